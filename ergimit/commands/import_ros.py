"""`python -m ergimit import-ros PATH... --subject S [--set N] --out DIR`: a rig's recordings -> study folder."""

from __future__ import annotations

import sys


def add_arguments(parser) -> None:
    parser.add_argument("paths", nargs="+", metavar="PATH",
                        help="ROS bags (ROS 1 .bag; ROS 2 bag folders, sqlite3 or MCAP), rostopic echo -p exports, "
                             "or folders of them as the lab publishes them (the rig profile picks the files)")
    parser.add_argument("--subject", required=True, metavar="S", help="subject id the trials belong to (e.g. R01)")
    parser.add_argument("--set", dest="set_", type=int, default=1, metavar="N",
                        help="set number of the imported attempts (from 1; default 1)")
    parser.add_argument("--out", required=True, metavar="DIR", help="study folder to create or extend")
    parser.add_argument("--attempt-start", type=int, default=None, metavar="A",
                        help="number of the first imported attempt (default: the next free one of the set)")
    parser.add_argument("--attempt-length", type=float, default=None, metavar="S",
                        help="protocol attempt_length in s of a new study (default: the study's, else the recordings' "
                             "most common trial length, restarts aside); an extended study keeps its own")
    parser.add_argument("--length-tolerance", type=float, default=None, metavar="S",
                        help="protocol length_tolerance in s of a new study (default: the study's, else two samples)")
    parser.add_argument("--stop-at-success", action="store_true", default=None,
                        help="the protocol stops an attempt when the pole reaches the success set: a recording "
                             "that ends there early is an attempt (a new study; an extended one keeps its own)")
    parser.add_argument("--min-duration", type=float, default=None, metavar="S",
                        help="also drop as a fragment any trial shorter than this (default: none; restarts are "
                             "fragments whatever their length)")
    parser.add_argument("--rig", default=None, metavar="RIG.yaml",
                        help="rig profile: topics, fields and file names of the rig (default: the shipped "
                             "trep_omni_cart profile; see docs/rigs.md)")
    parser.add_argument("--plant", default=None, metavar="PLANT.yaml",
                        help="nominal plant of a new study: a plant YAML, a study folder or its study.yaml "
                             "(default: ergimit/data/cartpole.yaml, the rig's)")
    parser.add_argument("--name", default=None, help="study name of a new study (default: the folder name)")
    parser.add_argument("--gzip", action="store_true", help="write a new subject's trials as trials/S.csv.gz")


def run(args) -> int:
    from ..study.import_ros import import_ros
    from ..study.validate import validate_study

    def progress(line):
        print(f"ergimit import-ros: {line}", file=sys.stderr, flush=True)

    result = import_ros(args.paths, args.out, args.subject, args.set_, attempt_start=args.attempt_start,
                        attempt_length=args.attempt_length, length_tolerance=args.length_tolerance,
                        min_duration=args.min_duration, plant_path=args.plant, name=args.name, gzip=args.gzip,
                        stop_at_success=args.stop_at_success, rig=args.rig, progress=progress)
    for path, why in result.skipped:
        print(f"{path}: skipped, {why}")
    attempts = {id(trial): attempt for trial, attempt in result.trials}
    for trial in result.order:
        where = trial.where()
        if id(trial) not in attempts:
            print(f"{where}: {len(trial.frame)} samples, {trial.duration:.3f} s -> dropped, "
                  f"{result.dropped[id(trial)]}")
            continue
        cleaned = []
        if trial.placeholder:
            cleaned.append("placeholder row dropped")
        if trial.repeats:
            cleaned.append(f"{trial.repeats} repeated sys_time rows dropped")
        if id(trial) in result.kept_why:
            cleaned.append(result.kept_why[id(trial)])
        print(f"{where}: {len(trial.frame)} samples, {trial.duration:.3f} s -> set {args.set_}, "
              f"attempt {attempts[id(trial)]}" + (f" ({', '.join(cleaned)})" if cleaned else ""))
    for note in result.notes:
        print(f"ergimit import-ros: note: {note}", file=sys.stderr)
    p = result.protocol
    print(f"{result.trials_file}: attempts written: {len(result.trials)}, trials dropped: "
          f"{len(result.fragments)}, files skipped: {len(result.skipped)}; protocol: sets {p['sets']}, "
          f"attempts_per_set {p['attempts_per_set']}, attempt_length {p['attempt_length']:g} s, "
          f"length_tolerance {p['length_tolerance']:g} s" + (", stop_at_success" if p.get("stop_at_success") else "")
          + ".")
    report = validate_study(args.out)
    for message in report.errors:
        print(f"ergimit import-ros: error: {message}", file=sys.stderr)
    if not report.ok:
        return 2
    print(report.line())
    return 0
