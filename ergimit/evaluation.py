"""The study's two outcomes of a cart-pole trajectory: success time and the ergodic metric.

Success time is the time spent inside |theta| < 0.4 rad and |theta_dot| < 0.75 rad/s (each sample
holds until the next); the ergodic metric compares the trajectory's c_k with the true task
definition (a delta at the upright) under one fixed basis, so that numbers are comparable.
"""

from __future__ import annotations

import numpy as np

from .definitions import FeatureSpace, TaskDefinition, cartpole_features, upright
from .spectral import ergodic_metric
from .trajectories import Trajectory, wrap_angle

SUCCESS_THETA = 0.4
SUCCESS_THETA_DOT = 0.75


def inside_success(theta, theta_dot, theta_max: float = SUCCESS_THETA, theta_dot_max: float = SUCCESS_THETA_DOT):
    """Boolean mask of samples inside the success set (theta wrapped, upright = 0)."""
    return (np.abs(wrap_angle(theta)) < theta_max) & (np.abs(np.asarray(theta_dot)) < theta_dot_max)


def success_time(traj: Trajectory, theta_max: float = SUCCESS_THETA, theta_dot_max: float = SUCCESS_THETA_DOT) -> float:
    """Seconds inside the success set; sample i counts from t[i] to t[i+1]."""
    inside = inside_success(traj.column("theta"), traj.column("theta_dot"), theta_max, theta_dot_max)
    return float(np.sum(np.diff(traj.t) * inside[:-1]))


def first_success(traj: Trajectory, theta_max: float = SUCCESS_THETA, theta_dot_max: float = SUCCESS_THETA_DOT):
    """Time of the first sample inside the success set, or None."""
    inside = inside_success(traj.column("theta"), traj.column("theta_dot"), theta_max, theta_dot_max)
    return float(traj.t[np.argmax(inside)] - traj.t[0]) if inside.any() else None


def ergodic_metric_of(traj: Trajectory, definition: TaskDefinition) -> float:
    """epsilon between a trajectory's coefficients and a definition's phi_k."""
    space = definition.space
    c = definition.basis.c_k(traj.t, space.features(traj))
    return float(ergodic_metric(c, definition.phi_k, definition.basis.Lambda_k))


def evaluate(traj: Trajectory, space: FeatureSpace | None = None) -> dict:
    """Both outcomes of a cart-pole trajectory, against the true (upright) task definition."""
    truth = upright(space or cartpole_features())
    return {"success_time_s": success_time(traj), "ergodic_metric": ergodic_metric_of(traj, truth),
            "first_success_s": first_success(traj), "duration_s": traj.duration,
            "max_abs_x_m": float(np.max(np.abs(traj.column("x"))))}


def success_intervals(traj: Trajectory, theta_max: float = SUCCESS_THETA, theta_dot_max: float = SUCCESS_THETA_DOT,
                      gap: float = 0.0) -> list[tuple[float, float]]:
    """Stretches [t_start, t_end) inside the success set (sample i holds until t[i+1]); stretches separated by
    less than `gap` seconds outside are merged into one stay."""
    inside = inside_success(traj.column("theta"), traj.column("theta_dot"), theta_max, theta_dot_max)[:-1]
    edges = np.flatnonzero(np.diff(np.r_[0, inside.astype(int), 0]))
    stays: list[tuple[float, float]] = []
    for a, b in zip(edges[::2], edges[1::2]):
        start, end = float(traj.t[a]), float(traj.t[b])
        if stays and start - stays[-1][1] < gap:
            stays[-1] = (stays[-1][0], end)
        else:
            stays.append((start, end))
    return stays


def stays(traj: Trajectory, theta_max: float = SUCCESS_THETA, theta_dot_max: float = SUCCESS_THETA_DOT,
          gap: float = 0.0) -> dict:
    """First entry into the success set (s from the start, NaN if never), the longest stay with gaps shorter than
    `gap` merged, and the time inside (unmerged, the success time) of a trajectory."""
    intervals = success_intervals(traj, theta_max, theta_dot_max, gap)
    return {"first_entry_s": intervals[0][0] - float(traj.t[0]) if intervals else float("nan"),
            "longest_stay_s": max((b - a for a, b in intervals), default=0.0),
            "time_inside_s": success_time(traj, theta_max, theta_dot_max)}
