"""`python -m ergimit report-index --selection SEL.csv... --values V.csv --figures fig4.png ... --summary summary.md
--metrics metrics.csv --subject-figures S01_demos.png S01_definitions.png ... --out report/index.html`: the study's
front page and, with --metrics, every subject's page beside it (the report folder, whose links all resolve inside
it). Without --metrics, --pages names the subject pages written otherwise (`ergimit report`)."""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("--pages", nargs="*", default=[], metavar="PAGE.html",
                   help="the subject pages it links, written otherwise (without --metrics)")
    p.add_argument("--metrics", default=None, metavar="metrics.csv",
                   help="write every subject's page beside the index, with its rows of metrics.csv")
    p.add_argument("--subject-figures", nargs="*", default=[], metavar="PNG",
                   help="the subject pages' figures, <subject>_demos.png and <subject>_definitions.png")
    p.add_argument("--gap", type=float, default=0.2,
                   help="the gap (s) below which metrics.csv's longest stays merge stays (for the pages' headings)")
    p.add_argument("--selection", nargs="+", required=True, metavar="selection.csv", help="each subject's selection")
    p.add_argument("--values", required=True, metavar="subjects.csv")
    p.add_argument("--figures", nargs="+", required=True, metavar="FIG.png",
                   help="the study's figures, named as the registry's figures (fig4.png, fig2.png, ...; those present)")
    p.add_argument("--example", default=None, metavar="fig3.json", help="Fig. 3's subject and why")
    p.add_argument("--stats", nargs="*", default=[], metavar="TABLE.csv", help="statistics tables to show")
    p.add_argument("--summary", required=True, metavar="summary.md")
    p.add_argument("--study", required=True, metavar="STUDY", help="the study folder (its name heads the page)")
    p.add_argument("--calibration", default=None, metavar="DIR",
                   help="the calibration folder of a simulated study (its participants are then named simulated)")
    p.add_argument("--title", default="Ergodic imitation: the cart-pole study")
    p.add_argument("--expert", choices=("simulated", "recorded"), default=None,
                   help="what the expert study is, for the banner (the pipeline's: simulated unless expert_dir is given)")
    p.add_argument("--out", required=True, metavar="index.html")


def participants(folder) -> tuple[str, dict | None]:
    """("simulated", calibration.json) with a calibration folder, else ("recorded", None)."""
    import json
    from pathlib import Path

    from ..errors import InputError

    if not folder:
        return "recorded", None
    path = Path(folder) / "calibration.json"
    try:
        return "simulated", json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: cannot read the calibration report ({exc}).") from None


def run(args) -> int:
    import json
    from pathlib import Path

    import pandas as pd

    from .. import registry
    from ..errors import InputError
    from ..reports.html import banner, index_page, subject_page
    from ..study.format import read_study
    from ..study.results import read_metric_rows
    from ..study.select import EXPERT, read_selection
    from ..trajectories import atomic_write_text

    selections = [read_selection(p) for p in args.selection]
    linked = {Path(p).stem for p in args.pages}
    missing = [s.subject for s in selections if s.subject not in linked]
    if missing and args.metrics is None:
        raise InputError(f"--pages: no page for subject {', '.join(missing)}; the index links one page a subject.")
    figures = {Path(p).stem: p for p in args.figures}
    unknown = [p for stem, p in figures.items() if registry.figure_by_file(stem) is None]
    if unknown:
        raise InputError(f"--figures {unknown[0]}: not a figure of the registry (ergimit/registry.py FIGURES).")
    values = pd.read_csv(args.values, keep_default_na=False, na_values=[""])
    kind, calibration = participants(args.calibration)
    example = json.loads(Path(args.example).read_text()) if args.example else None
    study = read_study(args.study)
    header = banner(study.name, kind, calibration, link=False, who=(study.config.get("design") or {}).get("participants"),
                    expert=args.expert)
    text = index_page(args.title, selections, values, figures, Path(args.summary).read_text(), args.stats, header,
                      example, (calibration, Path(args.calibration)) if calibration else None,
                      out_dir=Path(args.out).parent)
    if args.metrics is not None:
        rows = read_metric_rows(args.metrics)
        shown = {Path(p).name: p for p in args.subject_figures}
        who = (study.config.get("design") or {}).get("participants")
        order = [sel.subject for sel in selections]
        for i, sel in enumerate(selections):
            s = sel.subject
            pair = [shown.get(f"{s}_{kind_}.png") for kind_ in ("demos", "definitions")]
            if None in pair:
                raise InputError(f"--subject-figures: no {s}_demos.png and {s}_definitions.png for subject {s}.")
            neighbours = (order[i - 1] if i > 0 else None, order[i + 1] if i < len(order) - 1 else None)
            head = banner(study.name, kind, calibration, who=who, expert=args.expert, page_is_expert=s == EXPERT)
            page = subject_page(sel, [r for r in rows if r["subject"] == s], pair, neighbours, args.gap, head)
            atomic_write_text(Path(args.out).with_name(f"{s}.html"), page)
    atomic_write_text(args.out, text)
    print(f"wrote {args.out}" + (f" and {len(selections)} subject pages" if args.metrics else ""))
    return 0
