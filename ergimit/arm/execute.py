"""Execute a planned end-effector path on the simulated arm and measure what the arm really did.

The planner (ergodic MPC on the double integrator) gives desired positions [x, y] at its own times
(e.g. 10-20 Hz); they are interpolated linearly to the 60 Hz control ticks (IK + joint targets,
240 Hz physics, see sim.py). The arm starts at rest at the plan's first point. What comes back is
sampled at the plan's times: the measured grasp point, whether the arm touched the obstacle since
the previous sample, the arm's clearance from it, and the tracking error.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .sim import CONTROL_DT, ArmSim
from .tasks import TaskLayout

FREE_CLEARANCE = 0.005  # m: samples with the arm this far from the obstacle count as free space (tracking error)


@dataclass
class ExecutionResult:
    """The measured execution of a plan, one row per plan sample."""

    t: np.ndarray          # (N,) plan times (s)
    plan: np.ndarray       # (N, 2) planned end-effector positions
    z_d: float             # the plan's height
    ee: np.ndarray         # (N, 3) measured grasp point at the plan times
    contact: np.ndarray    # (N,) the arm touched the obstacle between the previous sample and this one
    clearance: np.ndarray  # (N,) smallest arm-obstacle distance over the same ticks (m, capped at 0.2)
    wall_time: float       # seconds of computation for the execution

    @property
    def tracking_error(self) -> np.ndarray:
        """(N,) distance between the measured grasp point and the planned point (x, y, z_d)."""
        return np.linalg.norm(self.ee - np.column_stack([self.plan, np.full(len(self.t), self.z_d)]), axis=1)

    @property
    def free(self) -> np.ndarray:
        """(N,) samples in free space: no contact and at least FREE_CLEARANCE from the obstacle."""
        return ~self.contact & (self.clearance >= FREE_CLEARANCE)

    @property
    def tracking_median(self) -> float:
        """Median tracking error in free space (m)."""
        return float(np.median(self.tracking_error[self.free])) if self.free.any() else float("nan")

    @property
    def tracking_max(self) -> float:
        """Largest tracking error in free space (m)."""
        return float(np.max(self.tracking_error[self.free])) if self.free.any() else float("nan")

    @property
    def collided(self) -> bool:
        return bool(self.contact.any())

    @property
    def min_clearance(self) -> float:
        return float(self.clearance.min())


def _check_plan(t, xy) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, float)
    xy = np.asarray(xy, float)
    if t.ndim != 1 or len(t) < 2 or xy.shape != (len(t), 2):
        raise ValueError(f"a plan needs times (N,) and positions (N, 2) with N >= 2, got {t.shape} and {xy.shape}.")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(xy))):
        raise ValueError("the plan has non-finite times or positions.")
    if np.any(np.diff(t) <= 0):
        raise ValueError(f"the plan's times must increase; they do not at sample {int(np.argmin(np.diff(t))) + 1}.")
    return t, xy


def execute_plan(task: TaskLayout, t, xy, *, settle: float = 0.5, gui: bool = False) -> ExecutionResult:
    """Drive the arm along a planned path xy (N, 2) at times t (N,) through IK and joint control.

    Deterministic (pybullet DIRECT, no noise): the same plan always gives the same result. With
    `gui` the run is shown in the pybullet window at real-time speed.
    """
    t, xy = _check_plan(t, xy)
    wall0 = time.perf_counter()
    n_ticks = int(np.ceil((t[-1] - t[0]) / CONTROL_DT - 1e-9)) + 1
    tick_t = t[0] + CONTROL_DT * np.arange(n_ticks)
    desired = np.column_stack([np.interp(tick_t, t, xy[:, 0]), np.interp(tick_t, t, xy[:, 1])])
    ee = np.empty((n_ticks, 3))
    contact = np.zeros(n_ticks, bool)
    clearance = np.empty(n_ticks)
    with ArmSim(task, gui=gui) as sim:
        sim.reset(xy[0], settle)
        ee[0], contact[0], clearance[0] = sim.ee_position(), sim.in_contact(), sim.clearance()
        for k in range(1, n_ticks):
            contact[k] = sim.drive(desired[k])
            ee[k], clearance[k] = sim.ee_position(), sim.clearance()
            if gui:
                time.sleep(max(0.0, wall0 + k * CONTROL_DT - time.perf_counter()))
    # Each plan sample gets the ticks since the previous sample's (nearest) tick, at least its own.
    k = np.clip(np.round((t - t[0]) / CONTROL_DT).astype(int), 0, n_ticks - 1)
    lo = np.minimum(np.r_[k[0], k[:-1] + 1], k)
    return ExecutionResult(
        t=t, plan=xy, z_d=task.z_d,
        ee=np.column_stack([np.interp(t, tick_t, ee[:, j]) for j in range(3)]),
        contact=np.array([contact[a: b + 1].any() for a, b in zip(lo, k)]),
        clearance=np.array([clearance[a: b + 1].min() for a, b in zip(lo, k)]),
        wall_time=time.perf_counter() - wall0)
