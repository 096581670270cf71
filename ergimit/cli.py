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
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m ergimit", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(_module=module)
        importlib.import_module(module).add_arguments(p)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(importlib.import_module(args._module).run(args) or 0)
    except InputError as exc:
        print(f"ergimit {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
