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
from ..trajectories import Trajectory
from . import cbf, records

__all__ = ["CONTROLLERS", "Reconstruction", "SACConfig", "reconstruct", "with_overrides"]


CONTROLLERS = ("sac", "sac+ilqr")


@dataclass(frozen=True)
class SACConfig:
    """Parameters of ergodic SAC (defaults: the study's cart-pole; see docs/engine.md).

    Parameters
    ----------
    q : float
        Ergodic cost weight.
    R : float
        Control weight (diagonal).
    horizon : float
        Prediction horizon T, s.
    dt : float
        Control and prediction step, s (the command is held over it).
    substeps : int
        Plant RK4 steps (and output rows) per control step.
    replan_every : int
        Control steps between SAC cycles.
    gamma : float
        Desired sensitivity alpha_d = gamma * J_init, gamma < 0.
    beta : float
        Application-time penalty (tau - t_i)^beta.
    duration : float
        Initial action duration before backtracking, s.
    omega : float
        Duration shrink factor per backtrack.
    max_backtracks : int
        Backtracks of the action duration.
    barrier_weight : float
        Weight of the quadratic walls that keep the state in its box.
    memory : bool
        Average over the trajectory so far (Mavrommati et al.).
    q_per_horizon : bool
        Scale q by (t_i + T) / T: constant authority as memory grows.
    explore : float
        Standard deviation of the seeded initial nominal control (breaks symmetry).
    track_soft_margin : float
        m (cart-pole): the barrier starts this far inside the track end.
    controller : str
        ``"sac"``, or ``"sac+ilqr"``: every control step an ergodic iLQR step on SAC's plan.
    sac_every : int
        sac+ilqr: SAC's action search every this many control steps (0: never).
    ilqr_mu : float
        sac+ilqr: regularisation added to the iLQR control Hessian.
    start_spread : float
        rad (cart-pole): the hanging start's theta is pi + U(-s, s), drawn from the seed.
    density_weight : float
        eta: running penalty on negative density.
    wall_alpha : float
        alpha of the walls' barrier h(x_k+1) >= (1 - alpha) h(x_k) (1: hard filter).

    Examples
    --------
    >>> SACConfig().horizon
    2.0
    >>> SACConfig(controller="sac").controller
    'sac'
    """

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
    """A closed-loop run: the trajectory (an honest rollout of the plant) and diagnostics.

    Parameters
    ----------
    trajectory : ergimit.trajectories.Trajectory
        The states and commands, `substeps` rows a control step.
    epsilon : numpy.ndarray
        The ergodic metric of the trajectory so far, one value a control step.
    accepted_actions : int
        SAC actions accepted over the run.
    config : SACConfig
        The settings the run used.

    Examples
    --------
    >>> from ergimit.definitions import upright
    >>> from ergimit.systems import load_plant
    >>> run = reconstruct(upright(), load_plant(), duration=0.5, seed=0, config=SACConfig(controller="sac"))
    >>> run.trajectory.t.shape, run.epsilon.shape
    ((31,), (30,))
    """

    trajectory: Trajectory
    epsilon: np.ndarray        # ergodic metric of the trajectory so far, after each step
    accepted_actions: int
    config: SACConfig


def limits_and_walls(plant, space, cfg: SACConfig, bounds=None):
    """The system's input limits as a LIMIT array (walls' alpha from cfg) and its soft walls as a Walls record."""
    names = plant.state_names
    by_input = {lim.input: lim for lim in plant.input_limits(space, bounds)}
    rows = []
    for u in plant.input_names:
        lim = by_input[u]
        rows.append((names.index(lim.position) if lim.position is not None else -1,
                     names.index(lim.velocity) if lim.velocity is not None else -1,
                     lim.lo, lim.hi, lim.speed, lim.bound, cfg.wall_alpha))
    walls = plant.walls(space, cfg, bounds)
    return records.limits_array(rows), records.Walls(
        np.array([names.index(w.state) for w in walls], np.int64), np.array([w.lo for w in walls], float),
        np.array([w.hi for w in walls], float), np.full(len(walls), cfg.barrier_weight))


def per_dimension_inv_h(basis) -> np.ndarray:
    """1/h_{i,k} per dimension (n, K+1): h_k is their product, so F_k factorises dimension by dimension."""
    L = basis.L[:, None]
    k = np.arange(basis.K + 1)[None, :]
    return 1.0 / np.where(k == 0, np.sqrt(L), np.sqrt(L / 2.0))


def make_task(definition: TaskDefinition, feat_idx, density_weight: float = 0.0, safety=None, plant=None):
    """The kernels' task record: basis tables, phi_k, the density weight eta and the safety sets."""
    space, basis = definition.space, definition.basis
    feat_idx = np.asarray(feat_idx, np.int64)
    M = basis.Lambda_k.shape[0]
    if safety:
        sets = cbf.pack(safety, plant, M, feat_idx, feature_map=None if plant is None else
                        feature_map_of(definition, plant))
    else:
        sets = cbf.pack(None, None, M, feat_idx)
    n = len(space.names)
    if definition.representation == "kernel":   # ergimit.control.kernel_metric; inv_hd is not read
        kernel = dict(kind=1, freq=basis.freq.copy(), dw=basis.dw.copy(), kscale=float(basis.scale),
                      omega=basis.omega.copy())
        inv_hd = np.ones((n, 1))
    else:
        kernel = dict(kind=0, freq=np.zeros((0, n), np.int64), dw=np.zeros(n), kscale=0.0, omega=np.zeros((0, n)))
        inv_hd = per_dimension_inv_h(basis)
    return records.Task(feat_idx, np.asarray(space.lo, float), basis.L.copy(), np.asarray(space.periodic, np.bool_),
                        inv_hd, basis.Lambda_k.copy(), np.asarray(definition.phi_k, float),
                        float(density_weight), **sets, **kernel)


def controller_record(cfg: SACConfig, n_inputs: int) -> records.Controller:
    """The closed loop's settings from a SACConfig."""
    ilqr = cfg.controller == "sac+ilqr"
    return records.Controller(records.SAC_ILQR if ilqr else records.SAC,
                              int(cfg.sac_every) if ilqr else max(1, int(cfg.replan_every)), float(cfg.q),
                              np.full(n_inputs, cfg.R), float(cfg.gamma), float(cfg.beta), float(cfg.duration),
                              float(cfg.omega), int(cfg.max_backtracks), float(cfg.ilqr_mu),
                              np.array([1.0, 0.5, 0.25]), bool(cfg.memory), bool(cfg.q_per_horizon),
                              int(cfg.substeps))


def feature_indices(definition: TaskDefinition, plant) -> np.ndarray:
    """Which states the definition's features are, or 0..n-1 over the features y(x) of a feature map the
    plant names (refused in one sentence if they are neither)."""
    space = definition.space
    if space.map is not None:
        if getattr(definition, "representation", "spectral") == "kernel":
            raise ValueError(f"the definition's features are the feature map {space.map!r}, which the controller "
                             f"reads in the spectral representation only (learn it without --representation kernel)")
        try:
            space.bind(plant)
        except Exception as exc:   # InputError: its sentence, without the file (the caller names it)
            raise ValueError(str(exc).rstrip(".")) from None
        return np.arange(len(space.names), dtype=np.int64)
    names = plant.state_names
    try:
        return np.array([names.index(n) for n in space.names], np.int64)
    except ValueError:
        raise ValueError(f"the definition's features {space.names} are not states of the "
                         f"{plant.name} system ({', '.join(names)})") from None


def feature_map_of(definition: TaskDefinition, plant):
    """The plant's FeatureMap the definition's features are (None: they are states)."""
    return None if definition.space.map is None else plant.feature_map(definition.space.map)


def reconstruct(definition: TaskDefinition, plant, duration: float, seed: int = 0,
                config: SACConfig | None = None, x0=None, bounds=None, safety=None) -> Reconstruction:
    """Run ergodic control on `plant` for `duration` s from x0 (default: the system's start, perturbed by the seed).

    The seed draws the start's perturbation (the cart-pole's hanging theta = pi + U(-s, s),
    s = config.start_spread; only when x0 is not given) and the initial nominal control.

    Parameters
    ----------
    definition : ergimit.definitions.TaskDefinition
        The task: the distribution the run's time-average should match.
    plant : ergimit.systems.System
        The system to control (`ergimit.systems.load_plant`).
    duration : float
        Seconds to run.
    seed : int
        Seed of the start's perturbation and the initial nominal control.
    config : SACConfig, optional
        The controller's settings (default `SACConfig()`).
    x0 : array_like, optional
        The start state (default: the system's start, perturbed by the seed).
    bounds : sequence of (float, float), optional
        Systems with position limits (e.g. the double integrator): the per-position (lo, hi) box the
        commands keep the robot inside (default: the definition's domain).
    safety : ergimit.control.cbf.SafetySet, optional
        Keep-outs and learned avoid sets that every command is projected onto.

    Returns
    -------
    Reconstruction

    Examples
    --------
    >>> from ergimit.definitions import upright
    >>> from ergimit.systems import load_plant
    >>> run = reconstruct(upright(), load_plant(), duration=0.5, seed=0, config=SACConfig(controller="sac"))
    >>> run.trajectory.state_names
    ('theta', 'theta_dot', 'x', 'x_dot')
    """
    cfg = config or SACConfig()
    if cfg.controller not in CONTROLLERS:
        raise ValueError(f"unknown controller {cfg.controller!r}; known: {', '.join(CONTROLLERS)}")
    if cfg.controller == "sac+ilqr" and (cfg.replan_every != 1 or cfg.sac_every < 0):
        raise ValueError("sac+ilqr plans every control step (replan_every = 1) with sac_every >= 0")
    names = plant.state_names
    feat_idx = feature_indices(definition, plant)
    rng = np.random.default_rng(seed)
    if x0 is None:
        x0 = plant.perturbed_start(rng, cfg.start_spread)
    x0 = np.asarray(x0, float).copy()
    limits, walls = limits_and_walls(plant, definition.space, cfg, bounds)
    n_steps = int(round(duration / cfg.dt))
    rows = n_steps * cfg.substeps
    N = max(1, int(round(cfg.horizon / cfg.dt)))
    m = plant.n_inputs
    U0 = np.zeros((N, m))
    U0[: max(1, N // 4)] = rng.normal(0.0, cfg.explore, size=(1, m))
    X = np.empty((rows + 1, plant.n_states))
    U = np.empty((rows, m))
    eps = np.empty(rows)
    task = make_task(definition, feat_idx, cfg.density_weight, safety, plant)
    n_sac, _ = plant.kernels(feature_map_of(definition, plant)).closed_loop(plant._p(), x0, n_steps, cfg.dt, U0, limits, task, walls,
                                           controller_record(cfg, m), X, U, eps)
    t = np.arange(rows + 1) * (cfg.dt / cfg.substeps)
    u_rows = np.vstack([U, np.full((1, m), np.nan)])
    traj = Trajectory(t=t, states=X, u=u_rows, state_names=names, input_names=plant.input_names)
    return Reconstruction(traj, eps, int(n_sac), cfg)


def with_overrides(cfg: SACConfig, **kw) -> SACConfig:
    """A copy of `cfg` with the given fields replaced (None values ignored).

    Parameters
    ----------
    cfg : SACConfig
        The settings to start from.
    **kw
        Fields of SACConfig and their new values; a value None keeps the field's.

    Returns
    -------
    SACConfig

    Examples
    --------
    >>> cfg = with_overrides(SACConfig(), horizon=1.0, q=None)
    >>> cfg.horizon, cfg.q
    (1.0, 100000.0)
    """
    return replace(cfg, **{k: v for k, v in kw.items() if v is not None})
