"""Ergodic iLQR refinement of the SAC plan: one Newton-like pass over the whole horizon each cycle.

SAC inserts one saturated action per cycle into a nominal plan that is otherwise zero, so a balance is
a train of one-step bangs and a manoeuvre that first costs (tilt the pole to bring the cart back from
the end of the track) is never found. Here, after SAC's cycle, the plan is refined by one iterative-LQR
step on the same cost J = q epsilon + sum dt (u'Ru/2 + barrier): the ergodic term is linearised about
the rollout (gradient dt sum_k w_k grad F_k, w_k = 2q Lambda_k (c_k - phi_k)/(t_i + T), as in the
adjoint) with the positive part of its own curvature dt sum_k w_k Hess F_k as the state weight, the
dynamics by their discrete Jacobians; the Riccati sweep gives feed-forward steps and feedback gains,
and a backtracking forward pass with that feedback keeps the refined plan only if the cost falls.

This module holds the step's system-independent pieces (the ergodic gradient and curvature, their positive
semidefinite part, the small Cholesky solve); the step itself, which calls the system's Jacobians, is
`ergimit.control.loop.ilqr_refine`, compiled once per system.
"""

import numpy as np
from numba import njit

from . import basis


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
