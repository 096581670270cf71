"""An n-D double integrator x = [p_1..p_n, v_1..v_n], u = [a_1..a_n]: the arm's end effector in its workspace."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from . import InputLimit, System, Wall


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


@dataclass(frozen=True)
class DoubleIntegrator(System):
    """n-D double integrator with the same acceleration and speed limits on every axis."""

    dims: int = 2
    accel_limit: float = 1.0
    speed_limit: float = 0.5

    name = "double_integrator"
    f = staticmethod(double_integrator_f)
    dfdx = staticmethod(double_integrator_dfdx)
    h = staticmethod(double_integrator_h)

    @property
    def states(self):  # type: ignore[override]
        names = ("x", "y", "z", "w")[: self.dims] if self.dims <= 4 else tuple(f"p{i}" for i in range(self.dims))
        return tuple((n, "m") for n in names) + tuple((f"{n}_dot", "m/s") for n in names)

    @property
    def inputs(self):  # type: ignore[override]
        return tuple((f"u_{n}", "m/s^2") for n, _ in self.states[: self.dims])

    @property
    def params(self) -> np.ndarray:
        return np.array([float(self.dims)])

    def _box(self, space, bounds, i):
        """(lo, hi) of position i: from `bounds` (dims x 2), else the feature box if it has the axis, else none."""
        if bounds is not None:
            return bounds[i]
        name = self.state_names[i]
        if space is not None and name in space.names:
            return space.lo[space.names.index(name)], space.hi[space.names.index(name)]
        return -np.inf, np.inf

    def input_limits(self, space=None, bounds=None):
        """Per axis: |a| <= accel_limit, |v| <= speed_limit, braking room inside the position's box."""
        names, d = self.state_names, self.dims
        return tuple(InputLimit(self.input_names[i], self.accel_limit, names[d + i], self.speed_limit, names[i],
                                *self._box(space, bounds, i)) for i in range(d))

    def walls(self, space, config, bounds=None):
        """Per axis: the position's box (where it has one) and 0.9 x the speed limit."""
        names, d, out = self.state_names, self.dims, []
        for i in range(d):
            lo, hi = self._box(space, bounds, i)
            if np.isfinite(lo):
                out.append(Wall(names[i], lo, hi))
            out.append(Wall(names[d + i], -0.9 * self.speed_limit, 0.9 * self.speed_limit))
        return tuple(out)
