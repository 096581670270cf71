"""The spectral representation of Mathew & Mezic (2011): cosine basis F_k on a box, c_k, phi_k, epsilon.

F_k(x) = (1/h_k) prod_i cos(k_i pi (x_i - lo_i) / L_i), k_i = 0..K; h_k makes each F_k unit-norm
on the box; Lambda_k = (1 + ||k||^2)^(-(n+1)/2); epsilon = sum_k Lambda_k (c_k - phi_k)^2.
Points outside the box count at its boundary (clipped), so that stray samples never alias back in.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

__all__ = ["Basis", "ergodic_metric", "weighted_sum"]

_CHUNK = 4096  # samples per block when evaluating F_k, to bound memory for large K and n


@dataclass(frozen=True)
class Basis:
    """Cosine basis of order K (K+1 terms a dimension) on the box [lo, hi] of n feature dimensions.

    F_k(x) = prod_i cos(k_i pi (x_i - lo_i) / L_i) / h_k, normalised so that each F_k has unit L2 norm on
    the box; Lambda_k = (1 + k.k)^(-(n+1)/2) weighs low orders more (Mathew and Mezic). A trajectory's
    c_k is the time average of F_k along it; a distribution's phi_k its inner products with F_k.

    Parameters
    ----------
    lo, hi : tuple of float
        The box's lower and upper bound of every dimension (hi > lo).
    K : int
        Highest order in every dimension (>= 0); the basis has (K + 1)^n terms.
    names : tuple of str, optional
        Names of the dimensions (default x0, x1, ...).

    Examples
    --------
    >>> import numpy as np
    >>> basis = Basis(lo=(0.0,), hi=(1.0,), K=4)
    >>> basis.Lambda_k.shape
    (5,)
    >>> t = np.linspace(0.0, 1.0, 101)
    >>> basis.c_k(t, np.full((101, 1), 0.5)).round(3)
    array([ 1.   ,  0.   , -1.414, -0.   ,  1.414])
    """

    lo: tuple[float, ...]
    hi: tuple[float, ...]
    K: int
    names: tuple[str, ...] = field(default=())

    def __post_init__(self):
        lo, hi = np.asarray(self.lo, float), np.asarray(self.hi, float)
        if lo.shape != hi.shape or lo.ndim != 1 or lo.size == 0:
            raise ValueError("lo and hi must be equal-length sequences with one bound per dimension")
        if not np.all(hi > lo):
            raise ValueError(f"every upper bound must exceed its lower bound (lo={self.lo}, hi={self.hi})")
        if int(self.K) != self.K or self.K < 0:
            raise ValueError(f"K must be a non-negative integer, got {self.K}")
        object.__setattr__(self, "lo", tuple(float(v) for v in lo))
        object.__setattr__(self, "hi", tuple(float(v) for v in hi))
        object.__setattr__(self, "K", int(self.K))
        if not self.names:
            object.__setattr__(self, "names", tuple(f"x{i}" for i in range(lo.size)))

    @property
    def n(self) -> int:
        return len(self.lo)

    @cached_property
    def L(self) -> np.ndarray:
        return np.asarray(self.hi) - np.asarray(self.lo)

    @cached_property
    def k(self) -> np.ndarray:
        """Multi-indices, shape (M, n) with M = (K+1)^n, last dimension varying fastest."""
        return np.indices((self.K + 1,) * self.n).reshape(self.n, -1).T.copy()

    @cached_property
    def h_k(self) -> np.ndarray:
        """Closed-form normalisers: prod_i sqrt(L_i) where k_i = 0, sqrt(L_i / 2) where k_i > 0."""
        return np.prod(np.where(self.k == 0, np.sqrt(self.L), np.sqrt(self.L / 2.0)), axis=1)

    @cached_property
    def Lambda_k(self) -> np.ndarray:
        """Sobolev weights (1 + ||k||^2)^(-(n+1)/2): low frequencies matter most.

        Computed as 1 / sqrt(1 + ||k||^2)^(n+1) by repeated products: the same bits everywhere (pow is not).
        """
        root = np.sqrt(1.0 + np.sum(self.k * self.k, axis=1).astype(float))
        power = np.ones_like(root)
        for _ in range(self.n + 1):
            power = power * root
        return 1.0 / power

    @property
    def volume(self) -> float:
        return float(np.prod(self.L))

    def _scaled(self, x) -> np.ndarray:
        x = np.atleast_2d(np.asarray(x, float))
        if x.shape[1] != self.n:
            raise ValueError(f"points have {x.shape[1]} dimensions, the basis has {self.n}")
        return np.clip(x - np.asarray(self.lo), 0.0, self.L) * (np.pi / self.L)

    def F_k(self, x) -> np.ndarray:
        """Basis functions at points x (N, n) -> (N, M)."""
        from .fpmath import cos_array   # compiled: imported where used, so that the report pages load no numba

        z = self._scaled(x)
        out = np.empty((z.shape[0], self.k.shape[0]))
        orders = np.arange(self.K + 1)
        for a in range(0, z.shape[0], _CHUNK):
            zc = z[a:a + _CHUNK]
            cos = cos_array(zc[:, :, None] * orders)         # (B, n, K+1)
            block = np.ones((zc.shape[0], self.k.shape[0]))
            for i in range(self.n):
                block *= cos[:, i, self.k[:, i]]
            out[a:a + _CHUNK] = block / self.h_k
        return out

    def grad_F_k(self, x) -> np.ndarray:
        """Gradients of the basis functions at points x (N, n) -> (N, M, n); zero outside the box."""
        from .fpmath import cos_array, sin_array

        x = np.atleast_2d(np.asarray(x, float))
        z = self._scaled(x)
        inside = (x >= np.asarray(self.lo)) & (x <= np.asarray(self.hi))
        orders = np.arange(self.K + 1)
        cos = cos_array(z[:, :, None] * orders)
        dsin = -sin_array(z[:, :, None] * orders) * orders * (np.pi / self.L)[None, :, None]
        out = np.empty((z.shape[0], self.k.shape[0], self.n))
        for d in range(self.n):
            g = np.ones((z.shape[0], self.k.shape[0]))
            for i in range(self.n):
                g *= (dsin if i == d else cos)[:, i, self.k[:, i]]
            out[:, :, d] = g * inside[:, d:d + 1]
        return out / self.h_k[None, :, None]

    def c_k(self, t, x) -> np.ndarray:
        """Time-averaged coefficients (1/T) int F_k(x(t)) dt of one trajectory, trapezoidal in real time."""
        return time_average(self.F_k, t, x)

    def c_k_batch(self, trajectories) -> np.ndarray:
        """c_k of several trajectories [(t, x), ...] -> (B, M); lengths may differ."""
        return np.stack([self.c_k(t, x) for t, x in trajectories])

    def quadrature_grid(self, points_per_dim: int = 64) -> tuple[np.ndarray, float]:
        """Midpoint grid over the box and its cell volume (exact for the basis up to order < 2*points)."""
        axes = [lo + (np.arange(points_per_dim) + 0.5) * L / points_per_dim
                for lo, L in zip(self.lo, self.L)]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=1), float(np.prod(self.L / points_per_dim))

    def phi_k_from_density(self, density, points_per_dim: int = 64) -> np.ndarray:
        """Distribution coefficients phi_k = int phi(x) F_k(x) dx of a density callable phi(x (N, n))."""
        grid, cell = self.quadrature_grid(points_per_dim)
        return cell * weighted_sum(np.asarray(density(grid), float), self.F_k(grid))

    def density(self, phi_k, x) -> np.ndarray:
        """The density back from coefficients: phi(x) = sum_k phi_k F_k(x), at points x (N, n)."""
        return np.sum(self.F_k(x) * np.asarray(phi_k, float)[None, :], axis=1)

    def density_grid(self, phi_k, points_per_dim: int = 100) -> tuple[list[np.ndarray], np.ndarray]:
        """The density on a regular grid for heat maps: (axes, values of shape (points,)*n)."""
        axes = [np.linspace(lo, hi, points_per_dim) for lo, hi in zip(self.lo, self.hi)]
        mesh = np.meshgrid(*axes, indexing="ij")
        values = self.density(phi_k, np.stack([m.ravel() for m in mesh], axis=1))
        return axes, values.reshape((points_per_dim,) * self.n)

    def uniform_phi_k(self) -> np.ndarray:
        """Coefficients of the uniform distribution on the box: only k = 0, equal to 1/h_0."""
        phi = np.zeros(self.k.shape[0])
        phi[0] = 1.0 / self.h_k[0]
        return phi

    def delta_phi_k(self, point) -> np.ndarray:
        """Coefficients of a Dirac delta at `point`: phi_k = F_k(point)."""
        return self.F_k(np.asarray(point, float)[None, :])[0]


def time_average(F_k, t, x) -> np.ndarray:
    """(1/T) int F_k(x(t)) dt of one trajectory, trapezoidal in real time (a single sample: F_k there).

    The time average of every representation's basis functions: `Basis.c_k` and the kernel
    representation's mean embedding (`ergimit.kernel_ergodic.KernelBasis.c_k`) both call it.
    """
    t = np.asarray(t, float)
    x = np.atleast_2d(np.asarray(x, float))
    if t.ndim != 1 or t.shape[0] != x.shape[0]:
        raise ValueError("t must be 1-D with one time per sample of x")
    if t.shape[0] == 1:
        return F_k(x)[0]
    T = t[-1] - t[0]
    if T <= 0:
        raise ValueError("a trajectory needs a positive duration to average over")
    dt = np.diff(t)
    w = np.zeros_like(t)
    w[:-1] += dt / 2.0
    w[1:] += dt / 2.0
    return weighted_sum(w, F_k(x)) / T


def weighted_sum(w, rows) -> np.ndarray:
    """sum_i w_i rows_i, row by row in order (w @ rows would go to BLAS, whose summation order depends on the CPU).

    Parameters
    ----------
    w : array_like, shape (m,)
        The weights.
    rows : array_like, shape (m, M)
        The rows to add up.

    Returns
    -------
    numpy.ndarray, shape (M,)
        The weighted sum, the same bytes on every machine.

    Examples
    --------
    >>> import numpy as np
    >>> weighted_sum(np.array([0.5, 0.5]), np.array([[1.0, 2.0], [3.0, 4.0]]))
    array([2., 3.])
    """
    w = np.asarray(w, float)
    rows = np.asarray(rows, float)
    if w.shape[0] != rows.shape[0]:
        raise ValueError(f"{w.shape[0]} weights for {rows.shape[0]} rows")
    return np.sum(w[:, None] * rows, axis=0)


def ergodic_metric(c_k, phi_k, Lambda_k) -> np.ndarray:
    """The ergodic metric epsilon = sum_k Lambda_k (c_k - phi_k)^2.

    Parameters
    ----------
    c_k : array_like, shape (M,) or (B, M)
        A trajectory's coefficients, or a batch of B trajectories' coefficients.
    phi_k : array_like, shape (M,)
        The task definition's coefficients.
    Lambda_k : array_like, shape (M,)
        The basis's weights (`Basis.Lambda_k`).

    Returns
    -------
    numpy.ndarray
        epsilon, a scalar array, or one value a trajectory of the batch.

    Examples
    --------
    >>> import numpy as np
    >>> basis = Basis(lo=(0.0,), hi=(1.0,), K=4)
    >>> c_k = basis.c_k(np.linspace(0.0, 1.0, 101), np.full((101, 1), 0.5))
    >>> round(float(ergodic_metric(c_k, basis.uniform_phi_k(), basis.Lambda_k)), 4)
    0.5176
    """
    d = np.asarray(c_k, float) - np.asarray(phi_k, float)
    return np.sum(np.asarray(Lambda_k) * d * d, axis=-1)
