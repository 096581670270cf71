"""`python -m ergimit calibrate STUDY_DIR --out DIR`: the simulated participants against the calibration targets."""

from __future__ import annotations

from .helpers import add_paths_relative_to, recorded_path


def add_arguments(parser) -> None:
    parser.add_argument("study", metavar="STUDY_DIR", help="a simulated study folder (from simulate-study)")
    parser.add_argument("--real", default=None, metavar="PATH",
                        help="the real operator: a folder of ROS exports, a study folder, or a trial summary CSV "
                             "(default: the committed summary ergimit/data/real_operator_summary.csv)")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="where calibration.md, calibration.json, calibration_attempts.csv and the figures go")
    add_paths_relative_to(parser)


def run(args) -> int:
    from ..study.calibration import calibration_report

    report = calibration_report(args.study, args.out, real=args.real,
                                shown_as=recorded_path(args.study, args.paths_relative_to))
    met = sum(r["met"] for r in report["targets"])
    print(f"{args.out}/calibration.md: {met} of {len(report['targets'])} calibration targets met.")
    for r in report["targets"]:
        if not r["met"]:
            print(f"  not met: {r['text']}: {r['value']:.3g}, target {r['bound']}")
    return 0
