"""`python -m ergimit report --selection SEL.csv --metrics metrics.csv --figures DEMOS.png DEFS.png --out S.html`.

One subject's HTML page (ergimit/reports/html.py): notes, demos, definitions, reconstructions, numbers.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("--selection", required=True, metavar="selection.csv")
    p.add_argument("--metrics", required=True, metavar="metrics.csv")
    p.add_argument("--figures", nargs=2, required=True, metavar=("DEMOS.png", "DEFINITIONS.png"))
    p.add_argument("--out", required=True, metavar="PAGE.html")


def run(args) -> int:
    from ..reports.html import subject_page
    from ..study.results import read_metrics
    from ..study.select import read_selection
    from ..trajectories import atomic_write_text

    selection = read_selection(args.selection)
    atomic_write_text(args.out, subject_page(selection, read_metrics(args.metrics), args.figures))
    print(f"wrote {args.out}")
    return 0
