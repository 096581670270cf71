"""`python -m ergimit import-ros FILES... --subject S --set N --out DIR`: ROS recordings -> study folder."""

from __future__ import annotations

import sys


def add_arguments(parser) -> None:
    parser.add_argument("files", nargs="+", metavar="FILE",
                        help="rostopic echo -p CSV exports, one or more trials each")
    parser.add_argument("--subject", required=True, metavar="S", help="subject id the trials belong to (e.g. R01)")
    parser.add_argument("--set", dest="set_", type=int, required=True, metavar="N", help="set number (from 1)")
    parser.add_argument("--out", required=True, metavar="DIR", help="study folder to create or extend")
    parser.add_argument("--attempt-start", type=int, default=None, metavar="A",
                        help="number of the first imported attempt (default: the next free one of the set)")
    parser.add_argument("--attempt-length", type=float, default=None, metavar="S",
                        help="protocol attempt_length in s (default: the longest recorded attempt)")
    parser.add_argument("--length-tolerance", type=float, default=None, metavar="S",
                        help="protocol length_tolerance in s (default: enough for the shortest attempt)")
    parser.add_argument("--plant", default=None, metavar="PLANT.yaml",
                        help="nominal plant of a new study (default: ergimit/data/cartpole.yaml, the rig's)")
    parser.add_argument("--name", default=None, help="study name of a new study (default: the folder name)")
    parser.add_argument("--gzip", action="store_true", help="write a new subject's trials as trials/S.csv.gz")


def run(args) -> int:
    from ..study.import_ros import import_ros
    from ..study.validate import validate_study

    result = import_ros(args.files, args.out, args.subject, args.set_, attempt_start=args.attempt_start,
                        attempt_length=args.attempt_length, length_tolerance=args.length_tolerance,
                        plant_path=args.plant, name=args.name, gzip=args.gzip)
    for trial, attempt in result.trials:
        cleaned = []
        if trial.placeholder:
            cleaned.append("placeholder row dropped")
        if trial.repeats:
            cleaned.append(f"{trial.repeats} repeated sys_time rows dropped")
        print(f"{trial.source} trial {trial.index} (from row {trial.first_row}): {len(trial.frame)} samples, "
              f"{trial.duration:.3f} s -> set {args.set_}, attempt {attempt}"
              + (f" ({', '.join(cleaned)})" if cleaned else ""))
    for note in result.notes:
        print(f"ergimit import-ros: note: {note}", file=sys.stderr)
    p = result.protocol
    print(f"{result.trials_file}: attempts written: {len(result.trials)}; protocol: sets {p['sets']}, "
          f"attempts_per_set {p['attempts_per_set']}, attempt_length {p['attempt_length']:g} s, "
          f"length_tolerance {p['length_tolerance']:g} s.")
    report = validate_study(args.out)
    for message in report.errors:
        print(f"ergimit import-ros: error: {message}", file=sys.stderr)
    if not report.ok:
        return 2
    print(report.line())
    return 0
