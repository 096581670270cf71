"""`record cartpole`: drive the study's cart-pole yourself through the protocol; `record arm`: the arm tasks.

    python -m ergimit record cartpole --subject S --out DIR [--study study.yaml] [--negative]
                                      [--input keyboard|mouse|joystick]
    python -m ergimit record arm --task reaching|cleaning --out DEMO.csv

Every finished cart-pole attempt is appended to DIR/trials/S.csv (with participants.csv and
study.yaml), so DIR is a study folder the pipeline reads; running again continues where S stopped.
--negative labels the attempts as deliberate "what not to do" demonstrations.
"""

from __future__ import annotations

import argparse
import importlib.util
from pathlib import Path

ARM_TELEOP = "ergimit.arm.teleop"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="system", required=True, metavar="SYSTEM")
    cp = sub.add_parser("cartpole", help="the study's cart-pole in a pygame window, 60 Hz")
    cp.add_argument("--subject", required=True, help="subject id, e.g. S01 (names trials/S01.csv)")
    cp.add_argument("--out", required=True, type=Path, metavar="DIR", help="study folder to record into")
    cp.add_argument("--study", type=Path, metavar="study.yaml",
                    help="plant and protocol (default: DIR/study.yaml if present, else the study's defaults)")
    cp.add_argument("--negative", action="store_true",
                    help="'what not to do' mode: label the attempts as negative demonstrations")
    cp.add_argument("--input", default="keyboard", choices=("keyboard", "mouse", "joystick"),
                    help="keyboard arrows (default), mouse (spring-damper to the pointer) or joystick")
    arm = sub.add_parser("arm", help="an arm task in the pybullet GUI with the arrow keys")
    if importlib.util.find_spec(ARM_TELEOP) is not None:
        from . import arm_teleop
        arm_teleop.add_arguments(arm)
    else:
        arm.add_argument("rest", nargs=argparse.REMAINDER)


def run(args) -> int:
    if args.system == "arm":
        return _record_arm(args)
    from ..recorder.display import require_display

    require_display("recording needs a window (run it on a desktop, or over ssh -X)")
    from ..recorder.cartpole import open_recorder, run_window

    rec = open_recorder(args.out, args.subject, study=args.study, negative=args.negative, device=args.input)
    print("space starts an attempt, esc quits; each attempt is saved as soon as it ends.")
    run_window(rec)
    done = len(rec.trials.recorded)
    print(f"{rec.trials.path}: {done} of {len(rec.setup.slots)} attempts recorded"
          + ("" if rec.queue else "; the protocol is complete") + ".")
    return 0


def _record_arm(args) -> int:
    if importlib.util.find_spec(ARM_TELEOP) is None:
        print("ergimit record arm: the arm branch (ergimit/arm/teleop.py) is not installed in this copy of "
              "ergimit; only `record cartpole` is available.")
        return 1
    from . import arm_teleop
    return arm_teleop.run(args)
