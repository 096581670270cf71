"""`python -m ergimit validate DIR`: check a raw study folder; print warnings, errors or a summary."""

from __future__ import annotations

import json
import sys

from .helpers import add_paths_relative_to, recorded_path


def add_arguments(parser) -> None:
    parser.add_argument("folder", metavar="DIR", help="study folder (study.yaml, participants.csv, trials/)")
    parser.add_argument("--tolerance", type=float, default=None, metavar="S",
                        help="how much shorter than attempt_length an attempt may be (s); "
                             "default: length_tolerance of study.yaml")
    parser.add_argument("--summary", default=None, metavar="OUT.json",
                        help="on success, write a machine-readable summary here (the pipeline's validated marker)")
    add_paths_relative_to(parser)


def run(args) -> int:
    from ..errors import InputError
    from ..study.validate import validate_study
    from ..fileio import atomic_write_text, check_output

    if args.tolerance is not None and not args.tolerance >= 0:
        raise InputError(f"--tolerance {args.tolerance:g}: the length tolerance must be a number of seconds >= 0.")
    if args.summary:
        check_output(args.summary, "--summary")
    report = validate_study(args.folder, tolerance=args.tolerance)
    if args.paths_relative_to is not None:
        report = report.shown_as(recorded_path(report.folder, args.paths_relative_to))
    for message in report.warnings:
        print(f"ergimit validate: warning: {message}", file=sys.stderr)
    for message in report.errors:
        print(f"ergimit validate: error: {message}", file=sys.stderr)
    if not report.ok:
        print(f"ergimit validate: {args.folder}: {len(report.errors)} error(s); the study is not valid.",
              file=sys.stderr)
        return 2
    if args.summary:
        atomic_write_text(args.summary, json.dumps(report.summary(), indent=2) + "\n")
    print(report.line())
    return 0
