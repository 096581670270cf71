"""`python -m ergimit evaluate RUN.csv [--plant PLANT.yaml]`: success time and ergodic metric as JSON."""


def add_arguments(p):
    p.add_argument("run", metavar="RUN.csv", help="a cart-pole trajectory CSV (or gzip-compressed CSV)")
    p.add_argument("--plant", default=None, metavar="PLANT.yaml", help="plant parameters (default: the study's cart-pole)")


def run(args) -> int:
    import json

    from ..evaluation import evaluate
    from ..systems import load_plant
    from ..trajectories import read_trajectory

    plant = load_plant(args.plant)
    traj = read_trajectory(args.run)
    if not traj.duration > 0:
        from ..errors import InputError
        raise InputError(f"{args.run}: the run lasts 0 s (one row); evaluating it needs at least two rows.")
    result = evaluate(traj)
    result["left_track"] = bool(result["max_abs_x_m"] > plant.track_half_length)
    print(json.dumps(result, indent=1))
    return 0
