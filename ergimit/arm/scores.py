"""The arm tasks' scores (paper §IV), from the arm's measured end effector and pybullet contacts, never the plan.

Reaching: 1 if the end effector comes within the task's tolerance of the target (horizontally)
and the arm never touches the obstacle, else 0. Cleaning (m in the paper): 0 if the end effector
comes closer than the safety distance to the object's side or the arm touches it, else the fraction
of the 5 x 5 workspace cells visited, counted over the cells that can be visited at all (those with
some part outside the keep-out disk; the centre cell under the object cannot), so that a run that
cleans everything it may scores 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .tasks import CleaningTask, ReachingTask, TaskLayout


@dataclass(frozen=True)
class ReachingScore:
    score: float          # 1 success, 0 failure
    collided: bool        # the arm touched the obstacle
    reached: bool         # the end effector came within tolerance of the target
    target_distance: float  # closest horizontal approach to the target (m)
    clearance: float      # closest horizontal approach of the end effector to the obstacle's side (m)


@dataclass(frozen=True)
class CleaningScore:
    score: float          # coverage in [0, 1], or 0 if too near the object or touching it
    collided: bool        # the arm touched the object
    too_near: bool        # the end effector came closer than the safety distance to the object's side
    coverage: float       # visited / visitable cells, whatever the safety outcome
    clearance: float      # closest horizontal approach of the end effector to the object's side (m)


def _inputs(ee_xy, contact) -> tuple[np.ndarray, np.ndarray]:
    ee_xy = np.atleast_2d(np.asarray(ee_xy, float))[:, :2]
    contact = np.asarray(contact, bool).reshape(-1)
    if len(contact) != len(ee_xy):
        raise ValueError(f"{len(ee_xy)} end-effector samples but {len(contact)} contact flags.")
    return ee_xy, contact


def reaching_score(task: ReachingTask, ee_xy, contact) -> ReachingScore:
    """Score of a reaching run from the measured end effector (N, 2+) and per-sample contact flags (N,)."""
    ee_xy, contact = _inputs(ee_xy, contact)
    distance = float(np.min(np.hypot(*(ee_xy - np.asarray(task.target)).T)))
    reached, collided = distance <= task.tolerance, bool(contact.any())
    return ReachingScore(score=float(reached and not collided), collided=collided, reached=reached,
                         target_distance=distance, clearance=float(task.obstacle.surface_distance(ee_xy).min()))


def visited_cells(task: CleaningTask, ee_xy) -> np.ndarray:
    """(grid) bool: the workspace cells that contain at least one end-effector sample."""
    i, j, inside = task.cell_index(ee_xy)
    visited = np.zeros(task.grid, bool)
    visited[i[inside], j[inside]] = True
    return visited


def cleaning_score(task: CleaningTask, ee_xy, contact) -> CleaningScore:
    """Score m of a cleaning run from the measured end effector (N, 2+) and per-sample contact flags (N,)."""
    ee_xy, contact = _inputs(ee_xy, contact)
    clearance = float(task.obstacle.surface_distance(ee_xy).min())
    reachable = task.reachable_cells()
    coverage = float((visited_cells(task, ee_xy) & reachable).sum() / reachable.sum())
    too_near, collided = clearance < task.safety_distance, bool(contact.any())
    return CleaningScore(score=0.0 if (too_near or collided) else coverage, collided=collided,
                         too_near=too_near, coverage=coverage, clearance=clearance)


def score(task: TaskLayout, ee_xy, contact) -> ReachingScore | CleaningScore:
    """The task's score (reaching or cleaning) of a run."""
    if isinstance(task, ReachingTask):
        return reaching_score(task, ee_xy, contact)
    if isinstance(task, CleaningTask):
        return cleaning_score(task, ee_xy, contact)
    raise TypeError(f"no score for task {task.name!r}")
