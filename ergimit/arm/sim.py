"""The pybullet scene of the arm tasks: table, fixed-base Franka Panda, obstacle and target; IK and joint control.

One `ArmSim` owns two pybullet clients of its own (so several can coexist and tests do not share
state): the physics scene, stepped at 240 Hz, and a kinematic copy of the arm on which inverse
kinematics is iterated (pybullet's IK reads the body's current joint state, so solving it on the
simulated arm would disturb the physics). Every call passes its client id; the same inputs give
the same outputs.
"""

from __future__ import annotations

import os
import sys

import numpy as np
import pybullet as p
import pybullet_data

from .. import fpmath as fp
from ..errors import InputError
from .tasks import ReachingTask, TaskLayout

PANDA_URDF = "franka_panda/panda.urdf"
ARM_JOINTS = (0, 1, 2, 3, 4, 5, 6)
FINGER_JOINTS = (9, 10)
EE_LINK = 11                                  # panda_grasptarget, between the fingertips (no collision shape)
REST_POSE = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)
FINGER_OPENING = 0.01                         # m per finger, held throughout
GRIPPER_DOWN = (1.0, 0.0, 0.0, 0.0)           # quaternion (x, y, z, w): roll pi, the gripper's z axis points down
TIME_STEP = 1.0 / 240.0                       # physics step (s)
SUBSTEPS = 4                                  # physics steps per control tick: IK and joint targets at 60 Hz
CONTROL_DT = SUBSTEPS * TIME_STEP
# Joint motors: the Panda's torque limits (N m), and position/velocity gains of pybullet's motor
# constraint; joint targets are interpolated over each tick with a velocity feed-forward.
ARM_FORCES = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
FINGER_FORCE = 20.0
POSITION_GAIN = 0.3
VELOCITY_GAIN = 1.0
IK_ITERATIONS = 10                            # null-space IK iterations per solve (warm-started every tick)
TABLE_URDF = "table/table.urdf"               # its top is 0.625 m above its origin
TABLE_TOP_OFFSET = 0.625
TABLE_POSITION = (0.5, 0.0)                   # table centre (1.5 x 1.0 m) under the workspace


class ArmSim:
    """The simulated arm in a task's scene: reset, drive the end effector one tick at a time, measure."""

    def __init__(self, task: TaskLayout, gui: bool = False):
        self.task = task
        self.gui = gui
        if gui and sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
            # pybullet would end the whole process with "cannot connect to X server".
            raise InputError("the pybullet GUI needs a display, and DISPLAY is not set.")
        self._cid = p.connect(p.GUI if gui else p.DIRECT)
        self._kid = p.connect(p.DIRECT)
        try:
            if self._cid < 0 or self._kid < 0:
                raise RuntimeError("pybullet could not start a physics client.")
            self._build_scene()
        except Exception:
            self.close()
            raise

    # -- scene ---------------------------------------------------------------------------------

    def _build_scene(self) -> None:
        c, task = self._cid, self.task
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=self._kid)
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
        p.setTimeStep(TIME_STEP, physicsClientId=c)
        if self.gui:
            p.configureDebugVisualizer(p.COV_ENABLE_GUI, 0, physicsClientId=c)
            p.configureDebugVisualizer(p.COV_ENABLE_KEYBOARD_SHORTCUTS, 0, physicsClientId=c)
            # Looking along +x from behind the robot, so the arrow keys match the screen.
            p.resetDebugVisualizerCamera(1.2, -90.0, -45.0, [0.5, 0.0, 0.0], physicsClientId=c)
        p.loadURDF("plane.urdf", [0.0, 0.0, -TABLE_TOP_OFFSET], physicsClientId=c)
        p.loadURDF(TABLE_URDF, [*TABLE_POSITION, -TABLE_TOP_OFFSET], useFixedBase=True, physicsClientId=c)
        self.robot = p.loadURDF(PANDA_URDF, [0.0, 0.0, 0.0], useFixedBase=True, physicsClientId=c)
        self._kin = p.loadURDF(PANDA_URDF, [0.0, 0.0, 0.0], useFixedBase=True, physicsClientId=self._kid)
        ob = task.obstacle
        shape = p.createCollisionShape(p.GEOM_CYLINDER, radius=ob.radius, height=ob.height, physicsClientId=c)
        look = p.createVisualShape(p.GEOM_CYLINDER, radius=ob.radius, length=ob.height,
                                   rgbaColor=[0.85, 0.15, 0.15, 1.0], physicsClientId=c)
        self.obstacle = p.createMultiBody(0.0, shape, look, [ob.x, ob.y, ob.height / 2], physicsClientId=c)
        if isinstance(task, ReachingTask):
            mark = p.createVisualShape(p.GEOM_CYLINDER, radius=task.tolerance, length=0.002,
                                       rgbaColor=[0.15, 0.35, 0.9, 1.0], physicsClientId=c)
            p.createMultiBody(0.0, -1, mark, [*task.target, 0.001], physicsClientId=c)
        self._joints = ARM_JOINTS + FINGER_JOINTS
        info = [p.getJointInfo(self.robot, j, physicsClientId=c) for j in self._joints]
        self.lower = np.array([i[8] for i in info])
        self.upper = np.array([i[9] for i in info])
        self._rest = list(REST_POSE) + [FINGER_OPENING] * len(FINGER_JOINTS)
        self._forces = list(ARM_FORCES) + [FINGER_FORCE] * len(FINGER_JOINTS)
        self._marker = None
        if self.gui:
            self._draw_workspace()
        self._q_target = np.array(self._rest)

    def _draw_workspace(self) -> None:
        (x0, x1), (y0, y1) = self.task.workspace
        corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        for a, b in zip(corners, corners[1:] + corners[:1]):
            p.addUserDebugLine([*a, 0.002], [*b, 0.002], [0.2, 0.6, 0.2], 2.0, physicsClientId=self._cid)
        dot = p.createVisualShape(p.GEOM_SPHERE, radius=0.008, rgbaColor=[0.1, 0.8, 0.1, 0.8],
                                  physicsClientId=self._cid)
        self._marker = p.createMultiBody(0.0, -1, dot, [0.0, 0.0, -1.0], physicsClientId=self._cid)

    def close(self) -> None:
        """Disconnect both clients (idempotent)."""
        for attr in ("_cid", "_kid"):
            cid = getattr(self, attr, -1)
            if cid >= 0 and p.isConnected(physicsClientId=cid):
                p.disconnect(physicsClientId=cid)
            setattr(self, attr, -1)

    def __enter__(self) -> "ArmSim":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def client_id(self) -> int:
        """The physics client (e.g. for p.getKeyboardEvents in GUI mode)."""
        return self._cid

    # -- kinematics ----------------------------------------------------------------------------

    def _set_kinematic(self, q) -> None:
        p.resetJointStatesMultiDof(self._kin, self._joints, [[float(v)] for v in q], physicsClientId=self._kid)

    def solve_ik(self, position, seed=None, rounds: int = 1) -> np.ndarray:
        """Joint positions (7 arm + 2 fingers) putting the grasp point at `position`, gripper down.

        pybullet's null-space IK (joint limits, ranges and the rest pose) from `seed` fixes the
        posture but stops ~1-2 mm short, pulled towards the rest pose; one Gauss-Newton step on
        the position and orientation error from that posture removes the residual (to ~0.01 mm).
        `rounds` > 1 repeats both from the last answer, for seeds far from the answer. The answer
        is clipped to the joint limits.
        """
        q = np.array(self._rest if seed is None else seed, float)
        target = [float(v) for v in position]
        ranges = list(self.upper - self.lower)
        for _ in range(rounds):
            self._set_kinematic(q)
            q = np.array(p.calculateInverseKinematics(
                self._kin, EE_LINK, target, GRIPPER_DOWN, lowerLimits=list(self.lower),
                upperLimits=list(self.upper), jointRanges=ranges, restPoses=self._rest,
                maxNumIterations=IK_ITERATIONS, residualThreshold=1e-5, physicsClientId=self._kid))
            q = self._newton_step(q, np.array(target))
        q[len(ARM_JOINTS):] = FINGER_OPENING
        return np.clip(q, self.lower, self.upper)

    def _newton_step(self, q, target) -> np.ndarray:
        """One least-squares step of the arm joints on the grasp point's pose error (world frame)."""
        self._set_kinematic(q)
        state = p.getLinkState(self._kin, EE_LINK, computeForwardKinematics=True, physicsClientId=self._kid)
        error = np.concatenate([target - np.array(state[4]), _rotation_error(GRIPPER_DOWN, state[5])])
        zeros = [0.0] * len(q)
        lin, ang = p.calculateJacobian(self._kin, EE_LINK, [0.0, 0.0, 0.0], list(q), zeros, zeros,
                                       physicsClientId=self._kid)
        jac = np.vstack([lin, ang])[:, : len(ARM_JOINTS)]
        q = q.copy()
        q[: len(ARM_JOINTS)] += fp.min_norm_step(np.ascontiguousarray(jac, dtype=float), error)
        return q

    def forward_kinematics(self, q) -> np.ndarray:
        """Grasp-point position of joint positions q on the kinematic copy (the physics is untouched)."""
        self._set_kinematic(q)
        return np.array(p.getLinkState(self._kin, EE_LINK, computeForwardKinematics=True,
                                       physicsClientId=self._kid)[4])

    # -- physics -------------------------------------------------------------------------------

    def desired_position(self, xy) -> np.ndarray:
        """The 3-D desired end-effector position of a planar point: (x, y, z_d)."""
        return np.array([float(xy[0]), float(xy[1]), self.task.z_d])

    def reset(self, xy, settle: float = 0.5) -> None:
        """Put the arm at the IK solution for (x, y, z_d), at rest, and hold it there for `settle` s."""
        q = self.solve_ik(self.desired_position(xy), rounds=4)
        p.resetJointStatesMultiDof(self.robot, self._joints, [[float(v)] for v in q],
                                   targetVelocities=[[0.0]] * len(q), physicsClientId=self._cid)
        self._q_target = q
        self._command(q, np.zeros_like(q))
        for _ in range(int(round(settle / TIME_STEP))):
            p.stepSimulation(physicsClientId=self._cid)
        self._show_marker(xy)

    def _command(self, q, qdot) -> None:
        p.setJointMotorControlArray(self.robot, self._joints, p.POSITION_CONTROL, targetPositions=list(q),
                                    targetVelocities=list(qdot), forces=self._forces,
                                    positionGains=[POSITION_GAIN] * len(q), velocityGains=[VELOCITY_GAIN] * len(q),
                                    physicsClientId=self._cid)

    def drive(self, xy) -> bool:
        """One control tick (1/60 s) towards the desired end effector (x, y, z_d); True if the arm touched the obstacle.

        IK once per tick from the previous joint target; the joint targets move linearly over the
        tick's physics steps with the matching velocity feed-forward.
        """
        q_new = self.solve_ik(self.desired_position(xy), seed=self._q_target)
        q_old = self._q_target
        qdot = (q_new - q_old) / CONTROL_DT
        touched = False
        for s in range(1, SUBSTEPS + 1):
            self._command(q_old + (q_new - q_old) * (s / SUBSTEPS), qdot)
            p.stepSimulation(physicsClientId=self._cid)
            touched = touched or self.in_contact()
        self._q_target = q_new
        self._show_marker(xy)
        return touched

    def _show_marker(self, xy) -> None:
        if self._marker is not None:
            p.resetBasePositionAndOrientation(self._marker, list(self.desired_position(xy)), [0, 0, 0, 1],
                                              physicsClientId=self._cid)

    # -- measurements --------------------------------------------------------------------------

    def ee_position(self) -> np.ndarray:
        """Measured grasp-point position (world frame, m)."""
        return np.array(p.getLinkState(self.robot, EE_LINK, computeForwardKinematics=True,
                                       physicsClientId=self._cid)[4])

    def in_contact(self) -> bool:
        """Whether any link of the arm touches the obstacle after the last physics step.

        All links with a collision shape count: base, links 0-6, hand and fingers (8-10); the
        flange (7) and the grasp target (11) have none.
        """
        return len(p.getContactPoints(self.robot, self.obstacle, physicsClientId=self._cid)) > 0

    def clearance(self, max_distance: float = 0.2) -> float:
        """Smallest distance between the arm's collision shapes and the obstacle (capped at max_distance)."""
        pts = p.getClosestPoints(self.robot, self.obstacle, max_distance, physicsClientId=self._cid)
        return min([pt[8] for pt in pts], default=max_distance)


def _rotation_error(q_des, q_cur) -> np.ndarray:
    """Small-angle rotation vector (world frame) taking orientation q_cur to q_des (quaternions x, y, z, w)."""
    x1, y1, z1, w1 = q_des
    x2, y2, z2, w2 = -q_cur[0], -q_cur[1], -q_cur[2], q_cur[3]   # conjugate of q_cur
    w = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2
    v = np.array([w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                  w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                  w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])
    return 2.0 * np.copysign(1.0, w) * v
