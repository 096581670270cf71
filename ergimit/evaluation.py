"""The study's two outcomes of a cart-pole trajectory: success time and the ergodic metric.

Success time is the time spent inside abs(theta) < 0.4 rad and abs(theta_dot) < 0.75 rad/s (each sample
holds until the next); the ergodic metric compares the trajectory's c_k with the true task
definition (a delta at the upright) under one fixed basis, so that numbers are comparable.
"""

from __future__ import annotations

import numpy as np

from .definitions import FeatureSpace, TaskDefinition, cartpole_features, upright
from .spectral import ergodic_metric
from .trajectories import Trajectory, wrap_angle

__all__ = ["ergodic_metric_of", "evaluate", "first_success", "inside_success", "stays", "success_intervals",
           "success_time"]

SUCCESS_THETA = 0.4
SUCCESS_THETA_DOT = 0.75


def inside_success(theta, theta_dot, theta_max: float = SUCCESS_THETA, theta_dot_max: float = SUCCESS_THETA_DOT):
    """Boolean mask of the samples inside the success set (theta wrapped, upright = 0).

    Parameters
    ----------
    theta, theta_dot : array_like
        The pole's angle (rad) and rate (rad/s), sample by sample.
    theta_max : float
        Half-width of the set in theta, rad (the paper's 0.4).
    theta_dot_max : float
        Half-width of the set in theta_dot, rad/s (the paper's 0.75).

    Returns
    -------
    numpy.ndarray of bool

    Examples
    --------
    >>> import numpy as np
    >>> inside_success(np.array([0.0, 1.0, 2 * np.pi]), np.zeros(3))
    array([ True, False,  True])
    """
    return (np.abs(wrap_angle(theta)) < theta_max) & (np.abs(np.asarray(theta_dot)) < theta_dot_max)


def success_time(traj: Trajectory, theta_max: float = SUCCESS_THETA, theta_dot_max: float = SUCCESS_THETA_DOT) -> float:
    """Seconds inside the success set; sample i counts from t[i] to t[i+1].

    Parameters
    ----------
    traj : ergimit.trajectories.Trajectory
        A cart-pole trajectory.
    theta_max, theta_dot_max : float
        The success set's half-widths (see `inside_success`).

    Returns
    -------
    float

    Examples
    --------
    >>> import numpy as np
    >>> from ergimit.trajectories import Trajectory
    >>> t = np.arange(0.0, 2.0, 0.5)
    >>> traj = Trajectory(t=t, states=np.column_stack([[3.0, 0.1, 0.1, 3.0], np.zeros((4, 3))]),
    ...                   u=np.zeros((4, 1)))
    >>> success_time(traj)
    1.0
    """
    inside = inside_success(traj.column("theta"), traj.column("theta_dot"), theta_max, theta_dot_max)
    return float(np.sum(np.diff(traj.t) * inside[:-1]))


def first_success(traj: Trajectory, theta_max: float = SUCCESS_THETA, theta_dot_max: float = SUCCESS_THETA_DOT):
    """Time of the first sample inside the success set, or None.

    Parameters
    ----------
    traj : ergimit.trajectories.Trajectory
        A cart-pole trajectory.
    theta_max, theta_dot_max : float
        The success set's half-widths (see `inside_success`).

    Returns
    -------
    float or None

    Examples
    --------
    >>> import numpy as np
    >>> from ergimit.trajectories import Trajectory
    >>> t = np.arange(0.0, 2.0, 0.5)
    >>> traj = Trajectory(t=t, states=np.column_stack([[3.0, 0.1, 0.1, 3.0], np.zeros((4, 3))]),
    ...                   u=np.zeros((4, 1)))
    >>> first_success(traj)
    0.5
    """
    inside = inside_success(traj.column("theta"), traj.column("theta_dot"), theta_max, theta_dot_max)
    return float(traj.t[np.argmax(inside)] - traj.t[0]) if inside.any() else None


def ergodic_metric_of(traj: Trajectory, definition: TaskDefinition) -> float:
    """epsilon between a trajectory's coefficients and a definition's phi_k.

    Parameters
    ----------
    traj : ergimit.trajectories.Trajectory
        The trajectory (its states must include the definition's features).
    definition : ergimit.definitions.TaskDefinition
        The task definition.

    Returns
    -------
    float

    Examples
    --------
    >>> import numpy as np
    >>> from ergimit.definitions import cartpole_features, learn
    >>> from ergimit.trajectories import Trajectory
    >>> t = np.arange(0.0, 2.0, 1 / 60)
    >>> traj = Trajectory(t=t, states=np.column_stack([np.full_like(t, 0.1)] + [np.zeros_like(t)] * 3),
    ...                   u=np.zeros((t.size, 1)))
    >>> ergodic_metric_of(traj, learn(cartpole_features(), [traj]))
    0.0
    """
    space = definition.space
    c = definition.basis.c_k(traj.t, space.features(traj))
    return float(ergodic_metric(c, definition.phi_k, definition.basis.Lambda_k))


def evaluate(traj: Trajectory, space: FeatureSpace | None = None) -> dict:
    """Both outcomes of a cart-pole trajectory, against the true (upright) task definition.

    Parameters
    ----------
    traj : ergimit.trajectories.Trajectory
        A cart-pole trajectory.
    space : ergimit.definitions.FeatureSpace, optional
        The space of the ergodic metric (default `cartpole_features()`).

    Returns
    -------
    dict
        success_time_s, ergodic_metric, first_success_s, duration_s and max_abs_x_m.

    Examples
    --------
    >>> import numpy as np
    >>> from ergimit.trajectories import Trajectory
    >>> t = np.arange(0.0, 2.0, 0.5)
    >>> traj = Trajectory(t=t, states=np.column_stack([[3.0, 0.1, 0.1, 3.0], np.zeros((4, 3))]),
    ...                   u=np.zeros((4, 1)))
    >>> outcome = evaluate(traj)
    >>> outcome["success_time_s"], outcome["first_success_s"]
    (1.0, 0.5)
    """
    truth = upright(space or cartpole_features())
    return {"success_time_s": success_time(traj), "ergodic_metric": ergodic_metric_of(traj, truth),
            "first_success_s": first_success(traj), "duration_s": traj.duration,
            "max_abs_x_m": float(np.max(np.abs(traj.column("x"))))}


def success_intervals(traj: Trajectory, theta_max: float = SUCCESS_THETA, theta_dot_max: float = SUCCESS_THETA_DOT,
                      gap: float = 0.0) -> list[tuple[float, float]]:
    """Stretches [t_start, t_end) inside the success set (sample i holds until t[i+1]).

    Stretches separated by less than `gap` seconds outside are merged into one stay.

    Parameters
    ----------
    traj : ergimit.trajectories.Trajectory
        A cart-pole trajectory.
    theta_max, theta_dot_max : float
        The success set's half-widths (see `inside_success`).
    gap : float
        Stretches closer than this (s) are one.

    Returns
    -------
    list of (float, float)

    Examples
    --------
    >>> import numpy as np
    >>> from ergimit.trajectories import Trajectory
    >>> t = np.arange(0.0, 3.0, 0.5)
    >>> traj = Trajectory(t=t, states=np.column_stack([[0.1, 3.0, 0.1, 0.1, 3.0, 3.0], np.zeros((6, 3))]),
    ...                   u=np.zeros((6, 1)))
    >>> success_intervals(traj)
    [(0.0, 0.5), (1.0, 2.0)]
    >>> success_intervals(traj, gap=1.0)
    [(0.0, 2.0)]
    """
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
    """First entry into the success set, the longest stay and the time inside, of a trajectory.

    Parameters
    ----------
    traj : ergimit.trajectories.Trajectory
        A cart-pole trajectory.
    theta_max, theta_dot_max : float
        The success set's half-widths (see `inside_success`).
    gap : float
        Stays separated by less than this (s) count as one for the longest stay.

    Returns
    -------
    dict
        first_entry_s (s from the start, NaN if never), longest_stay_s (gaps shorter than `gap` merged) and
        time_inside_s (unmerged: the success time).

    Examples
    --------
    >>> import numpy as np
    >>> from ergimit.trajectories import Trajectory
    >>> t = np.arange(0.0, 3.0, 0.5)
    >>> traj = Trajectory(t=t, states=np.column_stack([[0.1, 3.0, 0.1, 0.1, 3.0, 3.0], np.zeros((6, 3))]),
    ...                   u=np.zeros((6, 1)))
    >>> stays(traj)
    {'first_entry_s': 0.0, 'longest_stay_s': 1.0, 'time_inside_s': 1.5}
    """
    intervals = success_intervals(traj, theta_max, theta_dot_max, gap)
    return {"first_entry_s": intervals[0][0] - float(traj.t[0]) if intervals else float("nan"),
            "longest_stay_s": max((b - a for a, b in intervals), default=0.0),
            "time_inside_s": success_time(traj, theta_max, theta_dot_max)}
