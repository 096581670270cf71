"""The cart-pole of the study: state [theta, theta_dot, x, x_dot], input u = the cart's acceleration.

theta = 0 is upright; the plant itself is x_ddot = u, and the acceleration and speed limits and the
finite track are met by the commands (`input_limits`, braking room before the track's end).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from .. import fpmath as fp
from . import InputLimit, System, Wall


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


@dataclass(frozen=True)
class CartPole(System):
    """The cart-pole of the study (parameters of ergimit/data/cartpole.yaml)."""

    mass: float = 0.1
    length: float = 2.0
    damping: float = 0.1
    gravity: float = 9.81
    accel_limit: float = 20.0
    speed_limit: float = 7.0
    track_half_length: float = 5.0
    sample_rate: float = 60.0

    name = "cartpole"
    states = (("theta", "rad"), ("theta_dot", "rad/s"), ("x", "m"), ("x_dot", "m/s"))
    inputs = (("u", "m/s^2"),)
    angles = ("theta",)
    perturbed = ("theta",)       # the protocol's hanging start, theta = pi + U(-spread, spread)
    success = {"theta": 0.4, "theta_dot": 0.75}   # the study's success set (evaluation.SUCCESS_THETA, ..._DOT)
    f = staticmethod(cartpole_f)
    dfdx = staticmethod(cartpole_dfdx)
    h = staticmethod(cartpole_h)

    @property
    def params(self) -> np.ndarray:
        return np.array([self.gravity / self.length,
                         self.damping / (self.mass * self.length**2),
                         1.0 / self.length])

    @property
    def hanging(self) -> np.ndarray:
        return np.array([np.pi, 0.0, 0.0, 0.0])

    def start(self):
        return self.hanging

    def input_limits(self, space=None, bounds=None):
        """|u| <= accel_limit, |x_dot| <= speed_limit, braking room 5 cm inside the track's end."""
        X = self.track_half_length - 0.05
        return (InputLimit("u", self.accel_limit, "x_dot", self.speed_limit, "x", -X, X),)

    def walls(self, space, config, bounds=None):
        """The edge of the feature box in theta_dot, the cart from track_soft_margin inside the end, 0.9 x the speed limit."""
        td = space.hi[space.names.index("theta_dot")] if space is not None and "theta_dot" in space.names else np.inf
        soft = self.track_half_length - config.track_soft_margin
        vsoft = 0.9 * self.speed_limit
        return (Wall("theta_dot", -td, td), Wall("x", -soft, soft), Wall("x_dot", -vsoft, vsoft))

    def feature_box(self, name):
        from ..definitions import THETA_DOT_MAX

        return {"theta": (-np.pi, np.pi), "theta_dot": (-THETA_DOT_MAX, THETA_DOT_MAX),
                "x": (-self.track_half_length, self.track_half_length),
                "x_dot": (-self.speed_limit, self.speed_limit)}[name]

    def limit_command(self, x_dot: float, u: float, dt: float) -> float:
        """Clip u to the acceleration limit and so that one step keeps |x_c_dot| <= speed limit."""
        lo = max(-self.accel_limit, (-self.speed_limit - x_dot) / dt)
        hi = min(self.accel_limit, (self.speed_limit - x_dot) / dt)
        return float(min(max(u, lo), hi))
