"""Task definitions from labelled demonstrations (the paper's Eq. phi_k = sum_j w_j c_{k,j}).

Normalisation (the paper leaves it open; this is ours): the positive demos are length-weighted into
one unit-mass distribution P (w_j = T_j / sum T), the negative demos likewise into N, and the
definition is phi = (P - gamma N) / (1 - gamma), unit mass again, with 0 <= gamma < 1 the negative
weight. negonly uses the uniform distribution U in place of P. Explicit per-demo weights bypass
this and are used as given. A definition is a JSON file: domain, features, K, phi_k, provenance.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .errors import InputError
from .spectral import Basis, weighted_sum
from .trajectories import Trajectory, read_text
from .fileio import atomic_write_text

__all__ = ["CARTPOLE_K", "NEGATIVE_WEIGHT", "THETA_DOT_MAX", "FeatureSpace", "TaskDefinition",
           "cartpole_features", "learn", "state_features", "upright"]

FORMAT = "ergimit-task-definition/1"


@dataclass(frozen=True)
class FeatureSpace:
    """The task's feature space: state columns, or the features of a map a system names (`map`), their
    box and which of them wrap around.

    With `map` set, the features are y(x) of the system's `FeatureMap` of that name (an arm's end
    effector): a definition records the map's name, and `bind(plant)` rebuilds it from the system
    (on any machine) before trajectories are read in that space.

    Parameters
    ----------
    names : tuple of str
        The features that span the space, by name (columns of a trajectory, or a feature map's features).
    lo, hi : tuple of float
        The box of every feature.
    periodic : tuple of bool
        Which features are angles, wrapped into [lo, hi).
    K : int
        Highest basis order per dimension.
    map : str, optional
        The name of the system's feature map whose features these are (None: state columns).
    plant : ergimit.systems.System, optional
        The system whose feature map this is (set by `bind`; not saved).

    Examples
    --------
    >>> space = FeatureSpace(("x",), (0.0,), (1.0,), (False,), 3)
    >>> space.basis.k.shape
    (4, 1)
    """

    names: tuple[str, ...]
    lo: tuple[float, ...]
    hi: tuple[float, ...]
    periodic: tuple[bool, ...]
    K: int
    map: str | None = None
    plant: object = field(default=None, compare=False, repr=False)   # the system whose map this is (bind)

    @property
    def basis(self) -> Basis:
        return Basis(self.lo, self.hi, self.K, self.names)

    def bind(self, plant) -> "FeatureSpace":
        """This space with its feature map taken from `plant` (refused in one sentence if it names none such)."""
        if self.map is None:
            return self
        try:
            fmap = plant.feature_map(self.map)
        except KeyError:
            named = ", ".join(m.name for m in plant.feature_maps) or "none"
            raise InputError(f"the feature space is the feature map {self.map!r}, which the {plant.name} system does "
                             f"not name (its feature maps: {named}).") from None
        if fmap.names != self.names:
            raise InputError(f"the feature map {self.map!r} of the {plant.name} system gives "
                             f"{', '.join(fmap.names)}, not the definition's {', '.join(self.names)}.")
        return replace(self, plant=plant)

    @property
    def feature_map(self):
        """The bound system's FeatureMap (None for state columns)."""
        if self.map is None:
            return None
        if self.plant is None:
            raise InputError(f"the features {', '.join(self.names)} are the feature map {self.map!r} of a system; "
                             f"give the system (--plant) that names it.")
        return self.plant.feature_map(self.map)

    def features(self, traj: Trajectory) -> np.ndarray:
        """The trajectory's feature samples (N, n), periodic features wrapped into [lo, hi)."""
        needed = self.names if self.map is None else self.plant.state_names if self.plant is not None else ()
        fmap = self.feature_map
        missing = [n for n in needed if n not in traj.state_names]
        if missing:
            raise InputError(f"{traj.source or 'trajectory'}: has no state {', '.join(missing)} "
                             f"needed by the feature space {', '.join(self.names)}.")
        if fmap is not None:
            X = np.column_stack([traj.column(n) for n in self.plant.state_names])
            values = fmap.values(X, self.plant._p())
            columns = dict(zip(self.names, values.T))
        else:
            columns = {n: traj.column(n) for n in self.names}
        cols = []
        for name, lo, hi, wrap in zip(self.names, self.lo, self.hi, self.periodic):
            v = columns[name]
            cols.append((v - lo) % (hi - lo) + lo if wrap else v)
        return np.column_stack(cols)

    def to_dict(self) -> dict:
        out = {"names": list(self.names), "lo": list(self.lo), "hi": list(self.hi),
               "periodic": list(self.periodic), "K": self.K}
        if self.map is not None:
            out["map"] = self.map
        return out


def space_problem(names, lo, hi, periodic, K) -> str | None:
    """What is wrong with a feature space's fields (None if nothing): the rule a definition must keep."""
    n = len(names)
    if n == 0:
        return "the feature space needs at least one dimension"
    if not (len(lo) == len(hi) == len(periodic) == n):
        return "features, lo, hi and periodic must have one entry per dimension"
    if len(set(names)) != n:
        return f"feature names repeat ({', '.join(names)}); each dimension needs its own name"
    if isinstance(K, bool) or not isinstance(K, (int, np.integer)) or K < 1:
        return f"K must be a whole number >= 1, got {K!r}"
    for name, a, b in zip(names, lo, hi):
        if not (np.isfinite(a) and np.isfinite(b) and a < b):
            return f"the box of {name!r} must be finite with lo < hi, got [{a:g}, {b:g}]"
    return None


THETA_DOT_MAX = 15.0  # rad/s, half-width of the cart-pole's theta_dot box
CARTPOLE_K = 10       # highest basis order per dimension (121 terms)
NEGATIVE_WEIGHT = 0.5  # gamma in phi = (P - gamma N) / (1 - gamma), the paper's


def cartpole_features(theta_dot_max: float | None = None, K: int | None = None) -> FeatureSpace:
    """The cart-pole task space (theta wrapped to [-pi, pi), upright at the centre; theta_dot).

    The theta_dot box is wide enough for spinning attempts (novices over-pump to 12-13 rad/s): a
    narrower box piles their time onto its edge, where it reads as a false preference.

    Parameters
    ----------
    theta_dot_max : float, optional
        Half-width of the theta_dot box, rad/s (default `THETA_DOT_MAX`, 15).
    K : int, optional
        Highest basis order per dimension (default `CARTPOLE_K`, 10).

    Returns
    -------
    FeatureSpace
        The (theta, theta_dot) space of the study.

    Examples
    --------
    >>> space = cartpole_features()
    >>> space.names, space.K, space.periodic
    (('theta', 'theta_dot'), 10, (True, False))
    """
    theta_dot_max = THETA_DOT_MAX if theta_dot_max is None else theta_dot_max
    K = CARTPOLE_K if K is None else K
    if not (np.isfinite(theta_dot_max) and theta_dot_max > 0):
        raise InputError(f"--theta-dot-max {theta_dot_max:g}: the theta_dot half-width must be a positive "
                         f"number of rad/s.")
    if isinstance(K, bool) or not isinstance(K, (int, np.integer)) or K < 1:
        raise InputError(f"--K {K}: the highest basis order must be a whole number >= 1.")
    return FeatureSpace(("theta", "theta_dot"), (-np.pi, -theta_dot_max), (np.pi, theta_dot_max),
                        (True, False), K)


def state_features(plant, names, K: int, boxes: dict | None = None) -> FeatureSpace:
    """A feature space of states of `plant` by name, or of a feature map it names.

    A map is named by its features (``ee_x,ee_y``) or by its name; each state's box comes from `boxes`
    or the system's `feature_box`; angles (the system's `angles`) are periodic. A space that breaks a
    rule is refused in one sentence naming the rule.

    Parameters
    ----------
    plant : ergimit.systems.System
        The system whose states (or feature map) span the space.
    names : list of str
        The states, or a feature map's features or name.
    K : int
        Highest basis order per dimension.
    boxes : dict, optional
        ``{name: (lo, hi)}`` overriding the system's boxes.

    Returns
    -------
    FeatureSpace

    Raises
    ------
    ergimit.errors.InputError
        An unknown state, a state without a box, or a box that is not finite with lo < hi.

    Examples
    --------
    >>> from ergimit.systems import load_plant
    >>> state_features(load_plant(), ["theta", "theta_dot"], 5).hi
    (3.141592653589793, 15.0)
    """
    names = tuple(names)
    boxes = dict(boxes or {})
    fmap = plant.feature_map_of(names)           # ee_x,ee_y: the features of a map the system names
    if fmap is None and len(names) == 1 and names[0] not in plant.state_names:
        try:
            fmap = plant.feature_map(names[0])     # or the map by its name (end_effector)
        except KeyError:
            pass
    if fmap is not None:
        return mapped_features(plant, fmap, K, boxes)
    mapped = {n for m in plant.feature_maps for n in m.names}
    if any(n in mapped for n in names) and all(n in mapped or n in plant.state_names for n in names):
        maps = "; ".join(",".join(m.names) for m in plant.feature_maps)
        raise InputError(f"--features {','.join(names)}: a feature map's features are taken together and in its "
                         f"order ({maps}), not mixed with states or other maps.")
    bad = [n for n in names if n not in plant.state_names and n not in mapped]
    if bad:
        maps = "; ".join(f"{','.join(m.names)} (the feature map {m.name!r})" for m in plant.feature_maps)
        raise InputError(f"--features {','.join(names)}: {bad[0]!r} is not a state of the {plant.name} system "
                         f"({', '.join(plant.state_names)})" + (f" nor a feature map it names ({maps})" if maps else "")
                         + ".")
    lo, hi = [], []
    for n in names:
        try:
            a, b = boxes[n] if n in boxes else plant.feature_box(n)
        except KeyError:
            raise InputError(f"--features: the {plant.name} system states no box for {n!r}; give one with "
                             f"--box {n}=LO:HI.") from None
        lo.append(float(a))
        hi.append(float(b))
    periodic = tuple(n in plant.angles for n in names)
    problem = space_problem(names, lo, hi, periodic, K)
    if problem:
        raise InputError(f"--features {','.join(names)}: {problem}.")
    return FeatureSpace(names, tuple(lo), tuple(hi), periodic, int(K))


def mapped_features(plant, fmap, K: int, boxes: dict | None = None) -> FeatureSpace:
    """The feature space of a system's feature map (boxes from `boxes` or the map's, its periodic features)."""
    boxes = dict(boxes or {})
    lo = tuple(float((boxes.get(n) or fmap.boxes[n])[0]) for n in fmap.names)
    hi = tuple(float((boxes.get(n) or fmap.boxes[n])[1]) for n in fmap.names)
    periodic = tuple(n in fmap.periodic for n in fmap.names)
    problem = space_problem(fmap.names, lo, hi, periodic, K)
    if problem:
        raise InputError(f"--features {','.join(fmap.names)}: {problem}.")
    return FeatureSpace(fmap.names, lo, hi, periodic, int(K), fmap.name, plant)


@dataclass
class TaskDefinition:
    """A distribution over a feature space, as its coefficients phi_k, with how it was made.

    Parameters
    ----------
    space : FeatureSpace
        The space the distribution lives on.
    phi_k : numpy.ndarray, shape (M,)
        Its coefficients in the space's basis.
    provenance : dict, optional
        How it was made (method, demonstrations and their weights, the plant); saved with it.

    Examples
    --------
    >>> definition = upright()
    >>> definition.phi_k.shape
    (121,)
    >>> definition.provenance["method"]
    'true-task'
    """

    space: FeatureSpace
    phi_k: np.ndarray
    provenance: dict = field(default_factory=dict)

    @property
    def basis(self) -> Basis:
        """The spectral basis, or (kernel representation) the `ergimit.kernel_ergodic.KernelBasis`."""
        return self.space.basis

    @property
    def representation(self) -> str:
        """"spectral" (the paper's cosine basis) or "kernel" (ergimit.kernel_ergodic)."""
        return getattr(self.space, "representation", "spectral")

    def density_grid(self, points_per_dim: int = 100):
        return self.basis.density_grid(self.phi_k, points_per_dim)

    def to_dict(self) -> dict:
        out = {"format": FORMAT, "features": self.space.to_dict(),
               "phi_k": [float(v) for v in self.phi_k], "provenance": self.provenance}
        if self.representation != "spectral":   # a spectral file has no such field (older files load unchanged)
            out = {"format": FORMAT, "representation": self.representation, "features": out["features"],
                   "kernel": self.space.kernel_dict(), "phi_k": out["phi_k"], "provenance": self.provenance}
        return out

    def save(self, path: str | Path) -> None:
        atomic_write_text(path, json.dumps(self.to_dict(), indent=1) + "\n")

    @classmethod
    def load(cls, path: str | Path, expect: FeatureSpace | None = None) -> "TaskDefinition":
        """Read a definition file; with `expect`, refuse one over another feature space."""
        path = Path(path)
        try:
            spec = json.loads(read_text(path, "task definition"))
        except json.JSONDecodeError as exc:
            raise InputError(f"{path}: not valid JSON (line {exc.lineno}: {exc.msg}).") from None
        if not isinstance(spec, dict) or spec.get("format") != FORMAT:
            raise InputError(f"{path}: not an ergimit task definition (expected \"format\": \"{FORMAT}\").")
        representation = spec.get("representation", "spectral")
        if representation == "kernel":
            return cls._load_kernel(path, spec, expect)
        if representation != "spectral":
            raise InputError(f"{path}: representation {representation!r} is not one of spectral, kernel.")
        try:
            f = spec["features"]
            names, lo, hi = tuple(map(str, f["names"])), tuple(map(float, f["lo"])), tuple(map(float, f["hi"]))
            periodic, K = tuple(f["periodic"]), f["K"]
            fmap = f.get("map")
            phi_k = np.asarray(spec["phi_k"], float)
        except KeyError as exc:
            raise InputError(f"{path}: malformed task definition (missing field {exc}).") from None
        except (TypeError, ValueError) as exc:
            raise InputError(f"{path}: malformed task definition ({exc}).") from None
        if isinstance(K, float) and K.is_integer():
            K = int(K)
        problem = space_problem(names, lo, hi, periodic, K)
        if problem is None and not all(isinstance(v, bool) for v in periodic):
            problem = f"periodic must be true or false for each dimension, got {list(periodic)!r}"
        if problem is None and fmap is not None and not (isinstance(fmap, str) and fmap):
            problem = f"map must name a feature map of a system, got {fmap!r}"
        if problem:
            raise InputError(f"{path}: features: {problem}.")
        space = FeatureSpace(names, lo, hi, periodic, int(K), fmap)
        n = len(names)
        if phi_k.shape != ((space.K + 1) ** n,):
            raise InputError(f"{path}: phi_k has {phi_k.size} coefficients; K = {space.K} in {n} "
                             f"dimensions needs {(space.K + 1) ** n}.")
        bad = np.flatnonzero(~np.isfinite(phi_k))
        if bad.size:
            raise InputError(f"{path}: phi_k[{bad[0]}] is {phi_k[bad[0]]:g}; every coefficient must be a finite "
                             f"number.")
        huge = np.flatnonzero(np.abs(phi_k) > PHI_K_LIMIT)
        if huge.size:   # a density's |phi_k| is at most max |F_k| (~1 on these boxes); the controller's cost overflows
            raise InputError(f"{path}: phi_k[{huge[0]}] is {phi_k[huge[0]]:g}, beyond any task definition's "
                             f"(|phi_k| <= {PHI_K_LIMIT:g}).")
        if not isinstance(spec.get("provenance", {}), dict):
            raise InputError(f"{path}: provenance must be a mapping.")
        if expect is not None and space.names != expect.names:
            raise InputError(f"{path}: the definition is over {n} dimension(s) ({', '.join(space.names)}); "
                             f"this system needs {len(expect.names)} ({', '.join(expect.names)}).")
        return cls(space, phi_k, spec.get("provenance", {}))

    @classmethod
    def _load_kernel(cls, path: Path, spec: dict, expect: FeatureSpace | None) -> "TaskDefinition":
        from .kernel_ergodic import kernel_space_from_dict

        if not isinstance(spec.get("features"), dict) or not isinstance(spec.get("kernel"), dict):
            raise InputError(f"{path}: a kernel task definition needs the mappings \"features\" and \"kernel\".")
        space = kernel_space_from_dict(path, spec["features"], spec["kernel"])
        try:
            phi_k = np.asarray(spec["phi_k"], float)
        except KeyError:
            raise InputError(f"{path}: malformed task definition (missing field 'phi_k').") from None
        except (TypeError, ValueError) as exc:
            raise InputError(f"{path}: malformed task definition ({exc}).") from None
        m = len(space.lattice)
        if phi_k.shape != (2 * m,):
            raise InputError(f"{path}: phi_k has {phi_k.size} coefficients; {m} kernel frequencies need {2 * m}.")
        bad = np.flatnonzero(~np.isfinite(phi_k) | (np.abs(phi_k) > PHI_K_LIMIT))
        if bad.size:
            raise InputError(f"{path}: phi_k[{bad[0]}] is {phi_k[bad[0]]:g}; every coefficient must be a finite "
                             f"number with |phi_k| <= {PHI_K_LIMIT:g}.")
        if not isinstance(spec.get("provenance", {}), dict):
            raise InputError(f"{path}: provenance must be a mapping.")
        if expect is not None and space.names != expect.names:
            raise InputError(f"{path}: the definition is over {len(space.names)} dimension(s) "
                             f"({', '.join(space.names)}); this system needs {len(expect.names)} "
                             f"({', '.join(expect.names)}).")
        return cls(space, phi_k, spec.get("provenance", {}))


PHI_K_LIMIT = 1e6   # far beyond a learned definition's coefficients, far below where the cost overflows


def _durations(demos: list[Trajectory]) -> list[float]:
    """Each demo's duration; a demo of 0 s (one row) is refused: its weight T / sum T would be 0, silently."""
    for d in demos:
        if not d.duration > 0:
            raise InputError(f"{d.source or 'demonstration'}: the demonstration lasts 0 s ({len(d.t)} row); "
                             f"a demo is weighted by its duration and needs at least two rows.")
    return [d.duration for d in demos]


def _length_weighted(space: FeatureSpace, demos: list[Trajectory]) -> tuple[np.ndarray, list[float]]:
    basis = space.basis
    durations = _durations(demos)
    total = sum(durations)
    c = basis.c_k_batch([(d.t, space.features(d)) for d in demos])
    weights = [T / total for T in durations]
    return weighted_sum(weights, c), weights


def _describe(demos, label, weights):
    return [{"source": d.source, "label": label, "duration_s": round(d.duration, 6), "weight": w}
            for d, w in zip(demos, weights)]


def learn(space: FeatureSpace, positives=(), negatives=(), uniform: bool = False,
          negative_weight: float = NEGATIVE_WEIGHT, weights=None, representation: str = "spectral",
          frequencies: int | None = None, frequency_seed: int | None = None, bandwidth=None) -> TaskDefinition:
    """A task definition from positive and negative demonstrations.

    phi_k = (P - gamma N) / (1 - gamma), P and N the duration-weighted mean coefficients of the positive and
    negative demonstrations (the module's normalisation). posonly: positives only; negonly: negatives with
    `uniform=True` (P the uniform distribution); posneg: both.

    Parameters
    ----------
    space : FeatureSpace
        The task space.
    positives, negatives : sequence of Trajectory
        What to do and what not to do.
    uniform : bool
        Use the uniform distribution as the positive side (negonly).
    negative_weight : float
        gamma, 0 <= gamma < 1 (default `NEGATIVE_WEIGHT`, the paper's 0.5).
    weights : sequence of float, optional
        Explicit signed weights, one a positive then a negative demonstration: phi_k = sum_j w_j c_{k,j}.
    representation : {"spectral", "kernel"}
        "spectral" (the paper's cosine coefficients) or "kernel": the same signed measure as a kernel mean
        embedding (`ergimit.kernel_ergodic`).
    frequencies : int, optional
        Kernel representation: the number of lattice frequencies (default of `ergimit.kernel_ergodic`).
    frequency_seed : int, optional
        Kernel representation: the seed the lattice frequencies are drawn from.
    bandwidth : sequence of float, optional
        Kernel representation: the kernel's bandwidth per feature; by default Scott's rule over all the
        demonstrations' samples.

    Returns
    -------
    TaskDefinition

    Examples
    --------
    >>> import numpy as np
    >>> from ergimit.trajectories import Trajectory
    >>> t = np.arange(0.0, 2.0, 1 / 60)
    >>> near_upright = Trajectory(t=t, states=np.column_stack([np.full_like(t, 0.1)] + [np.zeros_like(t)] * 3),
    ...                           u=np.zeros((t.size, 1)))
    >>> posonly = learn(cartpole_features(), [near_upright])
    >>> posonly.provenance["method"], posonly.phi_k.shape
    ('posonly', (121,))
    >>> learn(cartpole_features(), [], [near_upright], uniform=True).provenance["method"]
    'negonly'
    """
    positives, negatives = list(positives), list(negatives)
    if not positives and not negatives:
        raise InputError("learn: no demonstrations given; pass positive demos, or negative demos with --uniform.")
    if representation not in ("spectral", "kernel"):
        raise InputError(f"learn: representation {representation!r} is not one of spectral, kernel.")
    if representation == "kernel" and getattr(space, "representation", "spectral") != "kernel":
        from .kernel_ergodic import kernel_space

        samples = np.vstack([space.features(d) for d in positives + negatives])
        space = kernel_space(space, samples, frequencies, frequency_seed, bandwidth)
    basis = space.basis
    if weights is not None:
        demos = positives + negatives
        _durations(demos)
        if len(weights) != len(demos):
            raise InputError(f"learn: {len(weights)} weights for {len(demos)} demonstrations.")
        c = basis.c_k_batch([(d.t, space.features(d)) for d in demos])
        phi = weighted_sum(weights, c)
        prov = {"method": "explicit-weights", "demos": _describe(positives, "positive", weights[:len(positives)])
                + _describe(negatives, "negative", weights[len(positives):])}
        if uniform:
            phi = phi + basis.uniform_phi_k()
            prov["uniform_weight"] = 1.0
        return TaskDefinition(space, phi, prov)
    if not 0.0 <= negative_weight < 1.0:
        raise InputError(f"learn: the negative weight gamma must be in [0, 1), got {negative_weight}.")
    if positives:
        P, wp = _length_weighted(space, positives)
    elif uniform:
        P, wp = basis.uniform_phi_k(), []
    else:
        raise InputError("learn: negative demonstrations alone need --uniform (the paper's negonly).")
    prov = {"demos": _describe(positives, "positive", wp)}
    if negatives:
        N, wn = _length_weighted(space, negatives)
        phi = (P - negative_weight * N) / (1.0 - negative_weight)
        prov["demos"] += _describe(negatives, "negative", [-negative_weight * w / (1 - negative_weight) for w in wn])
        prov["negative_weight"] = negative_weight
    else:
        phi = P
    prov["method"] = "posneg" if positives and negatives else ("posonly" if positives else "negonly")
    if not positives:
        prov["uniform_weight"] = 1.0 / (1.0 - negative_weight)
    elif uniform:
        phi = 0.5 * (phi + basis.uniform_phi_k())
        prov["uniform_weight"] = 0.5
    prov["normalisation"] = "(P - gamma N) / (1 - gamma), P and N length-weighted to unit mass"
    if representation == "kernel":
        prov["bandwidth_rule"] = "given" if bandwidth is not None else "Scott: std N^(-1/(n+4)) over all demo samples"
    return TaskDefinition(space, phi, prov)


def upright(space: FeatureSpace | None = None) -> TaskDefinition:
    """The true cart-pole task: a Dirac delta at [theta, theta_dot] = [0, 0].

    Parameters
    ----------
    space : FeatureSpace, optional
        The space (default `cartpole_features()`).

    Returns
    -------
    TaskDefinition

    Examples
    --------
    >>> upright().provenance
    {'method': 'true-task', 'delta_at': [0.0, 0.0]}
    """
    space = space or cartpole_features()
    return TaskDefinition(space, space.basis.delta_phi_k(np.zeros(len(space.names))),
                          {"method": "true-task", "delta_at": [0.0] * len(space.names)})
