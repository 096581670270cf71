"""Compiled helpers of ergodic control that do not depend on the system: command limits, the safety
projection, walls, the trajectory's memory, and small matrix products in a fixed order.

The loops that call a system's dynamics (rollouts, the adjoint, SAC's search, the iLQR step, the closed
loop) are in `ergimit.control.loop`, compiled once per system. Everything here reads named records
(`ergimit.control.records`).
"""

import numpy as np
from numba import njit

from . import basis, cbf, kernel_metric
from ..systems import braking_bound


# ---------------------------------------------------------------------------------------------
# Command limits: acceleration, speed after one step, and braking room on a finite track/box.
# ---------------------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def limit_command(x, u, limits, dt, out):
    """Clip the command u into the limits at state x (one LIMIT record per input).

    The position limits are discrete-time barrier functions with braking room (systems.braking_bound).
    """
    for i in range(u.shape[0]):
        lim = limits[i]
        pos = lim.position
        vel = lim.velocity
        amax = lim.accel
        lo = -amax
        hi = amax
        if vel >= 0:
            v = x[vel]
            lo = max(lo, (-lim.speed - v) / dt)
            hi = min(hi, (lim.speed - v) / dt)
            if pos >= 0:
                hi = min(hi, braking_bound(x[pos], v, lim.hi, amax, dt, lim.alpha))
                lo = max(lo, -braking_bound(-x[pos], -v, -lim.lo, amax, dt, lim.alpha))
                if hi < -amax:
                    hi = -amax
                if lo > amax:
                    lo = amax
                if lo > hi:  # no command keeps both: brake towards the nearer edge's inside
                    mid = 0.5 * (lo + hi)
                    lo = mid
                    hi = mid
        v = u[i]
        if v < lo:
            v = lo
        if v > hi:
            v = hi
        out[i] = v


@njit(cache=True, inline="always")
def safe_command(x, u, limits, task, has_sets, dt, out):
    """The command that is applied: u within the limits, then (has_sets: the task declares keep-outs or
    a learned avoid set, see ergimit.control.cbf) projected onto their barrier conditions."""
    limit_command(x, u, limits, dt, out)
    if not has_sets:
        return
    m = u.shape[0]
    lo = np.empty(m)
    hi = np.empty(m)
    limit_command(x, np.full(m, -np.inf), limits, dt, lo)
    limit_command(x, np.full(m, np.inf), limits, dt, hi)
    for _ in range(cbf.PASSES):
        cbf.project_keep_outs(x, out, task.keep_outs, dt, lo, hi)
        if task.avoid.shape[0] > 0:
            cbf.project_learned(x, out, task, dt, lo, hi)


@njit(cache=True)
def has_safety_sets(task):
    """Whether the task declares keep-outs or a learned avoid set (then every command is projected)."""
    return task.keep_outs.shape[0] > 0 or task.avoid.shape[0] > 0


# ---------------------------------------------------------------------------------------------
# Walls: the one soft barrier of the cost, its value, gradient and curvature.
# ---------------------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def wall_excess(s, lo, hi):
    """How far s lies beyond [lo, hi], signed (s - hi above, s - lo below); 0 inside."""
    if s > hi:
        return s - hi
    if s < lo:
        return s - lo
    return 0.0


@njit(cache=True, inline="always")
def add_walls_cost(c, x, state, lo, hi, weight):
    """c + weight * excess^2 of each wall, added in order."""
    for b in range(state.shape[0]):
        e = wall_excess(x[state[b]], lo[b], hi[b])
        if e != 0.0:
            c += weight[b] * e ** 2
    return c


@njit(cache=True, inline="always")
def add_walls_gradient(x, state, lo, hi, weight, scale, lx, lxx, hessian):
    """lx += scale * d(walls)/dx; with `hessian`, lxx += its (diagonal) curvature, scale * 2 weight."""
    for b in range(state.shape[0]):
        e = wall_excess(x[state[b]], lo[b], hi[b])
        if e != 0.0:
            i = state[b]
            lx[i] += scale * 2.0 * weight[b] * e
            if hessian:
                lxx[i, i] += scale * 2.0 * weight[b]


@njit(cache=True, inline="always")
def running_cost(x, u, R, state, lo, hi, weight):
    """u'Ru/2 (R diagonal) plus the walls at x."""
    c = 0.0
    for i in range(u.shape[0]):
        c += 0.5 * R[i] * u[i] * u[i]
    return add_walls_cost(c, x, state, lo, hi, weight)


# ---------------------------------------------------------------------------------------------
# The trajectory's memory: c_k of the run so far.
# ---------------------------------------------------------------------------------------------


@njit(cache=True)
def update_memory(x, task, c_past, t_past, dt):
    """c_past <- (c_past t + F_k(x) dt) / (t + dt): the trajectory so far, one more sample."""
    inv_hd = task.inv_hd
    n, K1 = inv_hd.shape
    M = c_past.shape[0]
    if task.kind == kernel_metric.KERNEL:
        psi = np.empty(M)
        J1 = kernel_metric.table_size(task.freq)
        kernel_metric.features(x, task.feat_idx, task.lo, task.L, task.periodic, task.dw, task.freq, task.kscale,
                               np.empty((n, J1)), np.empty((n, J1)), psi)
        for r in range(M):
            c_past[r] = (c_past[r] * t_past + dt * psi[r]) / (t_past + dt)
        return
    cos_t = np.empty((n, K1))
    dsin_t = np.empty((n, K1))
    work = np.empty(M)
    z = np.empty(n)
    dz = np.empty(n)
    basis.tables(x, task.feat_idx, task.lo, task.L, task.periodic, inv_hd, z, dz, cos_t, dsin_t)
    for r in range(M):
        c_past[r] *= t_past
    basis.accumulate_F(cos_t, dt, work, c_past)
    for r in range(M):
        c_past[r] /= t_past + dt


@njit(cache=True, inline="always")
def ergodic_metric(c, phi, Lam):
    """sum_k Lambda_k (c_k - phi_k)^2."""
    eps = 0.0
    for r in range(Lam.shape[0]):
        d = c[r] - phi[r]
        eps += Lam[r] * d * d
    return eps


# ---------------------------------------------------------------------------------------------
# Small dense products, each entry summed in index order from a given start (the Riccati sweep's and
# the adjoint's; BLAS would pick a CPU-specific order, see fpmath).
# ---------------------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def mat_mul(A, B, out):
    """out = A B."""
    for i in range(A.shape[0]):
        for c in range(B.shape[1]):
            acc = 0.0
            for r in range(A.shape[1]):
                acc += A[i, r] * B[r, c]
            out[i, c] = acc


@njit(cache=True, inline="always")
def mat_tmul_add(A, B, C, sign, out):
    """out = C + sign A^T B (sign +1 or -1; out may be C)."""
    for i in range(A.shape[1]):
        for c in range(B.shape[1]):
            acc = C[i, c]
            for r in range(A.shape[0]):
                acc += sign * (A[r, i] * B[r, c])
            out[i, c] = acc


@njit(cache=True, inline="always")
def vec_tmul_add(A, v, c, sign, out):
    """out = c + sign A^T v (vectors; out may be c)."""
    for i in range(A.shape[1]):
        acc = c[i]
        for r in range(A.shape[0]):
            acc += sign * (A[r, i] * v[r])
        out[i] = acc
