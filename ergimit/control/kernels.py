"""Compiled inner loops of ergodic SAC: basis evaluation, rollout, adjoint, action search.

Everything here works on plain arrays so that numba can compile it; `ergimit.control.sac` wraps it
in a numpy interface. Systems are selected by an integer id (see SYSTEM_IDS) so that one cached
kernel serves them all.
"""

import numpy as np
from numba import njit

from .. import fpmath as fp
from . import basis, cbf
from ..systems import (braking_bound, cartpole_dfdx, cartpole_f, cartpole_h, double_integrator_dfdx,
                       double_integrator_f, double_integrator_h)

SYSTEM_IDS = {"cartpole": 0, "double_integrator": 1}


@njit(cache=True, inline="always")
def _f(sys_id, x, u, p, out):
    if sys_id == 0:
        cartpole_f(x, u, p, out)
    else:
        double_integrator_f(x, u, p, out)


@njit(cache=True, inline="always")
def _dfdx(sys_id, x, u, p, out):
    if sys_id == 0:
        cartpole_dfdx(x, u, p, out)
    else:
        double_integrator_dfdx(x, u, p, out)


@njit(cache=True, inline="always")
def _h(sys_id, x, p, out):
    if sys_id == 0:
        cartpole_h(x, p, out)
    else:
        double_integrator_h(x, p, out)


@njit(cache=True, inline="always")
def _rk4(sys_id, x, u, p, dt, out, k1, k2, k3, k4, tmp):
    n = x.shape[0]
    _f(sys_id, x, u, p, k1)
    for i in range(n):
        tmp[i] = x[i] + 0.5 * dt * k1[i]
    _f(sys_id, tmp, u, p, k2)
    for i in range(n):
        tmp[i] = x[i] + 0.5 * dt * k2[i]
    _f(sys_id, tmp, u, p, k3)
    for i in range(n):
        tmp[i] = x[i] + dt * k3[i]
    _f(sys_id, tmp, u, p, k4)
    for i in range(n):
        out[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


# ---------------------------------------------------------------------------------------------
# Command limits: acceleration, speed after one step, and braking room on a finite track/box.
# ---------------------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def _limit(x, u, lim, dt, out):
    """Clip the command u into the limits at state x; lim rows: [pos_idx, vel_idx, lo, hi, vmax, amax, alpha].

    The position limits are discrete-time barrier functions with braking room (systems.braking_bound).
    """
    for i in range(u.shape[0]):
        pos = int(lim[i, 0])
        vel = int(lim[i, 1])
        amax = lim[i, 5]
        lo = -amax
        hi = amax
        if vel >= 0:
            v = x[vel]
            lo = max(lo, (-lim[i, 4] - v) / dt)
            hi = min(hi, (lim[i, 4] - v) / dt)
            if pos >= 0:
                hi = min(hi, braking_bound(x[pos], v, lim[i, 3], amax, dt, lim[i, 6]))
                lo = max(lo, -braking_bound(-x[pos], -v, -lim[i, 2], amax, dt, lim[i, 6]))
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
def _safe(x, u, lim, spec, has_sets, dt, out):
    """The command that is applied: u within the limits, then (has_sets: the spec declares keep-outs or
    learned avoid sets, spec[8:11], see ergimit.control.cbf) projected onto their barrier conditions."""
    _limit(x, u, lim, dt, out)
    if not has_sets:
        return
    m = u.shape[0]
    lo = np.empty(m)
    hi = np.empty(m)
    _limit(x, np.full(m, -np.inf), lim, dt, lo)
    _limit(x, np.full(m, np.inf), lim, dt, hi)
    for _ in range(cbf.PASSES):
        cbf.project_keep_outs(x, out, spec[8], dt, lo, hi)
        if spec[9].shape[0] > 0:
            cbf.project_learned(x, out, spec, dt, lo, hi)


@njit(cache=True)
def has_safety_sets(spec):
    """Whether the spec declares keep-outs or learned avoid sets (then every command is projected)."""
    return spec[8].shape[0] > 0 or spec[9].shape[0] > 0


# ---------------------------------------------------------------------------------------------
# Rollout cost and adjoint over the horizon.
# ---------------------------------------------------------------------------------------------


@njit(cache=True, inline="always")
def _running_cost(x, u, R, bar_idx, bar_lo, bar_hi, bar_w):
    c = 0.0
    for i in range(u.shape[0]):
        c += 0.5 * R[i] * u[i] * u[i]
    for b in range(bar_idx.shape[0]):
        s = x[bar_idx[b]]
        if s > bar_hi[b]:
            c += bar_w[b] * (s - bar_hi[b]) ** 2
        elif s < bar_lo[b]:
            c += bar_w[b] * (bar_lo[b] - s) ** 2
    return c


@njit(cache=True)
def rollout_cost(sys_id, p, U, dt, lim, spec, c_past, t_past, q, R, barrier, start, X, Uact,
                 ck_prefix, J_prefix):
    """Simulate the horizon from X[start] under the (limited) plan U; return J = q eps + int (u'Ru/2 + barrier).

    Rows before `start` of X, ck_prefix (running sums of F_k dt) and J_prefix are taken as given, so a
    line-search trial re-simulates only from where its action begins.
    """
    m = U.shape[1]
    return feedback_rollout_cost(sys_id, p, U, dt, lim, spec, c_past, t_past, q, R, barrier, start, X, Uact,
                                 ck_prefix, J_prefix, X, np.zeros((0, m)), np.zeros((0, m, X.shape[1])), 0.0)


@njit(cache=True)
def feedback_rollout_cost(sys_id, p, U, dt, lim, spec, c_past, t_past, q, R, barrier, start, X, Uact,
                          ck_prefix, J_prefix, Xref, kff, Kfb, alpha):
    """rollout_cost under the commands u_j = U_j + alpha kff_j + Kfb_j (x_j - Xref_j) (iLQR's forward pass);
    with no gains (kff, Kfb of length 0) the commands are U_j, as rollout_cost gives them."""
    N, m = U.shape
    ns = X.shape[1]
    feedback = Kfb.shape[0] > 0
    feat_idx, lo, L, periodic, inv_hd, Lam, phi, eta = spec[0], spec[1], spec[2], spec[3], spec[4], spec[5], spec[6], spec[7]
    has_sets = has_safety_sets(spec)
    n, K1 = inv_hd.shape
    M = Lam.shape[0]
    cos_t = np.empty((n, K1))
    work = np.empty(M)
    k1 = np.empty(ns)
    k2 = np.empty(ns)
    k3 = np.empty(ns)
    k4 = np.empty(ns)
    tmp = np.empty(ns)
    ua = np.empty(m)
    uc = np.empty(m)
    bar_idx, bar_lo, bar_hi, bar_w = barrier
    wd = 2.0 * q * eta / (t_past + N * dt)  # running density term, see adjoint
    for j in range(start, N):
        if feedback:
            for i in range(m):
                acc = U[j, i] + alpha * kff[j, i]
                for r in range(ns):
                    acc += Kfb[j, i, r] * (X[j, r] - Xref[j, r])
                uc[i] = acc
        else:
            for i in range(m):
                uc[i] = U[j, i]
        _safe(X[j], uc, lim, spec, has_sets, dt, ua)
        Uact[j, :] = ua
        J_prefix[j + 1] = J_prefix[j] + dt * _running_cost(X[j], ua, R, bar_idx, bar_lo, bar_hi, bar_w)
        _rk4(sys_id, X[j], ua, p, dt, X[j + 1], k1, k2, k3, k4, tmp)
        basis.cos_table(X[j + 1], feat_idx, lo, L, periodic, inv_hd, cos_t)
        for r in range(M):
            ck_prefix[j + 1, r] = ck_prefix[j, r]
        if wd != 0.0:
            basis.accumulate_F(cos_t, dt, work, ck_prefix[j + 1])
            dens = 0.0
            for r in range(M):
                dens += phi[r] * work[r]
            if dens < 0.0:
                J_prefix[j + 1] -= wd * dens
        else:
            basis.add_F(cos_t, dt, ck_prefix[j + 1])
    total = t_past + N * dt
    eps = 0.0
    for r in range(M):
        d = (t_past * c_past[r] + ck_prefix[N, r]) / total - phi[r]
        eps += Lam[r] * d * d
    return q * eps + J_prefix[N]


@njit(cache=True)
def adjoint(sys_id, p, X, Uact, dt, spec, ck, t_past, q, barrier, rho):
    """Backward Euler sweep of rho_dot = -dl/dx - (df/dx)^T rho, rho(T) = 0; ck is the full-window average.

    The ergodic part of dl/dx is (2q / (t_i + T)) sum_k Lambda_k (c_k - phi_k) grad F_k(x); the running
    density term (2q eta / (t_i + T)) max(-phi(x), 0) (spec[7] = eta) adds -(2q eta / (t_i + T)) phi_k to its
    weights where phi(x) < 0.
    """
    N = Uact.shape[0]
    ns = X.shape[1]
    feat_idx, lo, L, periodic, inv_hd, Lam, phi, eta = spec[0], spec[1], spec[2], spec[3], spec[4], spec[5], spec[6], spec[7]
    n, K1 = inv_hd.shape
    M = Lam.shape[0]
    bar_idx, bar_lo, bar_hi, bar_w = barrier
    w = np.empty(M)
    coef = 2.0 * q / (t_past + N * dt)
    for r in range(M):
        w[r] = coef * Lam[r] * (ck[r] - phi[r])
    wneg = np.empty(M)
    for r in range(M):
        wneg[r] = w[r] - coef * eta * phi[r]
    cos_t = np.empty((n, K1))
    dsin_t = np.empty((n, K1))
    work = np.empty(M)
    z = np.empty(n)
    dz = np.empty(n)
    g = np.empty(n)
    lx = np.empty(ns)
    A = np.empty((ns, ns))
    rho[N, :] = 0.0
    for j in range(N, 0, -1):
        x = X[j]
        for i in range(ns):
            lx[i] = 0.0
        basis.tables(x, feat_idx, lo, L, periodic, inv_hd, z, dz, cos_t, dsin_t)
        wx = w
        if eta != 0.0 and basis.value(phi, cos_t, dsin_t, work) < 0.0:
            wx = wneg
        basis.gradient(wx, cos_t, dsin_t, work, g)
        for i in range(n):
            lx[feat_idx[i]] += g[i]
        for b in range(bar_idx.shape[0]):
            s = x[bar_idx[b]]
            if s > bar_hi[b]:
                lx[bar_idx[b]] += 2.0 * bar_w[b] * (s - bar_hi[b])
            elif s < bar_lo[b]:
                lx[bar_idx[b]] -= 2.0 * bar_w[b] * (bar_lo[b] - s)
        _dfdx(sys_id, x, Uact[j - 1], p, A)
        for i in range(ns):
            acc = lx[i]
            for r in range(ns):
                acc += A[r, i] * rho[j, r]
            rho[j - 1, i] = rho[j, i] + dt * acc


@njit(cache=True)
def update_memory(x, spec, c_past, t_past, dt):
    """c_past <- (c_past t + F_k(x) dt) / (t + dt): the trajectory so far, one more sample."""
    inv_hd = spec[4]
    n, K1 = inv_hd.shape
    M = c_past.shape[0]
    cos_t = np.empty((n, K1))
    dsin_t = np.empty((n, K1))
    work = np.empty(M)
    z = np.empty(n)
    dz = np.empty(n)
    basis.tables(x, spec[0], spec[1], spec[2], spec[3], inv_hd, z, dz, cos_t, dsin_t)
    for r in range(M):
        c_past[r] *= t_past
    basis.accumulate_F(cos_t, dt, work, c_past)
    for r in range(M):
        c_past[r] /= t_past + dt


@njit(cache=True)
def sac_plan(sys_id, p, x0, U, dt, lim, spec, c_past, t_past, q, R, barrier, gamma, beta, lam0, omega,
             max_backtracks, X, Uact, ckp, Jp):
    """One SAC cycle: improve the nominal plan U in place by at most one action; returns (J1, J, accepted).

    X, Uact, ckp, Jp (shaped as rollout_cost's) are left holding the rollout of the returned plan, whose
    cost is J, so that a refinement step after it need not roll the plan out again.
    """
    N, m = U.shape
    ns = x0.shape[0]
    M = spec[5].shape[0]
    has_sets = has_safety_sets(spec)
    X[0, :] = x0
    ckp[0, :] = 0.0
    Jp[0] = 0.0
    J1 = rollout_cost(sys_id, p, U, dt, lim, spec, c_past, t_past, q, R, barrier, 0, X, Uact, ckp, Jp)
    ck = np.empty(M)
    total = t_past + N * dt
    for r in range(M):
        ck[r] = (t_past * c_past[r] + ckp[N, r]) / total
    rho = np.empty((N + 1, ns))
    adjoint(sys_id, p, X, Uact, dt, spec, ck, t_past, q, barrier, rho)
    alpha_d = gamma * J1
    hmat = np.empty((ns, m))
    b = np.empty(m)
    u2 = np.empty(m)
    best = np.inf
    best_j = -1
    best_u = np.zeros(m)
    for j in range(N):
        _h(sys_id, X[j], p, hmat)
        # b = h^T rho; u2* = (b b^T + R)^-1 (b b^T u1 + b alpha_d), by Sherman-Morrison with diagonal R.
        bRb = 0.0
        bu1 = 0.0
        for i in range(m):
            acc = 0.0
            for r in range(ns):
                acc += hmat[r, i] * rho[j, r]
            b[i] = acc
            bRb += acc * acc / R[i]
            bu1 += acc * Uact[j, i]
        s = bu1 + alpha_d
        for i in range(m):
            u2[i] = (b[i] / R[i]) * s / (1.0 + bRb)
        _safe(X[j], u2, lim, spec, has_sets, dt, u2)
        dJ = 0.0
        norm = 0.0
        for i in range(m):
            dJ += b[i] * (u2[i] - Uact[j, i])
            norm += u2[i] * u2[i]
        if dJ >= 0.0:
            continue
        crit = np.sqrt(norm) + dJ + fp.power(j * dt, beta)
        if crit < best:
            best = crit
            best_j = j
            best_u[:] = u2
    if best_j < 0:
        return J1, J1, False
    trial = np.empty((N, m))
    Xt = np.empty_like(X)
    Ut = np.empty_like(Uact)
    ckt = np.empty_like(ckp)
    Jt = np.empty_like(Jp)
    lam = lam0
    prev_a = -1
    prev_e = -1
    for _ in range(max_backtracks):
        half = int(0.5 * lam / dt + 0.5)
        a = max(0, best_j - half)
        e = min(N, best_j + half + 1)
        lam *= omega
        if a == prev_a and e == prev_e:
            continue  # the same window as the trial just rejected: the same rollout, the same cost
        prev_a = a
        prev_e = e
        trial[:, :] = U
        for j in range(a, e):
            trial[j, :] = best_u
        # the trial re-simulates from row a: rows up to a are the nominal rollout's
        Xt[: a + 1] = X[: a + 1]
        Ut[:a] = Uact[:a]
        ckt[: a + 1] = ckp[: a + 1]
        Jt[: a + 1] = Jp[: a + 1]
        J = rollout_cost(sys_id, p, trial, dt, lim, spec, c_past, t_past, q, R, barrier, a, Xt, Ut, ckt, Jt)
        if J < J1:
            U[:, :] = trial
            X[:, :] = Xt
            Uact[:, :] = Ut
            ckp[:, :] = ckt
            Jp[:] = Jt
            return J1, J, True
    return J1, J1, False


@njit(cache=True)
def run_closed_loop(sys_id, p, x0, n_steps, dt, substeps, replan_every, U0, lim, spec, q, R, barrier, gamma,
                    beta, lam0, omega, max_backtracks, memory, q_per_horizon, X_out, U_out, eps_out):
    """Receding-horizon ergodic SAC on the true plant for n_steps control steps of dt.

    Each command is held for `substeps` RK4 steps of dt/substeps on the plant, one output row each
    (X_out has n_steps*substeps + 1 rows); the controller predicts with one RK4 step per dt.
    """
    ns = x0.shape[0]
    N, m = U0.shape
    Lam = spec[5]
    phi = spec[6]
    M = Lam.shape[0]
    U = U0.copy()
    has_sets = has_safety_sets(spec)
    c_past = np.zeros(M)
    t_past = 0.0
    k1 = np.empty(ns)
    k2 = np.empty(ns)
    k3 = np.empty(ns)
    k4 = np.empty(ns)
    tmp = np.empty(ns)
    ua = np.empty(m)
    Xh = np.empty((N + 1, ns))
    Uh = np.empty((N, m))
    ckh = np.empty((N + 1, M))
    Jh = np.empty(N + 1)
    accepted = 0
    T = N * dt
    X_out[0, :] = x0
    for step in range(n_steps):
        x = X_out[step * substeps]
        if step % replan_every == 0:
            tp = t_past if memory else 0.0
            # q_per_horizon: q weighs epsilon per horizon's worth of trajectory, so the controller's
            # authority does not fade as the memory grows (the adjoint's factor becomes 2q/T).
            scale = (tp + T) / T if q_per_horizon else 1.0
            J1, J, ok = sac_plan(sys_id, p, x, U, dt, lim, spec, c_past, tp, q * scale, R, barrier, gamma, beta,
                                 lam0, omega, max_backtracks, Xh, Uh, ckh, Jh)
            if ok:
                accepted += 1
        _safe(x, U[0], lim, spec, has_sets, dt, ua)
        h = dt / substeps
        for sub in range(substeps):
            row = step * substeps + sub
            U_out[row, :] = ua
            _rk4(sys_id, X_out[row], ua, p, h, X_out[row + 1], k1, k2, k3, k4, tmp)
            update_memory(X_out[row + 1], spec, c_past, t_past, h)
            t_past += h
            eps = 0.0
            for r in range(M):
                d = c_past[r] - phi[r]
                eps += Lam[r] * d * d
            eps_out[row] = eps
        for j in range(N - 1):
            U[j, :] = U[j + 1, :]
        U[N - 1, :] = 0.0
    return accepted
