"""`python -m ergimit simulate-study --out DIR [--seed S]`: the simulated 24-participant cart-pole study."""

from __future__ import annotations


def add_arguments(parser) -> None:
    parser.add_argument("--out", required=True, metavar="DIR", help="study folder to write (replaced if it is a study)")
    parser.add_argument("--seed", default=2021, type=int, metavar="S",
                        help="seed of the population and of every attempt (the pipeline's)")
    parser.add_argument("--subjects", type=int, default=24, metavar="N", help="participants S01..SN")
    parser.add_argument("--sets", type=int, default=3, help="sets per participant")
    parser.add_argument("--attempts", type=int, default=30, help="attempts per set")
    parser.add_argument("--duration", type=float, default=30.0, metavar="S", help="attempt length in s")
    parser.add_argument("--format", choices=("csv.gz", "csv"), default="csv.gz",
                        help="trial files: gzip-compressed (~78 MB for the full study) or plain CSV")
    parser.add_argument("--jobs", type=int, default=2, metavar="N",
                        help="processes simulating participants in parallel (same bytes for any N)")


def run(args) -> int:
    from ..errors import InputError
    from ..study.format import DEFAULT_PROTOCOL
    from ..study.simulate import write_simulated_study

    for name in ("subjects", "sets", "attempts", "jobs"):
        if getattr(args, name) < 1:
            raise InputError(f"--{name} {getattr(args, name)}: must be at least 1.")
    if not args.duration * 60.0 >= 2:
        raise InputError(f"--duration {args.duration:g}: an attempt needs at least two samples at 60 Hz.")
    protocol = {**DEFAULT_PROTOCOL, "sets": args.sets, "attempts_per_set": args.attempts,
                "attempt_length": float(args.duration)}
    participants = write_simulated_study(args.out, args.seed, n_subjects=args.subjects, protocol=protocol,
                                         suffix=f".{args.format}", workers=args.jobs)
    print(f"{args.out}: simulated study of {len(participants)} participants, {args.sets} x {args.attempts} "
          f"attempts of {args.duration:g} s (seed {args.seed}).")
    return 0
