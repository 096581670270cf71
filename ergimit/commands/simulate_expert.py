"""`python -m ergimit simulate-expert --out DIR [--seed S]`: the expert study (3 optimal, 3 deliberate failures)."""

from __future__ import annotations


def add_arguments(parser) -> None:
    parser.add_argument("--out", required=True, metavar="DIR", help="study folder to write (replaced if it is a study)")
    parser.add_argument("--seed", default=2021, type=int, metavar="S",
                        help="seed of the initial conditions and of the demonstrator's motor noise (the pipeline's)")


def run(args) -> int:
    from ..study.expert import write_expert_study

    write_expert_study(args.out, args.seed)
    print(f"{args.out}: expert study, attempts 1-3 positive (optimal controller), 4-6 negative (seed {args.seed}).")
    return 0
