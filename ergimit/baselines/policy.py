"""Feedback policies u = pi(x) of the baselines, and their file format (JSON text weights, no pickles).

Two kinds: `MLPPolicy` (behaviour cloning, with or without the negatives' hinge) and `KNNPolicy`
(k-nearest-neighbour regression). Both act through compiled kernels, so that a closed loop computes the
same command bits on every machine, and both round-trip through `save` / `load_policy`: a JSON object

    {"format": "ergimit-policy", "version": 1, "learner": "bc" | "bc-neg" | "bc-knn", "kind": "mlp" | "knn",
     "state_names": [...], "input_names": [...], "features": [...], "training": {...}, ...}

with, for "mlp": "hidden", "feature_mean", "feature_std", "u_mean", "u_std" and "layers" (a list of
{"W": rows of weights, "b": biases}: W1 (H x n_features), W2 (H x H), W3 (n_inputs x H)); the command is
u = u_mean + u_std * (W3 tanh(W2 tanh(W1 z + b1) + b2) + b3), z = (features - feature_mean) / feature_std;
for "knn": "k", "scale", "period" (per state: the period of an angle, 0 for none) and the training pairs
"states" (N x n_states) and "u" (N x n_inputs): u is the mean of the k nearest training commands in the
distance sqrt(sum_i (d_i / scale_i)^2), d_i the difference of state i (wrapped into +-period/2 for an
angle), ties by training order. "training" records the seed, the hyper-parameters and the demonstrations
used. Floats are written as Python's repr (the shortest string that reads back to the same double), so
the same policy always gives the same bytes.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numba import njit

from .. import fpmath as fp
from ..errors import InputError
from ..fileio import atomic_write_text
from . import mlp

FORMAT = "ergimit-policy"
VERSION = 1
# feature maps: how a policy network sees the state. The cart-pole's angle enters as (sin, cos): the
# wrapped angle jumps from +pi to -pi at the hanging start, where every run begins.
FEATURE_MAPS = {"cartpole": ("sin_theta", "cos_theta", "theta_dot", "x", "x_dot")}
_MAP_IDS = {"cartpole": 0, "identity": 1}


@njit(cache=True)
def map_features(kind, x, out):
    """Features of one state: kind 0 the cart-pole's (sin theta, cos theta, theta_dot, x, x_dot), 1 the state."""
    if kind == 0:
        s, c = fp.sincos(x[0])
        out[0] = s
        out[1] = c
        for i in range(1, x.shape[0]):
            out[i + 1] = x[i]
    else:
        for i in range(x.shape[0]):
            out[i] = x[i]


@njit(cache=True)
def map_feature_rows(kind, X, n_features):
    out = np.empty((X.shape[0], n_features))
    for r in range(X.shape[0]):
        map_features(kind, X[r], out[r])
    return out


@njit(cache=True)
def column_stats(X):
    """Mean and standard deviation (population) of each column, summed in row order; a constant column
    gets std 1 (it carries no information, and dividing by 0 would not be finite)."""
    n, d = X.shape
    mean = np.zeros(d)
    std = np.zeros(d)
    for j in range(d):
        acc = 0.0
        for i in range(n):
            acc += X[i, j]
        mean[j] = acc / n
        acc = 0.0
        for i in range(n):
            e = X[i, j] - mean[j]
            acc += e * e
        s = np.sqrt(acc / n)
        std[j] = s if s > 0.0 else 1.0
    return mean, std


@njit(cache=True)
def _mlp_act(theta, H, kind, x, f_mean, f_std, u_mean, u_std, out):
    n_in = f_mean.shape[0]
    m = u_mean.shape[0]
    f = np.empty(n_in)
    map_features(kind, x, f)
    for i in range(n_in):
        f[i] = (f[i] - f_mean[i]) / f_std[i]
    h1 = np.empty(H)
    h2 = np.empty(H)
    y = np.empty(m)
    mlp.forward(theta, n_in, H, m, f, h1, h2, y)
    for o in range(m):
        out[o] = u_mean[o] + u_std[o] * y[o]


@njit(cache=True)
def _knn_act(X, U, scale, period, k, x, out):
    """Mean command of the k nearest training states (strictly nearer first: ties keep training order)."""
    n, d = X.shape
    m = U.shape[1]
    kk = min(k, n)
    best_d = np.full(kk, np.inf)
    best_i = np.full(kk, -1)
    for r in range(n):
        acc = 0.0
        for j in range(d):
            e = x[j] - X[r, j]
            if period[j] > 0.0:
                e = (e + 0.5 * period[j]) % period[j] - 0.5 * period[j]
            e /= scale[j]
            acc += e * e
        if acc < best_d[kk - 1]:
            p = kk - 1
            while p > 0 and acc < best_d[p - 1]:
                best_d[p] = best_d[p - 1]
                best_i[p] = best_i[p - 1]
                p -= 1
            best_d[p] = acc
            best_i[p] = r
    for o in range(m):
        acc = 0.0
        for q in range(kk):
            acc += U[best_i[q], o]
        out[o] = acc / kk


def _floats(a) -> list:
    return np.asarray(a, float).tolist()


@dataclass
class MLPPolicy:
    """Behaviour cloning's network (module docstring); `act(x)` gives the command in state x."""

    learner: str
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    feature_map: str
    hidden: int
    feature_mean: np.ndarray
    feature_std: np.ndarray
    u_mean: np.ndarray
    u_std: np.ndarray
    theta: np.ndarray            # the flat weights, in mlp._views order
    training: dict = field(default_factory=dict)
    kind: str = "mlp"

    @property
    def features(self) -> tuple[str, ...]:
        return FEATURE_MAPS.get(self.feature_map, self.state_names)

    def act(self, x, out=None) -> np.ndarray:
        out = np.empty(len(self.input_names)) if out is None else out
        _mlp_act(self.theta, self.hidden, _MAP_IDS[self.feature_map], np.asarray(x, float), self.feature_mean,
                 self.feature_std, self.u_mean, self.u_std, out)
        return out

    def to_dict(self) -> dict:
        n_in, H, m = len(self.feature_mean), self.hidden, len(self.u_mean)
        W1, b1, W2, b2, W3, b3 = mlp._views(self.theta, n_in, H, m)
        return {"format": FORMAT, "version": VERSION, "learner": self.learner, "kind": self.kind,
                "state_names": list(self.state_names), "input_names": list(self.input_names),
                "feature_map": self.feature_map, "features": list(self.features), "hidden": H,
                "feature_mean": _floats(self.feature_mean), "feature_std": _floats(self.feature_std),
                "u_mean": _floats(self.u_mean), "u_std": _floats(self.u_std),
                "layers": [{"W": _floats(W), "b": _floats(b)} for W, b in ((W1, b1), (W2, b2), (W3, b3))],
                "training": self.training}


@dataclass
class KNNPolicy:
    """k-nearest-neighbour regression of the command on the state (module docstring)."""

    learner: str
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    k: int
    scale: np.ndarray
    period: np.ndarray
    states: np.ndarray
    u: np.ndarray
    training: dict = field(default_factory=dict)
    kind: str = "knn"

    @property
    def features(self) -> tuple[str, ...]:
        return self.state_names

    def act(self, x, out=None) -> np.ndarray:
        out = np.empty(len(self.input_names)) if out is None else out
        _knn_act(self.states, self.u, self.scale, self.period, self.k, np.asarray(x, float), out)
        return out

    def to_dict(self) -> dict:
        return {"format": FORMAT, "version": VERSION, "learner": self.learner, "kind": self.kind,
                "state_names": list(self.state_names), "input_names": list(self.input_names),
                "features": list(self.features), "k": int(self.k), "scale": _floats(self.scale),
                "period": _floats(self.period), "states": _floats(self.states), "u": _floats(self.u),
                "training": self.training}


Policy = MLPPolicy | KNNPolicy


def save_policy(path: str | Path, policy: Policy) -> None:
    """Write the policy as JSON (module docstring), atomically; the same policy gives the same bytes."""
    atomic_write_text(path, json.dumps(policy.to_dict(), separators=(",", ":")) + "\n")


def load_policy(path: str | Path) -> Policy:
    """A policy file back as a policy that acts exactly as the saved one did."""
    path = Path(path)
    try:
        spec = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise InputError(f"{path}: cannot read the policy file ({exc}).") from None
    if not isinstance(spec, dict) or spec.get("format") != FORMAT or spec.get("version") != VERSION:
        raise InputError(f"{path}: not an ergimit policy file (expected \"format\": \"{FORMAT}\", "
                         f"\"version\": {VERSION}).")
    try:
        common = dict(learner=spec["learner"], state_names=tuple(spec["state_names"]),
                      input_names=tuple(spec["input_names"]), training=spec.get("training", {}))
        if spec["kind"] == "mlp":
            layers = spec["layers"]
            theta = np.concatenate([np.concatenate([np.ravel(np.asarray(layer["W"], float)),
                                                    np.asarray(layer["b"], float)]) for layer in layers])
            # _views order is W1, b1, W2, b2, W3, b3: the layers' (W, b) pairs in order
            return MLPPolicy(feature_map=spec["feature_map"], hidden=int(spec["hidden"]),
                             feature_mean=np.asarray(spec["feature_mean"], float),
                             feature_std=np.asarray(spec["feature_std"], float),
                             u_mean=np.asarray(spec["u_mean"], float), u_std=np.asarray(spec["u_std"], float),
                             theta=theta, **common)
        if spec["kind"] == "knn":
            return KNNPolicy(k=int(spec["k"]), scale=np.asarray(spec["scale"], float),
                             period=np.asarray(spec["period"], float),
                             states=np.asarray(spec["states"], float).reshape(-1, len(common["state_names"])),
                             u=np.asarray(spec["u"], float).reshape(-1, len(common["input_names"])), **common)
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"{path}: the policy file is incomplete or malformed ({exc!r}).") from None
    raise InputError(f"{path}: unknown policy kind {spec['kind']!r}; expected mlp or knn.")
