"""Control-affine systems x_dot = g(x) + h(x) u: what the controller, the simulators and the CLI know of a robot.

A system is one class (`System`), shipped in this package or written by a user in their own Python
file: it names its states and inputs (with units), gives the dynamics and their Jacobian as
compiled functions (numba), its input limits, its state limits (walls, with braking room where an
input accelerates a position), its default start and how a seed perturbs it, and which states are
angles. Nothing else in ergimit knows which system it runs: the controller's compiled loops are
specialised to the system's functions (`ergimit.control.loop.specialise`). Parameters come from a
small YAML file (`load_plant`): `system:` names a shipped system or a user's Python file, the other
keys are the class's parameters. docs/engine.md, "Adding a system", has the shortest complete example.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import inspect
import sys
from dataclasses import asdict, dataclass, fields, is_dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import yaml
from numba import njit

from ..errors import InputError
from ..yamlio import safe_load, yaml_problem

__all__ = ["InputLimit", "System", "Wall", "default_plant_path", "load_plant", "load_system_file",
           "plant_from_dict", "shipped"]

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


# ---------------------------------------------------------------------------------------------
# What a system states
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class InputLimit:
    """The limits of one input, met by every command (docs/engine.md, "Safety sets").

    abs(u) <= bound always. If the input is the rate of a state (`velocity`, v_dot = u), the command
    also keeps abs(v) <= speed after one step; if that state is in turn the rate of a position
    (`position`, p_dot = v), the command keeps braking room before lo and hi (a wall).

    Parameters
    ----------
    input : str
        The input, by name.
    bound : float
        abs(u) <= bound.
    velocity : str, optional
        The state whose rate the input is.
    speed : float
        abs(velocity) <= speed after one step.
    position : str, optional
        The state whose rate `velocity` is.
    lo, hi : float
        The position's walls.

    Examples
    --------
    >>> InputLimit("u", 10.0).speed
    inf
    """

    input: str
    bound: float
    velocity: str | None = None
    speed: float = np.inf
    position: str | None = None
    lo: float = -np.inf
    hi: float = np.inf


@dataclass(frozen=True)
class Wall:
    """A soft quadratic wall in the controller's cost: weight * (distance beyond [lo, hi])^2 on one state.

    Parameters
    ----------
    state : str
        The state, by name.
    lo, hi : float
        The box the state is kept in.

    Examples
    --------
    >>> Wall("x", -1.0, 1.0).hi
    1.0
    """

    state: str
    lo: float
    hi: float


@dataclass(frozen=True)
class FeatureMap:
    """Features y = y(x) of a system's state, with their Jacobian dy/dx: the space a task lives in.

    ``features``: ``(name, unit)`` pairs of y; ``y(x, p, out)`` and ``jac(x, p, out)``: compiled
    (``numba.njit``) functions writing y (n) and dy/dx (n x n_states) into out, reading the system's
    parameter vector p; ``boxes``: the default (lo, hi) of each feature; ``periodic``: the features
    that wrap around. A definition records the map by ``name``; `reconstruct` rebuilds it from the
    system that names it (`System.feature_maps`). The controller's cost is ergodic in y: its
    gradient is pulled back as J^T grad_y, its curvature as the Gauss-Newton J^T P J.
    """

    name: str
    features: tuple
    y: object
    jac: object
    boxes: dict
    periodic: tuple = ()

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f[0] for f in self.features)

    def values(self, X, p) -> np.ndarray:
        """y at each row of the states X (rows, n_states) -> (rows, n_features)."""
        X = np.atleast_2d(np.asarray(X, float))
        out = np.empty((len(X), len(self.features)))
        for i in range(len(X)):
            self.y(np.ascontiguousarray(X[i]), p, out[i])
        return out

    def jacobian(self, x, p) -> np.ndarray:
        """dy/dx at one state x (n_features x n_states)."""
        x = np.ascontiguousarray(x, dtype=float)
        out = np.empty((len(self.features), x.shape[0]))
        self.jac(x, p, out)
        return out

    def key(self) -> str:
        """Names the compiled loops specialised to this map: its name and a hash of the file of its y."""
        path = inspect.getsourcefile(getattr(self.y, "py_func", self.y))
        digest = hashlib.sha256(Path(path).read_bytes()).hexdigest()[:12] if path else "nosource"
        return f"{self.name}_{digest}"


class System:
    """A control-affine system x_dot = g(x) + h(x) u, stated by one class (see docs/engine.md, "Adding a system").

    A subclass is a frozen dataclass whose fields are its parameters (positive numbers, read from a
    plant YAML file) and states, as class attributes:

    - ``name``: how a plant file names it (``system: NAME``);
    - ``states``, ``inputs``: ``(name, unit)`` pairs, in the order of x and u;
    - ``angles``: names of the states that wrap around (2 pi);
    - ``f(x, u, p, out)``, ``dfdx(x, u, p, out)``, ``h(x, p, out)``: compiled (``numba.njit``)
      functions writing x_dot = g(x) + h(x) u, its Jacobian in x (n x n) and h(x) (n x m) into out;
    - ``perturbed``: the states a seed perturbs, each by U(-spread, spread), from ``start()``;
    - ``success`` (optional): a success set, ``{state: half-width}`` of a box about 0 (angles wrapped),
      which `evaluate` reports the time inside of;

    and as methods: ``params`` (a property: the vector p the compiled functions read), ``input_limits(space,
    bounds)`` (one `InputLimit` per input), ``walls(space, config, bounds)`` (soft `Wall` s), and
    ``start()`` (the default start, or None if a run must be given one) and, optionally,
    ``feature_box(name)`` (the default box of a state used as a feature) and ``feature_maps``
    (`FeatureMap` s: features that are other functions of the state, e.g. an arm's end effector).

    Examples
    --------
    >>> plant = load_plant()
    >>> isinstance(plant, System), plant.n_states, plant.n_inputs
    (True, 4, 1)
    >>> plant.angles
    ('theta',)
    """

    name: str = ""
    states: tuple = ()
    inputs: tuple = ()
    angles: tuple = ()
    perturbed: tuple = ()
    success: dict | None = None  # a success set, if the system has one: {state: half-width about 0} (angles wrapped)
    feature_maps: tuple = ()     # FeatureMap s the system names (task spaces other than its states)
    f = dfdx = h = None

    # -- what the controller reads ---------------------------------------------------------

    @property
    def state_names(self) -> tuple[str, ...]:
        return tuple(s[0] for s in self.states)

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(s[0] for s in self.inputs)

    @property
    def n_states(self) -> int:
        return len(self.states)

    @property
    def n_inputs(self) -> int:
        return len(self.inputs)

    @property
    def params(self) -> np.ndarray:
        """The parameter vector p of the compiled functions (default: the dataclass fields, in order)."""
        return np.array([float(getattr(self, f.name)) for f in fields(self)]) if is_dataclass(self) else np.zeros(0)

    def input_limits(self, space=None, bounds=None) -> tuple[InputLimit, ...]:
        raise NotImplementedError

    def walls(self, space, config, bounds=None) -> tuple[Wall, ...]:
        return ()

    def start(self):
        """The default start (None: every run must be given x0)."""
        return None

    def feature_box(self, name: str) -> tuple[float, float]:
        """The default (lo, hi) of a state used as a feature (`learn --features`); a system may state none."""
        raise KeyError(name)

    def feature_map(self, name: str) -> FeatureMap:
        """The feature map the system names `name`, or the one whose features are `name` ("ee_x,ee_y")."""
        for fmap in self.feature_maps:
            if name == fmap.name or name == ",".join(fmap.names):
                return fmap
        raise KeyError(name)

    def feature_map_of(self, names) -> FeatureMap | None:
        """The feature map whose features are `names` (in its order), None if the system names none such."""
        names = tuple(names)
        return next((m for m in self.feature_maps if m.names == names), None)

    def perturbed_start(self, rng: np.random.Generator, spread: float) -> np.ndarray:
        """The default start with each state of `perturbed` moved by U(-spread, spread), drawn from rng in order."""
        x0 = self.start()
        if x0 is None:
            raise ValueError(f"x0 is required for the {self.name} system (it states no default start)")
        x0 = np.asarray(x0, float).copy()
        for name in self.perturbed:
            x0[self.state_names.index(name)] += rng.uniform(-spread, spread)
        return x0

    def kernels(self, feature_map: FeatureMap | None = None):
        """The controller's and the simulator's compiled loops specialised to this system's functions
        (and, with `feature_map`, to a task space of mapped features)."""
        from ..control.loop import specialise

        return specialise(type(self), feature_map)

    # -- numpy interface -------------------------------------------------------------------

    def _p(self):
        p = self.__dict__.get("_params_cache")
        if p is None:
            p = self.params() if callable(self.params) else self.params
            p = np.ascontiguousarray(p, dtype=float)
            object.__setattr__(self, "_params_cache", p)
        return p

    def x_dot(self, x, u) -> np.ndarray:
        """x_dot = g(x) + h(x) u."""
        out = np.empty(self.n_states)
        type(self).f(np.asarray(x, float), np.atleast_1d(np.asarray(u, float)), self._p(), out)
        return out

    def jacobian(self, x, u) -> np.ndarray:
        """df/dx at (x, u), n x n."""
        out = np.empty((self.n_states, self.n_states))
        type(self).dfdx(np.asarray(x, float), np.atleast_1d(np.asarray(u, float)), self._p(), out)
        return out

    def input_matrix(self, x) -> np.ndarray:
        """h(x), n x m."""
        out = np.empty((self.n_states, self.n_inputs))
        type(self).h(np.asarray(x, float), self._p(), out)
        return out

    def step(self, x, u, dt: float) -> np.ndarray:
        """One RK4 step with u held constant over dt (the plant as simulated everywhere in ergimit)."""
        out = np.empty(self.n_states)
        self.kernels().rk4_step(np.asarray(x, float), np.atleast_1d(np.asarray(u, float)), self._p(), float(dt), out)
        return out

    def rollout(self, x0, u, dt: float) -> np.ndarray:
        """States x_0..x_N from holding each u[i] over one step dt; u has shape (N, n_inputs)."""
        u = np.asarray(u, float).reshape(len(u), self.n_inputs)
        xs = np.empty((len(u) + 1, self.n_states))
        xs[0] = x0
        step = self.kernels().rk4_step
        for i in range(len(u)):
            step(xs[i], u[i], self._p(), float(dt), xs[i + 1])
        return xs

    def to_dict(self) -> dict:
        return {"system": self.name, **(asdict(self) if is_dataclass(self) else {})}

    @classmethod
    def kernel_key(cls) -> str:
        """Names the system's specialised compiled loops: class name and a hash of the file that defines it."""
        path = inspect.getsourcefile(cls)
        digest = hashlib.sha256(Path(path).read_bytes()).hexdigest()[:12] if path else "nosource"
        return f"{cls.__name__}_{digest}"


# ---------------------------------------------------------------------------------------------
# A system's statement, checked once when it is loaded
# ---------------------------------------------------------------------------------------------


def system_problem(system: System) -> str | None:
    """What is wrong with a system's statement (None if nothing): the rule a system class must keep.

    Checks the names, the compiled functions, one limit per input, and, at a few seeded states near
    its start, that f, dfdx and h write arrays of their shapes (compiled with bounds checking for
    this), are finite, that dfdx agrees with central finite differences of f and that f is
    control-affine with input matrix h.
    """
    cls = type(system)
    for attr in ("states", "inputs"):
        pairs = getattr(system, attr)
        if not pairs or not all(isinstance(p, tuple) and len(p) == 2 and all(isinstance(s, str) for s in p)
                                for p in pairs):
            return f"{attr} must be a non-empty tuple of (name, unit) pairs of strings"
    names, inputs = system.state_names, system.input_names
    if len(set(names)) != len(names) or len(set(inputs)) != len(inputs):
        return "state names and input names must not repeat"
    for attr in ("angles", "perturbed", "success"):
        bad = [a for a in (getattr(system, attr) or ()) if a not in names]
        if bad:
            return f"{attr} names {bad[0]!r}, which is not a state ({', '.join(names)})"
    if not system.name or not isinstance(system.name, str):
        return "name must be a non-empty string (how a plant file names the system)"
    for fn in ("f", "dfdx", "h"):
        if not hasattr(getattr(cls, fn, None), "py_func"):
            return f"{fn} must be a compiled function (decorate it with numba's @njit)"
    try:
        limits = system.input_limits(None, None)
    except Exception as exc:  # a user's method
        return f"input_limits(None, None) failed ({type(exc).__name__}: {exc})"
    given = [lim.input for lim in limits]
    for u in inputs:
        if given.count(u) != 1:
            return f"input {u!r} needs exactly one InputLimit in input_limits(), found {given.count(u)}"
    for lim in limits:
        if lim.input not in inputs:
            return f"input_limits() names {lim.input!r}, which is not an input ({', '.join(inputs)})"
        if not (np.isfinite(lim.bound) and lim.bound > 0):
            return f"the limit of input {lim.input!r} must be a positive finite number, got {lim.bound!r}"
        for state in (lim.velocity, lim.position):
            if state is not None and state not in names:
                return f"the limit of input {lim.input!r} names {state!r}, which is not a state"
        if lim.position is not None and lim.velocity is None:
            return f"the limit of input {lim.input!r} names a position without the velocity the input drives"
    n, m = len(names), len(inputs)
    p = system._p()
    checked = {fn: njit(boundscheck=True)(getattr(cls, fn).py_func) for fn in ("f", "dfdx", "h")}
    x0 = system.start()
    base = np.zeros(n) if x0 is None else np.asarray(x0, float)
    if base.shape != (n,):
        return f"start() gives {base.shape[0] if base.ndim == 1 else base.shape} values for {n} states"
    rng = np.random.default_rng(0)
    bounds = np.array([lim.bound for lim in sorted(limits, key=lambda lim: inputs.index(lim.input))])
    for _ in range(3):
        x = base + rng.normal(0.0, 0.3, n)
        u = rng.uniform(-0.5, 0.5, m) * bounds
        try:
            fx, J, hm, f0 = np.full(n, np.nan), np.full((n, n), np.nan), np.full((n, m), np.nan), np.full(n, np.nan)
            checked["f"](x, u, p, fx)
            checked["dfdx"](x, u, p, J)
            checked["h"](x, p, hm)
            checked["f"](x, np.zeros(m), p, f0)
        except IndexError:
            return (f"f, dfdx or h writes outside its output (f: {n}, dfdx: {n} x {n}, h: {n} x {m} for "
                    f"{n} states and {m} inputs)")
        except Exception as exc:
            return f"f, dfdx or h failed at x = {np.round(x, 3).tolist()} ({type(exc).__name__}: {exc})"
        for label, arr in (("f", fx), ("dfdx", J), ("h", hm)):
            if not np.all(np.isfinite(arr)):
                return f"{label} leaves entries unset or not finite at x = {np.round(x, 3).tolist()}"
        fd = np.empty((n, n))
        for j in range(n):
            e = np.zeros(n)
            e[j] = 1e-6 * max(1.0, abs(x[j]))
            a, b = np.empty(n), np.empty(n)
            checked["f"](x + e, u, p, a)
            checked["f"](x - e, u, p, b)
            fd[:, j] = (a - b) / (2 * e[j])
        if not np.allclose(J, fd, rtol=1e-4, atol=1e-5 * max(1.0, np.abs(fd).max())):
            i, j = np.unravel_index(np.argmax(np.abs(J - fd)), J.shape)
            return (f"dfdx disagrees with finite differences of f: d f[{i}] / d x[{j}] is {J[i, j]:.6g}, "
                    f"finite differences give {fd[i, j]:.6g} at x = {np.round(x, 3).tolist()}")
        if not np.allclose(fx, f0 + hm @ u, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(fx).max())):
            return "f is not control-affine with input matrix h: f(x, u) - f(x, 0) differs from h(x) u"
    for fmap in system.feature_maps:
        problem = feature_map_problem(system, fmap, base)
        if problem:
            return problem
    return None


def feature_map_problem(system: System, fmap: FeatureMap, base=None) -> str | None:
    """What is wrong with one of a system's feature maps (None if nothing): names, boxes, compiled y and
    jac writing arrays of their shapes (bounds-checked), and jac against central finite differences of y."""
    if not isinstance(fmap, FeatureMap):
        return f"feature_maps must hold FeatureMap s, found a {type(fmap).__name__}"
    label = f"feature map {fmap.name!r}"
    names = fmap.names
    if not fmap.name or not names or len(set(names)) != len(names):
        return f"{label} needs a name and (name, unit) features that do not repeat"
    if any(nm in system.state_names for nm in names):
        return f"{label}: a feature must not be named as a state ({', '.join(n for n in names if n in system.state_names)})"
    for nm in names:
        box = fmap.boxes.get(nm) if isinstance(fmap.boxes, dict) else None
        if box is None or len(box) != 2 or not (np.isfinite(box[0]) and np.isfinite(box[1]) and box[0] < box[1]):
            return f"{label}: boxes must give each feature a finite (lo, hi) with lo < hi, {nm!r} has {box!r}"
    bad = [a for a in fmap.periodic if a not in names]
    if bad:
        return f"{label}: periodic names {bad[0]!r}, which is not one of its features"
    for fn in ("y", "jac"):
        if not hasattr(getattr(fmap, fn), "py_func"):
            return f"{label}: {fn} must be a compiled function (decorate it with numba's @njit)"
    y_c, jac_c = (njit(boundscheck=True)(getattr(fmap, fn).py_func) for fn in ("y", "jac"))
    n, k, p = system.n_states, len(names), system._p()
    base = np.zeros(n) if base is None else np.asarray(base, float)
    rng = np.random.default_rng(1)
    for _ in range(3):
        x = base + rng.normal(0.0, 0.3, n)
        y, J = np.full(k, np.nan), np.full((k, n), np.nan)
        try:
            y_c(x, p, y)
            jac_c(x, p, J)
        except IndexError:
            return f"{label}: y or jac writes outside its output (y: {k}, jac: {k} x {n} for {k} features of {n} states)"
        except Exception as exc:
            return f"{label}: y or jac failed at x = {np.round(x, 3).tolist()} ({type(exc).__name__}: {exc})"
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(J))):
            return f"{label}: y or jac leaves entries unset or not finite at x = {np.round(x, 3).tolist()}"
        fd = np.empty((k, n))
        for j in range(n):
            e = np.zeros(n)
            e[j] = 1e-6 * max(1.0, abs(x[j]))
            a, b = np.empty(k), np.empty(k)
            y_c(x + e, p, a)
            y_c(x - e, p, b)
            fd[:, j] = (a - b) / (2 * e[j])
        if not np.allclose(J, fd, rtol=1e-4, atol=1e-5 * max(1.0, np.abs(fd).max())):
            i, j = np.unravel_index(np.argmax(np.abs(J - fd)), J.shape)
            return (f"{label}: jac disagrees with finite differences of y: d y[{i}] / d x[{j}] is {J[i, j]:.6g}, "
                    f"finite differences give {fd[i, j]:.6g} at x = {np.round(x, 3).tolist()}")
    return None


# ---------------------------------------------------------------------------------------------
# Finding a system by name or file
# ---------------------------------------------------------------------------------------------

SHIPPED = {
    "cartpole": ("ergimit.systems.cartpole", "CartPole"),
    "double_integrator": ("ergimit.systems.double_integrator", "DoubleIntegrator"),
    "unicycle": ("ergimit.systems.unicycle", "Unicycle"),
    "two_link_arm": ("ergimit.systems.two_link_arm", "TwoLinkArm"),
}


def shipped(name: str) -> type[System]:
    """The shipped System subclass of a name.

    Parameters
    ----------
    name : str
        A shipped system's name (cartpole, double_integrator, two_link_arm, unicycle).

    Returns
    -------
    type
        The System subclass.

    Examples
    --------
    >>> shipped("cartpole").__name__
    'CartPole'
    """
    module, cls = SHIPPED[name]
    return getattr(importlib.import_module(module), cls)


def load_system_file(path: str | Path, source: str = "plant") -> type[System]:
    """The one System subclass a user's Python file defines (refused in one sentence if there is not exactly one).

    Parameters
    ----------
    path : str or pathlib.Path
        The Python file.
    source : str
        What the messages call the file's origin.

    Returns
    -------
    type
        The System subclass.

    Examples
    --------
    A file must define exactly one System (docs/engine.md, "Adding a system", has a complete one):

    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "empty.py"
    >>> _ = path.write_text("x = 1\\n")
    >>> load_system_file(path)
    Traceback (most recent call last):
    ...
    ergimit.errors.InputError: ...empty.py: a system file defines exactly one subclass of ergimit.systems.System...
    """
    path = Path(path).resolve()
    if not path.is_file():
        raise InputError(f"{source}: the system file {path} does not exist.")
    digest = hashlib.sha256(path.read_bytes()).hexdigest()[:12]
    modname = f"ergimit_user_system_{path.stem}_{digest}"
    module = sys.modules.get(modname)
    if module is None:
        spec = importlib.util.spec_from_file_location(modname, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[modname] = module
        try:
            spec.loader.exec_module(module)
        except Exception as exc:
            del sys.modules[modname]
            raise InputError(f"{path}: the system file fails to load ({type(exc).__name__}: {exc}).") from None
    found = [obj for obj in vars(module).values()
             if isinstance(obj, type) and issubclass(obj, System) and obj is not System
             and obj.__module__ == modname]
    if len(found) != 1:
        raise InputError(f"{path}: a system file defines exactly one subclass of ergimit.systems.System; "
                         f"found {len(found)}.")
    return found[0]


def plant_from_dict(spec: dict, source: str = "plant", base: Path | None = None, check: bool | None = None) -> System:
    """Build a system from a mapping, naming any unknown system, key or bad value in one sentence.

    ``system`` is a shipped system's name (default cartpole) or a Python file (relative to `base`)
    defining one `System`; the other keys are its parameters. A system from a user's file is
    checked (`system_problem`) before it is used; `check` forces or skips that.

    Parameters
    ----------
    spec : dict
        ``system:`` and the system's parameters.
    source : str
        What the messages call the mapping (e.g. the file it came from).
    base : pathlib.Path, optional
        The folder a relative ``system:`` file is found in.
    check : bool, optional
        Check the system (default: only one from a user's file).

    Returns
    -------
    System

    Examples
    --------
    >>> plant_from_dict({"system": "double_integrator"}).name
    'double_integrator'
    """
    if not isinstance(spec, dict):
        raise InputError(f"{source}: expected a mapping of plant parameters, got {type(spec).__name__}.")
    spec = dict(spec)
    kind = spec.pop("system", "cartpole")
    if not isinstance(kind, str):
        raise InputError(f"{source}: system must be a name or a Python file, got {kind!r}.")
    if kind.endswith(".py"):
        path = Path(kind) if base is None or Path(kind).is_absolute() else Path(base) / kind
        cls = load_system_file(path, source)
        check = True if check is None else check
    elif kind in SHIPPED:
        cls = shipped(kind)
    else:
        raise InputError(f"{source}: unknown system {kind!r}; known systems are {', '.join(SHIPPED)}, "
                         f"or a Python file (system: mine.py) defining one.")
    known = {f.name: f for f in fields(cls)} if is_dataclass(cls) else {}
    values = {}
    for key, value in spec.items():
        if key not in known:
            raise InputError(f"{source}: unknown plant key {key!r} for system {kind!r}; "
                             f"known keys are {', '.join(known) or 'none'}.")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value <= 0:
            raise InputError(f"{source}: plant key {key!r} must be a positive finite number, got {value!r}.")
        is_int = known[key].type in (int, "int")
        if is_int and int(value) != value:
            raise InputError(f"{source}: plant key {key!r} must be a whole number, got {value!r}.")
        values[key] = int(value) if is_int else float(value)
    system = cls(**values)
    if check:
        problem = system_problem(system)
        if problem:
            where = inspect.getsourcefile(cls) or source
            raise InputError(f"{where}: system {cls.__name__}: {problem}.")
    return system


def default_plant_path() -> Path:
    """The shipped study cart-pole (ergimit/data/cartpole.yaml).

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> default_plant_path().name
    'cartpole.yaml'
    """
    return Path(str(resources.files("ergimit") / "data" / "cartpole.yaml"))


def load_plant(path: str | Path | None = None) -> System:
    """Read a plant YAML file, or the plant of a study folder or its study.yaml (default: the study's cart-pole).

    Parameters
    ----------
    path : str or pathlib.Path, optional
        A plant YAML file, a study folder or its study.yaml; None: the shipped cart-pole.

    Returns
    -------
    System

    Raises
    ------
    ergimit.errors.InputError
        A missing or malformed file, an unknown system or parameter, in one sentence.

    Examples
    --------
    >>> plant = load_plant()
    >>> plant.name, plant.state_names, plant.input_names
    ('cartpole', ('theta', 'theta_dot', 'x', 'x_dot'), ('u',))
    """
    path = Path(path) if path is not None else default_plant_path()
    if path.is_dir():
        path = path / "study.yaml"
    if path.suffix == ".py":
        return plant_from_dict({"system": str(path)}, source=str(path))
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
        # a file is the plant as written: no parameter silently taken from the defaults
        cls = shipped("cartpole")
        missing = [f.name for f in fields(cls) if f.name not in spec]
        known = {f.name for f in fields(cls)} | {"system"}
        if missing and all(k in known for k in spec):   # an unknown key is named first (plant_from_dict)
            raise InputError(f"{source}: missing plant key {missing[0]!r}; a cart-pole plant file names every "
                             f"parameter ({', '.join(f.name for f in fields(cls))}).")
    return plant_from_dict(spec, source=source, base=path.parent)


def __getattr__(name):
    # the shipped classes (and the cart-pole's compiled RK4 step) without importing every system up front
    if name == "CartPole":
        return shipped("cartpole")
    if name == "DoubleIntegrator":
        return shipped("double_integrator")
    if name == "cartpole_rk4":
        return shipped("cartpole")().kernels().rk4_step
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
