"""The `python -m ergimit` command line: one sub-command a module under ergimit/commands/."""

from __future__ import annotations

import argparse
import importlib
import sys

from .errors import InputError

# name -> (module, one-line help). Each module defines add_arguments(parser) and run(args) -> int.
COMMANDS = {
    "learn": ("ergimit.commands.learn", "learn a task definition (JSON) from positive and negative demos"),
    "reconstruct": ("ergimit.commands.reconstruct", "run ergodic MPC on a task definition and write the run"),
    "evaluate": ("ergimit.commands.evaluate", "success time and ergodic metric of a cart-pole run (JSON)"),
    "arm-demos": ("ergimit.commands.arm_demos", "record the paper's arm demonstration set with a scripted operator"),
    "arm-teleop": ("ergimit.commands.arm_teleop", "record an arm demonstration with the arrow keys in the pybullet GUI"),
    "validate": ("ergimit.commands.validate", "check a raw study folder (study.yaml, participants.csv, trials/)"),
    "import-ros": ("ergimit.commands.import_ros", "import the lab's rostopic-echo CSV recordings into a study folder"),
}


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser; with `only`, just that sub-command's module is imported (fast start-up)."""
    parser = argparse.ArgumentParser(prog="python -m ergimit", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(_module=module)
        if only in (None, name):
            importlib.import_module(module).add_arguments(p)
    return parser


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser(argv[0] if argv and argv[0] in COMMANDS else None).parse_args(argv)
    try:
        return int(importlib.import_module(args._module).run(args) or 0)
    except InputError as exc:
        print(f"ergimit {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
