"""The baselines on the robot-arm tasks: a policy from end-effector position (x, y) to velocity, beside posneg.

Each baseline is trained on the demonstrations of the definition it stands beside, chosen exactly as the
arm's definitions choose theirs (`ergimit.arm.plan.select_demos`: bc and bc-knn on posonly's, bc-neg on
posneg's), as pairs of the demonstrated position and the velocity the operator commanded there. In closed
loop the policy's velocity is what the planner's double integrator is asked to reach within one control
step, under the planner's own limits (acceleration, speed, braking room before the workspace box:
`kernels.limit_command` with the records of `ergimit.control.sac` for the box); the path it makes is executed on the
simulated arm and scored from the measured end effector and contacts (`ergimit.arm.plan.execute_and_score`),
from the starts of the posneg runs (`run_start`: run r of a batch starts where posneg's run r starts).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd

from ..arm.plan import ArmPlanner, execute_and_score, feature_space, run_start, select_demos
from ..arm.tasks import TaskLayout
from ..control.sac import limits_and_walls
from ..trajectories import Trajectory
from ..fileio import atomic_write_text, format_rows
from . import BASELINE_SOURCES, TRAINING_DEFINITION, USES_NEGATIVES
from .learn import train_baseline
from .policy import save_policy
from .rollout import hold_command

ARM_STATES = ("x", "y")
ARM_INPUTS = ("x_dot", "y_dot")
RUN_COLUMNS = ("t", "x", "y", "x_dot", "y_dot", "ee_x", "ee_y", "ee_z", "contact")
METRIC_COLUMNS = ("task", "definition", "run", "score", "collided")


def arm_training_sets(task: TaskLayout, demos) -> dict[str, tuple[list, list]]:
    """{baseline: (positives, negatives)}: the demos of each baseline's definition (select_demos)."""
    out = {}
    for baseline in BASELINE_SOURCES:
        pos, neg = select_demos(task, demos, TRAINING_DEFINITION[baseline])
        out[baseline] = (pos, neg if USES_NEGATIVES[baseline] else [])
    return out


def velocity_tracking_run(policy, task: TaskLayout, start, duration: float, planner: ArmPlanner) -> Trajectory:
    """The double integrator from rest at `start`: each control step it is commanded the acceleration that
    reaches the policy's velocity within the step, limited as the planner's commands are."""
    cfg = planner.sac
    plant = planner.plant
    lim, _ = limits_and_walls(plant, feature_space(task, planner.K), cfg, task.bounds)
    n_steps = int(round(duration / cfg.dt))
    rows = n_steps * cfg.substeps
    X = np.zeros((rows + 1, plant.n_states))
    X[0, :2] = start
    U = np.empty((rows, plant.n_inputs))
    v = np.empty(2)
    for step in range(n_steps):
        row = step * cfg.substeps
        policy.act(X[row, :2], v)
        hold_command(plant, (v - X[row, 2:]) / cfg.dt, lim, cfg.dt, cfg.substeps, X, U, row)
    t = np.arange(rows + 1) * (cfg.dt / cfg.substeps)
    return Trajectory(t=t, states=X, u=np.vstack([U, np.full((1, 2), np.nan)]), state_names=plant.state_names,
                      input_names=("u_x", "u_y"))


def arm_baselines(task: TaskLayout, demos, runs: int, seed: int, duration: float, planner: ArmPlanner, out,
                  log=print) -> pd.DataFrame:
    """Train every baseline (seed `seed`), run it from the starts of runs 1..runs, execute and score each on
    the arm; writes out/policies/<baseline>.json, out/runs/<baseline>_<run>.csv and out/metrics.csv whole."""
    out = Path(out)
    tmp = out.with_name(f".{out.name}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    (tmp / "policies").mkdir(parents=True)
    (tmp / "runs").mkdir()
    rows = []
    for baseline, (pos, neg) in arm_training_sets(task, demos).items():
        policy = train_baseline(baseline, pos, neg, seed, state_names=ARM_STATES, input_names=ARM_INPUTS)
        policy.training["definition"] = TRAINING_DEFINITION[baseline]
        save_policy(tmp / "policies" / f"{baseline}.json", policy)
        for run in range(1, runs + 1):
            start, _ = run_start(task, seed, run)
            path = velocity_tracking_run(policy, task, start, duration, planner)
            execution, result = execute_and_score(task, path.t, path.states[:, :2])
            data = np.column_stack([path.t, path.states, execution.ee[: len(path.t)],
                                    execution.contact[: len(path.t)].astype(float)])
            atomic_write_text(tmp / "runs" / f"{baseline}_{run:02d}.csv", format_rows(RUN_COLUMNS, data))
            rows.append({"task": task.name, "definition": baseline, "run": run, "score": float(result.score),
                         "collided": bool(result.collided)})
            log(f"{task.name} {baseline} run {run}: score {result.score:.4g}, contact {bool(result.collided)}")
    table = pd.DataFrame(rows, columns=list(METRIC_COLUMNS))
    from ..fileio import format_table

    atomic_write_text(tmp / "metrics.csv", format_table(table))
    shutil.rmtree(out, ignore_errors=True)
    tmp.replace(out)
    return table


def side_by_side(arm_metrics: pd.DataFrame, baseline_metrics: pd.DataFrame,
                 compare=("posonly", "posneg")) -> pd.DataFrame:
    """Per task and method (posonly and posneg, then the baselines): runs, mean and range of the score, runs with contact."""
    frame = pd.concat([arm_metrics[arm_metrics["definition"].isin(compare)], baseline_metrics], ignore_index=True)
    rows = []
    for (task, method), g in frame.groupby(["task", "definition"], sort=False):
        s = g["score"].astype(float)
        rows.append({"task": task, "method": method, "runs": len(g), "score_mean": float(s.mean()),
                     "score_min": float(s.min()), "score_max": float(s.max()),
                     "runs_with_contact": int(g["collided"].astype(str).isin(["True", "true", "1"]).sum())})
    return pd.DataFrame(rows, columns=["task", "method", "runs", "score_mean", "score_min", "score_max",
                                       "runs_with_contact"])
