"""Compiled cosine basis at one state: the tables of F_k(x), their sum with weights, gradient and Hessian.

F_k(x) = prod_i cos(k_i z_i) / h_k with z_i = pi (s_i - lo_i) / L_i (see ergimit.spectral); h_k factorises
over dimensions, so F_k is the tensor product of per-dimension tables cos(k z_i) / h_{i,k}, k = 0..K. Every
controller and barrier function evaluates the basis through these few kernels. A basis is passed as plain
arrays (feat_idx, lo, L, periodic, inv_hd), never inside a tuple: taking an array out of a tuple in a hot
loop costs numba a reference count each time, which was most of a rollout step's cost.
Two-dimensional feature spaces (the cart-pole's and the arm's) take a direct outer-product path.
"""

import numpy as np
from numba import njit

from .. import fpmath as fp


@njit(cache=True, inline="always")
def tables(x, feat_idx, lo, L, periodic, inv_hd, z, dz, cos_t, dsin_t):
    """Scaled features z in [0, pi] of state x, dz/dx (0 where a feature is clipped), and the tables
    cos(k z_i)/h_{i,k} and d/dx_i of it, k = 0..K, by the angle-sum recurrence."""
    K1 = cos_t.shape[1]
    for i in range(feat_idx.shape[0]):
        s = x[feat_idx[i]]
        if periodic[i]:
            s = (s - lo[i]) % L[i]
            dz[i] = np.pi / L[i]
        else:
            s = s - lo[i]
            if s < 0.0:
                s = 0.0
                dz[i] = 0.0
            elif s > L[i]:
                s = L[i]
                dz[i] = 0.0
            else:
                dz[i] = np.pi / L[i]
        z[i] = s * np.pi / L[i]
        s1, c1 = fp.sincos(z[i])
        c = 1.0
        sn = 0.0
        for k in range(K1):
            cos_t[i, k] = c * inv_hd[i, k]
            dsin_t[i, k] = -k * sn * inv_hd[i, k] * dz[i]
            c, sn = c * c1 - sn * s1, sn * c1 + c * s1


@njit(cache=True, inline="always")
def cos_table(x, feat_idx, lo, L, periodic, inv_hd, cos_t):
    """cos(k z_i)/h_{i,k} at the features of x (as `tables`, without the derivatives: for sums of F_k)."""
    K1 = cos_t.shape[1]
    for i in range(feat_idx.shape[0]):
        s = x[feat_idx[i]]
        if periodic[i]:
            s = (s - lo[i]) % L[i]
        else:
            s = min(max(s - lo[i], 0.0), L[i])
        zi = s * np.pi / L[i]
        s1, c1 = fp.sincos(zi)
        c = 1.0
        sn = 0.0
        for k in range(K1):
            cos_t[i, k] = c * inv_hd[i, k]
            c, sn = c * c1 - sn * s1, sn * c1 + c * s1


@njit(cache=True, inline="always")
def add_F(cos_t, weight, acc):
    """acc_k += weight * F_k(x) (accumulate_F without keeping the terms)."""
    n, K1 = cos_t.shape
    if n == 2:
        for a in range(K1):
            base = weight * cos_t[0, a]
            for k in range(K1):
                acc[a * K1 + k] += base * cos_t[1, k]
        return
    work = np.empty(acc.shape[0])
    accumulate_F(cos_t, weight, work, acc)


@njit(cache=True)
def second_derivative_table(cos_t, dz, d2_t):
    """d^2/dx_i^2 of cos(k z_i)/h_{i,k} = -k^2 (dz_i)^2 cos(k z_i)/h_{i,k}."""
    n, K1 = cos_t.shape
    for i in range(n):
        for k in range(K1):
            d2_t[i, k] = -k * k * cos_t[i, k] * dz[i] * dz[i]


@njit(cache=True, inline="always")
def accumulate_F(cos_t, weight, work, acc):
    """work_k = weight * F_k(x) and acc_k += work_k (last dimension fastest)."""
    n, K1 = cos_t.shape
    if n == 2:
        for a in range(K1):
            base = weight * cos_t[0, a]
            for k in range(K1):
                v = base * cos_t[1, k]
                work[a * K1 + k] = v
                acc[a * K1 + k] += v
        return
    work[0] = weight
    size = 1
    for d in range(n):
        for idx in range(size - 1, -1, -1):
            base = work[idx]
            for k in range(K1 - 1, -1, -1):
                work[idx * K1 + k] = base * cos_t[d, k]
        size *= K1
    for m in range(size):
        acc[m] += work[m]


@njit(cache=True)
def contract(w, cos_t, dsin_t, d2_t, mode, work):
    """sum_k w_k prod_d T_d[k_d], T_d the cosine (mode[d] = 0), first (1) or second (2) derivative table."""
    n, K1 = cos_t.shape
    size = w.shape[0]
    src = w
    for d in range(n - 1, -1, -1):
        size //= K1
        for r in range(size):
            acc = 0.0
            for k in range(K1):
                if mode[d] == 0:
                    t = cos_t[d, k]
                elif mode[d] == 1:
                    t = dsin_t[d, k]
                else:
                    t = d2_t[d, k]
                acc += src[r * K1 + k] * t
            work[r] = acc
        src = work
    return work[0]


@njit(cache=True, inline="always")
def value(w, cos_t, dsin_t, work):
    """sum_k w_k F_k(x)."""
    n, K1 = cos_t.shape
    if n == 2:
        v = 0.0
        for a in range(K1):
            s0 = 0.0
            for k in range(K1):
                s0 += w[a * K1 + k] * cos_t[1, k]
            v += cos_t[0, a] * s0
        return v
    return contract(w, cos_t, dsin_t, cos_t, np.zeros(n, np.int64), work)


@njit(cache=True, inline="always")
def gradient(w, cos_t, dsin_t, work, grad):
    """grad_i = sum_k w_k dF_k/dx_i for each feature i; returns sum_k w_k F_k(x) as well."""
    n, K1 = cos_t.shape
    if n == 2:
        v = 0.0
        g0 = 0.0
        g1 = 0.0
        for a in range(K1):
            s0 = 0.0
            s1 = 0.0
            for k in range(K1):
                wv = w[a * K1 + k]
                s0 += wv * cos_t[1, k]
                s1 += wv * dsin_t[1, k]
            v += cos_t[0, a] * s0
            g0 += dsin_t[0, a] * s0
            g1 += cos_t[0, a] * s1
        grad[0] = g0
        grad[1] = g1
        return v
    mode = np.zeros(n, np.int64)
    for i in range(n):
        mode[i] = 1
        grad[i] = contract(w, cos_t, dsin_t, cos_t, mode, work)
        mode[i] = 0
    return contract(w, cos_t, dsin_t, cos_t, mode, work)


@njit(cache=True)
def gradient_and_hessian(w, cos_t, dsin_t, d2_t, work, grad, H):
    """grad and Hessian H of sum_k w_k F_k(x) in the features (d2_t: second_derivative_table)."""
    n, K1 = cos_t.shape
    if n == 2:
        g0 = 0.0
        g1 = 0.0
        h00 = 0.0
        h01 = 0.0
        h11 = 0.0
        for a in range(K1):
            s0 = 0.0
            s1 = 0.0
            s2 = 0.0
            for k in range(K1):
                wv = w[a * K1 + k]
                s0 += wv * cos_t[1, k]
                s1 += wv * dsin_t[1, k]
                s2 += wv * d2_t[1, k]
            g0 += dsin_t[0, a] * s0
            g1 += cos_t[0, a] * s1
            h00 += d2_t[0, a] * s0
            h01 += dsin_t[0, a] * s1
            h11 += cos_t[0, a] * s2
        grad[0] = g0
        grad[1] = g1
        H[0, 0] = h00
        H[0, 1] = h01
        H[1, 0] = h01
        H[1, 1] = h11
        return
    mode = np.zeros(n, np.int64)
    for i in range(n):
        mode[:] = 0
        mode[i] = 1
        grad[i] = contract(w, cos_t, dsin_t, d2_t, mode, work)
        for j in range(i, n):
            mode[:] = 0
            if i == j:
                mode[i] = 2
            else:
                mode[i] = 1
                mode[j] = 1
            H[i, j] = contract(w, cos_t, dsin_t, d2_t, mode, work)
            H[j, i] = H[i, j]
