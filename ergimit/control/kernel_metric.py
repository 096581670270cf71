"""Compiled kernel representation at one state: the lattice random Fourier features psi_r(x), their
weighted sum, gradient and curvature (see ergimit.kernel_ergodic for the construction).

With omega_r = j_r * dw (integer lattice j), exp(i omega_r . s) = prod_i exp(i j_{r,i} dw_i s_i); the tables
exp(i j dw_i s_i), j = 0..j_max, come from one sincos per feature by the angle-sum recurrence, so the 2m
features cost n complex products each: linear in the feature dimension n. Features are interleaved
(s cos theta_r, s sin theta_r); the derivatives follow from d psi_{2r} / dx_i = -omega_{r,i} psi_{2r+1},
d psi_{2r+1} / dx_i = omega_{r,i} psi_{2r}. No feature is clipped to the box (the Gaussian kernel is defined
everywhere; a non-periodic feature's period is four boxes).

The metric eps = q sum_r (c_r - phi_r)^2 with c = (t_p c_p + sum_j dt psi(x_j)) / T has, at x_j, the gradient
dt sum_r w_r grad psi_r, w = 2q (c - phi) / T, and the Hessian dt sum_r w_r Hess psi_r + (2q dt^2 / T^2)
J^T J, J = d psi / dx: the Gauss-Newton term is positive semidefinite and constant here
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
    """j_max + 1 over the lattice indices freq (m, n)."""
    jm = 0
    for r in range(freq.shape[0]):
        for i in range(freq.shape[1]):
            a = abs(freq[r, i])
            if a > jm:
                jm = a
    return jm + 1


@njit(cache=True, inline="always")
def features(x, feat_idx, lo, L, periodic, dw, freq, scale, tre, tim, out):
    """out (2m) = psi(x): the tables tre, tim (n, j_max + 1) are filled on the way."""
    n = feat_idx.shape[0]
    J1 = tre.shape[1]
    for i in range(n):
        s = x[feat_idx[i]] - lo[i]
        if periodic[i]:
            s = s % L[i]
        s1, c1 = fp.sincos(dw[i] * s)
        c = 1.0
        sn = 0.0
        for j in range(J1):
            tre[i, j] = c
            tim[i, j] = sn
            c, sn = c * c1 - sn * s1, sn * c1 + c * s1
    m = freq.shape[0]
    for r in range(m):
        re = 1.0
        im = 0.0
        for i in range(n):
            j = freq[r, i]
            if j >= 0:
                a = tre[i, j]
                b = tim[i, j]
            else:
                a = tre[i, -j]
                b = -tim[i, -j]
            re, im = re * a - im * b, re * b + im * a
        out[2 * r] = scale * re
        out[2 * r + 1] = scale * im


@njit(cache=True, inline="always")
def gradient(w, psi, freq, dw, grad):
    """grad_i = sum_r w_r d psi_r / dx_i at the state psi was evaluated at; returns sum_r w_r psi_r."""
    n = grad.shape[0]
    for i in range(n):
        grad[i] = 0.0
    v = 0.0
    for r in range(freq.shape[0]):
        a = w[2 * r]
        b = w[2 * r + 1]
        pc = psi[2 * r]
        ps = psi[2 * r + 1]
        v += a * pc + b * ps
        t = b * pc - a * ps
        for i in range(n):
            grad[i] += t * (freq[r, i] * dw[i])
    return v


@njit(cache=True, inline="always")
def value(w, psi):
    """sum_r w_r psi_r."""
    v = 0.0
    for r in range(psi.shape[0]):
        v += w[r] * psi[r]
    return v


@njit(cache=True)
def hessian(w, psi, freq, dw, H):
    """H = sum_r w_r Hess psi_r = -sum_r omega_r omega_r^T (w_2r psi_2r + w_2r+1 psi_2r+1)."""
    n = H.shape[0]
    for i in range(n):
        for j in range(n):
            H[i, j] = 0.0
    for r in range(freq.shape[0]):
        t = -(w[2 * r] * psi[2 * r] + w[2 * r + 1] * psi[2 * r + 1])
        for i in range(n):
            oi = freq[r, i] * dw[i]
            for j in range(i, n):
                H[i, j] += t * oi * (freq[r, j] * dw[j])
    for i in range(n):
        for j in range(i):
            H[i, j] = H[j, i]


@njit(cache=True)
def gauss_newton(freq, dw, scale, coef, feat_idx, lxx):
    """lxx[features] += coef * J^T J = coef * s^2 sum_r omega_r omega_r^T (the same at every state)."""
    n = feat_idx.shape[0]
    s2 = coef * scale * scale
    for i in range(n):
        for j in range(i, n):
            acc = 0.0
            for r in range(freq.shape[0]):
                acc += (freq[r, i] * dw[i]) * (freq[r, j] * dw[j])
            lxx[feat_idx[i], feat_idx[j]] += s2 * acc
            if j != i:
                lxx[feat_idx[j], feat_idx[i]] += s2 * acc


@njit(cache=True, inline="always")
def grad_hess(x, feat_idx, lo, L, periodic, dw, freq, scale, w, dt, gn, lx, lxx, tre, tim, psi, g, H, V):
    """The iLQR step's ergodic terms at x: lx += dt sum_r w_r grad psi_r; lxx += the positive semidefinite part
    of dt sum_r w_r Hess psi_r plus gn * J^T J (gn = 2q dt^2 / T^2, the Gauss-Newton term)."""
    n = feat_idx.shape[0]
    features(x, feat_idx, lo, L, periodic, dw, freq, scale, tre, tim, psi)
    gradient(w, psi, freq, dw, g)
    hessian(w, psi, freq, dw, H)
    for i in range(n):
        lx[feat_idx[i]] += dt * g[i]
        for j in range(n):
            H[i, j] *= dt
    _add_psd_part(H, feat_idx, lxx, V)
    if gn != 0.0:
        gauss_newton(freq, dw, scale, gn, feat_idx, lxx)


@njit(cache=True)
def learned_value(x, task, coef, grad):
    """sum_r coef_r psi_r(x) and its gradient in each feature (the learned safety set, kernel tasks)."""
    n = task.feat_idx.shape[0]
    J1 = table_size(task.freq)
    tre = np.empty((n, J1))
    tim = np.empty((n, J1))
    psi = np.empty(2 * task.freq.shape[0])
    features(x, task.feat_idx, task.lo, task.L, task.periodic, task.dw, task.freq, task.kscale, tre, tim, psi)
    return gradient(coef, psi, task.freq, task.dw, grad)
