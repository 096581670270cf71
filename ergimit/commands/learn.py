"""`python -m ergimit learn POS.csv ... [--negative NEG.csv ...] [--uniform] --out TASK.json`."""


def add_arguments(p):
    p.add_argument("positives", nargs="*", metavar="POS.csv", help="positive demonstrations (trajectory CSV)")
    p.add_argument("--negative", nargs="+", default=[], metavar="NEG.csv", help="negative demonstrations")
    p.add_argument("--uniform", action="store_true", help="add the uniform distribution (negonly)")
    p.add_argument("--negative-weight", type=float, default=0.5, help="gamma in (P - gamma N)/(1 - gamma)")
    p.add_argument("--K", type=int, default=None, help="highest basis order per dimension (default 10)")
    p.add_argument("--theta-dot-max", type=float, default=None, help="theta_dot half-width of the box (rad/s)")
    p.add_argument("--out", required=True, metavar="TASK.json")


def run(args) -> int:
    from ..definitions import cartpole_features, learn
    from ..trajectories import read_trajectory

    space = cartpole_features(args.theta_dot_max, args.K)
    pos = [read_trajectory(f) for f in args.positives]
    neg = [read_trajectory(f) for f in args.negative]
    definition = learn(space, pos, neg, uniform=args.uniform, negative_weight=args.negative_weight)
    definition.save(args.out)
    print(f"wrote {args.out}: {definition.provenance['method']} from {len(pos)} positive and {len(neg)} negative demos")
    return 0
