"""What several commands share, one way (a command imports this module, never another command):

- the controller's options (`--q --R --horizon --dt --replan-every --controller` for the settings users change,
  `--sac NAME=VALUE` for any other field of `ergimit.control.sac.SACConfig`), each bad value one sentence;
- the arm planner of the command line (`planner_from_args`);
- the plant a definition records (`recorded_plant_of`), the subjects of a validation summary
  (`validated_subjects`), where the participants come from (`participants`);
- `--paths-relative-to DIR`: the paths a command records, written as seen from DIR (`add_paths_relative_to`,
  `recorded_path`), so that a results folder records the same bytes wherever it is written.
"""

from __future__ import annotations

import math
import os

# Memory a reconstruction keeps per simulated second (measured: tracemalloc peak of 2 s and 8 s runs of the
# upright task, 145.9 kB and 163.1 kB, i.e. 2.9 kB/s; rounded up). A run is refused when its estimate exceeds
# the memory available, before anything is allocated.
BYTES_PER_SECOND = 4096


WEIGHTS = (1e-12, 1e12)      # q and R beyond these overflow or vanish against the other cost term
MAX_HORIZON_STEPS = 10_000   # steps of one plan (horizon / dt)
NAMED = (("q", float, "ergodic cost weight"), ("R", float, "control weight"),
         ("horizon", float, "prediction horizon T (s)"), ("dt", float, "control step (s)"),
         ("replan-every", int, "control steps between SAC cycles"))


def add_controller_arguments(p) -> None:
    from ..control.sac import SACConfig

    cfg = SACConfig()
    p.add_argument("--controller", choices=("sac", "sac+ilqr"), default=None,
                   help="ergodic SAC alone, or each plan refined by an ergodic iLQR step (default: sac+ilqr)")
    for name, kind, what in NAMED:
        default = getattr(cfg, name.replace("-", "_"))
        p.add_argument(f"--{name}", type=kind, default=None,
                       help=f"ergodic SAC: {what} (default: {default:g}; see docs/engine.md)")
    p.add_argument("--sac", nargs="*", default=[], metavar="NAME=VALUE",
                   help="any other ergodic SAC setting (a field of ergimit.control.sac.SACConfig)")


def sac_config(overrides: list[str]):
    """SACConfig with NAME=VALUE overrides, each checked against the config's fields and types."""
    from dataclasses import fields

    from ..control.sac import CONTROLLERS, SACConfig
    from ..errors import InputError

    types = {f.name: type(getattr(SACConfig(), f.name)) for f in fields(SACConfig)}
    values = {}
    for item in overrides:
        name, sep, text = item.partition("=")
        if not sep or name not in types:
            raise InputError(f"--sac {item!r}: expected NAME=VALUE with NAME one of {', '.join(types)}.")
        kind = types[name]
        try:
            values[name] = (text.lower() in ("1", "true", "yes")) if kind is bool else kind(float(text) if kind is int else text)
        except ValueError:
            raise InputError(f"--sac {item!r}: {text!r} is not a {kind.__name__}.") from None
        if kind in (int, float) and not math.isfinite(values[name]):
            raise InputError(f"--sac {item!r}: {text!r} is not a finite number.")
    if values.get("controller", CONTROLLERS[0]) not in CONTROLLERS:
        raise InputError(f"--sac controller={values['controller']}: expected one of {', '.join(CONTROLLERS)}.")
    return SACConfig(**values)


def controller_config(args):
    """The SACConfig of the command line: --sac fields, then the named options; refused in one sentence."""
    from ..control.sac import with_overrides
    from ..errors import InputError

    named = {"q": args.q, "R": args.R, "horizon": args.horizon, "dt": args.dt, "replan_every": args.replan_every,
             "controller": args.controller}
    both = [item.partition("=")[0] for item in args.sac if named.get(item.partition("=")[0]) is not None]
    if both:
        raise InputError(f"--sac {both[0]}=...: also given as --{both[0].replace('_', '-')}; give a setting once.")
    for name in ("q", "R", "horizon", "dt"):
        value = named[name]
        if value is not None and not (math.isfinite(value) and value > 0):
            raise InputError(f"--{name} {value:g}: it must be a finite number > 0.")
    for name in ("q", "R"):
        value = named[name]
        if value is not None and not WEIGHTS[0] <= value <= WEIGHTS[1]:
            raise InputError(f"--{name} {value:g}: a cost weight outside [{WEIGHTS[0]:g}, {WEIGHTS[1]:g}] overflows or "
                             f"vanishes in the controller's cost.")
    if args.replan_every is not None and args.replan_every < 1:
        raise InputError(f"--replan-every {args.replan_every}: it must be a whole number of steps >= 1.")
    cfg = with_overrides(sac_config(args.sac), **named)
    if cfg.dt <= 0 or cfg.horizon <= 0:
        raise InputError(f"--sac: dt {cfg.dt:g} and horizon {cfg.horizon:g} must be > 0.")
    if cfg.dt > cfg.horizon:
        raise InputError(f"--dt {cfg.dt:g}: longer than the horizon {cfg.horizon:g} s; the horizon holds whole steps.")
    if cfg.horizon / cfg.dt > MAX_HORIZON_STEPS:
        from ..control.sac import SACConfig

        d = SACConfig()
        raise InputError(f"--horizon {cfg.horizon:g} / --dt {cfg.dt:g}: {cfg.horizon / cfg.dt:.3g} steps a plan, more "
                         f"than the {MAX_HORIZON_STEPS} a plan can hold (the default plans {d.horizon / d.dt:.0f}).")
    if cfg.controller == "sac+ilqr" and cfg.replan_every != 1:
        raise InputError(f"--replan-every {cfg.replan_every}: the sac+ilqr controller plans every step; "
                         f"use --controller sac to plan less often.")
    return cfg


def check_seed(seed: int, option: str = "--seed") -> None:
    from ..errors import InputError

    if seed < 0:
        raise InputError(f"{option} {seed}: a seed is a whole number >= 0.")


def check_duration(duration: float, sample_rate: float | None = None) -> None:
    """A finite run of at least two samples whose memory estimate fits (see BYTES_PER_SECOND)."""
    import os

    from ..errors import InputError

    if not (math.isfinite(duration) and duration > 0):
        raise InputError(f"--duration {duration:g}: the run's length must be a finite number of seconds > 0.")
    if sample_rate is not None and duration * sample_rate < 1:
        raise InputError(f"--duration {duration:g}: shorter than one sample ({1 / sample_rate:.4g} s at "
                         f"{sample_rate:g} Hz); a run needs at least two rows.")
    try:
        available = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return
    need = duration * BYTES_PER_SECOND
    if need > available:
        raise InputError(f"--duration {duration:g}: the run would need about {need / 2**30:.3g} GiB, more than the "
                         f"memory available; run it in shorter pieces.")


def add_paths_relative_to(p) -> None:
    p.add_argument("--paths-relative-to", default=None, metavar="DIR",
                   help="write the paths this command records relative to DIR (those inside it; others absolute), "
                        "so that a results folder records the same bytes wherever it is; default: as given")


def recorded_path(path, base: str | None) -> str:
    """`path` as a command records it: as given without `base`; with `base`, relative to it if it lies inside
    `base` (or is `base`), else absolute."""
    if base is None:
        return str(path)
    path, root = os.path.abspath(path), os.path.abspath(base)
    return os.path.relpath(path, root) if path == root or path.startswith(root + os.sep) else path


def recorded_plant_of(path):
    """The plant parameters to record in a definition (None without --plant)."""
    if path is None:
        return None
    from ..systems import load_plant

    return load_plant(path).to_dict()


def validated_subjects(path) -> list[str]:
    """The subjects of a validation summary (python -m ergimit validate --summary)."""
    import json

    from ..errors import InputError

    try:
        return list(json.loads(open(path).read())["subjects"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(f"{path}: not a validation summary with a subjects list ({exc}).") from None


def participants(folder) -> tuple[str, dict | None]:
    """("simulated", calibration.json) with a calibration folder, else ("recorded", None)."""
    import json
    from pathlib import Path

    from ..errors import InputError

    if not folder:
        return "recorded", None
    path = Path(folder) / "calibration.json"
    try:
        return "simulated", json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: cannot read the calibration report ({exc}).") from None


def planner_from_args(args):
    """The ArmPlanner of the command-line options (defaults where not given)."""
    import json
    from dataclasses import fields, replace

    from ..arm.plan import ArmPlanner
    from ..control.sac import SACConfig
    from ..errors import InputError

    planner = ArmPlanner()
    overrides = {k: getattr(args, k) for k in ("K", "negative_weight", "speed_limit", "accel_limit", "safety_threshold")
                 if getattr(args, k, None) is not None}
    overrides["safety"] = getattr(args, "safety", "none")
    for key, value in overrides.items():
        if key != "safety" and value <= 0 and key != "negative_weight":
            raise InputError(f"--{key.replace('_', '-')} must be positive, got {value}.")
    if args.sac:
        try:
            sac = json.loads(args.sac)
        except json.JSONDecodeError as exc:
            raise InputError(f"--sac: not valid JSON ({exc.msg} at character {exc.pos}).") from None
        known = {f.name for f in fields(SACConfig)}
        if not isinstance(sac, dict) or set(sac) - known:
            bad = sorted(set(sac) - known) if isinstance(sac, dict) else [type(sac).__name__]
            raise InputError(f"--sac: must be an object with SACConfig fields; unknown {', '.join(map(str, bad))}.")
        overrides["sac"] = replace(planner.sac, **sac)
    return replace(planner, **overrides)


def parse_bandwidth(text):
    """--bandwidth "0.2" or "0.2,1.5" -> a list of floats (None: Scott's rule)."""
    from ..errors import InputError

    if text is None:
        return None
    try:
        return [float(v) for v in str(text).split(",")]
    except ValueError:
        raise InputError(f"--bandwidth {text}: expected one number, or one per feature separated by commas.") from None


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
