"""`arm-teleop`: record your own demonstration of an arm task with the arrow keys in the pybullet GUI.

Arrow keys move the desired end effector (up = away from the robot, left = to its left); Enter or
q ends the recording. Name the file pos_XX.csv or neg_XX.csv inside a folder to use it with
`load_demos` (ergimit/arm/teleop.py).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..arm.tasks import TASKS
from ..errors import InputError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--task", required=True, choices=sorted(TASKS), help="which arm task")
    parser.add_argument("--out", required=True, type=Path, help="demonstration CSV to write")
    parser.add_argument("--duration", type=float, default=60.0, help="longest recording in s (default 60)")
    parser.add_argument("--start", type=float, nargs=2, metavar=("X", "Y"),
                        help="start of the end effector (default: the task's usual start)")


def run(args) -> int:
    from ..arm.scores import score
    from ..arm.sim import ArmSim
    from ..arm.tasks import get_task
    from ..arm.teleop import gui_keys, teleop_loop

    if not args.duration > 0:
        raise InputError(f"--duration must be positive, got {args.duration:g}.")
    task = get_task(args.task)
    if args.start is not None and not task.contains(args.start):
        raise InputError(f"--start {args.start[0]:g} {args.start[1]:g} lies outside the {task.name} workspace "
                         f"x {task.workspace[0]}, y {task.workspace[1]}.")
    print("Arrow keys move the end effector; Enter or q ends the recording.")
    with ArmSim(task, gui=True) as sim:
        rec = teleop_loop(sim, gui_keys(sim), args.duration, start=args.start, realtime=True)
    rec.write(args.out)
    s = score(task, rec.ee, rec.contact)
    print(f"{args.out}: {rec.duration:.1f} s; score {s.score:.2f}, collided {s.collided}.")
    return 0
