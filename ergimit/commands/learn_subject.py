"""`python -m ergimit learn-subject SELECTION.csv [--definitions posonly negonly posneg] --out-dir DIR`.

A subject's task definitions in one process (one pipeline job a subject, not one per definition, whose
cost was mostly the interpreter's start): the demos listed in selection.csv, learned as `learn` does
(posonly: its positives; negonly: its negatives and the uniform distribution; posneg: both), written as
DIR/<definition>.json, the same bytes as `learn` writes for the same demos.
"""

from __future__ import annotations

from .. import registry


def add_arguments(p) -> None:
    p.add_argument("selection", metavar="SELECTION.csv", help="the subject's selection table (ergimit select)")
    p.add_argument("--definitions", nargs="+", default=None, metavar="NAME", choices=registry.ALL_DEFINITIONS,
                   help="definitions to learn, of " + ", ".join(registry.ALL_DEFINITIONS)
                        + " (default: every one the selection allows)")
    p.add_argument("--negative-weight", type=float, default=0.5, help="gamma in (P - gamma N)/(1 - gamma)")
    p.add_argument("--K", type=int, default=None, help="highest basis order per dimension (default 10)")
    p.add_argument("--theta-dot-max", type=float, default=None, help="theta_dot half-width of the box (rad/s)")
    p.add_argument("--plant", default=None, metavar="PLANT.yaml|STUDY",
                   help="the plant the demos were recorded on (a plant YAML, a study folder or its study.yaml); "
                        "recorded in the definition, where reconstruct takes it from")
    p.add_argument("--representation", choices=("spectral", "kernel"), default="spectral",
                   help="the definitions' representation (as learn's)")
    p.add_argument("--frequencies", type=int, default=None, help="kernel: number of random frequencies")
    p.add_argument("--frequency-seed", type=int, default=None, help="kernel: seed of the frequencies")
    p.add_argument("--bandwidth", default=None, help="kernel: bandwidth, one or one per feature (default: Scott's rule)")
    p.add_argument("--out-dir", required=True, metavar="DIR", help="folder for <definition>.json")


def run(args) -> int:
    from pathlib import Path

    from ..definitions import cartpole_features, learn
    from ..errors import InputError
    from ..study.select import EXPERT, EXPERT_DEFINITIONS, SUBJECT_DEFINITIONS, demo_paths, read_selection
    from ..trajectories import read_trajectory

    selection = read_selection(args.selection)
    plan = EXPERT_DEFINITIONS if selection.subject == EXPERT else SUBJECT_DEFINITIONS
    allowed = selection.definitions()
    names = args.definitions if args.definitions is not None else selection.learnable()
    for name in names:
        if name not in plan:
            raise InputError(f"{args.selection}: subject {selection.subject} has no task definition {name!r}; "
                             f"it has {', '.join(plan)}.")
        if allowed[name] is not None:
            raise InputError(f"{args.selection}: {selection.subject} cannot learn {name}: {allowed[name]}.")
    space = cartpole_features(args.theta_dot_max, args.K)
    from .learn import recorded_plant_of
    plant = recorded_plant_of(args.plant)
    demos = {role: [read_trajectory(p) for p in demo_paths(args.selection, role)]
             for role in {r for name in names for r in plan[name]}}
    kernel = {}
    if args.representation == "kernel":
        from .learn import parse_bandwidth

        kernel = dict(representation="kernel", frequencies=args.frequencies, frequency_seed=args.frequency_seed,
                      bandwidth=parse_bandwidth(args.bandwidth))
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for name in names:
        roles = plan[name]
        pos = demos["positive"] if "positive" in roles else []
        neg = demos["negative"] if "negative" in roles else []
        uniform = "negative" in roles and "positive" not in roles   # negonly: against the uniform distribution
        definition = learn(space, pos, neg, uniform=uniform, negative_weight=args.negative_weight, **kernel)
        if plant is not None:
            definition.provenance["plant"] = plant
        definition.save(out / f"{name}.json")
        print(f"wrote {out / f'{name}.json'}: {definition.provenance['method']} from {len(pos)} positive and "
              f"{len(neg)} negative demos")
    return 0
