"""`python -m ergimit reconstruct TASK.json|upright [--plant PLANT.yaml] [--safety FILE.yaml] --duration 30 --seed 0 --out RUN.csv`."""


import math
import sys

# Memory a reconstruction keeps per simulated second (measured: tracemalloc peak of 2 s and 8 s runs of the
# upright task, 145.9 kB and 163.1 kB, i.e. 2.9 kB/s; rounded up). A run is refused when its estimate exceeds
# the memory available, before anything is allocated.
BYTES_PER_SECOND = 4096


def check_options(args) -> None:
    """The controller's settings and the run's size, each refused in one sentence before any work."""
    from ..errors import InputError

    if args.seed < 0:
        raise InputError(f"--seed {args.seed}: a seed is a whole number >= 0.")
    if not (math.isfinite(args.duration) and args.duration > 0):
        raise InputError(f"--duration {args.duration:g}: the run's length must be a finite number of seconds > 0.")
    for name, value in (("q", args.q), ("R", args.R), ("horizon", args.horizon), ("dt", args.dt)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise InputError(f"--{name} {value:g}: it must be a finite number > 0.")
    if args.dt is not None and args.horizon is not None and args.dt > args.horizon:
        raise InputError(f"--dt {args.dt:g}: longer than --horizon {args.horizon:g}; the horizon holds whole steps.")
    if args.replan_every is not None and args.replan_every < 1:
        raise InputError(f"--replan-every {args.replan_every}: it must be a whole number of steps >= 1.")


def check_memory(duration: float) -> None:
    """Refuse a run whose memory estimate (BYTES_PER_SECOND per simulated second) exceeds what is available."""
    import os

    from ..errors import InputError

    try:
        available = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return
    need = duration * BYTES_PER_SECOND
    if need > available:
        raise InputError(f"--duration {duration:g}: the run would need about {need / 2**30:.3g} GiB, more than the "
                         f"memory available; run it in shorter pieces.")


def recorded_plant(task: str):
    """The plant parameters a definition's provenance records (learn --plant), else None."""
    import json
    from pathlib import Path

    if task == "upright":
        return None
    try:
        provenance = json.loads(Path(task).read_text()).get("provenance", {})
    except (OSError, ValueError, AttributeError):
        return None                      # TaskDefinition.load names the problem
    plant = provenance.get("plant") if isinstance(provenance, dict) else None
    return plant if isinstance(plant, dict) else None


def add_arguments(p):
    p.add_argument("task", metavar="TASK.json", help="a task definition file, or 'upright' for the true cart-pole task")
    p.add_argument("--plant", default=None, metavar="PLANT.yaml", help="plant parameters: a plant YAML, a study folder or its study.yaml (default: the plant recorded "
                        "in the definition's provenance, else the study's cart-pole)")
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
    from ..systems import CartPole, load_plant, plant_from_dict
    from ..trajectories import check_output, write_trajectory

    check_options(args)
    recorded = recorded_plant(args.task) if args.plant is None else None
    plant_path = args.plant if recorded is None else f"{args.task}: provenance: plant"
    plant = plant_from_dict(recorded, source=plant_path) if recorded is not None else load_plant(args.plant)
    if not isinstance(plant, CartPole):
        raise InputError(f"{plant_path}: reconstruct runs the cart-pole; use the Python API for other systems.")
    if args.duration * plant.sample_rate < 1:
        raise InputError(f"--duration {args.duration:g}: shorter than one sample ({1 / plant.sample_rate:.4g} s at "
                         f"{plant.sample_rate:g} Hz); a run needs at least two rows.")
    check_memory(args.duration)
    check_output(args.out, inputs=[p for p in (args.task, args.plant, args.safety) if p not in (None, "upright", "learned")])
    space = cartpole_features()
    definition = upright(space) if args.task == "upright" else TaskDefinition.load(args.task, expect=space)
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
    if args.duration >= 60:
        print(f"ergimit reconstruct: running {args.duration:g} s of control (about {args.duration * 0.05:.0f} s or "
              f"more here) ...", file=sys.stderr, flush=True)
    result = reconstruct(definition, plant, args.duration, seed=args.seed, config=cfg, safety=safety)
    write_trajectory(args.out, result.trajectory)
    print(f"wrote {args.out}: {len(result.trajectory.t)} rows, {result.accepted_actions} SAC actions")
    return 0
