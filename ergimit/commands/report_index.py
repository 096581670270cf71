"""`python -m ergimit report-index --pages P.html... --selection SEL.csv... --values V.csv --comparisons C.csv
--figures FIG4.png FIG2.png FIG3.png --summary summary.md --out index.html`: the study's front page."""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("--pages", nargs="+", required=True, metavar="PAGE.html", help="the subject pages it links")
    p.add_argument("--selection", nargs="+", required=True, metavar="selection.csv", help="each subject's selection")
    p.add_argument("--values", required=True, metavar="subjects.csv")
    p.add_argument("--comparisons", required=True, metavar="comparisons.csv")
    p.add_argument("--figures", nargs=3, required=True, metavar=("FIG4.png", "FIG2.png", "FIG3.png"))
    p.add_argument("--summary", required=True, metavar="summary.md")
    p.add_argument("--title", default="Ergodic imitation: the cart-pole study")
    p.add_argument("--out", required=True, metavar="index.html")


def run(args) -> int:
    from pathlib import Path

    import pandas as pd

    from ..errors import InputError
    from ..reports.html import index_page
    from ..study.select import read_selection
    from ..trajectories import atomic_write_text

    selections = [read_selection(p) for p in args.selection]
    linked = {Path(p).stem for p in args.pages}
    missing = [s.subject for s in selections if s.subject not in linked]
    if missing:
        raise InputError(f"--pages: no page for subject {', '.join(missing)}; the index links one page a subject.")
    values = pd.read_csv(args.values, keep_default_na=False, na_values=[""])
    comparisons = pd.read_csv(args.comparisons, keep_default_na=False, na_values=[""])
    text = index_page(args.title, selections, values, comparisons, args.figures, Path(args.summary).read_text())
    atomic_write_text(args.out, text)
    print(f"wrote {args.out}")
    return 0
