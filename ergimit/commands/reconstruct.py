"""`python -m ergimit reconstruct TASK.json|upright [--plant PLANT.yaml] [--safety FILE.yaml] --duration 30 --seed 0 --out RUN.csv`."""

import sys

from .helpers import add_controller_arguments, check_duration, check_seed, controller_config, recorded_plant


def add_arguments(p):
    p.add_argument("task", metavar="TASK.json", help="a task definition file, or 'upright' for the true cart-pole task")
    p.add_argument("--plant", default=None, metavar="PLANT.yaml|STUDY",
                   help="the system and its parameters: a plant YAML (system: a shipped system or a Python file "
                        "defining one), a study folder or its study.yaml (default: the plant recorded in the "
                        "definition's provenance, else the study's cart-pole)")
    p.add_argument("--duration", type=float, default=30.0, help="seconds to run")
    p.add_argument("--seed", "--seeds", dest="seed", type=int, default=0,
                   help="draws the hanging start theta = pi + U(-0.01, 0.01) rad and the first nominal push")
    p.add_argument("--out", required=True, metavar="RUN.csv", help="trajectory file to write")
    add_controller_arguments(p)
    p.add_argument("--safety", default=None, metavar="FILE.yaml|learned",
                   help="keep-out regions (control barrier functions, see docs/engine.md); 'learned' needs a "
                        "feature space of positions, which the cart-pole's (theta, theta_dot) is not")


def run(args) -> int:
    from ..control.sac import reconstruct
    from ..definitions import TaskDefinition, cartpole_features, upright
    from ..errors import InputError
    from ..control.sac import feature_indices, feature_map_of
    from ..systems import load_plant, plant_from_dict
    from ..trajectories import write_trajectory
    from ..fileio import check_output

    check_seed(args.seed)
    check_duration(args.duration)
    cfg = controller_config(args)
    recorded = recorded_plant(args.task) if args.plant is None else None
    plant_path = args.plant if recorded is None else f"{args.task}: provenance: plant"
    plant = plant_from_dict(recorded, source=plant_path) if recorded is not None else load_plant(args.plant)
    if recorded is not None:
        print(f"ergimit reconstruct: on the plant recorded in {args.task} (the plant of its demos).", file=sys.stderr)
    check_duration(args.duration, getattr(plant, "sample_rate", None))
    check_output(args.out, inputs=[p for p in (args.task, args.plant, args.safety) if p not in (None, "upright", "learned")])
    if args.task == "upright":
        if plant.name != "cartpole":
            raise InputError(f"upright: the true task of the cart-pole; the plant {plant_path} is a {plant.name}.")
        definition = upright(cartpole_features())
    else:
        definition = TaskDefinition.load(args.task)
        if (plant.name == "cartpole" and definition.space.map is None
                and not set(definition.space.names) <= set(plant.state_names)):
            TaskDefinition.load(args.task, expect=cartpole_features())   # names the cart-pole's feature space
        try:
            feature_indices(definition, plant)
        except ValueError as exc:
            raise InputError(f"{args.task}: {exc}.") from None
        definition = TaskDefinition(definition.space.bind(plant), definition.phi_k, definition.provenance)
    if plant.start() is None:
        raise InputError(f"{plant_path}: the {plant.name} system states no default start, which reconstruct "
                         f"runs from; use the Python API (reconstruct(..., x0=...)).")
    safety = None
    if args.safety == "learned":
        raise InputError("--safety learned: a learned avoid set needs features that are positions of a double "
                         "integrator (the arm runs' safety: learned); the cart-pole's theta_dot is not one.")
    if args.safety is not None:
        from ..control.cbf import check_against, load_safety

        safety = load_safety(args.safety)
        check_against(safety, plant, args.safety, feature_map_of(definition, plant))
    if args.duration >= 60:   # a long run says what it is doing before it starts
        print(f"ergimit reconstruct: running {args.duration:g} s of control into "
              f"{args.out} ...", file=sys.stderr, flush=True)
    result = reconstruct(definition, plant, args.duration, seed=args.seed, config=cfg, safety=safety)
    write_trajectory(args.out, result.trajectory)
    print(f"wrote {args.out}: {len(result.trajectory.t)} rows, {result.accepted_actions} SAC actions")
    return 0
