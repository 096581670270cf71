"""`python -m ergimit learn POS.csv ... [--negative NEG.csv]... [--uniform] --out TASK.json`.

Each `--negative` takes one file and may be repeated; every other file is a positive, wherever it
is written (`learn --negative bad.csv good.csv` has one positive and one negative).
"""

EXAMPLE = "python -m ergimit learn good1.csv good2.csv --negative bad1.csv --negative bad2.csv --out task.json"

# Files written after a --negative FILE are positives (the parser collects them into this attribute).
INTERMIXED = "positives"


def add_arguments(p):
    p.add_argument("positives", nargs="*", metavar="POS.csv",
                   help="positive demonstrations (trajectory CSV, or gzip-compressed CSV)")
    p.add_argument("--negative", action="append", default=[], metavar="NEG.csv",
                   help="a negative demonstration; repeat the option for each file")
    p.add_argument("--uniform", action="store_true", help="add the uniform distribution (negonly)")
    p.add_argument("--negative-weight", type=float, default=0.5, metavar="GAMMA",
                   help="gamma in (P - gamma N)/(1 - gamma), 0 <= gamma < 1")
    p.add_argument("--K", type=int, default=10, help="highest basis order per dimension (>= 1)")
    p.add_argument("--theta-dot-max", type=float, default=15.0, metavar="RAD_S",
                   help="theta_dot half-width of the feature box (rad/s, > 0)")
    p.add_argument("--out", required=True, metavar="TASK.json", help="task definition file to write")


def run(args) -> int:
    from ..definitions import cartpole_features, learn
    from ..trajectories import check_output, read_trajectory

    from ..errors import InputError

    space = cartpole_features(args.theta_dot_max, args.K)
    if not 0.0 <= args.negative_weight < 1.0:
        raise InputError(f"--negative-weight {args.negative_weight:g}: gamma must be in [0, 1).")
    check_output(args.out)
    pos = [read_trajectory(f) for f in args.positives]
    neg = [read_trajectory(f) for f in args.negative]
    definition = learn(space, pos, neg, uniform=args.uniform, negative_weight=args.negative_weight)
    definition.save(args.out)
    print(f"wrote {args.out}: {definition.provenance['method']} from {len(pos)} positive and {len(neg)} negative demos")
    return 0
