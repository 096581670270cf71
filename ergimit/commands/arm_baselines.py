"""`python -m ergimit arm-baselines --task reaching --demos DEMOS --runs 10 --seed 0 --duration 25 --out OUT`,
and with `--summarize OUT_TASK... --arm-metrics arm/metrics.csv --out-table T.csv --out-summary S.md` the
side-by-side table of posneg and the baselines over the arm tasks.

The baselines on an arm task (ergimit/baselines/arm.py): bc, bc-knn and bc-neg trained on the
demonstrations of posonly / posneg, a policy from end-effector position to velocity, run from the starts of
the definitions' runs under the planner's limits, executed on the simulated arm and scored from what it
measured. OUT holds policies/<baseline>.json, runs/<baseline>_<run>.csv and metrics.csv.
"""

from __future__ import annotations

from pathlib import Path


def add_arguments(parser) -> None:
    from ..arm.tasks import TASKS

    parser.add_argument("--summarize", nargs="+", type=Path, default=None, metavar="OUT_TASK",
                        help="instead of running: merge these baseline folders with --arm-metrics into a table")
    parser.add_argument("--arm-metrics", type=Path, default=None, metavar="metrics.csv",
                        help="the arm's metrics (posneg's runs), with --summarize")
    parser.add_argument("--out-table", type=Path, default=None, help="with --summarize: the side-by-side table (CSV)")
    parser.add_argument("--out-summary", type=Path, default=None, help="with --summarize: the summary's section")
    sub = parser.add_argument_group("running the baselines on one task (the arm-run options)")
    sub.add_argument("--task", choices=sorted(TASKS), help="which arm task")
    sub.add_argument("--demos", type=Path, help="demonstrations folder (python -m ergimit arm-demos)")
    sub.add_argument("--runs", type=int, default=10, help="runs per baseline, from the definitions' starts")
    sub.add_argument("--seed", type=int, default=0, help="seed of the starts and of the training (default 0)")
    sub.add_argument("--duration", type=float, default=None, help="seconds per run")
    for name, kind, what in (("--K", int, "basis order of the workspace box (its limits rows)"),
                             ("--speed-limit", float, "planner speed limit per axis (m/s)"),
                             ("--accel-limit", float, "planner acceleration limit per axis (m/s^2)")):
        sub.add_argument(name, type=kind, default=None, help=what)
    sub.add_argument("--sac", default=None, metavar="JSON", help="the arm SAC overrides (its dt and substeps apply)")
    sub.add_argument("--out", type=Path, help="output folder")


def run(args) -> int:
    import pandas as pd

    from ..errors import InputError
    from ..fileio import format_table
    from ..fileio import atomic_write_text

    if args.summarize:
        from ..baselines.arm import side_by_side

        if not (args.arm_metrics and args.out_table and args.out_summary):
            raise InputError("--summarize needs --arm-metrics, --out-table and --out-summary.")
        frames = [pd.read_csv(Path(d) / "metrics.csv", dtype={"collided": str}) for d in args.summarize]
        arm = pd.read_csv(args.arm_metrics, dtype={"collided": str})
        table = side_by_side(arm, pd.concat(frames, ignore_index=True))
        atomic_write_text(args.out_table, format_table(table))
        lines = ["## Robot arm: the standard learners beside the definitions", "",
                 "bc, bc-knn (posonly's demonstrations) and bc-neg (posneg's) as policies from end-effector position "
                 "to velocity, from the starts of the definitions' runs under the planner's limits, executed on the "
                 "simulated arm and scored from its measured end effector, as the definitions' runs are (reaching: "
                 "1 if it reached the target without touching the obstacle; cleaning: coverage of the allowed area, "
                 "0 if too near the object or touching it); posonly and posneg are the definitions' own runs. "
                 "No test: a handful of runs per method; the numbers as measured.", "",
                 "| task | method | runs | mean score | min | max | runs with contact |",
                 "| --- | --- | --- | --- | --- | --- | --- |"]
        for r in table.itertuples(index=False):
            lines.append(f"| {r.task} | {r.method} | {r.runs} | {r.score_mean:.3g} | {r.score_min:.3g} | "
                         f"{r.score_max:.3g} | {r.runs_with_contact} |")
        atomic_write_text(args.out_summary, "\n".join(lines) + "\n")
        print("\n".join(lines))
        return 0

    from dataclasses import replace

    from ..arm.tasks import get_task
    from ..arm.teleop import load_demos
    from ..baselines.arm import arm_baselines
    from .helpers import planner_from_args

    missing = [o for o in ("task", "demos", "duration", "out") if getattr(args, o) is None]
    if missing:
        raise InputError(f"arm-baselines: give --{' --'.join(missing)} (or --summarize).")
    if args.duration <= 0 or args.runs < 1:
        raise InputError(f"--duration must be positive and --runs at least 1, got {args.duration} and {args.runs}.")
    args.negative_weight, args.safety_threshold = None, None
    planner = replace(planner_from_args(args), safety="none")
    arm_baselines(get_task(args.task), load_demos(args.demos), args.runs, args.seed, args.duration, planner, args.out)
    return 0
