"""The `python -m ergimit` command line: one sub-command a module under ergimit/commands/."""

from __future__ import annotations

import argparse
import importlib
import sys

import ergimit

from . import __version__
from .errors import InputError

# name -> (module, one-line help). Each module defines add_arguments(parser) and run(args) -> int.
# A user's commands, listed first by `--help` in this order.
USER_COMMANDS = {
    "learn": ("ergimit.commands.learn", "learn a task definition (JSON) from positive and negative demos"),
    "reconstruct": ("ergimit.commands.reconstruct", "run ergodic MPC on a task definition and write the run"),
    "evaluate": ("ergimit.commands.evaluate", "success time and ergodic metric of a cart-pole run (JSON)"),
    "validate": ("ergimit.commands.validate", "check a raw study folder (study.yaml, participants.csv, trials/)"),
    "import-ros": ("ergimit.commands.import_ros", "import the lab's rostopic-echo CSV recordings into a study folder"),
    "export": ("ergimit.commands.export", "write a study's attempts as the trajectory CSVs that learn takes"),
    "verify": ("ergimit.commands.verify", "check a finished run's tables against the published run's checksums"),
    "record": ("ergimit.commands.record", "drive the cart-pole yourself through the study protocol (or an arm task) and record it"),
    "replay": ("ergimit.commands.replay", "animate a recorded attempt (and a reconstruction) in a window, or write a GIF/MP4"),
}

# The pipeline's steps (the Snakefile runs them; each also works alone).
PIPELINE_STEPS = {
    "simulate-study": ("ergimit.commands.simulate_study", "simulate the 24-participant cart-pole study as a study folder"),
    "simulate-expert": ("ergimit.commands.simulate_expert", "the expert study folder: 3 optimal demos, 3 deliberate failures"),
    "calibrate": ("ergimit.commands.calibrate", "the simulated participants against the calibration targets (report)"),
    "select": ("ergimit.commands.select", "select a subject's positive and negative demos from a study (selection.csv)"),
    "learn-subject": ("ergimit.commands.learn_subject", "learn all of a subject's task definitions from its selection.csv"),
    "reconstruct-subject": ("ergimit.commands.reconstruct_subject", "reconstruct a subject's task definitions for every seed"),
    "baselines-subject": ("ergimit.commands.baselines_subject",
                          "train a subject's baselines (bc, bc-knn, bc-neg) on its demos and run each closed loop"),
    "metrics": ("ergimit.commands.metrics", "evaluate every demo and reconstruction into metrics.csv"),
    "stats": ("ergimit.commands.stats", "the paired comparisons and non-inferiority tests of the paper's claims"),
    "stats-review": ("ergimit.commands.stats_review", "bootstrap CIs, mixed model and power tables"),
    "stats-baselines": ("ergimit.commands.stats_baselines",
                        "the task definitions against the baselines (baselines.csv), their figure and paragraph"),
    "run-stats": ("ergimit.commands.run_stats", "each reconstruction's stays and spin, each definition's density"),
    "stats-learning": ("ergimit.commands.stats_learning", "success by set and its contrasts (learning.csv)"),
    "figures": ("ergimit.commands.figures", "the paper's Figs. 2-4 from the pipeline's results (PNG and PDF)"),
    "subject-figures": ("ergimit.commands.subject_figures", "a subject's demos and definitions figures"),
    "report": ("ergimit.commands.report", "a subject's HTML report page"),
    "report-index": ("ergimit.commands.report_index", "the study's HTML index page"),
    "sweep-summary": ("ergimit.commands.sweep_summary", "summarise a parameter sweep (table and figure)"),
    "summarize": ("ergimit.commands.summarize", "summary.md: our numbers beside the paper's claims"),
    "arm-demos": ("ergimit.commands.arm_demos", "record the paper's arm demonstration set with a scripted operator"),
    "arm-teleop": ("ergimit.commands.arm_teleop", "record an arm demonstration with the arrow keys in the pybullet GUI"),
    "arm-run": ("ergimit.commands.arm_run", "learn the arm task definitions from demos and run each on the simulated arm"),
    "arm-baselines": ("ergimit.commands.arm_baselines",
                      "the baselines on an arm task (position -> velocity policies), and their table beside posneg"),
    "arm-summary": ("ergimit.commands.arm_summary", "merge the arm runs' tables and write the arm results summary"),
    "arm-figures": ("ergimit.commands.arm_figures", "draw the arm tasks' Figs. 5 and 6 from the arm runs"),
}

COMMANDS = {**USER_COMMANDS, **PIPELINE_STEPS}

# One example a sub-command, shown at the end of its --help (tests parse each of them).
EXAMPLES = {
    "learn": "python -m ergimit learn good1.csv good2.csv --negative bad1.csv --negative bad2.csv --out task.json",
    "reconstruct": "python -m ergimit reconstruct task.json --duration 30 --seed 0 --out run.csv",
    "evaluate": "python -m ergimit evaluate run.csv",
    "validate": "python -m ergimit validate data/raw/example-real-operator",
    "import-ros": "python -m ergimit import-ros trial1.csv trial2.csv --subject R01 --set 1 --out my-study",
    "export": "python -m ergimit export my-study --subject R01 --set 1 --attempt 1 --out attempt.csv",
    "record": "python -m ergimit record cartpole --subject S01 --out my-study",
    "verify": "python -m ergimit verify results",
    "replay": "python -m ergimit replay my-study --subject S01 --set 1 --attempt 2 --out attempt.gif",
    "simulate-study": "python -m ergimit simulate-study --out results/study --subjects 4",
    "simulate-expert": "python -m ergimit simulate-expert --out results/expert",
    "calibrate": "python -m ergimit calibrate results/study --out results/calibration",
    "select": "python -m ergimit select results/study --subject S01 --out-table S01/selection.csv --out-demos S01/demos",
    "learn-subject": "python -m ergimit learn-subject S01/selection.csv --out-dir S01/definitions",
    "reconstruct-subject": "python -m ergimit reconstruct-subject S01/posneg.json --plant results/study --seeds 0 1 "
                           "--out S01/reconstructions/posneg",
    "baselines-subject": "python -m ergimit baselines-subject S01/selection.csv --study results/study --seeds 0 1 "
                         "--out S01/baselines",
    "metrics": "python -m ergimit metrics --selection S01/selection.csv --reconstructions S01/reconstructions/posneg "
               "--study results/study --out S01/metrics.csv",
    "stats": "python -m ergimit stats metrics.csv --validated validated.json --out-comparisons comparisons.csv "
             "--out-subjects subjects.csv --out-noninferiority noninferiority.csv",
    "stats-baselines": "python -m ergimit stats-baselines metrics.csv --validated validated.json --out baselines.csv "
                       "--figure baselines --summary baselines.md",
    "stats-review": "python -m ergimit stats-review metrics.csv --validated validated.json "
                    "--out-bootstrap bootstrap.csv --out-mixed mixed_model.csv --out-power power.csv",
    "run-stats": "python -m ergimit run-stats --definitions definitions/S01/posneg.json --reconstructions "
                 "reconstructions/S01 --study results/study --theta-dot-max 15 --out-runs runs.csv "
                 "--out-densities densities.csv",
    "stats-learning": "python -m ergimit stats-learning results/study --validated validated.json "
                      "--out-attempts attempts.csv --out-learning learning.csv",
    "figures": "python -m ergimit figures --study results/study --expert-definition expert.json "
               "--expert-reconstructions expert/ --example-selection S01/selection.csv --values subjects.csv "
               "--metrics metrics.csv --comparisons comparisons.csv --out-dir figures --out-example fig3.json",
    "subject-figures": "python -m ergimit subject-figures --study results/study --selection S01/selection.csv "
                       "--out-demos S01/demos.png --out-definitions S01/definitions.png",
    "report": "python -m ergimit report --selection S01/selection.csv --metrics S01/metrics.csv "
              "--figures S01/demos.png S01/definitions.png --study results/study --out S01.html",
    "report-index": "python -m ergimit report-index --selection S01/selection.csv --metrics metrics.csv "
                    "--subject-figures S01_demos.png S01_definitions.png "
                    "--values subjects.csv --figures fig4.png fig2.png fig3.png --stats comparisons.csv "
                    "--summary summary.md --study results/study --out report/index.html",
    "sweep-summary": "python -m ergimit sweep-summary --table sweep.tsv --metrics a/metrics.csv b/metrics.csv "
                     "--out-csv sweep.csv --out-figure sweep.png",
    "summarize": "python -m ergimit summarize --comparisons comparisons.csv --noninferiority noninferiority.csv "
                 "--values subjects.csv --runs runs.csv --densities densities.csv --validated validated.json "
                 "--duration 30 --out summary.md",
    "arm-demos": "python -m ergimit arm-demos --task reaching --seed 0 --out arm/reaching/demos",
    "arm-teleop": "python -m ergimit arm-teleop --task reaching --out demo.csv",
    "arm-run": "python -m ergimit arm-run --task reaching --demos arm/reaching/demos --duration 20 "
               "--out arm/reaching/runs",
    "arm-baselines": "python -m ergimit arm-baselines --task reaching --demos arm/reaching/demos --runs 2 "
                     "--duration 20 --out arm/baselines/reaching",
    "arm-summary": "python -m ergimit arm-summary arm/reaching/runs arm/cleaning/runs --out-dir arm/summary",
    "arm-figures": "python -m ergimit arm-figures --reaching arm/reaching/runs --cleaning arm/cleaning/runs "
                   "--cleaning-demos arm/cleaning/demos --out-dir arm/figures",
}


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Descriptions and examples as written; every option's default at the end of its help."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if ("default" in text or default is None or default is argparse.SUPPRESS or default is False
                or default == [] or isinstance(action, (argparse._VersionAction, argparse._HelpAction))):
            return text
        if action.option_strings or action.nargs in (argparse.OPTIONAL, argparse.ZERO_OR_MORE):
            return f"{text} (default: %(default)s)".lstrip()
        return text


class Parser(argparse.ArgumentParser):
    """argparse with the project's one error format: `ergimit COMMAND: error: SENTENCE.` on one line, exit 2
    (not argparse's usage block and its own prefix); `--help` shows the usage."""

    def error(self, message):
        name = self.prog.split()[-1] if self.prog.split()[-1] in COMMANDS else ""
        sys.stderr.write(f"ergimit{' ' + name if name else ''}: error: {message.rstrip('.')}; see "
                         f"{self.prog} --help.\n")
        sys.exit(2)


def _finish(parser: argparse.ArgumentParser) -> None:
    """Give `parser` and its nested sub-parsers the help formatter, and a help line to every defaulted option."""
    parser.formatter_class = HelpFormatter
    for action in parser._actions:
        if action.help is None and action.option_strings and action.default not in (None, False, [],
                                                                                     argparse.SUPPRESS):
            action.help = ""
            action.help = HelpFormatter("")._get_help_string(action)
        if isinstance(action, argparse._SubParsersAction):
            for child in action.choices.values():
                _finish(child)


def _overview() -> str:
    """The top --help's list of sub-commands: a user's commands first, the pipeline's steps apart."""
    width = max(map(len, COMMANDS)) + 2

    def rows(group):
        return "\n".join(f"  {name:<{width}}{help_text}" for name, (_, help_text) in group.items())

    return (f"{ergimit.__doc__.splitlines()[0]}\n\ncommands:\n{rows(USER_COMMANDS)}\n\n"
            f"pipeline steps (the Snakefile runs them; each also works alone):\n{rows(PIPELINE_STEPS)}\n\n"
            f"`python -m ergimit COMMAND --help` shows a command's options, defaults and an example.")


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser; with `only`, just that sub-command's module is imported (fast start-up)."""
    parser = Parser(prog="python -m ergimit", usage="%(prog)s [-h] [--version] COMMAND ...",
                                     description=_overview(), formatter_class=HelpFormatter)
    parser.add_argument("--version", action="version", version=f"ergimit {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", help=argparse.SUPPRESS,
                                parser_class=Parser)
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, prog=f"{parser.prog} {name}", description=help_text, formatter_class=HelpFormatter)
        p.set_defaults(_module=module)
        if only in (None, name):
            mod = importlib.import_module(module)
            mod.add_arguments(p)
            example = EXAMPLES.get(name) or getattr(mod, "EXAMPLE", None)
            if example:
                p.epilog = f"example:\n  {example}"
    _finish(parser)
    return parser


def parse(argv) -> argparse.Namespace:
    """Parsed arguments; a module's INTERMIXED attribute names the positional list that takes stray files
    (so `learn --negative bad.csv good.csv` reads good.csv as a positive, not as an error)."""
    parser = build_parser(argv[0] if argv and argv[0] in COMMANDS else "")
    args, extra = parser.parse_known_args(argv)
    if extra:
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[args.command]
        target = getattr(importlib.import_module(args._module), "INTERMIXED", None)
        if target is None or any(e.startswith("-") for e in extra):
            sub.error(f"unrecognized arguments: {' '.join(extra)}")
        setattr(args, target, list(getattr(args, target)) + extra)
    return args


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv:  # the overview, rather than "the following arguments are required"
        build_parser(only="").print_help(sys.stderr)
        return 2
    args = parse(argv)
    try:
        return int(importlib.import_module(args._module).run(args) or 0)
    except InputError as exc:
        print(f"ergimit {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except (IsADirectoryError, NotADirectoryError, PermissionError, FileNotFoundError) as exc:
        where = exc.filename or "a file"
        print(f"ergimit {args.command}: error: {where}: {exc.strerror or exc}.", file=sys.stderr)
        return 2
    except BrokenPipeError:     # the reader of our output went away (`| head`): no traceback, no more output
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except KeyboardInterrupt:   # files are written atomically: an interrupted command leaves none half-written
        print(f"ergimit {args.command}: interrupted; nothing was written.", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
