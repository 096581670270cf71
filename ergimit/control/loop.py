"""The compiled loops that call a system's dynamics: RK4, rollouts, the adjoint, SAC's cycle, the iLQR
step and the one closed loop, compiled once per system.

The functions below are written against three globals, `system_f(x, u, p, out)`,
`system_dfdx(x, u, p, out)` and `system_h(x, p, out)`. `specialise(SystemClass)` compiles them (numba,
cached on disk) with those names bound to the class's own compiled functions, so that the dynamics are
direct calls (inlined), as fast as hand-written loops for one system, and a system written in a user's
file gets the same loops as a shipped one. Each specialisation is cached under the class's name and a
hash of the file that defines it (`System.kernel_key`): editing that file compiles afresh.
Tasks, limits, walls and settings are the named records of `ergimit.control.records`.
"""

from __future__ import annotations

import types
from types import SimpleNamespace

import numpy as np
from numba import njit

from .. import fpmath as fp
from . import basis, kernel_metric
from .ilqr import _ergodic_grad_hess, _solve_spd
from . import cbf
from ..systems import stopping_point
from .kernels import (add_walls_gradient, ergodic_metric, has_safety_sets, limit_command, mat_mul, mat_tmul_add,
                      running_cost, update_memory, vec_tmul_add)
from .kernels import safe_command as _safe_command
from .records import SAC_ILQR

_TEMPLATES: dict = {}   # name -> (python function, inline)
_SPECIALISED: dict = {}  # System.kernel_key() -> namespace of compiled loops


def _template(inline: bool = False):
    def register(fn):
        _TEMPLATES[fn.__name__] = (fn, inline)
        return fn

    return register


def system_f(x, u, p, out):  # bound to a system's compiled f in each specialisation
    raise NotImplementedError("compile the loops for a system with specialise(SystemClass)")


system_dfdx = system_h = system_f


def map_y(x, p, out):  # bound to a feature map's compiled y in a mapped specialisation
    raise NotImplementedError("compile the loops for a feature map with specialise(SystemClass, feature_map)")


map_jac = map_y


def specialise(cls, feature_map=None) -> SimpleNamespace:
    """The loops of this module compiled for the system class `cls` (its f, dfdx and h), once per process.

    With a `feature_map` (`ergimit.systems.FeatureMap`) the task's features are y(x): the loops read
    the basis at y (`features_at`) and pull its gradient and curvature back through dy/dx (the
    `_mapped` variants replace the identity helpers, which read states by the task's feat_idx).
    """
    key = cls.kernel_key() if feature_map is None else f"{cls.kernel_key()}__{feature_map.key()}"
    found = _SPECIALISED.get(key)
    if found is not None:
        return found
    scope = dict(globals())
    scope.update(system_f=cls.f, system_dfdx=cls.dfdx, system_h=cls.h)
    templates = dict(_TEMPLATES)
    if feature_map is not None:
        scope.update(map_y=feature_map.y, map_jac=feature_map.jac)
        for name in list(templates):
            if name + "_mapped" in templates:
                templates[name] = templates[name + "_mapped"]
    compiled = {}
    for name, (fn, inline) in templates.items():
        if name.endswith("_mapped"):
            continue
        copy = types.FunctionType(fn.__code__, scope, name, fn.__defaults__, fn.__closure__)
        copy.__qualname__ = f"{name}__{key}"
        copy.__doc__ = fn.__doc__
        compiled[name] = scope[name] = njit(cache=True, inline="always" if inline else "never")(copy)
    found = _SPECIALISED[key] = SimpleNamespace(system=cls, key=key, feature_map=feature_map, **compiled)
    return found


def features(feature_map, X, p, feat_idx=None) -> np.ndarray:
    """The task features of the states X (rows, n_states): y(x) of the map, or the columns feat_idx."""
    X = np.atleast_2d(np.asarray(X, float))
    return X[:, np.asarray(feat_idx)] if feature_map is None else feature_map.values(X, p)


# ---------------------------------------------------------------------------------------------
# Features: the point the basis reads and the pull-back of its gradient and curvature. The identity
# variants read states by feat_idx (the study's case, unchanged arithmetic); the _mapped variants
# replace them in a specialisation to a feature map (y, J = dy/dx), with feat_idx = 0..n-1 on y.
# ---------------------------------------------------------------------------------------------


@_template(inline=True)
def features_at(x, p, y):
    """The vector the basis reads at state x: x itself (its features are states, by feat_idx)."""
    return x


@_template(inline=True)
def features_at_mapped(x, p, y):
    """The vector the basis reads at state x: the features y(x), written into y."""
    map_y(x, p, y)
    return y


@_template(inline=True)
def add_feature_gradient(x, p, g, feat_idx, scale, lx, Jf):
    """lx += scale * (d/dx of the features)^T g: the states feat_idx take g."""
    for i in range(feat_idx.shape[0]):
        lx[feat_idx[i]] += scale * g[i]


@_template(inline=True)
def add_feature_gradient_mapped(x, p, g, feat_idx, scale, lx, Jf):
    """lx += scale * J^T g, J = dy/dx at x (into the scratch Jf)."""
    map_jac(x, p, Jf)
    for c in range(lx.shape[0]):
        acc = 0.0
        for i in range(g.shape[0]):
            acc += Jf[i, c] * g[i]
        lx[c] += scale * acc


@_template(inline=True)
def ergodic_grad_hess(x, p, feat_idx, lo, L, periodic, inv_hd, w, dt, lx, lxx, z, dz, cos_t, dsin_t, d2_t, work, g,
                      H, V, y, Jf, ly, lyy):
    """lx, lxx += the ergodic term's gradient and positive semidefinite curvature at the features of x."""
    _ergodic_grad_hess(x, feat_idx, lo, L, periodic, inv_hd, w, dt, lx, lxx, z, dz, cos_t, dsin_t, d2_t, work, g, H,
                       V)


@_template(inline=True)
def ergodic_grad_hess_mapped(x, p, feat_idx, lo, L, periodic, inv_hd, w, dt, lx, lxx, z, dz, cos_t, dsin_t, d2_t,
                             work, g, H, V, y, Jf, ly, lyy):
    """As ergodic_grad_hess, in the features y(x): lx += J^T l_y, lxx += J^T P J (Gauss-Newton: the map's
    own curvature is left out, so the state weight stays positive semidefinite)."""
    n = y.shape[0]
    ns = x.shape[0]
    map_y(x, p, y)
    map_jac(x, p, Jf)
    for i in range(n):
        ly[i] = 0.0
        for j in range(n):
            lyy[i, j] = 0.0
    _ergodic_grad_hess(y, feat_idx, lo, L, periodic, inv_hd, w, dt, ly, lyy, z, dz, cos_t, dsin_t, d2_t, work, g, H, V)
    for c in range(ns):
        acc = 0.0
        for i in range(n):
            acc += Jf[i, c] * ly[i]
        lx[c] += acc
    for a in range(ns):
        for b in range(ns):
            acc = 0.0
            for i in range(n):
                pj = 0.0
                for j in range(n):
                    pj += lyy[i, j] * Jf[j, b]
                acc += Jf[i, a] * pj
            lxx[a, b] += acc


@_template(inline=True)
def safe_command(x, u, limits, task, has_sets, dt, out, p):
    """The command that is applied (kernels.safe_command: limits, then keep-outs over states)."""
    _safe_command(x, u, limits, task, has_sets, dt, out)


@_template(inline=True)
def safe_command_mapped(x, u, limits, task, has_sets, dt, out, p):
    """The command that is applied: u within the limits, then projected onto the keep-outs over the features y(x)."""
    limit_command(x, u, limits, dt, out)
    if not has_sets:
        return
    m = u.shape[0]
    lo = np.empty(m)
    hi = np.empty(m)
    limit_command(x, np.full(m, -np.inf), limits, dt, lo)
    limit_command(x, np.full(m, np.inf), limits, dt, hi)
    for _ in range(cbf.PASSES):
        project_mapped_keep_outs(x, out, task.keep_outs, limits, p, task.inv_hd.shape[0], dt, lo, hi)


@_template()
def project_mapped_keep_outs(x, u, rows, limits, p, n_features, dt, lo, hi):
    """One pass onto h(x_{k+1}) >= (1 - alpha) h(x_k) for keep-outs over the features y(x) (cbf's rule).

    h = g(y(s)), s the state with each position an input limit moves at its stopping point (braking at
    that limit; a row with accel = inf: at the position itself); dh/du_i = grad g . dy/ds_i . ds_i/du_i.
    """
    ns = x.shape[0]
    m = u.shape[0]
    xs = x.copy()
    xn = x.copy()
    y = np.empty(n_features)
    J = np.empty((n_features, ns))
    dsdu = np.zeros(m)
    G = np.zeros(m)
    for s in range(rows.shape[0]):
        row = rows[s]
        two = row.p2 >= 0
        for i in range(m):
            lim = limits[i]
            dsdu[i] = 0.0
            if lim.position >= 0 and lim.velocity >= 0:
                a = lim.accel if row.accel < np.inf else np.inf
                xs[lim.position] = stopping_point(x[lim.position], x[lim.velocity], a)
                sn, ds = cbf._next_stop(x[lim.position], x[lim.velocity], u[i], a, dt)
                xn[lim.position] = sn
                dsdu[i] = ds
        map_y(xs, p, y)
        h0, _, _ = cbf._set_value(row, y[row.p1], y[row.p2] if two else 0.0)
        map_y(xn, p, y)
        map_jac(xn, p, J)
        h1, gx, gy = cbf._set_value(row, y[row.p1], y[row.p2] if two else 0.0)
        b = (1.0 - row.alpha) * h0
        if h1 >= b:
            continue
        G2 = 0.0
        for i in range(m):
            lim = limits[i]
            gi = 0.0
            if lim.position >= 0 and lim.velocity >= 0:
                gi = gx * J[row.p1, lim.position]
                if two:
                    gi += gy * J[row.p2, lim.position]
                gi *= dsdu[i]
            if (gi > 0.0 and u[i] >= hi[i]) or (gi < 0.0 and u[i] <= lo[i]):
                gi = 0.0
            G[i] = gi
            G2 += gi * gi
        if G2 <= 0.0:
            continue
        step = (b - h1) / G2
        for i in range(m):
            u[i] = min(max(u[i] + step * G[i], lo[i]), hi[i])


# ---------------------------------------------------------------------------------------------
# The plant step
# ---------------------------------------------------------------------------------------------


@_template(inline=True)
def rk4(x, u, p, dt, out, k1, k2, k3, k4, tmp):
    """One classic Runge-Kutta 4 step of x_dot = f(x, u) with u held over dt (k1..k4, tmp: scratch)."""
    n = x.shape[0]
    system_f(x, u, p, k1)
    for i in range(n):
        tmp[i] = x[i] + 0.5 * dt * k1[i]
    system_f(tmp, u, p, k2)
    for i in range(n):
        tmp[i] = x[i] + 0.5 * dt * k2[i]
    system_f(tmp, u, p, k3)
    for i in range(n):
        tmp[i] = x[i] + dt * k3[i]
    system_f(tmp, u, p, k4)
    for i in range(n):
        out[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@_template()
def rk4_step(x, u, p, dt, out):
    """rk4 with its own scratch: the plant as simulated everywhere in ergimit (simulators, numpy interface)."""
    n = x.shape[0]
    rk4(x, u, p, dt, out, np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n))


@_template(inline=True)
def discrete_jacobians(x, u, p, dt, A, B, fx, hm, fxfx, fxh):
    """x_{j+1} ~ A dx + B du for one step dt: second-order expansion I + dt fx + dt^2 fx^2 / 2, (dt + dt^2 fx / 2) h."""
    ns = x.shape[0]
    m = u.shape[0]
    system_dfdx(x, u, p, fx)
    system_h(x, p, hm)
    mat_mul(fx, fx, fxfx)
    mat_mul(fx, hm, fxh)
    for i in range(ns):
        for j in range(ns):
            A[i, j] = (1.0 if i == j else 0.0) + dt * fx[i, j] + 0.5 * dt * dt * fxfx[i, j]
        for j in range(m):
            B[i, j] = dt * hm[i, j] + 0.5 * dt * dt * fxh[i, j]


# ---------------------------------------------------------------------------------------------
# Rollout cost and adjoint over the horizon.
# ---------------------------------------------------------------------------------------------


@_template()
def rollout_cost(p, U, dt, limits, task, walls, c_past, t_past, q, R, start, X, Uact, ckp, Jp):
    """Simulate the horizon from X[start] under the (limited) plan U; return J = q eps + int (u'Ru/2 + walls).

    Rows before `start` of X, ckp (running sums of F_k dt) and Jp (running cost) are taken as given, so a
    line-search trial re-simulates only from where its action begins.
    """
    m = U.shape[1]
    return feedback_rollout_cost(p, U, dt, limits, task, walls, c_past, t_past, q, R, start, X, Uact, ckp, Jp,
                                 X, np.zeros((0, m)), np.zeros((0, m, X.shape[1])), 0.0)


@_template()
def feedback_rollout_cost(p, U, dt, limits, task, walls, c_past, t_past, q, R, start, X, Uact, ckp, Jp,
                          Xref, kff, Kfb, alpha):
    """rollout_cost under the commands u_j = U_j + alpha kff_j + Kfb_j (x_j - Xref_j) (iLQR's forward pass);
    with no gains (kff, Kfb of length 0) the commands are U_j, as rollout_cost gives them."""
    N, m = U.shape
    ns = X.shape[1]
    feedback = Kfb.shape[0] > 0
    feat_idx, lo, L, periodic, inv_hd = task.feat_idx, task.lo, task.L, task.periodic, task.inv_hd
    Lam, phi, eta = task.Lambda, task.phi, task.eta
    has_sets = has_safety_sets(task)
    n, K1 = inv_hd.shape
    M = Lam.shape[0]
    kern = task.kind == kernel_metric.KERNEL
    freq, dw, kscale = task.freq, task.dw, task.kscale
    J1 = kernel_metric.table_size(freq)
    tre = np.empty((n, J1))
    tim = np.empty((n, J1))
    cos_t = np.empty((n, K1))
    work = np.empty(M)
    k1 = np.empty(ns)
    k2 = np.empty(ns)
    k3 = np.empty(ns)
    k4 = np.empty(ns)
    tmp = np.empty(ns)
    ua = np.empty(m)
    uc = np.empty(m)
    yb = np.empty(n)
    w_state, w_lo, w_hi, w_weight = walls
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
        safe_command(X[j], uc, limits, task, has_sets, dt, ua, p)
        Uact[j, :] = ua
        Jp[j + 1] = Jp[j] + dt * running_cost(X[j], ua, R, w_state, w_lo, w_hi, w_weight)
        rk4(X[j], ua, p, dt, X[j + 1], k1, k2, k3, k4, tmp)
        xf = features_at(X[j + 1], p, yb)
        if kern:
            kernel_metric.features(xf, feat_idx, lo, L, periodic, dw, freq, kscale, tre, tim, work)
            for r in range(M):
                ckp[j + 1, r] = ckp[j, r] + dt * work[r]
            if wd != 0.0:
                dens = dt * kernel_metric.value(phi, work)
                if dens < 0.0:
                    Jp[j + 1] -= wd * dens
            continue
        basis.cos_table(xf, feat_idx, lo, L, periodic, inv_hd, cos_t)
        for r in range(M):
            ckp[j + 1, r] = ckp[j, r]
        if wd != 0.0:
            basis.accumulate_F(cos_t, dt, work, ckp[j + 1])
            dens = 0.0
            for r in range(M):
                dens += phi[r] * work[r]
            if dens < 0.0:
                Jp[j + 1] -= wd * dens
        else:
            basis.add_F(cos_t, dt, ckp[j + 1])
    total = t_past + N * dt
    eps = 0.0
    for r in range(M):
        d = (t_past * c_past[r] + ckp[N, r]) / total - phi[r]
        eps += Lam[r] * d * d
    return q * eps + Jp[N]


@_template()
def adjoint(p, X, Uact, dt, task, ck, t_past, q, walls, rho):
    """Backward Euler sweep of rho_dot = -dl/dx - (df/dx)^T rho, rho(T) = 0; ck is the full-window average.

    The ergodic part of dl/dx is (2q / (t_i + T)) sum_k Lambda_k (c_k - phi_k) grad F_k(x); the running
    density term (2q eta / (t_i + T)) max(-phi(x), 0) (task.eta) adds -(2q eta / (t_i + T)) phi_k to its
    weights where phi(x) < 0.
    """
    N = Uact.shape[0]
    ns = X.shape[1]
    feat_idx, lo, L, periodic, inv_hd = task.feat_idx, task.lo, task.L, task.periodic, task.inv_hd
    Lam, phi, eta = task.Lambda, task.phi, task.eta
    n, K1 = inv_hd.shape
    M = Lam.shape[0]
    w_state, w_lo, w_hi, w_weight = walls
    w = np.empty(M)
    coef = 2.0 * q / (t_past + N * dt)
    for r in range(M):
        w[r] = coef * Lam[r] * (ck[r] - phi[r])
    wneg = np.empty(M)
    for r in range(M):
        wneg[r] = w[r] - coef * eta * phi[r]
    kern = task.kind == kernel_metric.KERNEL
    freq, dw, kscale, omega = task.freq, task.dw, task.kscale, task.omega
    J1 = kernel_metric.table_size(freq)
    tre = np.empty((n, J1))
    tim = np.empty((n, J1))
    cos_t = np.empty((n, K1))
    dsin_t = np.empty((n, K1))
    work = np.empty(M)
    z = np.empty(n)
    dz = np.empty(n)
    g = np.empty(n)
    lx = np.empty(ns)
    A = np.empty((ns, ns))
    yb = np.empty(n)
    Jf = np.empty((n, ns))
    no_hessian = np.empty((0, 0))
    rho[N, :] = 0.0
    for j in range(N, 0, -1):
        x = X[j]
        for i in range(ns):
            lx[i] = 0.0
        wx = w
        xf = features_at(x, p, yb)
        if kern:
            kernel_metric.features(xf, feat_idx, lo, L, periodic, dw, freq, kscale, tre, tim, work)
            if eta != 0.0 and kernel_metric.value(phi, work) < 0.0:
                wx = wneg
            kernel_metric.gradient(wx, work, omega, g)
        else:
            basis.tables(xf, feat_idx, lo, L, periodic, inv_hd, z, dz, cos_t, dsin_t)
            if eta != 0.0 and basis.value(phi, cos_t, dsin_t, work) < 0.0:
                wx = wneg
            basis.gradient(wx, cos_t, dsin_t, work, g)
        add_feature_gradient(x, p, g, feat_idx, 1.0, lx, Jf)
        add_walls_gradient(x, w_state, w_lo, w_hi, w_weight, 1.0, lx, no_hessian, False)
        system_dfdx(x, Uact[j - 1], p, A)
        vec_tmul_add(A, rho[j], lx, 1.0, lx)
        for i in range(ns):
            rho[j - 1, i] = rho[j, i] + dt * lx[i]


# ---------------------------------------------------------------------------------------------
# SAC's cycle and the iLQR step
# ---------------------------------------------------------------------------------------------


@_template()
def sac_plan(p, x0, U, dt, limits, task, walls, c_past, t_past, q, ctl, X, Uact, ckp, Jp):
    """One SAC cycle: improve the nominal plan U in place by at most one action; returns (J1, J, accepted).

    X, Uact, ckp, Jp (shaped as rollout_cost's) are left holding the rollout of the returned plan, whose
    cost is J, so that a refinement step after it need not roll the plan out again.
    """
    N, m = U.shape
    ns = x0.shape[0]
    M = task.Lambda.shape[0]
    R = ctl.R
    gamma, beta, lam0, omega, max_backtracks = ctl.gamma, ctl.beta, ctl.lam0, ctl.omega, ctl.max_backtracks
    has_sets = has_safety_sets(task)
    X[0, :] = x0
    ckp[0, :] = 0.0
    Jp[0] = 0.0
    J1 = rollout_cost(p, U, dt, limits, task, walls, c_past, t_past, q, R, 0, X, Uact, ckp, Jp)
    ck = np.empty(M)
    total = t_past + N * dt
    for r in range(M):
        ck[r] = (t_past * c_past[r] + ckp[N, r]) / total
    rho = np.empty((N + 1, ns))
    adjoint(p, X, Uact, dt, task, ck, t_past, q, walls, rho)
    alpha_d = gamma * J1
    hmat = np.empty((ns, m))
    b = np.empty(m)
    u2 = np.empty(m)
    best = np.inf
    best_j = -1
    best_u = np.zeros(m)
    for j in range(N):
        system_h(X[j], p, hmat)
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
        safe_command(X[j], u2, limits, task, has_sets, dt, u2, p)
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
        J = rollout_cost(p, trial, dt, limits, task, walls, c_past, t_past, q, R, a, Xt, Ut, ckt, Jt)
        if J < J1:
            U[:, :] = trial
            X[:, :] = Xt
            Uact[:, :] = Ut
            ckp[:, :] = ckt
            Jp[:] = Jt
            return J1, J, True
    return J1, J1, False


@_template()
def ilqr_refine(p, x0, U, dt, limits, task, walls, c_past, t_past, q, ctl, X, Uact, ckp, Jp, J0, have_rollout):
    """One ergodic iLQR step on the plan U (in place; U becomes the limited, refined commands).

    X, Uact, ckp, Jp: buffers shaped as rollout_cost's; with have_rollout they already hold the rollout of
    U from x0 and J0 its cost (as sac_plan leaves them), else the plan is rolled out first.
    Returns (J before, J after, accepted).
    """
    N, m = U.shape
    ns = x0.shape[0]
    feat_idx, lo, L, periodic, inv_hd = task.feat_idx, task.lo, task.L, task.periodic, task.inv_hd
    n, K1 = inv_hd.shape
    Lam = task.Lambda
    phi = task.phi
    M = Lam.shape[0]
    R = ctl.R
    mu = ctl.mu
    alphas = ctl.alphas
    if not have_rollout:
        X[0, :] = x0
        ckp[0, :] = 0.0
        Jp[0] = 0.0
        J0 = rollout_cost(p, U, dt, limits, task, walls, c_past, t_past, q, R, 0, X, Uact, ckp, Jp)
    total = t_past + N * dt
    w = np.empty(M)
    for r in range(M):
        w[r] = 2.0 * q * Lam[r] * ((t_past * c_past[r] + ckp[N, r]) / total - phi[r]) / total
    w_state, w_lo, w_hi, w_weight = walls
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
    Vx = np.zeros(ns)
    Vxx = np.zeros((ns, ns))
    yb = np.empty(n)
    Jf = np.empty((n, ns))
    ly = np.empty(n)
    lyy = np.empty((n, n))
    kern = task.kind == kernel_metric.KERNEL   # (a kernel task over a feature map is refused: sac.reconstruct)
    freq, dw, kscale, omega = task.freq, task.dw, task.kscale, task.omega
    J1 = kernel_metric.table_size(freq)
    tre = np.empty((n, J1))
    tim = np.empty((n, J1))
    gn = 2.0 * q * Lam[0] * dt * dt / (total * total) if kern else 0.0   # kernel: Gauss-Newton weight (kernel_metric)
    if kern:
        kernel_metric.grad_hess(X[N], feat_idx, lo, L, periodic, dw, freq, omega, kscale, w, dt, gn, Vx, Vxx, tre, tim, work,
                                g, H, V)
    else:
        ergodic_grad_hess(X[N], p, feat_idx, lo, L, periodic, inv_hd, w, dt, Vx, Vxx, z, dz, cos_t, dsin_t, d2_t, work,
                          g, H, V, yb, Jf, ly, lyy)
    A = np.empty((ns, ns))
    B = np.empty((ns, m))
    fx = np.empty((ns, ns))
    hm = np.empty((ns, m))
    fxfx = np.empty((ns, ns))
    fxh = np.empty((ns, m))
    lx = np.empty(ns)
    lxx = np.empty((ns, ns))
    Qx = np.empty(ns)
    Qu = np.empty((m, 1))
    Qu0 = np.empty((m, 1))
    Qxx = np.empty((ns, ns))
    Quu = np.empty((m, m))
    Quu0 = np.empty((m, m))
    Qux = np.empty((m, ns))
    zero_mx = np.zeros((m, ns))
    VA = np.empty((ns, ns))
    VB = np.empty((ns, m))
    kj = np.empty((m, 1))
    Kj = np.empty((m, ns))
    kff = np.empty((N, m))
    Kfb = np.empty((N, m, ns))
    Vx2 = Vx.reshape((ns, 1))
    for j in range(N - 1, -1, -1):
        x = X[j]
        for i in range(ns):
            lx[i] = 0.0
            for r in range(ns):
                lxx[i, r] = 0.0
        if j > 0 and kern:
            kernel_metric.grad_hess(x, feat_idx, lo, L, periodic, dw, freq, omega, kscale, w, dt, gn, lx, lxx, tre,
                                    tim, work, g, H, V)
        elif j > 0:
            ergodic_grad_hess(x, p, feat_idx, lo, L, periodic, inv_hd, w, dt, lx, lxx, z, dz, cos_t, dsin_t, d2_t,
                              work, g, H, V, yb, Jf, ly, lyy)
        add_walls_gradient(x, w_state, w_lo, w_hi, w_weight, dt, lx, lxx, True)
        discrete_jacobians(x, Uact[j], p, dt, A, B, fx, hm, fxfx, fxh)
        # Q = l + the value function carried back one step through x_{j+1} = A dx + B du
        mat_mul(Vxx, A, VA)
        mat_mul(Vxx, B, VB)
        vec_tmul_add(A, Vx, lx, 1.0, Qx)
        mat_tmul_add(A, VA, lxx, 1.0, Qxx)
        for i in range(m):
            Qu0[i, 0] = dt * R[i] * Uact[j, i]
            for c in range(m):
                Quu0[i, c] = (dt * R[i] + mu) if i == c else 0.0
        mat_tmul_add(B, Vx2, Qu0, 1.0, Qu)
        mat_tmul_add(B, VB, Quu0, 1.0, Quu)
        mat_tmul_add(B, VA, zero_mx, 1.0, Qux)
        _solve_spd(Quu, Qu, kj, Lc, ysc)
        _solve_spd(Quu, Qux, Kj, Lc, ysc)
        for i in range(m):
            kff[j, i] = -kj[i, 0]
            for c in range(ns):
                Kfb[j, i, c] = -Kj[i, c]
        # V_x = Q_x - Qux' k ;  V_xx = Q_xx - Qux' Quu^-1 Qux   (with k = Quu^-1 Qu, K = Quu^-1 Qux)
        vec_tmul_add(Qux, kj[:, 0], Qx, -1.0, Vx)
        mat_tmul_add(Qux, Kj, Qxx, -1.0, Vxx)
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
        J = feedback_rollout_cost(p, Uact, dt, limits, task, walls, c_past, t_past, q, R, 0, Xn, Un, ckn, Jn,
                                  X, kff, Kfb, alphas[a])
        if J < J0:
            U[:, :] = Un
            return J0, J, True
    U[:, :] = Uact
    return J0, J0, False


# ---------------------------------------------------------------------------------------------
# The closed loop
# ---------------------------------------------------------------------------------------------


@_template()
def closed_loop(p, x0, n_steps, dt, U0, limits, task, walls, ctl, X_out, U_out, eps_out):
    """Receding-horizon ergodic control on the true plant for n_steps control steps of dt.

    ctl.kind: SAC (its action search every ctl.every steps) or SAC_ILQR (the search every ctl.every steps,
    0: never, then one iLQR step every step). Memory (ctl.memory) and q per horizon (ctl.q_per_horizon:
    q weighs epsilon per horizon's worth of trajectory, so the controller's authority does not fade as
    the memory grows; the adjoint's factor becomes 2q/T). Each command is held for ctl.substeps plant
    RK4 steps of dt/substeps, one output row each (X_out has n_steps*substeps + 1 rows); the controller
    predicts with one RK4 step per dt. Returns (accepted SAC actions, accepted iLQR steps).
    """
    ns = x0.shape[0]
    N, m = U0.shape
    substeps = ctl.substeps
    every = ctl.every
    refine = ctl.kind == SAC_ILQR
    q = ctl.q
    Lam = task.Lambda
    phi = task.phi
    M = Lam.shape[0]
    U = U0.copy()
    has_sets = has_safety_sets(task)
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
    yb = np.empty(task.inv_hd.shape[0])
    n_sac = 0
    n_ilqr = 0
    T = N * dt
    X_out[0, :] = x0
    for step in range(n_steps):
        x = X_out[step * substeps]
        tp = t_past if ctl.memory else 0.0
        scale = (tp + T) / T if ctl.q_per_horizon else 1.0
        search = every > 0 and step % every == 0
        J = 0.0
        if search:
            _, J, ok = sac_plan(p, x, U, dt, limits, task, walls, c_past, tp, q * scale, ctl, Xh, Uh, ckh, Jh)
            if ok:
                n_sac += 1
        if refine:
            _, _, ok = ilqr_refine(p, x, U, dt, limits, task, walls, c_past, tp, q * scale, ctl, Xh, Uh, ckh, Jh,
                                   J, search)
            if ok:
                n_ilqr += 1
        safe_command(x, U[0], limits, task, has_sets, dt, ua, p)
        h = dt / substeps
        for sub in range(substeps):
            row = step * substeps + sub
            U_out[row, :] = ua
            rk4(X_out[row], ua, p, h, X_out[row + 1], k1, k2, k3, k4, tmp)
            update_memory(features_at(X_out[row + 1], p, yb), task, c_past, t_past, h)
            t_past += h
            eps_out[row] = ergodic_metric(c_past, phi, Lam)
        for j in range(N - 1):
            U[j, :] = U[j + 1, :]
        U[N - 1, :] = 0.0
    return n_sac, n_ilqr
