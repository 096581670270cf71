"""A batch of arm runs and its files: demos -> definitions -> N runs per definition -> tables and trajectories.

A batch folder (one task) holds
- definitions/<definition>.json: the task definitions over (x, y);
- runs/<definition>_<run>.csv: plan and measurement per plan sample (RUN_COLUMNS): planned state
  x, y, x_dot, y_dot, commanded u_x, u_y (empty in the last row), measured grasp point ee_x, ee_y,
  ee_z, contact (0/1, since the previous sample), arm-obstacle clearance (m);
- metrics.csv (METRIC_COLUMNS, the pipeline's contract), tracking.csv (TRACKING_COLUMNS: the IK
  tracking error of the measured end effector against the plan, in free space), details.csv
  (DETAIL_COLUMNS: start, seeds, what the score is made of, and when the arm first touched the
  obstacle or entered its avoidance zone, see plan.avoidance_margin);
- manifest.json: task, seed, runs, duration, planner, demos and which of them each definition used.
The same inputs give the same bytes (wall times are printed, not written), whatever the number of
worker processes: each run is planned and executed on its own (own seeds, own pybullet clients) and
the runs are gathered in DEFINITIONS then run order.
"""

from __future__ import annotations

import json
import multiprocessing
import shutil
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..definitions import TaskDefinition
from ..errors import InputError
from ..fileio import format_table
from ..fileio import atomic_write_text, format_rows, swap_in_folder
from .plan import DEFINITIONS, SAFE, ArmPlanner, ArmRun, learn_definitions, run_arm
from .scores import ReachingScore
from .tasks import TaskLayout
from .teleop import load_demos

METRIC_COLUMNS = ("task", "definition", "run", "score", "collided")
TRACKING_COLUMNS = ("task", "definition", "run", "median_mm", "max_mm", "free_fraction")
DETAIL_COLUMNS = ("task", "definition", "run", "start_x", "start_y", "sac_seed", "ee_clearance_mm",
                  "arm_clearance_mm", "first_contact_s", "first_in_zone_s", "target_distance_mm", "coverage",
                  "plan_metric")
RUN_COLUMNS = ("t", "x", "y", "x_dot", "y_dot", "u_x", "u_y", "ee_x", "ee_y", "ee_z", "contact", "clearance")


@dataclass
class Batch:
    """The definitions of a task and its runs, in DEFINITIONS then run order."""

    task: TaskLayout
    seed: int
    duration: float
    planner: ArmPlanner
    definitions: dict[str, TaskDefinition]
    runs: list[ArmRun] = field(default_factory=list)
    wall_time: float = 0.0


def run_batch(task: TaskLayout, demos_folder, runs: int, seed: int, duration: float,
              planner: ArmPlanner = ArmPlanner(), jobs: int = 1) -> Batch:
    """Learn the three definitions from a demos folder and run each `runs` times (run r from the same start).

    With `jobs` > 1 the runs are spread over that many worker processes (spawned, so that each
    starts its own pybullet clients from a clean interpreter); the batch is the same either way.
    """
    if runs < 1:
        raise InputError(f"the number of runs must be at least 1, got {runs}.")
    if not duration > 0:
        raise InputError(f"the run duration must be positive, got {duration} s.")
    if jobs < 1:
        raise InputError(f"the number of parallel jobs must be at least 1, got {jobs}.")
    wall0 = time.perf_counter()
    definitions = learn_definitions(task, load_demos(demos_folder), planner, source=str(demos_folder))
    batch = Batch(task, seed, duration, planner, definitions)
    order = [(name, r) for name in definitions for r in range(1, runs + 1)]
    args = ([task] * len(order), [n for n, _ in order], [definitions[n] for n, _ in order], [r for _, r in order],
            [seed] * len(order), [duration] * len(order), [planner] * len(order))
    workers = min(jobs, len(order))
    if workers == 1:
        batch.runs = list(map(run_arm, *args))
    else:
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
            batch.runs = list(pool.map(run_arm, *args))   # map keeps the submission (run) order
    batch.wall_time = time.perf_counter() - wall0
    return batch


def run_table(run: ArmRun) -> str:
    """The CSV text of one run (RUN_COLUMNS)."""
    traj, ex = run.plan.trajectory, run.execution
    data = np.column_stack([traj.t, traj.states, traj.u, ex.ee, ex.contact.astype(float), ex.clearance])
    return format_rows(RUN_COLUMNS, data)


def metrics(batch: Batch) -> pd.DataFrame:
    return pd.DataFrame([{"task": batch.task.name, "definition": r.definition, "run": r.run,
                          "score": float(r.score.score), "collided": bool(r.score.collided)} for r in batch.runs],
                        columns=list(METRIC_COLUMNS))


def tracking(batch: Batch) -> pd.DataFrame:
    return pd.DataFrame([{"task": batch.task.name, "definition": r.definition, "run": r.run,
                          "median_mm": 1e3 * r.execution.tracking_median, "max_mm": 1e3 * r.execution.tracking_max,
                          "free_fraction": float(r.execution.free.mean())} for r in batch.runs],
                        columns=list(TRACKING_COLUMNS))


def details(batch: Batch) -> pd.DataFrame:
    rows = []
    for r in batch.runs:
        reaching = isinstance(r.score, ReachingScore)
        rows.append({"task": batch.task.name, "definition": r.definition, "run": r.run,
                     "start_x": float(r.start[0]), "start_y": float(r.start[1]), "sac_seed": r.sac_seed,
                     "ee_clearance_mm": 1e3 * r.score.clearance, "arm_clearance_mm": 1e3 * r.execution.min_clearance,
                     "first_contact_s": r.first_contact, "first_in_zone_s": r.first_in_zone,
                     "target_distance_mm": 1e3 * r.score.target_distance if reaching else float("nan"),
                     "coverage": float("nan") if reaching else float(r.score.coverage),
                     "plan_metric": r.plan_metric})
    return pd.DataFrame(rows, columns=list(DETAIL_COLUMNS))


def run_name(definition: str, run: int) -> str:
    return f"{definition}_{run:02d}.csv"


def write_batch(batch: Batch, out, demos_folder) -> None:
    """Write the batch folder (see the module docstring), built beside `out` and swapped in whole."""
    from .. import __version__

    out = Path(out)
    if out.exists() and (not out.is_dir() or (any(out.iterdir()) and not (out / "manifest.json").exists())):
        raise InputError(f"{out}: exists and is not an earlier arm-run folder (no manifest.json); "
                         "choose another --out.")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.partial")
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        for name, definition in batch.definitions.items():
            definition.save(tmp / "definitions" / f"{name}.json")
        for r in batch.runs:
            atomic_write_text(tmp / "runs" / run_name(r.definition, r.run), run_table(r))
        for table, frame in (("metrics", metrics(batch)), ("tracking", tracking(batch)), ("details", details(batch))):
            atomic_write_text(tmp / f"{table}.csv", format_table(frame))
        manifest = {"ergimit": __version__, "task": batch.task.name, "seed": batch.seed,
                    "runs": len(batch.runs) // len(batch.definitions), "duration": batch.duration,
                    "demos": Path(demos_folder).name, "planner": batch.planner.to_dict(),
                    "definitions": {name: [d["source"] for d in definition.provenance["demos"]]
                                    for name, definition in batch.definitions.items()}}
        atomic_write_text(tmp / "manifest.json", json.dumps(manifest, indent=2, sort_keys=True) + "\n")
        swap_in_folder(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def read_table(path, columns) -> pd.DataFrame:
    """A batch table, checked for its columns (one sentence naming the file if it is not one)."""
    path = Path(path)
    try:
        frame = pd.read_csv(path)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise InputError(f"{path}: cannot read the table ({exc}).") from None
    if tuple(frame.columns) != tuple(columns):
        raise InputError(f"{path}: the columns must be {','.join(columns)}; found {','.join(map(str, frame.columns))}.")
    return frame


def read_run(path) -> pd.DataFrame:
    """One run's plan and measurement (RUN_COLUMNS)."""
    return read_table(path, RUN_COLUMNS)


def batch_definitions(folder) -> dict[str, TaskDefinition]:
    """The definitions of a batch folder."""
    names = DEFINITIONS + ((SAFE,) if (Path(folder) / "definitions" / f"{SAFE}.json").exists() else ())
    return {name: TaskDefinition.load(Path(folder) / "definitions" / f"{name}.json") for name in names}
