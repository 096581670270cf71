"""`python -m ergimit reconstruct-subject DEF.json... --study STUDY --seeds 0 1 2 --duration 30 --out DIR`.

One job reconstructs all of a subject's task definitions for every seed (ergodic SAC from the hanging
start on the study's plant) and writes DIR/<definition>_<seed>.csv: a cluster gets one job a subject,
not thousands of sub-second ones. DIR appears only when complete (a killed job leaves no partial DIR).
"""

from __future__ import annotations


def add_arguments(p) -> None:
    p.add_argument("definitions", nargs="+", metavar="DEF.json", help="task definitions; the file stem names each")
    p.add_argument("--study", required=True, metavar="STUDY", help="study folder whose plant (study.yaml) is used")
    p.add_argument("--seeds", type=int, nargs="+", required=True,
                   help="seeds; each draws its own hanging start theta = pi + U(-0.01, 0.01) rad (replicates)")
    p.add_argument("--duration", type=float, default=30.0, help="seconds to run (default 30)")
    p.add_argument("--sac", nargs="*", default=[], metavar="NAME=VALUE",
                   help="ergodic SAC parameters to override (fields of ergimit.control.sac.SACConfig)")
    p.add_argument("--out", required=True, metavar="DIR")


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
    if values.get("controller", CONTROLLERS[0]) not in CONTROLLERS:
        raise InputError(f"--sac controller={values['controller']}: expected one of {', '.join(CONTROLLERS)}.")
    return SACConfig(**values)


def run(args) -> int:
    import shutil
    from pathlib import Path

    from ..control.sac import reconstruct
    from ..definitions import TaskDefinition
    from ..errors import InputError
    from ..study.format import read_study_file
    from ..study.results import reconstruction_name
    from ..trajectories import write_trajectory

    if args.duration <= 0:
        raise InputError(f"--duration must be positive, got {args.duration}.")
    plant = read_study_file(args.study).plant
    config = sac_config(args.sac)
    out = Path(args.out)
    # the folder appears complete or not at all: written as a hidden sibling, renamed when done
    tmp = out.with_name(f".{out.name}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    for path in args.definitions:
        definition = TaskDefinition.load(path)
        name = Path(path).stem
        for seed in args.seeds:
            result = reconstruct(definition, plant, args.duration, seed=seed, config=config)
            write_trajectory(tmp / reconstruction_name(name, seed), result.trajectory)
            print(f"{name} seed {seed}: {len(result.trajectory.t)} rows, {result.accepted_actions} SAC actions")
    shutil.rmtree(out, ignore_errors=True)
    tmp.replace(out)
    return 0
