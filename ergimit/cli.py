"""The `python -m ergimit` command line: one sub-command a module under ergimit/commands/."""

from __future__ import annotations

import argparse
import importlib
import sys

from .errors import InputError

# name -> (module, one-line help). Each module defines add_arguments(parser) and run(args) -> int.
COMMANDS = {
    "learn": ("ergimit.commands.learn", "learn a task definition (JSON) from positive and negative demos"),
    "learn-subject": ("ergimit.commands.learn_subject", "learn all of a subject's task definitions from its selection.csv"),
    "reconstruct": ("ergimit.commands.reconstruct", "run ergodic MPC on a task definition and write the run"),
    "evaluate": ("ergimit.commands.evaluate", "success time and ergodic metric of a cart-pole run (JSON)"),
    "arm-demos": ("ergimit.commands.arm_demos", "record the paper's arm demonstration set with a scripted operator"),
    "arm-teleop": ("ergimit.commands.arm_teleop", "record an arm demonstration with the arrow keys in the pybullet GUI"),
    "arm-run": ("ergimit.commands.arm_run", "learn the arm task definitions from demos and run each on the simulated arm"),
    "arm-summary": ("ergimit.commands.arm_summary", "merge the arm runs' tables and write the arm results summary"),
    "arm-figures": ("ergimit.commands.arm_figures", "draw the arm tasks' Figs. 5 and 6 from the arm runs"),
    "validate": ("ergimit.commands.validate", "check a raw study folder (study.yaml, participants.csv, trials/)"),
    "import-ros": ("ergimit.commands.import_ros", "import the lab's rostopic-echo CSV recordings into a study folder"),
    "simulate-study": ("ergimit.commands.simulate_study", "simulate the 24-participant cart-pole study as a study folder"),
    "simulate-expert": ("ergimit.commands.simulate_expert", "the expert study folder: 3 optimal demos, 3 deliberate failures"),
    "calibrate": ("ergimit.commands.calibrate", "the simulated participants against the calibration targets (report)"),
    "record": ("ergimit.commands.record", "drive the cart-pole yourself through the study protocol (or an arm task) and record it"),
    "replay": ("ergimit.commands.replay", "animate a recorded attempt (and a reconstruction) in a window, or write a GIF/MP4"),
    "select": ("ergimit.commands.select", "select a subject's positive and negative demos from a study (selection.csv)"),
    "reconstruct-subject": ("ergimit.commands.reconstruct_subject", "reconstruct a subject's task definitions for every seed"),
    "metrics": ("ergimit.commands.metrics", "evaluate every demo and reconstruction into metrics.csv"),
    "stats": ("ergimit.commands.stats", "the study's paired comparisons (comparisons.csv) from metrics.csv"),
    "figures": ("ergimit.commands.figures", "the paper's Figs. 2-4 from the pipeline's results (PNG and PDF)"),
    "subject-figures": ("ergimit.commands.subject_figures", "a subject's demos and definitions figures"),
    "report": ("ergimit.commands.report", "a subject's HTML report page"),
    "report-index": ("ergimit.commands.report_index", "the study's HTML index page"),
    "sweep-summary": ("ergimit.commands.sweep_summary", "summarise a parameter sweep (table and figure)"),
    "summarize": ("ergimit.commands.summarize", "summary.md: our numbers beside the paper's claims"),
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
