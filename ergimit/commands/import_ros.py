"""`python -m ergimit import-ros PATH... --subject S [--set N] --out DIR`: ROS recordings -> study folder."""

from __future__ import annotations

import sys


def add_arguments(parser) -> None:
    parser.add_argument("paths", nargs="+", metavar="PATH",
                        help="rostopic echo -p CSV exports, or folders of them (every *.csv below, by path)")
    parser.add_argument("--subject", required=True, metavar="S", help="subject id the trials belong to (e.g. R01)")
    parser.add_argument("--set", dest="set_", type=int, default=1, metavar="N",
                        help="set number of the imported attempts (from 1; default 1)")
    parser.add_argument("--out", required=True, metavar="DIR", help="study folder to create or extend")
    parser.add_argument("--attempt-start", type=int, default=None, metavar="A",
                        help="number of the first imported attempt (default: the next free one of the set)")
    parser.add_argument("--attempt-length", type=float, default=None, metavar="S",
                        help="protocol attempt_length in s (default: the study's, else the recordings' most "
                             "common trial length, to a whole sample)")
    parser.add_argument("--length-tolerance", type=float, default=None, metavar="S",
                        help="protocol length_tolerance in s (default: the study's, else two samples)")
    parser.add_argument("--min-duration", type=float, default=None, metavar="S",
                        help="a trial shorter than this is a fragment of a restart and is dropped "
                             "(default: half the attempt length)")
    parser.add_argument("--plant", default=None, metavar="PLANT.yaml",
                        help="nominal plant of a new study: a plant YAML, a study folder or its study.yaml "
                             "(default: ergimit/data/cartpole.yaml, the rig's)")
    parser.add_argument("--name", default=None, help="study name of a new study (default: the folder name)")
    parser.add_argument("--gzip", action="store_true", help="write a new subject's trials as trials/S.csv.gz")


def run(args) -> int:
    from ..study.import_ros import import_ros
    from ..study.validate import validate_study

    result = import_ros(args.paths, args.out, args.subject, args.set_, attempt_start=args.attempt_start,
                        attempt_length=args.attempt_length, length_tolerance=args.length_tolerance,
                        min_duration=args.min_duration, plant_path=args.plant, name=args.name, gzip=args.gzip)
    attempts = {id(trial): attempt for trial, attempt in result.trials}
    for trial in result.order:
        where = f"{trial.source} trial {trial.index} (rows {trial.first_row}-{trial.last_row})"
        if id(trial) not in attempts:
            print(f"{where}: {len(trial.frame)} samples, {trial.duration:.3f} s -> dropped, a fragment "
                  f"(shorter than --min-duration {result.min_duration:g} s)")
            continue
        cleaned = []
        if trial.placeholder:
            cleaned.append("placeholder row dropped")
        if trial.repeats:
            cleaned.append(f"{trial.repeats} repeated sys_time rows dropped")
        print(f"{where}: {len(trial.frame)} samples, {trial.duration:.3f} s -> set {args.set_}, "
              f"attempt {attempts[id(trial)]}" + (f" ({', '.join(cleaned)})" if cleaned else ""))
    for note in result.notes:
        print(f"ergimit import-ros: note: {note}", file=sys.stderr)
    p = result.protocol
    print(f"{result.trials_file}: attempts written: {len(result.trials)}, fragments dropped: "
          f"{len(result.fragments)}; protocol: sets {p['sets']}, attempts_per_set {p['attempts_per_set']}, "
          f"attempt_length {p['attempt_length']:g} s, length_tolerance {p['length_tolerance']:g} s.")
    report = validate_study(args.out)
    for message in report.errors:
        print(f"ergimit import-ros: error: {message}", file=sys.stderr)
    if not report.ok:
        return 2
    print(report.line())
    return 0
