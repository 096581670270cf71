"""A planar two-link arm in joint space: state [q1, q2, q1_dot, q2_dot], inputs the joint accelerations.

The joints are driven in acceleration (a robot's joint controller under the planner), so each joint is
a double integrator with acceleration, speed and range limits met by the commands (braking room
before each joint's end stop). Its task lives at the end effector: the feature map `end_effector`
(features ee_x, ee_y) is the forward kinematics p = (l1 cos q1 + l2 cos(q1 + q2), l1 sin q1 +
l2 sin(q1 + q2)) with dp/dx, so a definition learned in end-effector coordinates is reconstructed in
joint space (`learn --features ee_x,ee_y`); `end_effector(q)` gives p and dp/dq to numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from .. import fpmath as fp
from . import FeatureMap, InputLimit, System, Wall


@njit(cache=True)
def joint_f(x, u, p, out):
    out[0] = x[2]
    out[1] = x[3]
    out[2] = u[0]
    out[3] = u[1]


@njit(cache=True)
def joint_dfdx(x, u, p, out):
    out[:, :] = 0.0
    out[0, 2] = 1.0
    out[1, 3] = 1.0


@njit(cache=True)
def joint_h(x, p, out):
    out[:, :] = 0.0
    out[2, 0] = 1.0
    out[3, 1] = 1.0


@njit(cache=True)
def forward_kinematics(q1, q2, l1, l2, out, jac):
    """End-effector position (out, 2) and its Jacobian in (q1, q2) (jac, 2 x 2)."""
    s1, c1 = fp.sincos(q1)
    s12, c12 = fp.sincos(q1 + q2)
    out[0] = l1 * c1 + l2 * c12
    out[1] = l1 * s1 + l2 * s12
    jac[0, 0] = -l1 * s1 - l2 * s12
    jac[0, 1] = -l2 * s12
    jac[1, 0] = l1 * c1 + l2 * c12
    jac[1, 1] = l2 * c12


@njit(cache=True)
def ee_y(x, p, out):
    """The end effector (ee_x, ee_y) at the joint angles x[0], x[1] (p = [l1, l2, ...])."""
    s1, c1 = fp.sincos(x[0])
    s12, c12 = fp.sincos(x[0] + x[1])
    out[0] = p[0] * c1 + p[1] * c12
    out[1] = p[0] * s1 + p[1] * s12


@njit(cache=True)
def ee_jac(x, p, out):
    """d(ee_x, ee_y)/dx (2 x 4): the kinematic Jacobian in the joints, 0 in the joint speeds."""
    s1, c1 = fp.sincos(x[0])
    s12, c12 = fp.sincos(x[0] + x[1])
    out[:, :] = 0.0
    out[0, 0] = -p[0] * s1 - p[1] * s12
    out[0, 1] = -p[1] * s12
    out[1, 0] = p[0] * c1 + p[1] * c12
    out[1, 1] = p[1] * c12


@dataclass(frozen=True)
class TwoLinkArm(System):
    """Links l1, l2 (m); joints within [joint_lo, joint_hi] (rad) at |q_dot| <= speed_limit, |q_ddot| <= accel_limit."""

    l1: float = 0.5
    l2: float = 0.4
    accel_limit: float = 2.0
    speed_limit: float = 1.0
    joint_range: float = 2.8     # rad: each joint within +- joint_range

    name = "two_link_arm"
    states = (("q1", "rad"), ("q2", "rad"), ("q1_dot", "rad/s"), ("q2_dot", "rad/s"))
    inputs = (("a1", "rad/s^2"), ("a2", "rad/s^2"))
    angles = ()                  # the joints have end stops; they do not wrap
    perturbed = ("q1", "q2")
    f = staticmethod(joint_f)
    dfdx = staticmethod(joint_dfdx)
    h = staticmethod(joint_h)

    @property
    def params(self) -> np.ndarray:
        return np.array([self.l1, self.l2])

    @property
    def feature_maps(self):  # type: ignore[override]
        reach = self.l1 + self.l2
        return (FeatureMap("end_effector", (("ee_x", "m"), ("ee_y", "m")), ee_y, ee_jac,
                           {"ee_x": (-reach, reach), "ee_y": (-reach, reach)}),)

    def start(self):
        return np.array([0.3, 1.2, 0.0, 0.0])

    def input_limits(self, space=None, bounds=None):
        r = self.joint_range
        return (InputLimit("a1", self.accel_limit, "q1_dot", self.speed_limit, "q1", -r, r),
                InputLimit("a2", self.accel_limit, "q2_dot", self.speed_limit, "q2", -r, r))

    def walls(self, space, config, bounds=None):
        v = 0.9 * self.speed_limit
        return (Wall("q1_dot", -v, v), Wall("q2_dot", -v, v))

    def feature_box(self, name):
        r, v = self.joint_range, self.speed_limit
        return {"q1": (-r, r), "q2": (-r, r), "q1_dot": (-v, v), "q2_dot": (-v, v)}[name]

    def end_effector(self, q) -> tuple[np.ndarray, np.ndarray]:
        """End-effector position and dp/dq at joint angles q = (q1, q2)."""
        out, jac = np.empty(2), np.empty((2, 2))
        forward_kinematics(float(q[0]), float(q[1]), self.l1, self.l2, out, jac)
        return out, jac
