"""`python -m ergimit report-index --pages P.html... --selection SEL.csv... --values V.csv --figures fig4.png ...
--summary summary.md --out index.html`: the study's front page."""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("--pages", nargs="+", required=True, metavar="PAGE.html", help="the subject pages it links")
    p.add_argument("--selection", nargs="+", required=True, metavar="selection.csv", help="each subject's selection")
    p.add_argument("--values", required=True, metavar="subjects.csv")
    p.add_argument("--figures", nargs="+", required=True, metavar="FIG.png",
                   help="the study's figures, named fig2.png ... fig6.png and baselines.png (those present)")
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



def run(args) -> int:
    import json
    from pathlib import Path

    import pandas as pd

    from ..errors import InputError
    from ..reports.html import banner, index_page
    from ..study.format import read_study
    from ..study.select import read_selection
    from ..fileio import atomic_write_text

    selections = [read_selection(p) for p in args.selection]
    linked = {Path(p).stem for p in args.pages}
    missing = [s.subject for s in selections if s.subject not in linked]
    if missing:
        raise InputError(f"--pages: no page for subject {', '.join(missing)}; the index links one page a subject.")
    figures = {Path(p).stem: p for p in args.figures}
    values = pd.read_csv(args.values, keep_default_na=False, na_values=[""])
    from .helpers import participants

    kind, calibration = participants(args.calibration)
    example = json.loads(Path(args.example).read_text()) if args.example else None
    study = read_study(args.study)
    header = banner(study.name, kind, calibration, link=False, who=(study.config.get("design") or {}).get("participants"),
                    expert=args.expert)
    text = index_page(args.title, selections, values, figures, Path(args.summary).read_text(), args.stats, header,
                      example, (calibration, Path(args.calibration)) if calibration else None,
                      out_dir=Path(args.out).parent)
    atomic_write_text(args.out, text)
    print(f"wrote {args.out}")
    return 0
