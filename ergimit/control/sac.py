"""Receding-horizon ergodic control by Sequential Action Control (Ansari & Murphey 2016), with memory.

J = q * epsilon(c_k, phi_k) + int (u'Ru/2 + barrier(x)) dt over the horizon, where c_k averages the
whole trajectory so far plus the horizon (Mavrommati et al. 2018). Each cycle: roll the nominal plan
out, sweep the adjoint back (ergodic part divided by t_i + T), find the SAC action
u2* = (Lambda + R)^-1 (Lambda u1 + h'rho alpha_d), pick its time by min ||u2*|| + dJ/dlambda + tau^beta,
and backtrack its duration until the cost really falls (else apply nothing). Limits are met by the
commands: acceleration, speed after one step, and braking room before the track or box edge.
With controller "sac+ilqr" (the cart-pole default) every plan is then refined by one ergodic iLQR step
(`ergimit.control.ilqr`), whose feedback holds the balance SAC's one-step bangs could not.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np

from ..definitions import TaskDefinition
from ..systems import CartPole, DoubleIntegrator
from ..trajectories import Trajectory
from . import cbf, kernels


CONTROLLERS = ("sac", "sac+ilqr")


@dataclass(frozen=True)
class SACConfig:
    """Parameters of ergodic SAC (defaults: the study's cart-pole; see docs/engine.md)."""

    q: float = 1.0e5               # ergodic cost weight
    R: float = 0.01                # control weight (diagonal)
    horizon: float = 2.0           # s, prediction horizon T
    dt: float = 1.0 / 30.0         # s, control and prediction step (the command is held over it)
    substeps: int = 2              # plant RK4 steps (and output rows) per control step: 60 Hz rows
    replan_every: int = 1          # steps between SAC cycles
    gamma: float = -15.0           # alpha_d = gamma * J_init (desired sensitivity), gamma < 0
    beta: float = 1.0              # application-time penalty (tau - t_i)^beta
    duration: float = 0.3          # s, initial action duration before backtracking
    omega: float = 0.55            # duration shrink factor per backtrack
    max_backtracks: int = 6
    barrier_weight: float = 5.0    # weight of the quadratic walls that keep the state in its box
    memory: bool = True            # average over the trajectory so far (Mavrommati et al.)
    q_per_horizon: bool = True     # scale q by (t_i + T) / T: constant authority as memory grows
    explore: float = 1.0           # std of the seeded initial nominal control (breaks symmetry)
    track_soft_margin: float = 3.5  # m (cart-pole): the barrier starts this far inside the track end
    controller: str = "sac+ilqr"   # "sac", or "sac+ilqr": every control step an ergodic iLQR step on SAC's plan
    sac_every: int = 2             # sac+ilqr: SAC's action search every this many control steps (0: never)
    ilqr_mu: float = 1e-3          # sac+ilqr: regularisation added to the iLQR control Hessian
    start_spread: float = 0.01     # rad (cart-pole): the hanging start's theta is pi + U(-s, s), drawn from the seed
    density_weight: float = 0.0    # eta: running penalty on negative density (docs/engine.md); arm: 0.5
    wall_alpha: float = 1.0        # alpha of the walls' barrier h(x_k+1) >= (1 - alpha) h(x_k) (1: hard filter)

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass
class Reconstruction:
    """A closed-loop run: the trajectory (an honest rollout of the plant) and diagnostics."""

    trajectory: Trajectory
    epsilon: np.ndarray        # ergodic metric of the trajectory so far, after each step
    accepted_actions: int
    config: SACConfig


def _limits_and_barriers(plant, space, cfg: SACConfig, bounds=None):
    """Rows of command limits and state barriers for a system (see kernels._limit)."""
    if isinstance(plant, CartPole):
        X = plant.track_half_length - 0.05
        lim = np.array([[2, 3, -X, X, plant.speed_limit, plant.accel_limit, cfg.wall_alpha]], float)
        soft = plant.track_half_length - cfg.track_soft_margin
        vsoft = 0.9 * plant.speed_limit
        td = space.hi[space.names.index("theta_dot")] if "theta_dot" in space.names else np.inf
        bar = [(1, -td, td), (2, -soft, soft), (3, -vsoft, vsoft)]
        return lim, bar
    if isinstance(plant, DoubleIntegrator):
        d = plant.dims
        rows, bar = [], []
        for i in range(d):
            name = plant.state_names[i]
            lo_b, hi_b = bounds[i] if bounds is not None else (
                (space.lo[space.names.index(name)], space.hi[space.names.index(name)])
                if name in space.names else (-np.inf, np.inf))
            rows.append([i, d + i, lo_b, hi_b, plant.speed_limit, plant.accel_limit, cfg.wall_alpha])
            if np.isfinite(lo_b):
                bar.append((i, lo_b, hi_b))
            bar.append((d + i, -0.9 * plant.speed_limit, 0.9 * plant.speed_limit))
        return np.array(rows, float), bar
    raise TypeError(f"no ergodic SAC set-up for {type(plant).__name__}")


def per_dimension_inv_h(basis) -> np.ndarray:
    """1/h_{i,k} per dimension (n, K+1): h_k is their product, so F_k factorises dimension by dimension."""
    L = basis.L[:, None]
    k = np.arange(basis.K + 1)[None, :]
    return 1.0 / np.where(k == 0, np.sqrt(L), np.sqrt(L / 2.0))


def make_spec(definition: TaskDefinition, feat_idx, density_weight: float = 0.0, safety=None, plant=None):
    """The kernels' task tuple: basis tables, phi_k, the density weight eta and the packed safety sets."""
    space, basis = definition.space, definition.basis
    feat_idx = np.asarray(feat_idx, np.int64)
    if safety:
        rows, avoid, params = cbf.pack(safety, plant, basis.Lambda_k.shape[0], feat_idx)
    else:
        rows, avoid, params = (np.zeros((0, cbf.ROW)), np.zeros((0, basis.Lambda_k.shape[0])),
                               np.zeros(3 + 2 * len(feat_idx)))
    return (feat_idx, np.asarray(space.lo, float), basis.L.copy(), np.asarray(space.periodic, np.bool_),
            per_dimension_inv_h(basis), basis.Lambda_k.copy(), np.asarray(definition.phi_k, float),
            float(density_weight), rows, avoid, params)


def reconstruct(definition: TaskDefinition, plant, duration: float, seed: int = 0,
                config: SACConfig | None = None, x0=None, bounds=None, safety=None) -> Reconstruction:
    """Run ergodic SAC on `plant` for `duration` s from x0 (default: the cart-pole hanging at rest).

    `bounds` (double integrator): per-position (lo, hi) box the commands keep the robot inside
    (default: the definition's domain). `safety`: a cbf.SafetySet of keep-outs and learned avoid sets
    that every command is projected onto. The seed draws the hanging start's theta = pi + U(-s, s),
    s = config.start_spread (only when x0 is not given), and the initial nominal control.
    """
    cfg = config or SACConfig()
    if cfg.controller not in CONTROLLERS:
        raise ValueError(f"unknown controller {cfg.controller!r}; known: {', '.join(CONTROLLERS)}")
    if cfg.controller == "sac+ilqr" and (cfg.replan_every != 1 or cfg.sac_every < 0):
        raise ValueError("sac+ilqr plans every control step (replan_every = 1) with sac_every >= 0")
    space = definition.space
    basis = definition.basis
    sys_name = "cartpole" if isinstance(plant, CartPole) else "double_integrator"
    names = plant.state_names
    try:
        feat_idx = np.array([names.index(n) for n in space.names], np.int64)
    except ValueError:
        raise ValueError(f"the definition's features {space.names} are not states of {type(plant).__name__} "
                         f"({', '.join(names)})") from None
    if x0 is None:
        if not isinstance(plant, CartPole):
            raise ValueError("x0 is required for systems other than the cart-pole")
        x0 = plant.hanging
        rng = np.random.default_rng(seed)
        x0[0] += rng.uniform(-cfg.start_spread, cfg.start_spread)
    else:
        rng = np.random.default_rng(seed)
    x0 = np.asarray(x0, float).copy()
    lim, bar = _limits_and_barriers(plant, space, cfg, bounds)
    n_steps = int(round(duration / cfg.dt))
    rows = n_steps * cfg.substeps
    N = max(1, int(round(cfg.horizon / cfg.dt)))
    U0 = np.zeros((N, plant.n_inputs))
    U0[: max(1, N // 4)] = rng.normal(0.0, cfg.explore, size=(1, plant.n_inputs))
    X = np.empty((rows + 1, plant.n_states))
    U = np.empty((rows, plant.n_inputs))
    eps = np.empty(rows)
    bar_idx = np.array([b[0] for b in bar], np.int64)
    bar_lo = np.array([b[1] for b in bar], float)
    bar_hi = np.array([b[2] for b in bar], float)
    bar_w = np.full(len(bar), cfg.barrier_weight)
    spec = make_spec(definition, feat_idx, cfg.density_weight, safety, plant)
    barrier = (bar_idx, bar_lo, bar_hi, bar_w)
    if cfg.controller == "sac+ilqr":
        from . import ilqr
        accepted, _ = ilqr.run_closed_loop(
            kernels.SYSTEM_IDS[sys_name], plant.params, x0, n_steps, cfg.dt, cfg.substeps, U0, lim, spec, cfg.q,
            np.full(plant.n_inputs, cfg.R), barrier, cfg.gamma, cfg.beta, cfg.duration, cfg.omega,
            cfg.max_backtracks, cfg.sac_every, cfg.ilqr_mu, np.array([1.0, 0.5, 0.25]), cfg.memory,
            cfg.q_per_horizon, X, U, eps)
    else:
        accepted = kernels.run_closed_loop(
            kernels.SYSTEM_IDS[sys_name], plant.params, x0, n_steps, cfg.dt, cfg.substeps, max(1, cfg.replan_every),
            U0, lim, spec, cfg.q, np.full(plant.n_inputs, cfg.R), barrier, cfg.gamma, cfg.beta, cfg.duration,
            cfg.omega, cfg.max_backtracks, cfg.memory, cfg.q_per_horizon, X, U, eps)
    t = np.arange(rows + 1) * (cfg.dt / cfg.substeps)
    u_rows = np.vstack([U, np.full((1, plant.n_inputs), np.nan)])
    input_names = ("u",) if plant.n_inputs == 1 else tuple(f"u_{n}" for n in names[: plant.n_inputs])
    traj = Trajectory(t=t, states=X, u=u_rows, state_names=names, input_names=input_names)
    return Reconstruction(traj, eps, int(accepted), cfg)


def with_overrides(cfg: SACConfig, **kw) -> SACConfig:
    """A copy of cfg with the given fields replaced (None values ignored)."""
    return replace(cfg, **{k: v for k, v in kw.items() if v is not None})
