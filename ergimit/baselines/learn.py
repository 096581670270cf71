"""Training the baselines: demonstrations in, a feedback policy out (one interface, `train_baseline`).

A demonstration gives (state, command) pairs: the state of sample i and the command u_i held from t_i to
t_(i+1) (the trajectory format). A demonstration without a recorded command (a rig that logged none) gets
it from its own cart velocity, u_i = (x_dot_(i+1) - x_dot_i) / (t_(i+1) - t_i), which is the command the
plant's x_ddot = u would have needed; a derived command beyond the plant's acceleration limit is no command
the plant accepts (a velocity spike of the recording) and its sample is dropped and counted.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..trajectories import Trajectory
from . import TRAINING_DEFINITION, USES_NEGATIVES, mlp
from .policy import FEATURE_MAPS, KNNPolicy, MLPPolicy, column_stats, map_feature_rows

CARTPOLE_STATES = ("theta", "theta_dot", "x", "x_dot")


@dataclass(frozen=True)
class BCConfig:
    """Behaviour cloning's network and training (both bc and bc-neg; docs/method.md, "Baselines")."""

    hidden: int = 64            # tanh units in each of the two hidden layers
    steps: int = 4000           # Adam steps
    batch: int = 64             # positive samples per step (drawn with replacement)
    lr: float = 1e-3            # Adam's step size
    neg_batch: int = 64         # bc-neg: negative samples per step
    neg_weight: float = 1.0     # bc-neg: lambda, the weight of the hinge
    margin: float = 1.0         # bc-neg: m, in units of the positives' command standard deviation


@dataclass(frozen=True)
class KNNConfig:
    k: int = 5                  # neighbours averaged


@dataclass
class PairSet:
    """(state, command) pairs of a set of demonstrations and what was taken from each."""

    states: np.ndarray
    u: np.ndarray
    demos: list[dict]


def demo_pairs(traj: Trajectory, state_names=CARTPOLE_STATES, input_names=("u",),
               accel_limit: float | None = None) -> tuple[np.ndarray, np.ndarray, dict]:
    """(states (n, d), commands (n, m), note) of one demonstration (module docstring)."""
    idx = [traj.state_names.index(s) for s in state_names]
    states = traj.states[:, idx]
    u = np.column_stack([traj.column(n) for n in input_names])
    note = {"source": Path(traj.source).name if traj.source else "", "samples": len(traj.t), "u": "recorded"}
    if np.isnan(u[:-1]).all() and input_names == ("u",) and "x_dot" in traj.state_names:
        v = traj.column("x_dot")
        u = np.r_[np.diff(v) / np.diff(traj.t), np.nan][:, None]
        note["u"] = "derived from x_dot"
        if accel_limit is not None:
            beyond = np.abs(u[:, 0]) > accel_limit
            note["dropped_beyond_accel_limit"] = int(beyond.sum())
            u[beyond] = np.nan
    keep = np.isfinite(u).all(axis=1)
    note["pairs"] = int(keep.sum())
    return np.ascontiguousarray(states[keep]), np.ascontiguousarray(u[keep]), note


def pair_set(demos: list[Trajectory], **kw) -> PairSet:
    parts = [demo_pairs(d, **kw) for d in demos]
    if not parts:
        return PairSet(np.zeros((0, len(kw.get("state_names", CARTPOLE_STATES)))),
                       np.zeros((0, len(kw.get("input_names", ("u",))))), [])
    return PairSet(np.vstack([p[0] for p in parts]), np.vstack([p[1] for p in parts]), [p[2] for p in parts])


def feature_map_of(state_names) -> str:
    return "cartpole" if tuple(state_names) == CARTPOLE_STATES else "identity"


def train_bc(learner: str, positives: PairSet, negatives: PairSet | None, seed: int, config: BCConfig,
             state_names=CARTPOLE_STATES, input_names=("u",)) -> MLPPolicy:
    """Behaviour cloning (with negatives: the hinge of ergimit.baselines.mlp); seeded and bit-for-bit."""
    if len(positives.states) == 0:
        raise ValueError("behaviour cloning needs at least one (state, command) pair of a positive demonstration")
    fmap = feature_map_of(state_names)
    n_features = len(FEATURE_MAPS.get(fmap, state_names))
    kind = 0 if fmap == "cartpole" else 1
    F = map_feature_rows(kind, positives.states, n_features)
    neg = negatives if negatives is not None and len(negatives.states) else None
    Fn = map_feature_rows(kind, neg.states, n_features) if neg else np.zeros((0, n_features))
    f_mean, f_std = column_stats(np.vstack([F, Fn]) if neg else F)
    u_mean, u_std = column_stats(positives.u)
    Z, T = (F - f_mean) / f_std, (positives.u - u_mean) / u_std
    Zn = (Fn - f_mean) / f_std
    Tn = (neg.u - u_mean) / u_std if neg else np.zeros((0, len(input_names)))
    rng = np.random.default_rng(seed)
    theta = mlp.glorot_init(rng, n_features, config.hidden, len(input_names))
    batches = rng.integers(0, len(Z), size=(config.steps, config.batch))
    neg_batches = (rng.integers(0, len(Zn), size=(config.steps, config.neg_batch)) if neg
                   else np.zeros((config.steps, 0), np.int64))
    losses = np.empty(config.steps)
    mlp.train(theta, Z, T, Zn, Tn, config.hidden, batches, neg_batches, config.lr, config.neg_weight,
              config.margin, losses)
    tail = losses[-max(1, config.steps // 10):]
    training = {"seed": int(seed), **asdict(config), "positive_pairs": int(len(Z)), "negative_pairs": int(len(Zn)),
                "mse_positives": float(mlp.mean_squared_error(theta, Z, T, config.hidden)),
                "loss_last_tenth": float(sum(tail.tolist()) / len(tail)),
                "positives": positives.demos, "negatives": neg.demos if neg else []}
    if not USES_NEGATIVES.get(learner, neg is not None):
        for key in ("neg_batch", "neg_weight", "margin"):
            training.pop(key)
    return MLPPolicy(learner, tuple(state_names), tuple(input_names), fmap, config.hidden, f_mean, f_std,
                     u_mean, u_std, theta, training)


def train_knn(learner: str, positives: PairSet, config: KNNConfig, state_names=CARTPOLE_STATES,
              input_names=("u",)) -> KNNPolicy:
    """k-nearest-neighbour regression: the training pairs themselves, and each state's scale."""
    if len(positives.states) == 0:
        raise ValueError("k-nearest neighbours needs at least one (state, command) pair of a positive demonstration")
    period = np.array([2.0 * np.pi if n == "theta" else 0.0 for n in state_names])
    wrapped = positives.states.copy()
    for j, p in enumerate(period):
        if p > 0:
            wrapped[:, j] = (wrapped[:, j] + 0.5 * p) % p - 0.5 * p
    _, scale = column_stats(wrapped)
    training = {**asdict(config), "positive_pairs": int(len(positives.states)), "positives": positives.demos,
                "scale": "each state's standard deviation over the training states (angles wrapped)"}
    return KNNPolicy(learner, tuple(state_names), tuple(input_names), config.k, scale, period,
                     positives.states.copy(), positives.u.copy(), training)


def train_baseline(learner: str, positives: list[Trajectory], negatives: list[Trajectory], seed: int,
                   bc: BCConfig = BCConfig(), knn: KNNConfig = KNNConfig(), state_names=CARTPOLE_STATES,
                   input_names=("u",), accel_limit: float | None = None):
    """The one interface: demonstrations in, a feedback policy out. A learner that uses no negatives
    (bc, bc-knn) must be given none: its training set is its definition's positives, nothing more."""
    if learner not in TRAINING_DEFINITION:
        raise ValueError(f"unknown baseline {learner!r}; known: {', '.join(TRAINING_DEFINITION)}")
    if negatives and not USES_NEGATIVES[learner]:
        raise ValueError(f"{learner} learns from positives alone; it was given {len(negatives)} negatives")
    if USES_NEGATIVES[learner] and not negatives:
        raise ValueError(f"{learner} learns from positives and negatives; it was given no negatives")
    kw = dict(state_names=state_names, input_names=input_names, accel_limit=accel_limit)
    pos = pair_set(positives, **kw)
    if learner == "bc-knn":
        return train_knn(learner, pos, knn, state_names, input_names)
    return train_bc(learner, pos, pair_set(negatives, **kw) if negatives else None, seed, bc, state_names,
                    input_names)
