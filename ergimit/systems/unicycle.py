"""A unicycle (differential-drive base) on a square floor: state [x, y, heading], inputs forward speed and turn rate.

Kinematic: x_dot = v cos(heading), y_dot = v sin(heading), heading_dot = omega. The inputs are
speeds, so the limits are |v| <= speed_limit and |omega| <= turn_limit; the floor's edges are soft
walls (there is no braking room to keep: the base stops at once). Its task space is (x, y).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from .. import fpmath as fp
from . import InputLimit, System, Wall


@njit(cache=True)
def unicycle_f(x, u, p, out):
    s, c = fp.sincos(x[2])
    out[0] = u[0] * c
    out[1] = u[0] * s
    out[2] = u[1]


@njit(cache=True)
def unicycle_dfdx(x, u, p, out):
    s, c = fp.sincos(x[2])
    out[:, :] = 0.0
    out[0, 2] = -u[0] * s
    out[1, 2] = u[0] * c


@njit(cache=True)
def unicycle_h(x, p, out):
    s, c = fp.sincos(x[2])
    out[:, :] = 0.0
    out[0, 0] = c
    out[1, 0] = s
    out[2, 1] = 1.0


@dataclass(frozen=True)
class Unicycle(System):
    """A differential-drive base on a floor of side `floor` (m), starting at its centre facing +x."""

    speed_limit: float = 0.5     # m/s
    turn_limit: float = 2.0      # rad/s
    floor: float = 2.0           # m, the floor is [0, floor] x [0, floor]

    name = "unicycle"
    states = (("x", "m"), ("y", "m"), ("heading", "rad"))
    inputs = (("v", "m/s"), ("omega", "rad/s"))
    angles = ("heading",)
    perturbed = ("heading",)
    f = staticmethod(unicycle_f)
    dfdx = staticmethod(unicycle_dfdx)
    h = staticmethod(unicycle_h)

    def start(self):
        return np.array([0.5 * self.floor, 0.5 * self.floor, 0.0])

    def input_limits(self, space=None, bounds=None):
        return (InputLimit("v", self.speed_limit), InputLimit("omega", self.turn_limit))

    def walls(self, space, config, bounds=None):
        return (Wall("x", 0.0, self.floor), Wall("y", 0.0, self.floor))

    def feature_box(self, name):
        return {"x": (0.0, self.floor), "y": (0.0, self.floor), "heading": (-np.pi, np.pi)}[name]
