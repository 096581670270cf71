"""`python -m ergimit evaluate RUN.csv [--plant PLANT.yaml] [--task TASK.json]`: a run's outcomes as JSON.

For the cart-pole: success time and the ergodic metric against the true (upright) task, as in the
study. With --task: also the ergodic metric against that definition, in its own feature space (state
columns, or the feature map it records, rebuilt from the plant's system, e.g. an arm's end effector). Success
time is reported only for a system that states a success set (`System.success`).
"""


def add_arguments(p):
    p.add_argument("run", metavar="RUN.csv", help="a trajectory CSV (or gzip-compressed CSV)")
    p.add_argument("--plant", default=None, metavar="PLANT.yaml",
                   help="plant parameters (default: the plant the --task definition records, else the study's cart-pole)")
    p.add_argument("--task", default=None, metavar="TASK.json",
                   help="a task definition: report the run's ergodic metric in its feature space")


def run(args) -> int:
    import json

    from ..definitions import TaskDefinition
    from ..errors import InputError
    from ..evaluation import ergodic_metric_of, evaluate
    from ..systems import load_plant
    from ..trajectories import read_trajectory

    from ..systems import plant_from_dict
    from .helpers import recorded_plant

    recorded = recorded_plant(args.task) if args.plant is None and args.task is not None else None
    # without --plant: the plant a definition records (learn --plant), else the study's cart-pole
    plant = plant_from_dict(recorded, source=f"{args.task}: provenance: plant") if recorded else load_plant(args.plant)
    traj = read_trajectory(args.run, columns=("t",) + plant.state_names + plant.input_names,
                           optional=plant.input_names)
    if not traj.duration > 0:
        raise InputError(f"{args.run}: the run lasts 0 s (one row); evaluating it needs at least two rows.")
    if plant.name == "cartpole":   # the study's outcomes: its success set and the metric against the true task
        result = evaluate(traj)
        result["left_track"] = bool(result["max_abs_x_m"] > plant.track_half_length)
    else:
        result = {"duration_s": traj.duration}
        if plant.success:
            import numpy as np

            from ..trajectories import wrap_angle

            inside = np.ones(len(traj.t), bool)
            for name, half in plant.success.items():
                v = traj.column(name)
                inside &= np.abs(wrap_angle(v) if name in plant.angles else v) < half
            result["success_time_s"] = float(np.sum(np.diff(traj.t) * inside[:-1]))
    if args.task is not None:
        definition = TaskDefinition.load(args.task)
        try:
            definition = TaskDefinition(definition.space.bind(plant), definition.phi_k, definition.provenance)
        except InputError as exc:
            raise InputError(f"{args.task}: {exc}") from None
        result["task_ergodic_metric"] = ergodic_metric_of(traj, definition)
        result["task_features"] = list(definition.space.names)
    print(json.dumps(result, indent=1))
    return 0
