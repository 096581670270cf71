"""A policy in closed loop on the cart-pole, exactly as the reconstructions run.

The same plant (RK4, `substeps` steps a control step, one output row each: 60 Hz rows), the same
control step (the reconstructions' `SACConfig.dt`, the command held over it), the same command limits
(acceleration, speed after one step, braking room before the track's ends: `kernels.limit_command` with
the limit records of `ergimit.control.sac`), and the same hanging start drawn from the seed,
theta = pi + U(-s, s) with s = `SACConfig.start_spread`. The policy computes the command from the state
at the start of each control step; the plant applies its limited value.
"""

from __future__ import annotations

import numpy as np

from ..control import kernels
from ..control.loop import specialise
from ..control.sac import SACConfig, limits_and_walls
from ..definitions import cartpole_features
from ..trajectories import Trajectory


def hold_command(plant, u, lim, dt, substeps, X, U, row):
    """Limit u at X[row] (kernels.limit_command: the reconstructions' limits) and hold it for `substeps` RK4
    steps of dt / substeps (the system's compiled step, as in the reconstructions), filling
    X[row + 1 .. row + substeps] and U[row .. row + substeps - 1]."""
    ua = np.empty(u.shape[0])
    kernels.limit_command(X[row], u, lim, dt, ua)
    step = specialise(type(plant)).rk4_step
    p = plant.params
    h = dt / substeps
    for sub in range(substeps):
        U[row + sub, :] = ua
        step(X[row + sub], ua, p, h, X[row + sub + 1])


def hanging_start(plant, seed: int, config: SACConfig) -> np.ndarray:
    """The reconstructions' start for `seed`: hanging at rest, theta = pi + U(-s, s) (the seed's first draw)."""
    x0 = plant.hanging
    x0[0] += np.random.default_rng(seed).uniform(-config.start_spread, config.start_spread)
    return x0


def run_policy(policy, plant, duration: float, seed: int, config: SACConfig | None = None) -> Trajectory:
    """`duration` s of `policy` (anything with act(x, out)) on `plant` from the seed's hanging start."""
    cfg = config or SACConfig()
    if plant.name != "cartpole":
        raise TypeError(f"run_policy runs the cart-pole, not a {plant.name}")
    lim, _ = limits_and_walls(plant, cartpole_features(), cfg)
    n_steps = int(round(duration / cfg.dt))
    rows = n_steps * cfg.substeps
    X = np.empty((rows + 1, plant.n_states))
    U = np.empty((rows, plant.n_inputs))
    X[0] = hanging_start(plant, seed, cfg)
    u = np.empty(plant.n_inputs)
    for step in range(n_steps):
        row = step * cfg.substeps
        policy.act(X[row], u)
        hold_command(plant, u, lim, cfg.dt, cfg.substeps, X, U, row)
    t = np.arange(rows + 1) * (cfg.dt / cfg.substeps)
    return Trajectory(t=t, states=X, u=np.vstack([U, np.full((1, plant.n_inputs), np.nan)]),
                      state_names=plant.state_names, input_names=("u",))
