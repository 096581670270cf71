"""`python -m ergimit stats metrics.csv --validated validated.json --out-comparisons C.csv --out-subjects V.csv
--out-noninferiority N.csv`.

The tests of the paper's claims over the validated study's subjects: the paired comparisons
(ergimit/stats/paired.py, docs/method.md §6.1) and the non-inferiority tests of its "at least as good" and
"comparable" claims (ergimit/stats/robustness.py, §6.3); subjects missing a value are counted as excluded,
never dropped silently. Also writes the per-subject values compared. The three tables are computed before any
is written.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("metrics", metavar="metrics.csv")
    p.add_argument("--validated", required=True, metavar="validated.json",
                   help="the study's validation summary (its subjects are the ones compared)")
    p.add_argument("--out-comparisons", required=True, metavar="comparisons.csv")
    p.add_argument("--out-subjects", required=True, metavar="subjects.csv",
                   help="per subject and outcome: the mean of each group (demos, definitions, expert)")
    p.add_argument("--out-noninferiority", required=True, metavar="noninferiority.csv")
    p.add_argument("--margin", type=float, default=0.2, metavar="SHARE",
                   help="non-inferiority margin: this share of what the reference achieves over the failed "
                        "attempts (default 0.2)")
    p.add_argument("--alpha", type=float, default=0.05, help="level of the non-inferiority tests (default 0.05)")



def run(args) -> int:
    from ..errors import InputError
    from ..stats import compare, subject_values
    from ..fileio import format_table
    from ..stats.robustness import noninferiority
    from ..study.results import read_metrics
    from ..fileio import atomic_write_text
    from .helpers import validated_subjects

    for name, value, high in (("--margin", args.margin, 1.0), ("--alpha", args.alpha, 0.5)):
        if not 0 < value < high:
            raise InputError(f"{name} must be between 0 and {high:g} (exclusive), got {value}.")
    subjects = validated_subjects(args.validated)
    metrics = read_metrics(args.metrics)
    extra = [s for s in dict.fromkeys(metrics["subject"]) if s not in subjects]
    values = subject_values(metrics, subjects + extra)
    table = compare(values, subjects)
    ni = noninferiority(values, subjects, args.margin, args.alpha)
    atomic_write_text(args.out_subjects, format_table(values))
    atomic_write_text(args.out_comparisons, format_table(table))
    atomic_write_text(args.out_noninferiority, format_table(ni))
    for row in table.itertuples(index=False):
        print(f"{row.comparison:18s} {row.outcome:15s} n={row.n_pairs:2d} excluded={row.n_excluded} "
              f"diff={row.mean_diff:.4g} t={row.t:.3g} lead={row.lead} p={row.p_lead:.3g} p_holm={row.p_holm:.3g} "
              f"BF10={row.bf10:.3g} {row.note}")
    for r in ni.itertuples(index=False):
        print(f"non-inferiority {r.comparison} {r.outcome}: diff={r.mean_diff:.4g} bound={r.bound:.4g} "
              f"p={r.p:.3g} p_holm={r.p_holm:.3g} noninferior={r.noninferior or '-'} {r.note}")
    return 0
