"""`python -m ergimit stats-baselines metrics.csv --validated validated.json --out baselines.csv --figure STEM --summary PART.md`.

The task definitions against the baselines (ergimit/stats/baselines.py, docs/method.md §6.9): the paired
tests of posneg and posonly against bc, bc-knn and bc-neg and of bc-neg against bc, Holm over this table's
own rows; the figure of every method subject by subject; and the summary's paragraph with its verdict rule.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("metrics", metavar="metrics.csv")
    p.add_argument("--validated", required=True, metavar="validated.json",
                   help="the study's validation summary (its subjects are the ones compared)")
    p.add_argument("--alpha", type=float, default=0.05, help="significance level of the verdicts (default 0.05)")
    p.add_argument("--duration", type=float, default=None, help="run length (s), quoted in the paragraph")
    p.add_argument("--out", required=True, metavar="baselines.csv")
    p.add_argument("--figure", required=True, metavar="STEM", help="writes STEM.png and STEM.pdf")
    p.add_argument("--summary", required=True, metavar="PART.md", help="the summary's paragraph (markdown)")


def run(args) -> int:
    from ..figures.baselines import baselines_figure
    from ..figures.style import savefig
    from ..reports.baselines import baselines_paragraph, means_lines
    from ..fileio import format_table
    from ..stats.baselines import compare_baselines, method_values
    from ..study.results import read_metrics
    from ..fileio import atomic_write_text
    from .helpers import validated_subjects

    subjects = validated_subjects(args.validated)
    metrics = read_metrics(args.metrics)
    extra = [s for s in dict.fromkeys(metrics["subject"]) if s not in subjects]   # the expert
    values = method_values(metrics, subjects + extra)
    table = compare_baselines(values, subjects)
    atomic_write_text(args.out, format_table(table))
    savefig(baselines_figure(metrics, subjects), args.figure)
    text = baselines_paragraph(table, args.alpha, args.duration, means_lines(values, subjects))
    atomic_write_text(args.summary, text)
    print(text)
    return 0
