"""`python -m ergimit learn POS.csv ... [--negative NEG.csv]... [--uniform] --out TASK.json`.

Each `--negative` takes one file and may be repeated; every other file is a positive, wherever it
is written (`learn --negative bad.csv good.csv` has one positive and one negative).
"""

EXAMPLE = "python -m ergimit learn good1.csv good2.csv --negative bad1.csv --negative bad2.csv --out task.json"

# Files written after a --negative FILE are positives (the parser collects them into this attribute).
INTERMIXED = "positives"


# Learning evaluates the (K + 1)^2 basis functions on every sample of a demo at once. Measured (learn on one
# 2001-sample demo, /usr/bin/time): K = 100: 0.51 GB, 5.7 s; K = 200: 1.93 GB, 15.7 s; i.e. about 24 bytes and
# 2e-7 s per sample and coefficient (the K = 1000 on a 121-sample demo: 2.9 GB, 16 s).
BYTES_PER_SAMPLE_COEFFICIENT = 24
SECONDS_PER_SAMPLE_COEFFICIENT = 2e-7


def check_size(K: int, rows: list[int]) -> None:
    """Refuse a basis whose memory estimate exceeds the memory available; say so when it will take a while."""
    import os
    import sys

    from ..errors import InputError

    coefficients = (K + 1) ** 2
    need = BYTES_PER_SAMPLE_COEFFICIENT * max(rows, default=0) * coefficients
    try:
        available = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        available = None
    if available is not None and need > available:
        raise InputError(f"--K {K}: {coefficients} coefficients over the {max(rows)} samples of the longest demo would "
                         f"need about {need / 2**30:.3g} GiB, more than the memory available; the study uses K = 10.")
    seconds = SECONDS_PER_SAMPLE_COEFFICIENT * sum(rows) * coefficients
    if seconds > 3:
        print(f"ergimit learn: K = {K}: {coefficients} coefficients over {sum(rows)} samples, about {seconds:.0f} s "
              f"and {need / 2**30:.2g} GiB ...", file=sys.stderr, flush=True)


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



def add_arguments(p):
    from ..definitions import CARTPOLE_K, NEGATIVE_WEIGHT, THETA_DOT_MAX
    from .helpers import add_paths_relative_to

    p.add_argument("positives", nargs="*", metavar="POS.csv",
                   help="positive demonstrations (trajectory CSV, or gzip-compressed CSV)")
    p.add_argument("--negative", action="append", default=[], metavar="NEG.csv",
                   help="a negative demonstration; repeat the option for each file")
    p.add_argument("--uniform", action="store_true", help="add the uniform distribution (negonly)")
    p.add_argument("--negative-weight", type=float, default=NEGATIVE_WEIGHT, metavar="GAMMA",
                   help="gamma in (P - gamma N)/(1 - gamma), 0 <= gamma < 1")
    p.add_argument("--K", type=int, default=CARTPOLE_K, help="highest basis order per dimension (>= 1)")
    p.add_argument("--theta-dot-max", type=float, default=THETA_DOT_MAX, metavar="RAD_S",
                   help="theta_dot half-width of the feature box (rad/s, > 0)")
    p.add_argument("--plant", default=None, metavar="PLANT.yaml|STUDY",
                   help="the plant the demos were recorded on (a plant YAML, a study folder or its study.yaml; "
                        "default: the study's cart-pole); recorded in the definition, where reconstruct takes it from")
    p.add_argument("--features", default=None, metavar="NAME,...",
                   help="the states that span the feature space, by name (default: the cart-pole's theta,theta_dot), "
                        "or the features of a feature map the system names (the arm's ee_x,ee_y); boxes from the "
                        "system, angles periodic")
    p.add_argument("--box", action="append", default=[], metavar="NAME=LO:HI",
                   help="the box of one feature (repeatable; overrides the system's)")
    p.add_argument("--representation", choices=("spectral", "kernel"), default="spectral",
                   help="spectral: the paper's cosine basis (coefficients phi_k up to --K); kernel: the demos' signed "
                        "sample measure as random Fourier features of a Gaussian kernel (cost linear in the number "
                        "of features; docs/engine.md)")
    p.add_argument("--frequencies", type=int, default=None, metavar="M",
                   help="kernel: number of random frequencies (2M coefficients; default 64)")
    p.add_argument("--frequency-seed", type=int, default=None, metavar="SEED",
                   help="kernel: seed of the frequencies (default 0)")
    p.add_argument("--bandwidth", default=None, metavar="SIGMA[,SIGMA...]",
                   help="kernel: Gaussian bandwidth, one for all features or one per feature in its units "
                        "(default: Scott's rule over all the demos' samples)")
    p.add_argument("--out", required=True, metavar="TASK.json", help="task definition file to write")
    add_paths_relative_to(p)


def run(args) -> int:
    from ..definitions import cartpole_features, learn
    from ..trajectories import read_trajectory
    from ..fileio import check_output

    from ..errors import InputError

    from ..systems import load_plant

    read = read_trajectory
    plant = load_plant(args.plant) if args.plant is not None else None
    if args.features is None and not args.box and (plant is None or plant.name == "cartpole"):
        space = cartpole_features(args.theta_dot_max, args.K)   # the paper's (theta, theta_dot)
    else:
        from ..definitions import state_features

        plant = plant or load_plant(None)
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
        try:
            space = state_features(plant, [n.strip() for n in names], args.K, boxes)
        except InputError as exc:
            if args.plant is not None:
                raise
            raise InputError(f"{str(exc).rstrip('.')}; --plant names another system.") from None
        columns = ("t",) + plant.state_names + plant.input_names

        def read(path):
            return read_trajectory(path, columns=columns, optional=plant.input_names)
    if not 0.0 <= args.negative_weight < 1.0:
        raise InputError(f"--negative-weight {args.negative_weight:g}: gamma must be in [0, 1).")
    same = _same_file(args.positives, args.negative)
    if same:
        raise InputError(f"{same[1]}: the same file as the positive {same[0]}; a demonstration is either what to do "
                         f"or what not to do.")
    from .helpers import parse_bandwidth, recorded_path, recorded_plant_of

    recorded = recorded_plant_of(args.plant)
    check_output(args.out, inputs=[*args.positives, *args.negative])
    pos = [read(f) for f in args.positives]
    neg = [read(f) for f in args.negative]
    for demo, path in zip(pos + neg, [*args.positives, *args.negative]):
        demo.source = recorded_path(path, args.paths_relative_to)   # the definition records its demos' paths
    kernel = {}
    if args.representation == "kernel":
        kernel = dict(representation="kernel", frequencies=args.frequencies, frequency_seed=args.frequency_seed,
                      bandwidth=parse_bandwidth(args.bandwidth))
    else:
        unused = [f"--{k.replace('_', '-')}" for k in ("frequencies", "frequency_seed", "bandwidth")
                  if getattr(args, k) is not None]
        if unused:
            raise InputError(f"{', '.join(unused)}: only for --representation kernel.")
        check_size(args.K, [len(d.t) for d in pos + neg])
    definition = learn(space, pos, neg, uniform=args.uniform, negative_weight=args.negative_weight, **kernel)
    if recorded is not None:
        definition.provenance["plant"] = recorded
    definition.save(args.out)
    print(f"wrote {args.out}: {definition.provenance['method']} from {len(pos)} positive and {len(neg)} negative demos")
    return 0
