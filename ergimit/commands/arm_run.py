"""`arm-run`: posonly, negonly and posneg definitions from an arm demos folder, N planned runs each on the arm.

    python -m ergimit arm-run --task cleaning --demos DEMOS --runs 10 --seed 0 --duration 60 --jobs 2 --out OUT

Writes the batch folder OUT (definitions/, runs/, metrics.csv, tracking.csv, details.csv,
manifest.json; see ergimit/arm/runs.py), built beside OUT and swapped in whole. --jobs N runs N of
the runs at a time in worker processes; the folder is byte-identical for any N.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..arm.tasks import TASKS
from ..errors import InputError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--task", required=True, choices=sorted(TASKS), help="which arm task")
    parser.add_argument("--demos", required=True, type=Path, help="demonstrations folder (python -m ergimit arm-demos)")
    parser.add_argument("--runs", type=int, default=10, help="runs per definition, from random starts (default 10)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the starts and the planner (>= 0, default 0)")
    parser.add_argument("--duration", type=float, required=True, help="seconds per run")
    parser.add_argument("--K", type=int, default=None, help="highest basis order per dimension (default 8)")
    parser.add_argument("--negative-weight", type=float, default=None, help="gamma in (P - gamma N)/(1 - gamma)")
    parser.add_argument("--speed-limit", type=float, default=None, help="planner speed limit per axis (m/s)")
    parser.add_argument("--accel-limit", type=float, default=None, help="planner acceleration limit per axis (m/s^2)")
    parser.add_argument("--sac", default=None, metavar="JSON",
                        help='overrides of the arm SAC settings as a JSON object, e.g. \'{"horizon": 1.5}\'')
    parser.add_argument("--safety", choices=("none", "learned"), default="none",
                        help="learned: also run posneg behind the barrier of its learned avoid set (posneg+safe)")
    parser.add_argument("--safety-threshold", type=float, default=None,
                        help="learned avoid set: negatives' density above this x uniform where posneg < 0 (default 1)")
    parser.add_argument("--jobs", type=int, default=1, metavar="N",
                        help="runs in parallel, one worker process each (default 1; the output does not depend on it)")
    parser.add_argument("--out", required=True, type=Path, help="output folder (replaced if it holds an earlier batch)")




def run(args) -> int:
    from ..arm.runs import run_batch, write_batch
    from ..arm.tasks import get_task

    if args.seed < 0:
        raise InputError(f"--seed must be a non-negative integer, got {args.seed}.")
    if args.jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {args.jobs}.")
    task = get_task(args.task)
    from .helpers import planner_from_args

    batch = run_batch(task, args.demos, args.runs, args.seed, args.duration, planner_from_args(args), jobs=args.jobs)
    write_batch(batch, args.out, args.demos)
    collided = sum(r.score.collided for r in batch.runs)
    print(f"{args.out}: {len(batch.runs)} {task.name} runs of {args.duration:g} s "
          f"({args.runs} per definition), {collided} with contact; {batch.wall_time:.1f} s wall time, {args.jobs} job(s).")
    return 0
