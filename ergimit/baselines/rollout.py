"""A policy in closed loop on the cart-pole, exactly as the reconstructions run.

The same plant (RK4, `substeps` steps a control step, one output row each: 60 Hz rows), the same
control step (the reconstructions' `SACConfig.dt`, the command held over it), the same command limits
(acceleration, speed after one step, braking room before the track's ends: `kernels._limit` with the
limit rows of `ergimit.control.sac`), and the same hanging start drawn from the seed,
theta = pi + U(-s, s) with s = `SACConfig.start_spread`. The policy computes the command from the state
at the start of each control step; the plant applies its limited value.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..control import kernels
from ..control.sac import SACConfig, _limits_and_barriers
from ..definitions import cartpole_features
from ..systems import CartPole
from ..trajectories import Trajectory


@njit(cache=True)
def hold_command(sys_id, p, u, lim, dt, substeps, X, U, row):
    """Limit u at X[row] (kernels._limit: the reconstructions' limits) and hold it for `substeps` RK4 steps
    of dt / substeps, filling X[row + 1 .. row + substeps] and U[row .. row + substeps - 1]."""
    ns = X.shape[1]
    m = u.shape[0]
    ua = np.empty(m)
    kernels._limit(X[row], u, lim, dt, ua)
    k1 = np.empty(ns)
    k2 = np.empty(ns)
    k3 = np.empty(ns)
    k4 = np.empty(ns)
    tmp = np.empty(ns)
    h = dt / substeps
    for sub in range(substeps):
        U[row + sub, :] = ua
        kernels._rk4(sys_id, X[row + sub], ua, p, h, X[row + sub + 1], k1, k2, k3, k4, tmp)


def hanging_start(plant: CartPole, seed: int, config: SACConfig) -> np.ndarray:
    """The reconstructions' start for `seed`: hanging at rest, theta = pi + U(-s, s) (the seed's first draw)."""
    x0 = plant.hanging
    x0[0] += np.random.default_rng(seed).uniform(-config.start_spread, config.start_spread)
    return x0


def run_policy(policy, plant: CartPole, duration: float, seed: int, config: SACConfig | None = None) -> Trajectory:
    """`duration` s of `policy` (anything with act(x, out)) on `plant` from the seed's hanging start."""
    cfg = config or SACConfig()
    if not isinstance(plant, CartPole):
        raise TypeError(f"run_policy runs the cart-pole, not {type(plant).__name__}")
    lim, _ = _limits_and_barriers(plant, cartpole_features(), cfg)
    n_steps = int(round(duration / cfg.dt))
    rows = n_steps * cfg.substeps
    X = np.empty((rows + 1, plant.n_states))
    U = np.empty((rows, plant.n_inputs))
    X[0] = hanging_start(plant, seed, cfg)
    p = plant.params
    u = np.empty(plant.n_inputs)
    sys_id = kernels.SYSTEM_IDS["cartpole"]
    for step in range(n_steps):
        row = step * cfg.substeps
        policy.act(X[row], u)
        hold_command(sys_id, p, u, lim, cfg.dt, cfg.substeps, X, U, row)
    t = np.arange(rows + 1) * (cfg.dt / cfg.substeps)
    return Trajectory(t=t, states=X, u=np.vstack([U, np.full((1, plant.n_inputs), np.nan)]),
                      state_names=plant.state_names, input_names=("u",))
