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
    p.add_argument("--plant", default=None, metavar="PLANT.yaml",
                   help="the system the demos are of (a plant YAML file; default: the study's cart-pole)")
    p.add_argument("--features", default=None, metavar="NAME,...",
                   help="the states that span the feature space, by name (default: the cart-pole's theta,theta_dot); "
                        "boxes from the system, angles periodic")
    p.add_argument("--box", action="append", default=[], metavar="NAME=LO:HI",
                   help="the box of one feature (repeatable; overrides the system's)")
    p.add_argument("--out", required=True, metavar="TASK.json", help="task definition file to write")


def run(args) -> int:
    from ..definitions import cartpole_features, learn
    from ..trajectories import check_output, read_trajectory

    from ..errors import InputError

    read = read_trajectory
    if args.features is None and args.plant is None and not args.box:
        space = cartpole_features(args.theta_dot_max, args.K)
    else:
        from ..definitions import state_features
        from ..systems import load_plant

        plant = load_plant(args.plant)
        names = args.features.split(",") if args.features else ["theta", "theta_dot"]
        boxes = {}
        for item in args.box:
            try:
                name, rng = item.split("=")
                a, b = (float(v) for v in rng.split(":"))
            except ValueError:
                raise InputError(f"--box {item}: expected NAME=LO:HI with two numbers, e.g. x=0:2.") from None
            boxes[name] = (a, b)
        if plant.name == "cartpole" and "theta_dot" not in boxes:
            boxes["theta_dot"] = (-args.theta_dot_max, args.theta_dot_max)
        space = state_features(plant, [n.strip() for n in names], args.K, boxes)
        columns = ("t",) + plant.state_names + plant.input_names

        def read(path):
            return read_trajectory(path, columns=columns, optional=plant.input_names)
    if not 0.0 <= args.negative_weight < 1.0:
        raise InputError(f"--negative-weight {args.negative_weight:g}: gamma must be in [0, 1).")
    check_output(args.out)
    pos = [read(f) for f in args.positives]
    neg = [read(f) for f in args.negative]
    definition = learn(space, pos, neg, uniform=args.uniform, negative_weight=args.negative_weight)
    definition.save(args.out)
    print(f"wrote {args.out}: {definition.provenance['method']} from {len(pos)} positive and {len(neg)} negative demos")
    return 0
