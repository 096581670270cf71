"""`python -m ergimit reconstruct-subject DEF.json... --plant STUDY --seeds 0 1 2 --duration 30 --out DIR`.

Its options are reconstruct's (`--plant` a study folder or a plant file, `--seed`/`--seeds`, the controller's
settings as `--q --R --horizon --dt --replan-every --controller` or `--sac NAME=VALUE`).

One job reconstructs all of a subject's task definitions for every seed (ergodic SAC from the hanging
start on the study's plant) and writes DIR/<definition>_<seed>.csv: a cluster gets one job a subject,
not thousands of sub-second ones. DIR appears only when complete (a killed job leaves no partial DIR).
"""

from __future__ import annotations


def add_arguments(p) -> None:
    from .helpers import add_controller_arguments

    p.add_argument("definitions", nargs="+", metavar="DEF.json", help="task definitions; the file stem names each")
    p.add_argument("--plant", "--study", dest="study", required=True, metavar="PLANT.yaml|STUDY",
                   help="the plant: a study folder (its study.yaml's plant), its study.yaml or a plant YAML")
    p.add_argument("--seeds", "--seed", dest="seeds", type=int, nargs="+", required=True,
                   help="seeds; each draws its own hanging start theta = pi + U(-0.01, 0.01) rad (replicates)")
    p.add_argument("--duration", type=float, default=30.0, help="seconds to run (default 30)")
    add_controller_arguments(p)
    p.add_argument("--out", required=True, metavar="DIR")


def run(args) -> int:
    import shutil
    from pathlib import Path

    from ..control.sac import reconstruct
    from ..definitions import TaskDefinition
    from ..errors import InputError
    from ..study.results import reconstruction_name
    from ..systems import load_plant
    from ..trajectories import write_trajectory
    from .helpers import check_duration, check_seed, controller_config

    for seed in args.seeds:
        check_seed(seed, "--seeds")
    check_duration(args.duration)
    config = controller_config(args)
    plant = load_plant(args.study)
    if plant.name != "cartpole":
        raise InputError(f"{args.study}: reconstruct-subject runs the study's cart-pole, not a {plant.name}.")
    check_duration(args.duration, plant.sample_rate)
    total = len(args.definitions) * len(args.seeds)
    definitions = [(Path(path).stem, TaskDefinition.load(path)) for path in args.definitions]   # all checked first
    out = Path(args.out)
    # the folder appears complete or not at all: written as a hidden sibling, renamed when done
    tmp = out.with_name(f".{out.name}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    done = 0
    for name, definition in definitions:
        for seed in args.seeds:
            result = reconstruct(definition, plant, args.duration, seed=seed, config=config)
            write_trajectory(tmp / reconstruction_name(name, seed), result.trajectory)
            done += 1
            print(f"{name} seed {seed}: {len(result.trajectory.t)} rows, {result.accepted_actions} SAC actions "
                  f"({done} of {total})", flush=True)
    shutil.rmtree(out, ignore_errors=True)
    tmp.replace(out)
    return 0
