"""Compiled kernel representation at one state: the lattice random Fourier features psi_r(x), their
weighted sum, gradient and curvature (see ergimit.kernel_ergodic for the construction).

With omega_r = j_r * dw (integer lattice j), exp(i omega_r . s) = prod_i exp(i j_{r,i} dw_i s_i); the tables
exp(i j dw_i s_i), j = 0..j_max, come from one sincos per feature by the angle-sum recurrence, so the 2m
features cost n complex products each: linear in the feature dimension n. Features are interleaved
(s cos theta_r, s sin theta_r); the derivatives follow from d psi_{2r} / dx_i = -omega_{r,i} psi_{2r+1},
d psi_{2r+1} / dx_i = omega_{r,i} psi_{2r}. No feature is clipped to the box (the Gaussian kernel is defined
everywhere; a non-periodic feature's period is four boxes).

The metric eps = q Lambda sum_r (c_r - phi_r)^2 with c = (t_p c_p + sum_j dt psi(x_j)) / T (Lambda the same for
every feature) has, at x_j, the gradient dt sum_r w_r grad psi_r, w = 2q Lambda (c - phi) / T, and the Hessian
dt sum_r w_r Hess psi_r + (2q Lambda dt^2 / T^2) J^T J, J = d psi / dx: the Gauss-Newton term is positive semidefinite and constant here
(J^T J = s^2 sum_r omega_r omega_r^T, as cos^2 + sin^2 = 1); `grad_hess` adds the positive semidefinite part
of the first term and the Gauss-Newton term to the iLQR step's state weight.
"""

import numpy as np
from numba import njit

from .. import fpmath as fp
from .ilqr import _add_psd_part

SPECTRAL, KERNEL = 0, 1


@njit(cache=True)
def table_size(freq):
    """2 j_max + 1 over the lattice indices freq (m, n): the tables hold j = -j_max..j_max."""
    jm = 0
    for r in range(freq.shape[0]):
        for i in range(freq.shape[1]):
            a = abs(freq[r, i])
            if a > jm:
                jm = a
    return 2 * jm + 1


@njit(cache=True, inline="always")
def features(x, feat_idx, lo, L, periodic, dw, freq, scale, tre, tim, out):
    """out (2m) = psi(x): the tables tre, tim (n, 2 j_max + 1) of exp(i j dw_i s_i) are filled on the way.

    The tables are built by four interleaved angle-sum chains (j -> j + 4), whose products do not wait on
    each other, and hold negative j as conjugates, so that the features' loop has no branch. Row i is filled
    only for |j| <= max_r |freq[r, i]| (the entries the features read; a feature whose bandwidth is wide
    needs a short row even when another's is long): an entry depends on its chain alone, so its bits do not
    depend on how far the row goes."""
    n = feat_idx.shape[0]
    m = freq.shape[0]
    J0 = (tre.shape[1] - 1) // 2
    for i in range(n):
        Ji = 0
        for r in range(m):
            a = freq[r, i]
            if a < 0:
                a = -a
            if a > Ji:
                Ji = a
        s = x[feat_idx[i]] - lo[i]
        if periodic[i]:
            s = s % L[i]
        s1, c1 = fp.sincos(dw[i] * s)
        tre[i, J0] = 1.0
        tim[i, J0] = 0.0
        c, sn = 1.0, 0.0
        for j in range(1, min(4, Ji) + 1):
            c, sn = c * c1 - sn * s1, sn * c1 + c * s1
            tre[i, J0 + j] = c
            tim[i, J0 + j] = sn
            tre[i, J0 - j] = c
            tim[i, J0 - j] = -sn
        if Ji > 4:
            c4, s4 = c, sn
            for j in range(5, Ji + 1):
                a = tre[i, J0 + j - 4]
                b = tim[i, J0 + j - 4]
                re = a * c4 - b * s4
                im = b * c4 + a * s4
                tre[i, J0 + j] = re
                tim[i, J0 + j] = im
                tre[i, J0 - j] = re
                tim[i, J0 - j] = -im
    for r in range(m):
        re = 1.0
        im = 0.0
        for i in range(n):
            k = freq[r, i] + J0
            a = tre[i, k]
            b = tim[i, k]
            re, im = re * a - im * b, re * b + im * a
        out[2 * r] = scale * re
        out[2 * r + 1] = scale * im


@njit(cache=True, inline="always")
def gradient(w, psi, omega, grad):
    """grad_i = sum_r w_r d psi_r / dx_i at the state psi was evaluated at; returns sum_r w_r psi_r."""
    n = grad.shape[0]
    for i in range(n):
        grad[i] = 0.0
    v = 0.0
    for r in range(omega.shape[0]):
        a = w[2 * r]
        b = w[2 * r + 1]
        pc = psi[2 * r]
        ps = psi[2 * r + 1]
        v += a * pc + b * ps
        t = b * pc - a * ps
        for i in range(n):
            grad[i] += t * omega[r, i]
    return v


@njit(cache=True, inline="always")
def value(w, psi):
    """sum_r w_r psi_r."""
    v = 0.0
    for r in range(psi.shape[0]):
        v += w[r] * psi[r]
    return v


@njit(cache=True)
def hessian(w, psi, omega, H):
    """H = sum_r w_r Hess psi_r = -sum_r omega_r omega_r^T (w_2r psi_2r + w_2r+1 psi_2r+1)."""
    n = H.shape[0]
    for i in range(n):
        for j in range(n):
            H[i, j] = 0.0
    for r in range(omega.shape[0]):
        t = -(w[2 * r] * psi[2 * r] + w[2 * r + 1] * psi[2 * r + 1])
        for i in range(n):
            ti = t * omega[r, i]
            for j in range(i, n):
                H[i, j] += ti * omega[r, j]
    for i in range(n):
        for j in range(i):
            H[i, j] = H[j, i]


@njit(cache=True)
def gauss_newton(omega, scale, coef, feat_idx, lxx):
    """lxx[features] += coef * J^T J = coef * s^2 sum_r omega_r omega_r^T (the same at every state)."""
    n = feat_idx.shape[0]
    s2 = coef * scale * scale
    for i in range(n):
        for j in range(i, n):
            acc = 0.0
            for r in range(omega.shape[0]):
                acc += omega[r, i] * omega[r, j]
            lxx[feat_idx[i], feat_idx[j]] += s2 * acc
            if j != i:
                lxx[feat_idx[j], feat_idx[i]] += s2 * acc


@njit(cache=True, inline="always")
def grad_hess(x, feat_idx, lo, L, periodic, dw, freq, omega, scale, w, dt, gn, lx, lxx, tre, tim, psi, g, H, V):
    """The iLQR step's ergodic terms at x: lx += dt sum_r w_r grad psi_r; lxx += the positive semidefinite part
    of dt sum_r w_r Hess psi_r plus gn * J^T J (gn = 2q Lambda dt^2 / T^2, the Gauss-Newton term).

    One pass over the frequencies accumulates the gradient, the Hessian and J^T J (in V) together, each sum in
    the order `gradient`, `hessian` and `gauss_newton` take it, so the three are their bits. The Gauss-Newton
    term is added to lxx before the positive semidefinite part (V is the eigen-solver's scratch): the iLQR
    step passes lxx zeroed, where the two orders give the same bits."""
    n = feat_idx.shape[0]
    features(x, feat_idx, lo, L, periodic, dw, freq, scale, tre, tim, psi)
    with_gn = gn != 0.0
    for i in range(n):
        g[i] = 0.0
        for j in range(n):
            H[i, j] = 0.0
            V[i, j] = 0.0
    for r in range(omega.shape[0]):
        a = w[2 * r]
        b = w[2 * r + 1]
        pc = psi[2 * r]
        ps = psi[2 * r + 1]
        tg = b * pc - a * ps
        th = -(a * pc + b * ps)
        for i in range(n):
            oi = omega[r, i]
            g[i] += tg * oi
            ti = th * oi
            if with_gn:
                for j in range(i, n):
                    oj = omega[r, j]
                    H[i, j] += ti * oj
                    V[i, j] += oi * oj
            else:
                for j in range(i, n):
                    H[i, j] += ti * omega[r, j]
    for i in range(n):
        for j in range(i):
            H[i, j] = H[j, i]
    for i in range(n):
        lx[feat_idx[i]] += dt * g[i]
        for j in range(n):
            H[i, j] *= dt
    if with_gn:
        s2 = gn * scale * scale
        for i in range(n):
            for j in range(i, n):
                lxx[feat_idx[i], feat_idx[j]] += s2 * V[i, j]
                if j != i:
                    lxx[feat_idx[j], feat_idx[i]] += s2 * V[i, j]
    _add_psd_part(H, feat_idx, lxx, V)


@njit(cache=True)
def learned_value(x, task, coef, grad):
    """sum_r coef_r psi_r(x) and its gradient in each feature (the learned safety set, kernel tasks)."""
    n = task.feat_idx.shape[0]
    J1 = table_size(task.freq)
    tre = np.empty((n, J1))
    tim = np.empty((n, J1))
    psi = np.empty(2 * task.freq.shape[0])
    features(x, task.feat_idx, task.lo, task.L, task.periodic, task.dw, task.freq, task.kscale, tre, tim, psi)
    return gradient(coef, psi, task.omega, grad)
