"""The named records the compiled controller reads: a task, walls, command limits, keep-outs, controller settings.

numba compiles namedtuples and structured arrays, so the kernels read every number by name
(`task.phi`, `limits[i].accel`, `row.radius_x`). Hot per-step helpers take the arrays they need out of a
record once, at the top of a loop, not inside it: each array taken out of a tuple costs numba a
reference count (docs/engine.md, "Where a control cycle's time goes").
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

# The task: the basis of the feature space (which states, their box, which wrap, 1/h per dimension),
# Lambda_k and phi_k, the running density weight eta, and the safety sets (declared keep-outs, a
# learned avoid set as the coefficients of vol phi and vol N, its threshold, alpha, the braking
# acceleration and, per feature, the velocity state and the input that moves it).
# kind: the representation (0 spectral, 1 kernel: ergimit.control.kernel_metric, whose lattice indices freq
# (m, n), spacing dw (n), feature scale kscale and frequencies omega = freq * dw; a spectral task has m = 0).
Task = namedtuple("Task", ("feat_idx", "lo", "L", "periodic", "inv_hd", "Lambda", "phi", "eta", "keep_outs",
                           "avoid", "avoid_threshold", "avoid_alpha", "avoid_accel", "avoid_velocity",
                           "avoid_input", "kind", "freq", "dw", "kscale", "omega"))

# Soft quadratic walls of the cost: weight * (distance of x[state] beyond [lo, hi])^2.
Walls = namedtuple("Walls", ("state", "lo", "hi", "weight"))

# One row per input: |u| <= accel; with a velocity state (>= 0) |v| <= speed after the step; with a
# position state (>= 0) braking room inside [lo, hi] (systems.braking_bound, parameter alpha).
LIMIT = np.dtype([("position", np.int64), ("velocity", np.int64), ("lo", np.float64), ("hi", np.float64),
                  ("speed", np.float64), ("accel", np.float64), ("alpha", np.float64)])

# One keep-out region (a disc or a box) over one or two position axes (p, v, u: position state,
# velocity state, input; the second axis is -1 for a one-axis box), held at the stopping point when
# braking at `accel` (inf: at the position itself).
DISC, BOX = 0, 1
KEEP_OUT = np.dtype([("kind", np.int64), ("p1", np.int64), ("v1", np.int64), ("u1", np.int64), ("p2", np.int64),
                     ("v2", np.int64), ("u2", np.int64), ("center_x", np.float64), ("center_y", np.float64),
                     ("radius_x", np.float64), ("radius_y", np.float64), ("alpha", np.float64),
                     ("accel", np.float64)])

# The closed loop's settings: controller 0 = SAC (its search every `every` steps), 1 = SAC + iLQR (SAC's
# search every `every` steps, 0 never, then one iLQR step every step).
Controller = namedtuple("Controller", ("kind", "every", "q", "R", "gamma", "beta", "lam0", "omega",
                                       "max_backtracks", "mu", "alphas", "memory", "q_per_horizon", "substeps"))
SAC, SAC_ILQR = 0, 1


def limits_array(rows) -> np.ndarray:
    """A LIMIT array from rows (position, velocity, lo, hi, speed, accel, alpha)."""
    out = np.zeros(len(rows), LIMIT)
    for i, r in enumerate(rows):
        out[i] = tuple(r)
    return out


def keep_out_array(rows) -> np.ndarray:
    """A KEEP_OUT array from rows in the field order of KEEP_OUT."""
    out = np.zeros(len(rows), KEEP_OUT)
    for i, r in enumerate(rows):
        out[i] = tuple(r)
    return out
