"""What each reconstruction did and where each task definition puts its mass (docs/method.md §6.8): the
numbers behind the verdicts on held inversions (the expert's, negonly's) and behind the likely cause of
negonly's shortfall.

- `run_table`: per subject, definition and seed: the first entry into the success set, the longest stay
  (gaps shorter than `gap` merged), the time inside, the stay that lasts to the end of the run, and how much
  of the run the pole spends spinning fast (|theta_dot| >= FAST of the theta_dot box) and at the box's edge
  (|theta_dot| >= EDGE of it).
- `density_table`: per subject and definition: the definition's mean density over the success set, over the
  fast band of the box and over the rest, each relative to the uniform density, and where it peaks.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..evaluation import inside_success, stays
from ..trajectories import wrap_angle

FAST = 2 / 3     # |theta_dot| >= FAST * theta_dot_max: the outer third of the theta_dot box
EDGE = 0.9       # |theta_dot| >= EDGE * theta_dot_max: at the box's edge
GRID = 241       # density grid points per dimension
RUN_COLUMNS = ("subject", "definition", "seed", "duration_s", "first_entry_s", "longest_stay_s", "time_inside_s",
               "final_stay_s", "fast_share", "edge_share", "median_abs_theta_dot")
DENSITY_COLUMNS = ("subject", "definition", "success_x_uniform", "fast_x_uniform", "rest_x_uniform",
                   "peak_theta", "peak_theta_dot", "peak_x_uniform", "negative_share", "theta_dot_max")


def final_stay(traj, success: tuple[float, float], gap: float) -> float:
    """The length of the stay (gaps merged) that lasts to the end of the run; 0 if the run ends outside."""
    from ..evaluation import success_intervals

    intervals = success_intervals(traj, *success, gap=gap)
    if intervals and float(traj.t[-1]) - intervals[-1][1] < max(gap, 1e-9):   # out for less than a merged gap
        return intervals[-1][1] - intervals[-1][0]
    return 0.0


def run_row(subject: str, definition: str, seed: int, traj, success: tuple[float, float], gap: float,
            theta_dot_max: float) -> dict:
    """One RUN_COLUMNS row of a reconstruction."""
    s = stays(traj, *success, gap=gap)
    dt = np.diff(traj.t)
    w = np.abs(np.asarray(traj.column("theta_dot"), float))[:-1]
    total = float(dt.sum())
    return {"subject": subject, "definition": definition, "seed": int(seed), "duration_s": total, **s,
            "final_stay_s": final_stay(traj, success, gap),
            "fast_share": float(dt[w >= FAST * theta_dot_max].sum() / total),
            "edge_share": float(dt[w >= EDGE * theta_dot_max].sum() / total),
            "median_abs_theta_dot": float(np.median(w))}


def run_table(runs: dict[str, dict[str, dict[int, object]]], success: tuple[float, float], gap: float,
              theta_dot_max: float) -> pd.DataFrame:
    """RUN_COLUMNS rows of {subject: {definition: {seed: Trajectory}}}, in the given order, seeds ascending."""
    rows = [run_row(subject, name, seed, seeds[seed], success, gap, theta_dot_max)
            for subject, by_definition in runs.items() for name, seeds in by_definition.items()
            for seed in sorted(seeds)]
    return pd.DataFrame(rows, columns=list(RUN_COLUMNS))


def density_row(subject: str, name: str, definition, success: tuple[float, float]) -> dict:
    """One DENSITY_COLUMNS row: the definition's density (sum_k phi_k F_k) on a grid over its (theta, theta_dot)
    box, averaged over the success set, the fast band and the rest, relative to the uniform density."""
    basis = definition.basis
    axes, values = definition.density_grid(GRID)
    theta, theta_dot = np.meshgrid(wrap_angle(axes[0]), axes[1], indexing="ij")
    uniform = 1.0 / basis.volume
    top = float(definition.space.hi[1])
    inside = inside_success(theta, theta_dot, *success)
    fast = np.abs(theta_dot) >= FAST * top
    rest = ~inside & ~fast
    peak = np.unravel_index(int(np.argmax(values)), values.shape)
    return {"subject": subject, "definition": name,
            "success_x_uniform": float(values[inside].mean() / uniform),
            "fast_x_uniform": float(values[fast].mean() / uniform),
            "rest_x_uniform": float(values[rest].mean() / uniform),
            "peak_theta": float(axes[0][peak[0]]), "peak_theta_dot": float(axes[1][peak[1]]),
            "peak_x_uniform": float(values[peak] / uniform), "negative_share": float((values < 0).mean()),
            "theta_dot_max": top}


def density_table(definitions: dict[str, dict[str, object]], success: tuple[float, float]) -> pd.DataFrame:
    """DENSITY_COLUMNS rows of {subject: {definition name: TaskDefinition}}."""
    rows = [density_row(subject, name, d, success) for subject, defs in definitions.items() for name, d in defs.items()]
    return pd.DataFrame(rows, columns=list(DENSITY_COLUMNS))
