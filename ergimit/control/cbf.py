"""Safety sets as discrete-time control barrier functions (Lerch, Dong & Abraham, ICRA 2023).

A safety set is h(x) >= 0. An action that ergodic SAC proposes is applied, at every step of its
rollout and on the plant, only in the form that keeps h(x_{k+1}) >= (1 - alpha) h(x_k): a clip for
a scalar input (the walls, `systems.braking_bound`), a small projection onto the linearised
condition for a vector input (keep-out discs and boxes, learned avoid sets). Every set is a
function g of position evaluated at the braking stopping point (`systems.stopping_point`, braking
at the acceleration limit), so h = g(stopping point) leaves room to brake (keep-outs are also held at
the position itself, since a curved braking path may cut a region whose stopping point lies outside): h = edge - stopping
point for a wall, distance to a disc's or a box's side for a keep-out, and for a learned set
max(vol phi(s), tau - vol N(s)) (negative where the definition's density is below zero and the
negatives' density is above tau times uniform).

Kernels (numba) work on named records (`records.KEEP_OUT`, the task's avoid fields; see `pack`); `SafetySet`, `load_safety` and `learned_avoid_set`
are the numpy interface.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from numba import njit

from ..errors import InputError
from ..systems import stopping_point
from . import basis, kernel_metric
from .records import BOX, DISC, keep_out_array

PASSES = 4        # projection passes, each over every set, inside the command limits


# ---------------------------------------------------------------------------------------------
# Kernels
# ---------------------------------------------------------------------------------------------


@njit(cache=True)
def _set_value(row, sx, sy):
    """g and its gradient (gx, gy) at the stopping point (sx, sy) of one keep-out (a KEEP_OUT record)."""
    two = row.p2 >= 0
    dx = sx - row.center_x
    dy = sy - row.center_y if two else 0.0
    if row.kind == DISC:
        r = np.sqrt(dx * dx + dy * dy)
        if r < 1e-12:
            return -row.radius_x, 1.0, 0.0
        return r - row.radius_x, dx / r, dy / r
    # box: signed distance to its side (negative inside)
    ox = abs(dx) - row.radius_x
    oy = abs(dy) - row.radius_y if two else -np.inf
    sgx = 1.0 if dx >= 0 else -1.0
    sgy = 1.0 if dy >= 0 else -1.0
    if ox > 0.0 or oy > 0.0:
        px = max(ox, 0.0)
        py = max(oy, 0.0)
        d = np.sqrt(px * px + py * py)
        return d, sgx * px / d, sgy * py / d
    if ox >= oy:
        return ox, sgx, 0.0
    return oy, 0.0, sgy


@njit(cache=True)
def _next_stop(p, v, u, a, dt):
    """Stopping point after one step of constant acceleration u, and d(stopping point)/du."""
    vn = v + u * dt
    pn = p + v * dt + 0.5 * u * dt * dt
    return stopping_point(pn, vn, a), 0.5 * dt * dt + abs(vn) * dt / a


@njit(cache=True)
def _move(u, ui, uj, Gx, Gy, deficit, lo, hi):
    """u += step * G (G restricted to the inputs not held at a limit in G's direction), then clipped."""
    if (Gx > 0.0 and u[ui] >= hi[ui]) or (Gx < 0.0 and u[ui] <= lo[ui]):
        Gx = 0.0
    if uj >= 0 and ((Gy > 0.0 and u[uj] >= hi[uj]) or (Gy < 0.0 and u[uj] <= lo[uj])):
        Gy = 0.0
    G2 = Gx * Gx + Gy * Gy
    if G2 <= 0.0:
        return
    step = deficit / G2
    u[ui] = min(max(u[ui] + step * Gx, lo[ui]), hi[ui])
    if uj >= 0:
        u[uj] = min(max(u[uj] + step * Gy, lo[uj]), hi[uj])


@njit(cache=True)
def project_keep_outs(x, u, rows, dt, lo, hi):
    """One pass: move u (in place, inside [lo, hi]) onto h(x_{k+1}) >= (1 - alpha) h(x_k) for each keep-out row."""
    for s in range(rows.shape[0]):
        row = rows[s]
        a = row.accel
        two = row.p2 >= 0
        sx0 = stopping_point(x[row.p1], x[row.v1], a)
        sy0 = 0.0
        if two:
            sy0 = stopping_point(x[row.p2], x[row.v2], a)
        h0, _, _ = _set_value(row, sx0, sy0)
        sx, dsx = _next_stop(x[row.p1], x[row.v1], u[row.u1], a, dt)
        sy, dsy = 0.0, 0.0
        if two:
            sy, dsy = _next_stop(x[row.p2], x[row.v2], u[row.u2], a, dt)
        h1, gx, gy = _set_value(row, sx, sy)
        b = (1.0 - row.alpha) * h0
        if h1 >= b:
            continue
        _move(u, row.u1, row.u2 if two else -1, gx * dsx, gy * dsy, b - h1, lo, hi)


@njit(cache=True)
def _learned_value(x, task, coef, cos_t, dsin_t, z, dz, work, grad):
    """Value of vol * sum_k coef_k F_k at the features of x, and its gradient in each feature (grad)."""
    if task.kind == kernel_metric.KERNEL:
        return kernel_metric.learned_value(x, task, coef, grad)
    basis.tables(x, task.feat_idx, task.lo, task.L, task.periodic, task.inv_hd, z, dz, cos_t, dsin_t)
    return basis.gradient(coef, cos_t, dsin_t, work, grad)


@njit(cache=True)
def project_learned(x, u, task, dt, lo, hi):
    """One pass onto the learned barrier g(s) = max(A(s), tau - B(s)) at the stopping point s (task.avoid)."""
    avoid = task.avoid
    feat_idx = task.feat_idx
    vel = task.avoid_velocity
    inp = task.avoid_input
    n, K1 = task.inv_hd.shape
    M = avoid.shape[1]
    tau, alpha, a = task.avoid_threshold, task.avoid_alpha, task.avoid_accel
    cos_t = np.empty((n, K1))
    dsin_t = np.empty((n, K1))
    work = np.empty(M)
    z = np.empty(n)
    dz = np.empty(n)
    gA = np.empty(n)
    gB = np.empty(n)
    dsdu = np.empty(n)
    xs = x.copy()
    for i in range(n):
        xs[feat_idx[i]] = stopping_point(x[feat_idx[i]], x[vel[i]], a)
    A = _learned_value(xs, task, avoid[0], cos_t, dsin_t, z, dz, work, gA)
    B = _learned_value(xs, task, avoid[1], cos_t, dsin_t, z, dz, work, gB)
    h0 = max(A, tau - B)
    for i in range(n):
        p = feat_idx[i]
        s, ds = _next_stop(x[p], x[vel[i]], u[inp[i]], a, dt)
        xs[p] = s
        dsdu[i] = ds
    A = _learned_value(xs, task, avoid[0], cos_t, dsin_t, z, dz, work, gA)
    B = _learned_value(xs, task, avoid[1], cos_t, dsin_t, z, dz, work, gB)
    b = (1.0 - alpha) * h0
    if A >= tau - B:
        h1 = A
        for i in range(n):
            gA[i] = gA[i] * dsdu[i]
    else:
        h1 = tau - B
        for i in range(n):
            gA[i] = -gB[i] * dsdu[i]
    if h1 >= b:
        return
    for i in range(n):
        ui = inp[i]
        if (gA[i] > 0.0 and u[ui] >= hi[ui]) or (gA[i] < 0.0 and u[ui] <= lo[ui]):
            gA[i] = 0.0
    G2 = 0.0
    for i in range(n):
        G2 += gA[i] * gA[i]
    if G2 <= 0.0:
        return
    step = (b - h1) / G2
    for i in range(n):
        ui = inp[i]
        u[ui] = min(max(u[ui] + step * gA[i], lo[ui]), hi[ui])


# ---------------------------------------------------------------------------------------------
# numpy interface
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Disc:
    """Keep out of the disc |p - center| < radius (p: two position states, by name)."""

    center: dict
    radius: float


@dataclass(frozen=True)
class Box:
    """Keep out of the box lo < p < hi (p: one or two position states, by name)."""

    lo: dict
    hi: dict


@dataclass(frozen=True)
class LearnedSet:
    """Avoid where vol*phi < 0 and vol*N > tau (phi: the definition, N: its negatives, same basis)."""

    phi_k: np.ndarray
    negatives_k: np.ndarray
    volume: float
    threshold: float = 1.0


@dataclass(frozen=True)
class SafetySet:
    """Declared keep-outs and an optional learned avoid set, each a barrier with parameter alpha."""

    keep_out: tuple = ()
    learned: LearnedSet | None = None
    alpha: float = 0.5

    def __bool__(self) -> bool:
        return bool(self.keep_out) or self.learned is not None


def disc(center, radius: float, names=("x", "y")) -> Disc:
    return Disc(dict(zip(names, map(float, center))), float(radius))


def _axis(plant, name: str, source: str):
    """(position, velocity, input, braking acceleration) of a position state: one that an input limit moves."""
    names = plant.state_names
    axes = {lim.position: lim for lim in plant.input_limits() if lim.position is not None}
    if name not in axes:
        raise InputError(f"{source}: {name!r} is not a position state of the plant; the position states are "
                         f"{', '.join(axes) or 'none'}.")
    lim = axes[name]
    return names.index(name), names.index(lim.velocity), plant.input_names.index(lim.input), float(lim.bound)


def pack(safety: SafetySet | None, plant, spec_len: int, feat_idx, source: str = "safety", feature_map=None) -> dict:
    """The safety fields of a `records.Task`: keep-out rows (KEEP_OUT) and the learned avoid set."""
    if feature_map is not None and safety is not None and safety.learned is not None:
        raise InputError(f"{source}: a learned avoid set needs features that are positions of a double integrator; "
                         f"the feature map {feature_map.name!r} is not one.")
    rows = []
    if feature_map is not None:   # keep-outs over the features y(x): p1, p2 index y (loop.project_mapped_keep_outs)
        for s in (safety.keep_out if safety else ()):
            names = list(s.center if isinstance(s, Disc) else s.lo)
            bad = [n for n in names if n not in feature_map.names]
            if bad:
                raise InputError(f"{source}: {bad[0]!r} is not a feature of the definition's feature map "
                                 f"{feature_map.name!r} ({', '.join(feature_map.names)}); keep-outs of a task over "
                                 f"mapped features are regions of those features.")
            idx = [feature_map.names.index(n) for n in names]
            if isinstance(s, Disc):
                (_, c1), (_, c2) = list(s.center.items())
                rows.append([DISC, idx[0], -1, -1, idx[1], -1, -1, c1, c2, s.radius, 0.0, safety.alpha, 1.0])
            else:
                c = [(s.lo[n] + s.hi[n]) / 2 for n in names]
                r = [(s.hi[n] - s.lo[n]) / 2 for n in names]
                two = len(names) == 2
                rows.append([BOX, idx[0], -1, -1, idx[1] if two else -1, -1, -1, c[0], c[1] if two else 0.0, r[0],
                             r[1] if two else 0.0, safety.alpha, 1.0])
        safety_states = ()
    else:
        safety_states = safety.keep_out if safety else ()
    for s in safety_states:
        if isinstance(s, Disc):
            (n1, c1), (n2, c2) = list(s.center.items())
            ax1, ax2 = _axis(plant, n1, source), _axis(plant, n2, source)
            rows.append([DISC, *ax1[:3], *ax2[:3], c1, c2, s.radius, 0.0, safety.alpha, min(ax1[3], ax2[3])])
        else:
            names = list(s.lo)
            axes = [_axis(plant, n, source) for n in names]
            c = [(s.lo[n] + s.hi[n]) / 2 for n in names]
            r = [(s.hi[n] - s.lo[n]) / 2 for n in names]
            a = min(ax[3] for ax in axes)
            if len(names) == 1:
                rows.append([BOX, *axes[0][:3], -1, -1, -1, c[0], 0.0, r[0], 0.0, safety.alpha, a])
            else:
                rows.append([BOX, *axes[0][:3], *axes[1][:3], c[0], c[1], r[0], r[1], safety.alpha, a])
    # each region twice: at the stopping point (room to brake) and at the position itself (the way there)
    out = {"keep_outs": keep_out_array(rows + [r[:12] + [np.inf] for r in rows])}
    n = len(feat_idx)
    if safety is not None and safety.learned is not None:
        ls = safety.learned
        axes = [_axis(plant, plant.state_names[f], source) for f in feat_idx]
        out.update(avoid=np.vstack([ls.volume * np.asarray(ls.phi_k, float),
                                    ls.volume * np.asarray(ls.negatives_k, float)]),
                   avoid_threshold=float(ls.threshold), avoid_alpha=float(safety.alpha),
                   avoid_accel=min(ax[3] for ax in axes),
                   avoid_velocity=np.array([ax[1] for ax in axes], np.int64),
                   avoid_input=np.array([ax[2] for ax in axes], np.int64))
    else:
        out.update(avoid=np.zeros((0, spec_len)), avoid_threshold=0.0, avoid_alpha=0.0, avoid_accel=0.0,
                   avoid_velocity=np.zeros(n, np.int64), avoid_input=np.zeros(n, np.int64))
    return out


def learned_avoid_set(definition, negatives_k, threshold: float = 1.0) -> LearnedSet:
    """The learned avoid set of a posneg definition from its negatives' coefficients N_k (same basis)."""
    return LearnedSet(np.asarray(definition.phi_k, float), np.asarray(negatives_k, float),
                      float(definition.basis.volume), float(threshold))


def _point(value, key: str, source: str) -> dict:
    if not isinstance(value, dict) or not value:
        raise InputError(f"{source}: {key} must map position names to numbers, e.g. {{x: 0.5, y: 0.0}}.")
    out = {}
    for name, v in value.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
            raise InputError(f"{source}: {key}.{name} must be a finite number, got {v!r}.")
        out[str(name)] = float(v)
    return out


def safety_from_dict(spec, source: str = "safety") -> SafetySet:
    """Keep-out regions from a mapping {alpha: 0.5, keep_out: [{disc: ...} | {box: ...}, ...]}."""
    if not isinstance(spec, dict):
        raise InputError(f"{source}: expected a mapping with a keep_out list, got {type(spec).__name__}.")
    unknown = set(spec) - {"alpha", "keep_out"}
    if unknown:
        raise InputError(f"{source}: unknown key {sorted(unknown)[0]!r}; the keys are alpha and keep_out.")
    alpha = spec.get("alpha", 0.5)
    if isinstance(alpha, bool) or not isinstance(alpha, (int, float)) or not 0.0 < alpha <= 1.0:
        raise InputError(f"{source}: alpha must be a number in (0, 1], got {alpha!r}.")
    items = spec.get("keep_out")
    if not isinstance(items, list) or not items:
        raise InputError(f"{source}: keep_out must be a non-empty list of regions ({{disc: ...}} or {{box: ...}}).")
    regions = []
    for i, item in enumerate(items):
        where = f"{source}: keep_out[{i}]"
        if not isinstance(item, dict) or len(item) != 1 or next(iter(item)) not in ("disc", "box"):
            raise InputError(f"{where} must be one mapping, either {{disc: {{center, radius}}}} or {{box: {{lo, hi}}}}.")
        kind, body = next(iter(item.items()))
        if not isinstance(body, dict):
            raise InputError(f"{where}: the {kind} must be a mapping.")
        need = {"disc": {"center", "radius"}, "box": {"lo", "hi"}}[kind]
        if set(body) != need:
            raise InputError(f"{where}: a {kind} has exactly the keys {', '.join(sorted(need))}; "
                             f"found {', '.join(sorted(map(str, body))) or 'none'}.")
        if kind == "disc":
            center = _point(body["center"], "center", where)
            r = body["radius"]
            if len(center) != 2:
                raise InputError(f"{where}: a disc's center names two position states, found {len(center)}.")
            if isinstance(r, bool) or not isinstance(r, (int, float)) or not (np.isfinite(r) and r > 0):
                raise InputError(f"{where}: radius must be a positive number, got {r!r}.")
            regions.append(Disc(center, float(r)))
        else:
            lo, hi = _point(body["lo"], "lo", where), _point(body["hi"], "hi", where)
            if set(lo) != set(hi) or len(lo) > 2:
                raise InputError(f"{where}: lo and hi must name the same one or two position states.")
            bad = [n for n in lo if not lo[n] < hi[n]]
            if bad:
                raise InputError(f"{where}: lo.{bad[0]} must be below hi.{bad[0]}.")
            regions.append(Box(lo, {n: hi[n] for n in lo}))
    return SafetySet(keep_out=tuple(regions), alpha=float(alpha))


def load_safety(path) -> SafetySet:
    """Read a keep-out YAML file (see docs/engine.md, "Safety sets")."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"{path}: cannot read the safety file ({exc.strerror}).") from None
    try:
        spec = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise InputError(f"{path}: not valid YAML ({str(exc).splitlines()[0]}).") from None
    return safety_from_dict(spec, source=str(path))


def check_against(safety: SafetySet, plant, source: str = "safety", feature_map=None) -> None:
    """Refuse keep-outs over states the plant cannot move, or over what is not a feature of the task's
    feature map (one sentence naming the file)."""
    if feature_map is not None:
        pack(safety, plant, 1, np.arange(len(feature_map.names)), source, feature_map)
        return
    for s in safety.keep_out:
        for name in (s.center if isinstance(s, Disc) else s.lo):
            _axis(plant, name, source)
