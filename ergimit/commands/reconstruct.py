"""`python -m ergimit reconstruct TASK.json|upright [--plant PLANT.yaml] [--safety FILE.yaml] --duration 30 --seed 0 --out RUN.csv`."""


def add_arguments(p):
    p.add_argument("task", metavar="TASK.json", help="a task definition file, or 'upright' for the true cart-pole task")
    p.add_argument("--plant", default=None, metavar="PLANT.yaml", help="a plant YAML file: system (a shipped system or a Python file defining one) and its parameters (default: the study's cart-pole)")
    p.add_argument("--duration", type=float, default=30.0, help="seconds to run")
    p.add_argument("--seed", type=int, default=0,
                   help="draws the hanging start theta = pi + U(-0.01, 0.01) rad and the first nominal push")
    p.add_argument("--controller", choices=("sac", "sac+ilqr"), default=None,
                   help="ergodic SAC alone, or each plan refined by an ergodic iLQR step (default: sac+ilqr)")
    p.add_argument("--out", required=True, metavar="RUN.csv", help="trajectory file to write")
    from ..control.sac import SACConfig

    cfg = SACConfig()
    for name, kind, what in (("q", float, "ergodic cost weight"), ("R", float, "control weight"),
                             ("horizon", float, "prediction horizon T (s)"), ("dt", float, "control step (s)"),
                             ("replan-every", int, "control steps between SAC cycles")):
        default = getattr(cfg, name.replace("-", "_"))
        p.add_argument(f"--{name}", type=kind, default=None,
                       help=f"ergodic SAC: {what} (default: {default:g}; see docs/engine.md)")
    p.add_argument("--safety", default=None, metavar="FILE.yaml|learned",
                   help="keep-out regions (control barrier functions, see docs/engine.md); 'learned' needs a "
                        "feature space of positions, which the cart-pole's (theta, theta_dot) is not")


def run(args) -> int:
    from ..control.sac import SACConfig, reconstruct, with_overrides
    from ..definitions import TaskDefinition, cartpole_features, upright
    from ..errors import InputError
    from ..control.sac import feature_indices
    from ..systems import load_plant
    from ..trajectories import check_output, write_trajectory

    plant = load_plant(args.plant)
    if not args.duration > 0:
        raise InputError(f"--duration must be positive, got {args.duration}.")
    check_output(args.out)
    if args.task == "upright":
        if plant.name != "cartpole":
            raise InputError(f"upright: the true task of the cart-pole; the plant {args.plant} is a {plant.name}.")
        definition = upright(cartpole_features())
    else:
        definition = TaskDefinition.load(args.task, expect=cartpole_features() if plant.name == "cartpole" else None)
        try:
            feature_indices(definition, plant)
        except ValueError as exc:
            raise InputError(f"{args.task}: {exc}.") from None
    if plant.start() is None:
        raise InputError(f"{args.plant}: the {plant.name} system states no default start, which reconstruct "
                         f"runs from; use the Python API (reconstruct(..., x0=...)).")
    safety = None
    if args.safety == "learned":
        raise InputError("--safety learned: a learned avoid set needs features that are positions of a double "
                         "integrator (the arm runs' safety: learned); the cart-pole's theta_dot is not one.")
    if args.safety is not None:
        from ..control.cbf import check_against, load_safety

        safety = load_safety(args.safety)
        check_against(safety, plant, args.safety)
    cfg = with_overrides(SACConfig(), q=args.q, R=args.R, horizon=args.horizon, dt=args.dt,
                         replan_every=args.replan_every, controller=args.controller)
    if cfg.controller == "sac+ilqr" and cfg.replan_every != 1:
        raise InputError(f"--replan-every {cfg.replan_every}: the sac+ilqr controller plans every step; "
                         f"use --controller sac to plan less often.")
    result = reconstruct(definition, plant, args.duration, seed=args.seed, config=cfg, safety=safety)
    write_trajectory(args.out, result.trajectory)
    print(f"wrote {args.out}: {len(result.trajectory.t)} rows, {result.accepted_actions} SAC actions")
    return 0
