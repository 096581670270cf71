"""`python -m ergimit stats-review metrics.csv --validated study.json --out-bootstrap B.csv --out-mixed M.csv
--out-power P.csv`: the statistics a reviewer asks for beside the paired tests.

BCa bootstrap CIs of the paired mean differences, a linear mixed model on seed- and attempt-level rows where
the design allows one (identical copies collapsed), and power and sensitivity (ergimit/stats/robustness.py and
power.py; docs/method.md §6.4-6.7). All three tables are computed before any is written.
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("metrics", metavar="metrics.csv")
    p.add_argument("--validated", required=True, metavar="study.json",
                   help="the study's validation summary (its subjects are the ones compared)")
    p.add_argument("--alpha", type=float, default=0.05, help="significance level of the family (default 0.05)")
    p.add_argument("--power", type=float, default=0.8, help="target power of the sensitivity table (default 0.8)")
    p.add_argument("--confidence", type=float, default=0.95, help="bootstrap confidence level (default 0.95)")
    p.add_argument("--resamples", type=int, default=9999, help="bootstrap resamples (default 9999)")
    p.add_argument("--seed", type=int, default=2021, help="bootstrap seed (default 2021)")
    p.add_argument("--out-bootstrap", required=True, metavar="bootstrap.csv")
    p.add_argument("--out-mixed", required=True, metavar="mixed_model.csv")
    p.add_argument("--out-power", required=True, metavar="power.csv")


def check_arguments(args) -> None:
    from ..errors import InputError

    for name, value in (("--alpha", args.alpha), ("--power", args.power), ("--confidence", args.confidence)):
        if not 0 < value < 1:
            raise InputError(f"{name} must be between 0 and 1 (exclusive), got {value}.")
    if args.resamples < 100:
        raise InputError(f"--resamples must be at least 100, got {args.resamples}.")
    if args.seed < 0:
        raise InputError(f"--seed must be 0 or more, got {args.seed}.")


def run(args) -> int:
    from ..stats import compare, subject_values
    from ..fileio import format_table
    from ..stats.power import power_table
    from ..stats.robustness import bootstrap, mixed_model
    from ..study.results import read_metrics
    from ..fileio import atomic_write_text
    from .helpers import validated_subjects

    check_arguments(args)
    subjects = validated_subjects(args.validated)
    metrics = read_metrics(args.metrics)
    values = subject_values(metrics, subjects)
    tables = {
        args.out_bootstrap: bootstrap(values, subjects, args.confidence, args.resamples, args.seed),
        args.out_mixed: mixed_model(metrics, subjects),
        args.out_power: power_table(compare(values, subjects), len(subjects), args.alpha, args.power),
    }
    for path, table in tables.items():
        atomic_write_text(path, format_table(table))
    for r in tables[args.out_mixed].itertuples(index=False):
        print(f"mixed {r.comparison} {r.outcome}: {r.term} = {r.estimate:.4g} p={r.p:.3g} n_obs={r.n_obs} "
              f"collapsed={r.n_collapsed} converged={r.converged or '-'} {r.note}")
    design = tables[args.out_power].iloc[0]
    print(f"power: {design.n_pairs} subjects detect |d_z| >= {design.min_dz_holm:.3g} with power {args.power} "
          f"at alpha/m = {design.alpha_holm:.3g} ({design.min_dz_unadjusted:.3g} at alpha = {args.alpha})")
    return 0
