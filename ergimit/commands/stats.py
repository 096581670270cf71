"""`python -m ergimit stats metrics.csv --validated validated.json --out-comparisons C.csv --out-subjects V.csv`.

The study's paired comparisons (ergimit/stats/paired.py, docs/method.md §6.1) over the validated study's
subjects; subjects missing a value are counted as excluded, never dropped silently. Also writes the
per-subject values compared.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("metrics", metavar="metrics.csv")
    p.add_argument("--validated", required=True, metavar="validated.json",
                   help="the study's validation summary (its subjects are the ones compared)")
    p.add_argument("--out-comparisons", required=True, metavar="comparisons.csv")
    p.add_argument("--out-subjects", required=True, metavar="subjects.csv",
                   help="per subject and outcome: the mean of each group (demos, definitions, expert)")


def validated_subjects(path) -> list[str]:
    """The subjects of a validation summary (python -m ergimit validate --summary)."""
    import json

    from ..errors import InputError

    try:
        return list(json.loads(open(path).read())["subjects"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(f"{path}: not a validation summary with a subjects list ({exc}).") from None


def run(args) -> int:
    from ..stats import compare, format_table, subject_values
    from ..study.results import read_metrics
    from ..trajectories import atomic_write_text

    subjects = validated_subjects(args.validated)
    metrics = read_metrics(args.metrics)
    extra = [s for s in dict.fromkeys(metrics["subject"]) if s not in subjects]
    values = subject_values(metrics, subjects + extra)
    table = compare(values, subjects)
    atomic_write_text(args.out_subjects, format_table(values))
    atomic_write_text(args.out_comparisons, format_table(table))
    for row in table.itertuples(index=False):
        print(f"{row.comparison:18s} {row.outcome:15s} n={row.n_pairs:2d} excluded={row.n_excluded} "
              f"diff={row.mean_diff:.4g} t={row.t:.3g} p={row.p:.3g} p_holm={row.p_holm:.3g} {row.note}")
    return 0
