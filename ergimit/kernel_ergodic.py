"""The kernel representation of a task definition: the target as a signed sample measure, compared
with the trajectory's time average through a kernel (the kernel ergodic metric of Sun et al. 2025,
an MMD between the two measures).

The target is mu = (P - gamma N) / (1 - gamma), P and N the length-weighted sample measures of the
positive and negative demos' features (the paper's Eq. 3 with the normalisation of
`ergimit.definitions`). With a shift-invariant kernel k, the metric is

    epsilon = || m(c) - m(mu) ||^2_H = iint k(x - y) d(c - mu)(x) d(c - mu)(y),

c the trajectory's time average and m the mean embedding. The kernel is Gaussian with one bandwidth
sigma_i per feature, represented by random Fourier features on a lattice:

    psi_r(x) = s (cos omega_r . x, sin omega_r . x),  r = 1..m,   omega_{r,i} = j_{r,i} * 2 pi / P_i,

with integer j (drawn by a scrambled Sobol sequence through the normal quantile, omega_i ~ N(0, 1/sigma_i^2),
rounded to the lattice). P_i is the feature's period (its box for a periodic feature, 4 x its box
otherwise: the Gaussian is wrapped at a distance of two boxes, where it has decayed, and a state up to one
box outside stays distinct). On the lattice exp(i omega . x) is the product of per-dimension tables
exp(i j 2 pi x_i / P_i), each built from one sincos by the angle-sum recurrence: a feature costs n complex
products, so one evaluation costs O(m n + n j_max), linear in the dimension (the spectral basis costs (K+1)^n).
s^2 = 1 / (m Z), Z the integral of the kernel over a period, so that psi(x) . psi(y) approximates the
normalised kernel k(x - y) / Z (a density in y) and sum_r phi_r psi_r(x) is the target's kernel-smoothed
density, the same object the spectral representation's sum_k phi_k F_k is.

The coefficients phi (2m numbers) are the target's embedding, c the trajectory's; the metric is
sum_r Lambda_r (c_r - phi_r)^2 with Lambda_r = Z / vol (the spectral metric's units, see `Lambda_k`), the
spectral metric's form, so the controller, its
memory (a running sum of features), the running density term and the learned safety set take either
representation through one dispatch on the task's kind.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from math import erf, sqrt

import numpy as np

from .definitions import FeatureSpace, space_problem
from .errors import InputError

REPRESENTATIONS = ("spectral", "kernel")
DEFAULT_FREQUENCIES = 64     # m: random frequencies (2m features); see docs/engine.md for cost and accuracy
DEFAULT_SEED = 0
APERIODIC_PERIOD = 4.0       # a non-periodic feature's period, in boxes
BANDWIDTH_MIN = 1.0 / 40.0   # Scott's rule is floored at this fraction of the box (bounds the lattice)
BANDWIDTH_MAX = 0.5          # ... and capped at this fraction


def scott_bandwidth(samples, lo, hi) -> np.ndarray:
    """Scott's rule per feature: sigma_i = std_i N^(-1/(n+4)) over the pooled samples (N, n), floored at
    BANDWIDTH_MIN and capped at BANDWIDTH_MAX of the box. Chosen before any run, from the demos alone."""
    x = np.atleast_2d(np.asarray(samples, float))
    N, n = x.shape
    L = np.asarray(hi, float) - np.asarray(lo, float)
    if N < 2:
        return BANDWIDTH_MAX * L
    mean = np.sum(x, axis=0) / N
    std = np.sqrt(np.sum((x - mean) ** 2, axis=0) / (N - 1))
    sigma = std * N ** (-1.0 / (n + 4))
    return np.clip(sigma, BANDWIDTH_MIN * L, BANDWIDTH_MAX * L)


def _normal_cdf(v):
    return 0.5 * (1.0 + erf(v / sqrt(2.0)))


def lattice_probabilities(sigma: float, dw: float, jmax: int) -> np.ndarray:
    """P(round(omega / dw) = j) for omega ~ N(0, 1/sigma^2), j = -jmax..jmax: the lattice measure of one feature."""
    a = sigma * dw
    return np.array([_normal_cdf((j + 0.5) * a) - _normal_cdf((j - 0.5) * a) for j in range(-jmax, jmax + 1)])


def draw_frequencies(sigma, period, m: int, seed: int) -> np.ndarray:
    """Integer lattice indices j (m, n): omega = j 2 pi / P, omega_i ~ N(0, 1/sigma_i^2) by scrambled Sobol points.

    Rounding to integers makes the drawn frequencies the same bits on every machine."""
    from scipy.stats import norm, qmc

    sigma = np.asarray(sigma, float)
    n = sigma.size
    u = qmc.Sobol(d=n, scramble=True, seed=int(seed)).random(int(m))
    u = np.clip(u, 1e-12, 1 - 1e-12)
    omega = norm.ppf(u) / sigma
    dw = 2.0 * np.pi / np.asarray(period, float)
    return np.rint(omega / dw).astype(np.int64)


@dataclass
class KernelBasis:
    """Random Fourier features of a Gaussian kernel on a lattice (see the module): the kernel twin of
    `ergimit.spectral.Basis`, with the same methods (F_k are the features, phi_k the target's embedding)."""

    lo: np.ndarray
    hi: np.ndarray
    periodic: np.ndarray
    sigma: np.ndarray
    freq: np.ndarray          # (m, n) integer lattice indices
    names: tuple = field(default=())

    def __post_init__(self):
        self.lo = np.asarray(self.lo, float)
        self.hi = np.asarray(self.hi, float)
        self.periodic = np.asarray(self.periodic, bool)
        self.sigma = np.asarray(self.sigma, float)
        self.freq = np.asarray(self.freq, np.int64).reshape(-1, self.lo.size)

    @property
    def n(self) -> int:
        return self.lo.size

    @property
    def m(self) -> int:
        return self.freq.shape[0]

    @cached_property
    def L(self) -> np.ndarray:
        return self.hi - self.lo

    @cached_property
    def period(self) -> np.ndarray:
        return np.where(self.periodic, self.L, APERIODIC_PERIOD * self.L)

    @cached_property
    def dw(self) -> np.ndarray:
        """The lattice spacing of each feature's frequencies, 2 pi / P_i."""
        return 2.0 * np.pi / self.period

    @cached_property
    def omega(self) -> np.ndarray:
        return self.freq * self.dw[None, :]

    @cached_property
    def Z(self) -> float:
        """Integral of the (lattice) kernel over one period: prod_i P_i p_i(0)."""
        return float(np.prod([P * lattice_probabilities(s, w, 0)[0]
                               for P, s, w in zip(self.period, self.sigma, self.dw)]))

    @cached_property
    def scale(self) -> float:
        return 1.0 / np.sqrt(self.m * self.Z)

    @cached_property
    def Lambda_k(self) -> np.ndarray:
        """The metric's weight, Z / vol for every feature: epsilon = (1/vol) iint k d(c - mu) d(c - mu) with the
        unit-peak kernel k, in the spectral metric's units (its F_k are normalised on the box, so it too is
        a unit-peak kernel's distance over the box's volume). Without it the metric is vol / Z times the
        spectral one (60x in the cart-pole's 2-D box, 3600x in 4-D) and the controller's q, R and walls,
        set for the spectral metric, lose their balance (docs/engine.md)."""
        return np.full(2 * self.m, self.Z / self.volume)

    @property
    def volume(self) -> float:
        return float(np.prod(self.L))

    def _s(self, x) -> np.ndarray:
        x = np.atleast_2d(np.asarray(x, float))
        if x.shape[1] != self.n:
            raise ValueError(f"points have {x.shape[1]} dimensions, the kernel basis has {self.n}")
        s = x - self.lo
        return np.where(self.periodic, np.mod(s, self.L), s)

    def _theta(self, x) -> np.ndarray:
        s = self._s(x)
        th = np.zeros((s.shape[0], self.m))
        for i in range(self.n):   # in feature order (a BLAS product would sum in a CPU-dependent order)
            th += s[:, i:i + 1] * self.omega[None, :, i]
        return th

    def F_k(self, x) -> np.ndarray:
        """Features at points x (N, n) -> (N, 2m), interleaved (cos, sin) times the scale s."""
        from .fpmath import cos_array, sin_array

        th = self._theta(x)
        out = np.empty((th.shape[0], 2 * self.m))
        out[:, 0::2] = cos_array(th) * self.scale
        out[:, 1::2] = sin_array(th) * self.scale
        return out

    def grad_F_k(self, x) -> np.ndarray:
        """Gradients of the features at points x (N, n) -> (N, 2m, n)."""
        from .fpmath import cos_array, sin_array

        th = self._theta(x)
        c, s = cos_array(th) * self.scale, sin_array(th) * self.scale
        out = np.empty((th.shape[0], 2 * self.m, self.n))
        out[:, 0::2, :] = -s[:, :, None] * self.omega[None]
        out[:, 1::2, :] = c[:, :, None] * self.omega[None]
        return out

    def c_k(self, t, x) -> np.ndarray:
        """The trajectory's mean embedding (1/T) int psi(x(t)) dt, trapezoidal in real time."""
        from .spectral import time_average

        return time_average(self.F_k, t, x)

    def c_k_batch(self, trajectories) -> np.ndarray:
        return np.stack([self.c_k(t, x) for t, x in trajectories])

    def density(self, phi_k, x) -> np.ndarray:
        """The target's kernel-smoothed density sum_r phi_r psi_r(x) at points x (N, n)."""
        return np.sum(self.F_k(x) * np.asarray(phi_k, float)[None, :], axis=1)

    def density_grid(self, phi_k, points_per_dim: int = 100):
        axes = [np.linspace(lo, hi, points_per_dim) for lo, hi in zip(self.lo, self.hi)]
        mesh = np.meshgrid(*axes, indexing="ij")
        values = self.density(phi_k, np.stack([m.ravel() for m in mesh], axis=1))
        return axes, values.reshape((points_per_dim,) * self.n)

    def uniform_phi_k(self) -> np.ndarray:
        """Embedding of the uniform distribution on the box: prod_i (exp(i w_i L_i) - 1) / (i w_i L_i), in closed form."""
        from .fpmath import cos_array, sin_array

        re = np.ones(self.m)
        im = np.zeros(self.m)
        for i in range(self.n):
            a = self.omega[:, i] * self.L[i]
            safe = np.where(a == 0.0, 1.0, a)
            fr = np.where(a == 0.0, 1.0, sin_array(safe) / safe)
            fi = np.where(a == 0.0, 0.0, (1.0 - cos_array(safe)) / safe)
            re, im = re * fr - im * fi, re * fi + im * fr
        out = np.empty(2 * self.m)
        out[0::2] = re * self.scale
        out[1::2] = im * self.scale
        return out

    def phi_k_from_density(self, density, points_per_dim: int = 64) -> np.ndarray:
        """The embedding of a (signed) density callable phi(x (N, n)): the midpoint-grid sample measure
        sum_g phi(g) cell delta_g, the kernel twin of `Basis.phi_k_from_density`."""
        from .spectral import weighted_sum

        axes = [lo + (np.arange(points_per_dim) + 0.5) * L / points_per_dim for lo, L in zip(self.lo, self.L)]
        mesh = np.meshgrid(*axes, indexing="ij")
        grid = np.stack([m.ravel() for m in mesh], axis=1)
        cell = float(np.prod(self.L / points_per_dim))
        return cell * weighted_sum(np.asarray(density(grid), float), self.F_k(grid))

    def delta_phi_k(self, point) -> np.ndarray:
        return self.F_k(np.asarray(point, float)[None, :])[0]

    # the kernel itself, for brute-force checks ------------------------------------------------------------

    def exact_kernel(self, d) -> np.ndarray:
        """k(d) of the lattice measure the frequencies are drawn from (prod_i sum_j p_ij cos(j dw_i d_i)),
        normalised like the features: psi(x) . psi(y) -> exact_kernel(x - y) as m grows."""
        d = np.atleast_2d(np.asarray(d, float))
        out = np.ones(d.shape[0])
        for i in range(self.n):
            jmax = int(np.ceil(7.0 / (self.sigma[i] * self.dw[i]))) + 1   # p_j < 1e-11 beyond
            p = lattice_probabilities(self.sigma[i], self.dw[i], jmax)
            j = np.arange(-jmax, jmax + 1)
            out *= np.cos(np.outer(d[:, i], j * self.dw[i])) @ p
        return out / self.Z

    def sampled_kernel(self, d) -> np.ndarray:
        """The kernel the features represent exactly: (1/(m Z)) sum_r cos(omega_r . d)."""
        d = np.atleast_2d(np.asarray(d, float))
        return np.cos(d @ self.omega.T).sum(axis=1) / (self.m * self.Z)

    def to_dict(self) -> dict:
        return {"bandwidth": [float(v) for v in self.sigma], "period": [float(v) for v in self.period],
                "frequencies": int(self.m), "scale": float(self.scale),
                "lattice": [[int(v) for v in row] for row in self.freq]}


def brute_force_metric(basis: KernelBasis, kernel, x, wx, y, wy) -> float:
    """|| sum_a wx_a delta(x_a) - sum_b wy_b delta(y_b) ||^2 in the kernel's space by the exact double sum."""
    x, y = np.atleast_2d(x), np.atleast_2d(y)
    wx, wy = np.asarray(wx, float), np.asarray(wy, float)

    def gram(a, b):
        d = a[:, None, :] - b[None, :, :]
        return kernel(d.reshape(-1, basis.n)).reshape(a.shape[0], b.shape[0])

    return float(wx @ gram(x, x) @ wx - 2.0 * wx @ gram(x, y) @ wy + wy @ gram(y, y) @ wy)


@dataclass(frozen=True)
class KernelSpace(FeatureSpace):
    """A feature space whose definitions are in the kernel representation: the box and wrapping of
    `FeatureSpace` (K is unused), the bandwidth per feature and the lattice frequencies."""

    bandwidth: tuple = ()
    lattice: tuple = ()       # m rows of n integers
    seed: int = DEFAULT_SEED

    representation = "kernel"

    @cached_property
    def basis(self) -> KernelBasis:
        return KernelBasis(self.lo, self.hi, self.periodic, self.bandwidth, np.array(self.lattice, np.int64),
                           self.names)

    def to_dict(self) -> dict:
        return {"names": list(self.names), "lo": list(self.lo), "hi": list(self.hi),
                "periodic": list(self.periodic)}

    def kernel_dict(self) -> dict:
        return {"seed": int(self.seed), **self.basis.to_dict()}


def kernel_space(space: FeatureSpace, samples, frequencies: int | None = None, seed: int | None = None,
                 bandwidth=None) -> KernelSpace:
    """The kernel twin of `space`: bandwidth given (one per feature, or one for all) or by Scott's rule over
    the pooled demo samples, and `frequencies` lattice frequencies drawn from `seed`."""
    m = DEFAULT_FREQUENCIES if frequencies is None else frequencies
    seed = DEFAULT_SEED if seed is None else seed
    if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or m < 1:
        raise InputError(f"--frequencies {m}: the number of random frequencies must be a whole number >= 1.")
    n = len(space.names)
    if bandwidth is None:
        sigma = scott_bandwidth(samples, space.lo, space.hi)
    else:
        sigma = np.broadcast_to(np.asarray(bandwidth, float).ravel(), (n,)) if np.size(bandwidth) in (1, n) \
            else None
        if sigma is None:
            raise InputError(f"--bandwidth: {np.size(bandwidth)} values for {n} features ({', '.join(space.names)}); "
                             f"give one for all or one per feature.")
        if not np.all(np.isfinite(sigma) & (sigma > 0)):
            raise InputError(f"--bandwidth {', '.join(f'{v:g}' for v in sigma)}: every bandwidth must be a positive "
                             f"number in the feature's units.")
    period = np.where(space.periodic, np.subtract(space.hi, space.lo),
                      APERIODIC_PERIOD * np.subtract(space.hi, space.lo))
    lattice = draw_frequencies(sigma, period, int(m), int(seed))
    return KernelSpace(space.names, space.lo, space.hi, space.periodic, 1, bandwidth=tuple(float(v) for v in sigma),
                       lattice=tuple(tuple(int(v) for v in row) for row in lattice), seed=int(seed))


def kernel_space_from_dict(path, features: dict, spec: dict) -> KernelSpace:
    """A KernelSpace from a definition file's "features" and "kernel" fields (refused in one sentence)."""
    try:
        names, lo, hi = tuple(map(str, features["names"])), tuple(map(float, features["lo"])), \
            tuple(map(float, features["hi"]))
        periodic = tuple(features["periodic"])
        sigma = tuple(map(float, spec["bandwidth"]))
        lattice = np.asarray(spec["lattice"], dtype=float)
        seed = spec.get("seed", DEFAULT_SEED)
    except KeyError as exc:
        raise InputError(f"{path}: malformed kernel task definition (missing field {exc}).") from None
    except (TypeError, ValueError) as exc:
        raise InputError(f"{path}: malformed kernel task definition ({exc}).") from None
    problem = space_problem(names, lo, hi, periodic, 1)
    if problem is None and not all(isinstance(v, bool) for v in periodic):
        problem = f"periodic must be true or false for each dimension, got {list(periodic)!r}"
    if problem:
        raise InputError(f"{path}: features: {problem}.")
    n = len(names)
    if len(sigma) != n or not all(np.isfinite(v) and v > 0 for v in sigma):
        raise InputError(f"{path}: kernel.bandwidth must hold one positive number per feature ({n}).")
    if lattice.ndim != 2 or lattice.shape[1] != n or lattice.shape[0] < 1 or not np.all(lattice == np.rint(lattice)):
        raise InputError(f"{path}: kernel.lattice must be rows of {n} whole numbers, one row per frequency.")
    if np.max(np.abs(lattice)) > LATTICE_LIMIT:
        raise InputError(f"{path}: kernel.lattice holds {np.max(np.abs(lattice)):g}, beyond any drawn frequency "
                         f"(|j| <= {LATTICE_LIMIT}).")
    return KernelSpace(names, lo, hi, periodic, 1, bandwidth=sigma,
                       lattice=tuple(tuple(int(v) for v in row) for row in lattice), seed=int(seed))


LATTICE_LIMIT = 100_000
