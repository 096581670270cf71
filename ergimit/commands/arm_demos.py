"""`arm-demos`: record the paper's demonstration set of an arm task with the scripted keyboard operator.

Writes a folder with pos_01.csv ... and neg_01.csv ... (columns t,x,y,x_dot,y_dot,ee_x,ee_y,ee_z,contact;
see ergimit/arm/teleop.py) and manifest.json (task and its layout, seed, operator model, one entry
per file with duration, draws, side and score). The folder is built next to OUT and swapped in
whole, so OUT is never half written.
"""

from __future__ import annotations

import argparse
import json
import shutil
from dataclasses import asdict
from pathlib import Path

from ..arm.tasks import TASKS
from ..errors import InputError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--task", required=True, choices=sorted(TASKS), help="which arm task")
    parser.add_argument("--seed", type=int, default=0, help="seed of the operator model (>= 0, default 0)")
    parser.add_argument("--out", required=True, type=Path, help="output folder (replaced if it holds an earlier set)")


def run(args) -> int:
    from .. import __version__
    from ..arm.operator import OperatorModel, demo_set
    from ..arm.scores import score
    from ..arm.sim import CONTROL_DT
    from ..arm.tasks import get_task
    from ..arm.teleop import DEMO_COLUMNS, LABEL_PREFIXES
    from ..fileio import swap_in_folder

    if args.seed < 0:
        raise InputError(f"--seed must be a non-negative integer, got {args.seed}.")
    out: Path = args.out
    if out.exists() and (not out.is_dir() or (any(out.iterdir()) and not (out / "manifest.json").exists())):
        raise InputError(f"{out}: exists and is not an earlier arm-demos folder (no manifest.json); "
                         "choose another --out.")
    task = get_task(args.task)
    model = OperatorModel()
    demos = demo_set(task, args.seed, model)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.partial")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    prefix = {label: pre for pre, label in LABEL_PREFIXES.items()}
    try:
        entries, counts = [], {"positive": 0, "negative": 0}
        for demo in demos:
            counts[demo.label] += 1
            name = f"{prefix[demo.label]}_{counts[demo.label]:02d}.csv"
            demo.recording.write(tmp / name)
            s = score(task, demo.recording.ee, demo.recording.contact)
            entries.append({"file": name, "label": demo.label, "duration": demo.recording.duration,
                            "draws": demo.draws, "side": demo.side, "score": s.score, "collided": s.collided})
        manifest = {"ergimit": __version__, "task": task.name, "seed": args.seed, "layout": asdict(task),
                    "columns": list(DEMO_COLUMNS), "sample_rate": 1.0 / CONTROL_DT,
                    "operator": asdict(model), "demos": entries}
        (tmp / "manifest.json").write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
        swap_in_folder(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    n_pos, n_neg = counts["positive"], counts["negative"]
    print(f"{out}: {n_pos} positive and {n_neg} negative {task.name} demonstrations (seed {args.seed}).")
    return 0
