"""Ergodic iLQR refinement of the SAC plan: one Newton-like pass over the whole horizon each cycle.

SAC inserts one saturated action per cycle into a nominal plan that is otherwise zero, so a balance is
a train of one-step bangs and a manoeuvre that first costs (tilt the pole to bring the cart back from
the end of the track) is never found. Here, after SAC's cycle, the plan is refined by one iterative-LQR
step on the same cost J = q epsilon + sum dt (u'Ru/2 + barrier): the ergodic term is linearised about
the rollout (gradient dt sum_k w_k grad F_k, w_k = 2q Lambda_k (c_k - phi_k)/(t_i + T), as in the
adjoint) with the positive part of its own curvature dt sum_k w_k Hess F_k as the state weight, the
dynamics by their discrete Jacobians; the Riccati sweep gives feed-forward steps and feedback gains,
and a backtracking forward pass with that feedback keeps the refined plan only if the cost falls.
"""

import numpy as np
from numba import njit

from . import basis
from .kernels import (_dfdx, _h, _rk4, _safe, feedback_rollout_cost, has_safety_sets, rollout_cost, sac_plan,
                      update_memory)


@njit(cache=True, inline="always")
def _ergodic_grad_hess(x, feat_idx, lo, L, periodic, inv_hd, w, dt, lx, lxx, z, dz, cos_t, dsin_t, d2_t, work, g, H,
                       V):
    """Add dt * sum_k w_k grad F_k(x) to lx and the positive semidefinite part of dt * sum_k w_k Hess F_k to lxx."""
    n = feat_idx.shape[0]
    basis.tables(x, feat_idx, lo, L, periodic, inv_hd, z, dz, cos_t, dsin_t)
    basis.second_derivative_table(cos_t, dz, d2_t)
    basis.gradient_and_hessian(w, cos_t, dsin_t, d2_t, work, g, H)
    for i in range(n):
        lx[feat_idx[i]] += dt * g[i]
        for j in range(n):
            H[i, j] *= dt
    _add_psd_part(H, feat_idx, lxx, V)


@njit(cache=True, inline="always")
def _add_psd_part_2(H, feat_idx, lxx):
    """The 2 x 2 case of _add_psd_part in closed form: l1 >= l2 the eigenvalues, v the unit eigenvector of l1."""
    a = H[0, 0]
    b = H[0, 1]
    c = H[1, 1]
    mean = 0.5 * (a + c)
    r = np.sqrt(0.25 * (a - c) * (a - c) + b * b)
    l1 = mean + r
    l2 = mean - r
    i0 = feat_idx[0]
    i1 = feat_idx[1]
    if l2 >= 0.0:
        p00, p01, p11 = a, b, c
    elif l1 <= 0.0:
        return
    else:
        # (b, l1 - a) and (l1 - c, b) both span the eigenvector of l1; take the better conditioned one
        v0, v1 = b, l1 - a
        if (l1 - c) * (l1 - c) > v1 * v1:
            v0, v1 = l1 - c, b
        nrm = v0 * v0 + v1 * v1
        if nrm == 0.0:  # H = l1 I
            p00, p01, p11 = l1, 0.0, l1
        else:
            p00 = l1 * v0 * v0 / nrm
            p01 = l1 * v0 * v1 / nrm
            p11 = l1 * v1 * v1 / nrm
    lxx[i0, i0] += p00
    lxx[i0, i1] += p01
    lxx[i1, i0] += p01
    lxx[i1, i1] += p11


@njit(cache=True, inline="always")
def _add_psd_part(H, feat_idx, lxx, V):
    """lxx[features] += the positive semidefinite part of the symmetric H (H and the scratch V are overwritten)."""
    n = H.shape[0]
    if n == 2:
        _add_psd_part_2(H, feat_idx, lxx)
        return
    # positive semidefinite part: eigen-decompose (Jacobi sweeps; n is the small feature dimension)
    for i in range(n):
        for j in range(n):
            V[i, j] = 1.0 if i == j else 0.0
    for _ in range(8):
        off = 0.0
        for p_ in range(n):
            for q_ in range(p_ + 1, n):
                off += H[p_, q_] * H[p_, q_]
        if off < 1e-30:
            break
        for p_ in range(n):
            for q_ in range(p_ + 1, n):
                if abs(H[p_, q_]) < 1e-300:
                    continue
                # the rotation with tan(2 theta) = 2 H_pq / (H_qq - H_pp), |theta| <= pi/4, from square roots alone
                tau = (H[q_, q_] - H[p_, p_]) / (2.0 * H[p_, q_])
                t = 1.0 / (abs(tau) + np.sqrt(1.0 + tau * tau))
                if tau < 0.0:
                    t = -t
                c = 1.0 / np.sqrt(1.0 + t * t)
                s = t * c
                for r in range(n):
                    hp = H[r, p_]
                    hq = H[r, q_]
                    H[r, p_] = c * hp - s * hq
                    H[r, q_] = s * hp + c * hq
                for r in range(n):
                    hp = H[p_, r]
                    hq = H[q_, r]
                    H[p_, r] = c * hp - s * hq
                    H[q_, r] = s * hp + c * hq
                for r in range(n):
                    vp = V[r, p_]
                    vq = V[r, q_]
                    V[r, p_] = c * vp - s * vq
                    V[r, q_] = s * vp + c * vq
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for e in range(n):
                if H[e, e] > 0.0:
                    acc += V[i, e] * H[e, e] * V[j, e]
            lxx[feat_idx[i], feat_idx[j]] += acc


@njit(cache=True, inline="always")
def _discrete_jacobians(sys_id, x, u, p, dt, A, B, fx, hm):
    """x_{j+1} ~ A dx + B du for one step dt: second-order expansion I + dt fx + dt^2 fx^2 / 2, (dt + dt^2 fx / 2) h."""
    ns = x.shape[0]
    m = u.shape[0]
    _dfdx(sys_id, x, u, p, fx)
    _h(sys_id, x, p, hm)
    for i in range(ns):
        for j in range(ns):
            acc = 0.0
            for r in range(ns):
                acc += fx[i, r] * fx[r, j]
            A[i, j] = (1.0 if i == j else 0.0) + dt * fx[i, j] + 0.5 * dt * dt * acc
        for j in range(m):
            acc = 0.0
            for r in range(ns):
                acc += fx[i, r] * hm[r, j]
            B[i, j] = dt * hm[i, j] + 0.5 * dt * dt * acc


@njit(cache=True, inline="always")
def _solve_spd(M, b, out, Lc, y):
    """out = M^-1 b for a small symmetric positive definite M (Cholesky into the scratch Lc; y: scratch of
    length m); b may have several columns."""
    m = M.shape[0]
    for i in range(m):
        for j in range(i + 1):
            acc = M[i, j]
            for r in range(j):
                acc -= Lc[i, r] * Lc[j, r]
            if i == j:
                Lc[i, i] = np.sqrt(max(acc, 1e-300))
            else:
                Lc[i, j] = acc / Lc[j, j]
    for c in range(b.shape[1]):
        for i in range(m):
            acc = b[i, c]
            for r in range(i):
                acc -= Lc[i, r] * y[r]
            y[i] = acc / Lc[i, i]
        for i in range(m - 1, -1, -1):
            acc = y[i]
            for r in range(i + 1, m):
                acc -= Lc[r, i] * out[r, c]
            out[i, c] = acc / Lc[i, i]


@njit(cache=True)
def ilqr_refine(sys_id, p, x0, U, dt, lim, spec, c_past, t_past, q, R, barrier, mu, alphas, X, Uact, ckp, Jp,
                J0, have_rollout):
    """One ergodic iLQR step on the plan U (in place; U becomes the limited, refined commands).

    X, Uact, ckp, Jp: buffers shaped as rollout_cost's; with have_rollout they already hold the rollout of
    U from x0 and J0 its cost (as sac_plan leaves them), else the plan is rolled out first.
    Returns (J before, J after, accepted).
    """
    N, m = U.shape
    ns = x0.shape[0]
    feat_idx = spec[0]
    n, K1 = spec[4].shape
    Lam = spec[5]
    phi = spec[6]
    M = Lam.shape[0]
    if not have_rollout:
        X[0, :] = x0
        ckp[0, :] = 0.0
        Jp[0] = 0.0
        J0 = rollout_cost(sys_id, p, U, dt, lim, spec, c_past, t_past, q, R, barrier, 0, X, Uact, ckp, Jp)
    total = t_past + N * dt
    w = np.empty(M)
    for r in range(M):
        w[r] = 2.0 * q * Lam[r] * ((t_past * c_past[r] + ckp[N, r]) / total - phi[r]) / total
    bar_idx, bar_lo, bar_hi, bar_w = barrier
    cos_t = np.empty((n, K1))
    dsin_t = np.empty((n, K1))
    d2_t = np.empty((n, K1))
    work = np.empty(M)
    z = np.empty(n)
    dz = np.empty(n)
    g = np.empty(n)
    H = np.empty((n, n))
    V = np.empty((n, n))
    Lc = np.zeros((m, m))
    ysc = np.empty(m)
    lo, L, periodic, inv_hd = spec[1], spec[2], spec[3], spec[4]
    Vx = np.zeros(ns)
    Vxx = np.zeros((ns, ns))
    _ergodic_grad_hess(X[N], feat_idx, lo, L, periodic, inv_hd, w, dt, Vx, Vxx, z, dz, cos_t, dsin_t, d2_t, work, g, H, V)
    A = np.empty((ns, ns))
    B = np.empty((ns, m))
    fx = np.empty((ns, ns))
    hm = np.empty((ns, m))
    lx = np.empty(ns)
    lxx = np.empty((ns, ns))
    Qx = np.empty(ns)
    Qu = np.empty((m, 1))
    Qxx = np.empty((ns, ns))
    Quu = np.empty((m, m))
    Qux = np.empty((m, ns))
    VA = np.empty((ns, ns))
    VB = np.empty((ns, m))
    kj = np.empty((m, 1))
    Kj = np.empty((m, ns))
    kff = np.empty((N, m))
    Kfb = np.empty((N, m, ns))
    for j in range(N - 1, -1, -1):
        x = X[j]
        for i in range(ns):
            lx[i] = 0.0
            for r in range(ns):
                lxx[i, r] = 0.0
        if j > 0:
            _ergodic_grad_hess(x, feat_idx, lo, L, periodic, inv_hd, w, dt, lx, lxx, z, dz, cos_t, dsin_t, d2_t, work, g, H, V)
        for b in range(bar_idx.shape[0]):
            s = x[bar_idx[b]]
            ib = bar_idx[b]
            if s > bar_hi[b]:
                lx[ib] += dt * 2.0 * bar_w[b] * (s - bar_hi[b])
                lxx[ib, ib] += dt * 2.0 * bar_w[b]
            elif s < bar_lo[b]:
                lx[ib] -= dt * 2.0 * bar_w[b] * (bar_lo[b] - s)
                lxx[ib, ib] += dt * 2.0 * bar_w[b]
        _discrete_jacobians(sys_id, x, Uact[j], p, dt, A, B, fx, hm)
        for i in range(ns):
            for c in range(ns):
                acc = 0.0
                for r in range(ns):
                    acc += Vxx[i, r] * A[r, c]
                VA[i, c] = acc
            for c in range(m):
                acc = 0.0
                for r in range(ns):
                    acc += Vxx[i, r] * B[r, c]
                VB[i, c] = acc
        for i in range(ns):
            acc = lx[i]
            for r in range(ns):
                acc += A[r, i] * Vx[r]
            Qx[i] = acc
            for c in range(ns):
                acc = lxx[i, c]
                for r in range(ns):
                    acc += A[r, i] * VA[r, c]
                Qxx[i, c] = acc
        for i in range(m):
            acc = dt * R[i] * Uact[j, i]
            for r in range(ns):
                acc += B[r, i] * Vx[r]
            Qu[i, 0] = acc
            for c in range(m):
                acc = (dt * R[i] + mu) if i == c else 0.0
                for r in range(ns):
                    acc += B[r, i] * VB[r, c]
                Quu[i, c] = acc
            for c in range(ns):
                acc = 0.0
                for r in range(ns):
                    acc += B[r, i] * VA[r, c]
                Qux[i, c] = acc
        _solve_spd(Quu, Qu, kj, Lc, ysc)
        _solve_spd(Quu, Qux, Kj, Lc, ysc)
        for i in range(m):
            kff[j, i] = -kj[i, 0]
            for c in range(ns):
                Kfb[j, i, c] = -Kj[i, c]
        # V_x = Q_x - Qux' k ;  V_xx = Q_xx - Qux' Quu^-1 Qux   (with k = Quu^-1 Qu, K = Quu^-1 Qux)
        for i in range(ns):
            acc = Qx[i]
            for r in range(m):
                acc -= Qux[r, i] * kj[r, 0]
            Vx[i] = acc
            for c in range(ns):
                acc = Qxx[i, c]
                for r in range(m):
                    acc -= Qux[r, i] * Kj[r, c]
                Vxx[i, c] = acc
        for i in range(ns):
            for c in range(i + 1, ns):
                s = 0.5 * (Vxx[i, c] + Vxx[c, i])
                Vxx[i, c] = s
                Vxx[c, i] = s
    Xn = np.empty((N + 1, ns))
    Un = np.empty((N, m))
    ckn = np.empty((N + 1, M))
    Jn = np.empty(N + 1)
    Xn[0, :] = x0
    ckn[0, :] = 0.0
    Jn[0] = 0.0
    for a in range(alphas.shape[0]):
        J = feedback_rollout_cost(sys_id, p, Uact, dt, lim, spec, c_past, t_past, q, R, barrier, 0, Xn, Un, ckn, Jn,
                                  X, kff, Kfb, alphas[a])
        if J < J0:
            U[:, :] = Un
            return J0, J, True
    U[:, :] = Uact
    return J0, J0, False


@njit(cache=True)
def run_closed_loop(sys_id, p, x0, n_steps, dt, substeps, U0, lim, spec, q, R, barrier, gamma, beta, lam0, omega,
                    max_backtracks, sac_every, mu, alphas, memory, q_per_horizon, X_out, U_out, eps_out):
    """Receding-horizon ergodic control: SAC's cycle every `sac_every` control steps (0: never), then one iLQR step.

    Memory and q per horizon as in kernels.run_closed_loop; the command is held over `substeps` plant
    RK4 steps of dt/substeps (one output row each). Returns (accepted SAC actions, accepted iLQR steps).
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
    n_sac = 0
    n_ilqr = 0
    T = N * dt
    X_out[0, :] = x0
    for step in range(n_steps):
        x = X_out[step * substeps]
        tp = t_past if memory else 0.0
        scale = (tp + T) / T if q_per_horizon else 1.0
        have = sac_every > 0 and step % sac_every == 0
        J = 0.0
        if have:
            _, J, ok = sac_plan(sys_id, p, x, U, dt, lim, spec, c_past, tp, q * scale, R, barrier, gamma, beta,
                                lam0, omega, max_backtracks, Xh, Uh, ckh, Jh)
            if ok:
                n_sac += 1
        _, _, ok = ilqr_refine(sys_id, p, x, U, dt, lim, spec, c_past, tp, q * scale, R, barrier, mu, alphas, Xh, Uh,
                               ckh, Jh, J, have)
        if ok:
            n_ilqr += 1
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
    return n_sac, n_ilqr
