"""`python -m ergimit learn POS.csv ... [--negative NEG.csv]... [--uniform] --out TASK.json`.

Each `--negative` takes one file and may be repeated; every other file is a positive, wherever it
is written (`learn --negative bad.csv good.csv` has one positive and one negative).
"""

EXAMPLE = "python -m ergimit learn good1.csv good2.csv --negative bad1.csv --negative bad2.csv --out task.json"

# Files written after a --negative FILE are positives (the parser collects them into this attribute).
INTERMIXED = "positives"


# (K + 1)^2 at most: K = 200 already takes ~40 k coefficients per sample (the study uses K = 10)
MAX_COEFFICIENTS = 201 ** 2
CHUNK = 1000      # samples the basis is evaluated on at once (an estimate's unit, not a setting)


def _same_file(positives, negatives):
    """(positive, negative) naming one file, or None."""
    import os

    def key(p):
        try:
            st = os.stat(p)
            return (st.st_dev, st.st_ino)
        except OSError:
            return os.path.abspath(p)

    pos = {key(p): p for p in positives}
    return next(((pos[key(n)], n) for n in negatives if key(n) in pos), None)


def recorded_plant_of(path):
    """The plant parameters to record in a definition (None without --plant)."""
    if path is None:
        return None
    from ..systems import load_plant

    return load_plant(path).to_dict()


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
    p.add_argument("--plant", default=None, metavar="PLANT.yaml|STUDY",
                   help="the plant the demos were recorded on (a plant YAML, a study folder or its study.yaml); "
                        "recorded in the definition, where reconstruct takes it from")
    p.add_argument("--out", required=True, metavar="TASK.json", help="task definition file to write")


def run(args) -> int:
    from ..definitions import cartpole_features, learn
    from ..trajectories import check_output, read_trajectory

    from ..errors import InputError

    space = cartpole_features(args.theta_dot_max, args.K)
    if not 0.0 <= args.negative_weight < 1.0:
        raise InputError(f"--negative-weight {args.negative_weight:g}: gamma must be in [0, 1).")
    if (args.K + 1) ** 2 > MAX_COEFFICIENTS:
        raise InputError(f"--K {args.K}: (K + 1)^2 = {(args.K + 1) ** 2} coefficients a demo sample would need about "
                         f"{(args.K + 1) ** 2 * 8 * CHUNK / 2**30:.1f} GiB at once and minutes of work; the study uses "
                         f"K = 10, and K <= {int(MAX_COEFFICIENTS ** 0.5) - 1} is allowed.")
    same = _same_file(args.positives, args.negative)
    if same:
        raise InputError(f"{same[1]}: the same file as the positive {same[0]}; a demonstration is either what to do "
                         f"or what not to do.")
    plant = recorded_plant_of(args.plant)
    check_output(args.out, inputs=[*args.positives, *args.negative])
    pos = [read_trajectory(f) for f in args.positives]
    neg = [read_trajectory(f) for f in args.negative]
    definition = learn(space, pos, neg, uniform=args.uniform, negative_weight=args.negative_weight)
    if plant is not None:
        definition.provenance["plant"] = plant
    definition.save(args.out)
    print(f"wrote {args.out}: {definition.provenance['method']} from {len(pos)} positive and {len(neg)} negative demos")
    return 0
