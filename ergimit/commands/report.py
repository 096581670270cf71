"""`python -m ergimit report --selection SEL.csv --metrics metrics.csv --figures DEMOS.png DEFS.png --out S.html`.

One subject's HTML page: notes, demos and reconstructions with first entry, longest stay, time inside and
ergodic metric (the columns of metrics.csv), the two figures, and links to the previous and next subjects.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("--selection", required=True, metavar="selection.csv")
    p.add_argument("--metrics", required=True, metavar="metrics.csv")
    p.add_argument("--figures", nargs=2, required=True, metavar=("DEMOS.png", "DEFINITIONS.png"))
    p.add_argument("--study", required=True, metavar="STUDY", help="the subject's study folder")
    p.add_argument("--main-study", default=None, metavar="STUDY", help="the study the banner names (default --study)")
    p.add_argument("--subjects", nargs="*", default=[], metavar="S", help="every subject in page order (for links)")
    p.add_argument("--gap", type=float, default=0.2,
                   help="the gap (s) below which metrics.csv's longest stays merge stays (for the tables' heading)")
    p.add_argument("--calibration", default=None, metavar="DIR",
                   help="the calibration folder of a simulated study (its participants are then named simulated)")
    p.add_argument("--expert", choices=("simulated", "recorded"), default=None,
                   help="what the expert study is, for the banner (the pipeline's: simulated unless expert_dir is given)")
    p.add_argument("--out", required=True, metavar="PAGE.html")


def run(args) -> int:
    from ..reports.html import banner, subject_page
    from ..study.format import read_study_file
    from ..study.results import read_metric_rows
    from ..study.select import read_selection
    from ..trajectories import atomic_write_text
    from .report_index import participants

    study = read_study_file(args.study)
    selection = read_selection(args.selection)
    order = list(args.subjects)
    i = order.index(selection.subject) if selection.subject in order else -1
    neighbours = (order[i - 1] if i > 0 else None, order[i + 1] if 0 <= i < len(order) - 1 else None)
    kind, calibration = participants(args.calibration)
    main = read_study_file(args.main_study) if args.main_study else study
    who = (main.config.get("design") or {}).get("participants")
    header = banner(main.name, kind, calibration, who=who, expert=args.expert,
                    page_is_expert=selection.subject == "expert")
    metrics = read_metric_rows(args.metrics, selection.subject)
    page = subject_page(selection, metrics, args.figures, neighbours, args.gap, header)
    atomic_write_text(args.out, page)
    print(f"wrote {args.out}")
    return 0
