"""`python -m ergimit metrics --selection SEL.csv... --reconstructions DIR... [--baselines DIR...] --study STUDY --out metrics.csv`.

Evaluates every selected demonstration, every reconstruction and every baseline run (success time in the study's success
set, ergodic metric against the true task under the pipeline's basis, first entry into the success set and
longest stay) into the results contract's table.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("--selection", nargs="+", required=True, metavar="SEL.csv", help="each subject's selection.csv")
    p.add_argument("--reconstructions", nargs="*", default=[], metavar="DIR",
                   help="reconstruction folders, named after their subject (results/reconstructions/<subject>)")
    p.add_argument("--baselines", nargs="*", default=[], metavar="DIR",
                   help="baseline folders, named after their subject (results/baselines/<subject>)")
    p.add_argument("--study", required=True, metavar="STUDY", help="study folder whose protocol defines success")
    p.add_argument("--K", type=int, default=None, help="highest basis order per dimension of the metric")
    p.add_argument("--theta-dot-max", type=float, default=None, help="theta_dot half-width of the box (rad/s)")
    p.add_argument("--gap", type=float, default=0.2,
                   help="stays in the success set separated by less than this (s) count as one (longest stay)")
    p.add_argument("--out", required=True, metavar="metrics.csv")


def run(args) -> int:
    from pathlib import Path

    from ..definitions import cartpole_features
    from ..errors import InputError
    from ..study.format import read_study
    from ..study.results import subject_metrics, write_metrics
    from ..study.select import read_selection, study_success

    success = study_success(read_study(args.study))
    space = cartpole_features(args.theta_dot_max, args.K)
    folders = {Path(d).name: d for d in args.reconstructions}
    baselines = {Path(d).name: d for d in args.baselines}
    rows = []
    for sel in args.selection:
        subject = read_selection(sel).subject
        rows += subject_metrics(sel, folders.pop(subject, None), space, success, baselines.pop(subject, None),
                             gap=args.gap)
    for option, left in (("--reconstructions", folders), ("--baselines", baselines)):
        if left:
            raise InputError(f"{option} {', '.join(left.values())}: no selection.csv given for "
                             f"subject {', '.join(left)}.")
    write_metrics(args.out, rows)
    print(f"wrote {args.out}: {len(rows)} trajectories of {len(args.selection)} subjects")
    return 0
