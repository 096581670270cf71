"""Control-affine systems x_dot = g(x) + h(x) u: the study's cart-pole and an n-D double integrator.

Each system has a plain numpy interface (f, dfdx, h) for readers and tests, and compiled kernels
(numba) that the ergodic controller and the simulators call in their hot loops. Plant parameters
come from a small YAML file; `load_plant()` with no path gives the study's cart-pole.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from importlib import resources
from pathlib import Path

import numpy as np
import yaml
from numba import njit

from . import fpmath as fp
from .errors import InputError
from .yamlio import safe_load, yaml_problem

# ---------------------------------------------------------------------------------------------
# Compiled kernels. `p` is the parameter vector of the system (see each class's `params`).
# ---------------------------------------------------------------------------------------------


@njit(cache=True)
def cartpole_f(x, u, p, out):
    """Cart-pole drift plus input: theta_ddot = (g/l) sin th - b th_dot - (u/l) cos th, x_ddot = u.

    p = [g/l, b = B/(m l^2), 1/l]; x = [theta, theta_dot, x_c, x_c_dot]; u has one entry.
    """
    s, c = fp.sincos(x[0])
    out[0] = x[1]
    out[1] = p[0] * s - p[1] * x[1] - p[2] * c * u[0]
    out[2] = x[3]
    out[3] = u[0]


@njit(cache=True)
def cartpole_dfdx(x, u, p, out):
    """Jacobian df/dx of the cart-pole (4 x 4)."""
    out[:, :] = 0.0
    out[0, 1] = 1.0
    out[1, 0] = p[0] * fp.cos(x[0]) + p[2] * fp.sin(x[0]) * u[0]
    out[1, 1] = -p[1]
    out[2, 3] = 1.0


@njit(cache=True)
def cartpole_h(x, p, out):
    """Input matrix h(x) = [0, -cos(theta)/l, 0, 1]^T (4 x 1)."""
    out[0, 0] = 0.0
    out[1, 0] = -p[2] * fp.cos(x[0])
    out[2, 0] = 0.0
    out[3, 0] = 1.0


@njit(cache=True)
def double_integrator_f(x, u, p, out):
    """n-D double integrator, x = [positions (n), velocities (n)], u = accelerations (n)."""
    n = u.shape[0]
    for i in range(n):
        out[i] = x[n + i]
        out[n + i] = u[i]


@njit(cache=True)
def double_integrator_dfdx(x, u, p, out):
    """Jacobian df/dx of the double integrator (2n x 2n)."""
    n = u.shape[0]
    out[:, :] = 0.0
    for i in range(n):
        out[i, n + i] = 1.0


@njit(cache=True)
def double_integrator_h(x, p, out):
    """Input matrix of the double integrator: [0; I] (2n x n)."""
    n = out.shape[1]
    out[:, :] = 0.0
    for i in range(n):
        out[n + i, i] = 1.0


# ---------------------------------------------------------------------------------------------
# Braking room: the one formula for a position limit on a double-integrator axis (the cart on its
# track, the arm's end effector in its box, a keep-out's side). Used by the controller's barrier
# functions, the simulated operators and the recorder alike.
# ---------------------------------------------------------------------------------------------


@njit(cache=True)
def stopping_point(pos, vel, a):
    """Where an axis moving at vel stops when braking at a: pos + vel |vel| / (2 a)."""
    return pos + vel * abs(vel) / (2.0 * a)


@njit(cache=True)
def braking_room(pos, vel, edge, a):
    """h = room left before an upper limit `edge` minus the braking distance at a: edge - stopping point."""
    return edge - stopping_point(pos, vel, a)


@njit(cache=True)
def braking_bound(pos, vel, edge, a, dt, alpha):
    """Largest acceleration u, held over dt, that keeps h(x_{k+1}) >= (1 - alpha) h(x_k), h = braking_room.

    The step is exact for constant u: pos' = pos + (vel + w) dt / 2 with w = vel + u dt, so with
    gap = edge' - pos - vel dt / 2 (edge' = edge - (1 - alpha) h(x_k)) the end-of-step speed w solves
    w dt / 2 + w^2 / (2a) = gap. With no room left (gap < 0) the axis must come back to edge' within
    the step, w = 2 gap / dt (stricter than the stopping point alone, which would let the position
    stay beyond the edge while moving back). alpha = 1 is the hard filter h(x_{k+1}) >= 0.
    """
    edge_eff = edge - (1.0 - alpha) * braking_room(pos, vel, edge, a)
    gap = edge_eff - pos - 0.5 * vel * dt
    if gap < 0.0:
        w = 2.0 * gap / dt
    else:
        w = a * (-0.5 * dt + np.sqrt(0.25 * dt * dt + 2.0 * gap / a))
    return (w - vel) / dt


def _make_rk4(f):
    @njit(cache=True)
    def rk4_step(x, u, p, dt, out):
        """One classic Runge-Kutta 4 step of x_dot = f(x, u) with u held over dt."""
        n = x.shape[0]
        k1 = np.empty(n)
        k2 = np.empty(n)
        k3 = np.empty(n)
        k4 = np.empty(n)
        tmp = np.empty(n)
        f(x, u, p, k1)
        for i in range(n):
            tmp[i] = x[i] + 0.5 * dt * k1[i]
        f(tmp, u, p, k2)
        for i in range(n):
            tmp[i] = x[i] + 0.5 * dt * k2[i]
        f(tmp, u, p, k3)
        for i in range(n):
            tmp[i] = x[i] + dt * k3[i]
        f(tmp, u, p, k4)
        for i in range(n):
            out[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])

    return rk4_step


cartpole_rk4 = _make_rk4(cartpole_f)
double_integrator_rk4 = _make_rk4(double_integrator_f)


# ---------------------------------------------------------------------------------------------
# Systems
# ---------------------------------------------------------------------------------------------


class _System:
    """Shared numpy interface over the compiled kernels of a control-affine system."""

    n_states: int
    n_inputs: int
    state_names: tuple[str, ...]
    _f = _dfdx = _h = _rk4 = None

    @property
    def params(self) -> np.ndarray:
        raise NotImplementedError

    def f(self, x, u) -> np.ndarray:
        """x_dot = g(x) + h(x) u."""
        out = np.empty(self.n_states)
        type(self)._f(np.asarray(x, float), np.atleast_1d(np.asarray(u, float)), self.params, out)
        return out

    def dfdx(self, x, u) -> np.ndarray:
        out = np.empty((self.n_states, self.n_states))
        type(self)._dfdx(np.asarray(x, float), np.atleast_1d(np.asarray(u, float)), self.params, out)
        return out

    def h(self, x) -> np.ndarray:
        out = np.empty((self.n_states, self.n_inputs))
        type(self)._h(np.asarray(x, float), self.params, out)
        return out

    def step(self, x, u, dt: float) -> np.ndarray:
        """One RK4 step with u held constant over dt (the plant as simulated everywhere in ergimit)."""
        out = np.empty(self.n_states)
        type(self)._rk4(np.asarray(x, float), np.atleast_1d(np.asarray(u, float)), self.params, float(dt), out)
        return out

    def rollout(self, x0, u, dt: float) -> np.ndarray:
        """States x_0..x_N from holding each u[i] over one step dt; u has shape (N, n_inputs)."""
        u = np.asarray(u, float).reshape(len(u), self.n_inputs)
        xs = np.empty((len(u) + 1, self.n_states))
        xs[0] = x0
        for i in range(len(u)):
            type(self)._rk4(xs[i], u[i], self.params, float(dt), xs[i + 1])
        return xs


@dataclass(frozen=True)
class CartPole(_System):
    """The cart-pole of the study: state [theta, theta_dot, x_c, x_c_dot], input u = x_c_ddot.

    theta = 0 is upright; the plant itself is x_c_ddot = u, and the acceleration and speed limits
    and the finite track are met by the commands (see `limit_command`).
    """

    mass: float = 0.1
    length: float = 2.0
    damping: float = 0.1
    gravity: float = 9.81
    accel_limit: float = 20.0
    speed_limit: float = 7.0
    track_half_length: float = 5.0
    sample_rate: float = 60.0

    n_states = 4
    n_inputs = 1
    state_names = ("theta", "theta_dot", "x", "x_dot")
    _f = staticmethod(cartpole_f)
    _dfdx = staticmethod(cartpole_dfdx)
    _h = staticmethod(cartpole_h)
    _rk4 = staticmethod(cartpole_rk4)

    @property
    def params(self) -> np.ndarray:
        return np.array([self.gravity / self.length,
                         self.damping / (self.mass * self.length**2),
                         1.0 / self.length])

    @property
    def hanging(self) -> np.ndarray:
        return np.array([np.pi, 0.0, 0.0, 0.0])

    def limit_command(self, x_dot: float, u: float, dt: float) -> float:
        """Clip u to the acceleration limit and so that one step keeps |x_c_dot| <= speed limit."""
        lo = max(-self.accel_limit, (-self.speed_limit - x_dot) / dt)
        hi = min(self.accel_limit, (self.speed_limit - x_dot) / dt)
        return float(min(max(u, lo), hi))

    def to_dict(self) -> dict:
        return {"system": "cartpole", **asdict(self)}


@dataclass(frozen=True)
class DoubleIntegrator(_System):
    """n-D double integrator x = [p_1..p_n, v_1..v_n], u = [a_1..a_n] (the arm's end effector)."""

    dims: int = 2
    accel_limit: float = 1.0
    speed_limit: float = 0.5

    _f = staticmethod(double_integrator_f)
    _dfdx = staticmethod(double_integrator_dfdx)
    _h = staticmethod(double_integrator_h)
    _rk4 = staticmethod(double_integrator_rk4)

    @property
    def n_states(self) -> int:  # type: ignore[override]
        return 2 * self.dims

    @property
    def n_inputs(self) -> int:  # type: ignore[override]
        return self.dims

    @property
    def state_names(self) -> tuple[str, ...]:  # type: ignore[override]
        names = ("x", "y", "z", "w")[: self.dims] if self.dims <= 4 else tuple(f"p{i}" for i in range(self.dims))
        return tuple(names) + tuple(f"{n}_dot" for n in names)

    @property
    def params(self) -> np.ndarray:
        return np.array([float(self.dims)])

    def to_dict(self) -> dict:
        return {"system": "double_integrator", **asdict(self)}


_SYSTEMS = {"cartpole": CartPole, "double_integrator": DoubleIntegrator}


def default_plant_path() -> Path:
    """The shipped study cart-pole (ergimit/data/cartpole.yaml)."""
    return Path(str(resources.files("ergimit") / "data" / "cartpole.yaml"))


def plant_from_dict(spec: dict, source: str = "plant") -> CartPole | DoubleIntegrator:
    """Build a system from a mapping, naming any unknown key or bad value in one sentence."""
    if not isinstance(spec, dict):
        raise InputError(f"{source}: expected a mapping of plant parameters, got {type(spec).__name__}.")
    spec = dict(spec)
    kind = spec.pop("system", "cartpole")
    if not isinstance(kind, str) or kind not in _SYSTEMS:
        raise InputError(f"{source}: unknown system {kind!r}; known systems are {', '.join(_SYSTEMS)}.")
    cls = _SYSTEMS[kind]
    known = {f.name: f for f in fields(cls)}
    for key, value in spec.items():
        if key not in known:
            raise InputError(f"{source}: unknown plant key {key!r} for system {kind!r}; "
                             f"known keys are {', '.join(known)}.")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value <= 0:
            raise InputError(f"{source}: plant key {key!r} must be a positive finite number, got {value!r}.")
    if kind == "double_integrator" and "dims" in spec:
        spec["dims"] = int(spec["dims"])
    return cls(**{k: (float(v) if k != "dims" else v) for k, v in spec.items()})


def load_plant(path: str | Path | None = None) -> CartPole | DoubleIntegrator:
    """Read a plant YAML file, or the plant of a study folder or its study.yaml (default: the study's cart-pole)."""
    path = Path(path) if path is not None else default_plant_path()
    if path.is_dir():
        path = path / "study.yaml"
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"{path}: cannot read the plant file ({exc.strerror}).") from None
    try:
        spec = safe_load(text)
    except yaml.YAMLError as exc:
        raise InputError(f"{path}: {yaml_problem(exc)}.") from None
    source = str(path)
    if isinstance(spec, dict) and isinstance(spec.get("plant"), dict) and "protocol" in spec:
        spec, source = spec["plant"], f"{path}: plant"   # a study's study.yaml
    if isinstance(spec, dict) and spec.get("system", "cartpole") == "cartpole":
        missing = [f.name for f in fields(CartPole) if f.name not in spec]
        known = {f.name for f in fields(CartPole)} | {"system"}
        if missing and all(k in known for k in spec):   # an unknown key is named first (plant_from_dict)   # a file is the plant as written: no parameter silently taken from the defaults
            raise InputError(f"{source}: missing plant key {missing[0]!r}; a cart-pole plant file names every "
                             f"parameter ({', '.join(f.name for f in fields(CartPole))}).")
    return plant_from_dict(spec, source=source)
