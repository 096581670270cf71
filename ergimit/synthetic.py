"""Synthetic tasks for the shipped example systems: scripted operators, positives and negatives.

Each task is a region to cover and a region to keep out of, demonstrated by a scripted operator (no
person in the loop): positives cover the region and go round the keep-out, negatives cross it.

- `unicycle_task`: the base covers the floor's lower half, keeping out of a disc in it; negatives
  drive straight through the disc.
- `arm_task`: the two-link arm's end effector covers a square target region, keeping out of a disc
  inside it, in end-effector coordinates (the `end_effector` feature map); the operator moves the
  end effector and the joints follow by inverse kinematics (elbow up); negatives sweep through the disc.
- `cartpole_track_task`: the expert's optimal swing-ups (positives) and runs that push the cart into
  each end of the track (negatives), for the cart-pole's four states as features.

A task is a `SyntheticTask`: the plant, the positives and negatives (trajectories of the plant's
states), the feature names to learn in, the target region and the keep-out disc (feature
coordinates), and `coverage` / `entries` to score a run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .trajectories import Trajectory


@dataclass
class SyntheticTask:
    """A scripted task: demos, its feature space by name, the target box and the keep-out disc."""

    name: str
    plant: object
    positives: list
    negatives: list
    features: tuple
    target: tuple = ()          # ((lo_1, hi_1), (lo_2, hi_2)) in feature coordinates
    disc: tuple = ()            # (center_1, center_2, radius) in feature coordinates
    K: int = 8

    def points(self, traj: Trajectory) -> np.ndarray:
        """The run's first two features at each row (the end effector for the arm, x, y for the base)."""
        fmap = self.plant.feature_map_of(self.features)
        if fmap is not None:
            X = np.column_stack([traj.column(n) for n in self.plant.state_names])
            return fmap.values(X, self.plant._p())[:, :2]
        return np.column_stack([traj.column(n) for n in self.features[:2]])

    def coverage(self, traj: Trajectory, cells: int = 10) -> float:
        """Share of the target box's cells (cells x cells, those wholly outside the disc) the run visits."""
        (x0, x1), (y0, y1) = self.target
        cx, cy, r = self.disc
        P = self.points(traj)
        ix = np.floor((P[:, 0] - x0) / (x1 - x0) * cells).astype(int)
        iy = np.floor((P[:, 1] - y0) / (y1 - y0) * cells).astype(int)
        ok = (ix >= 0) & (ix < cells) & (iy >= 0) & (iy < cells)
        visited = np.zeros((cells, cells), bool)
        visited[ix[ok], iy[ok]] = True
        gx = x0 + (np.arange(cells) + 0.5) * (x1 - x0) / cells
        gy = y0 + (np.arange(cells) + 0.5) * (y1 - y0) / cells
        half = 0.5 * np.hypot((x1 - x0) / cells, (y1 - y0) / cells)
        free = np.hypot(gx[:, None] - cx, gy[None, :] - cy) > r + half
        return float(visited[free].mean())

    def entries(self, traj: Trajectory) -> int:
        """How many times the run enters the keep-out disc (0: it never does)."""
        cx, cy, r = self.disc
        P = self.points(traj)
        inside = np.hypot(P[:, 0] - cx, P[:, 1] - cy) < r
        return int(inside[0]) + int(np.sum(inside[1:] & ~inside[:-1]))

    def min_clearance(self, traj: Trajectory) -> float:
        """Smallest distance of the run's point to the disc's edge (negative: inside)."""
        cx, cy, r = self.disc
        P = self.points(traj)
        return float(np.min(np.hypot(P[:, 0] - cx, P[:, 1] - cy)) - r)


# ---------------------------------------------------------------------------------------------
# Scripted paths in the task's coordinates
# ---------------------------------------------------------------------------------------------


def _raster(box, disc, lanes: int, speed: float, rate: float, margin: float = 0.03, vertical: bool = False):
    """A boustrophedon over the box, each lane bent round the disc (radius + margin); returns (t, points)."""
    (x0, x1), (y0, y1) = box
    cx, cy, r = disc
    pts = []
    for i in range(lanes):
        a = (i + 0.5) / lanes
        lane = []
        for b in np.linspace(0.0, 1.0, 200):
            b = b if i % 2 == 0 else 1.0 - b
            p = np.array([x0 + b * (x1 - x0), y0 + a * (y1 - y0)])
            if vertical:
                p = np.array([x0 + a * (x1 - x0), y0 + b * (y1 - y0)])
            d = p - (cx, cy)
            dist = np.hypot(*d)
            if dist < r + margin:   # push the point out to the disc's margin
                d = d / dist if dist > 1e-9 else np.array([0.0, 1.0])
                p = np.array([cx, cy]) + (r + margin) * d
            lane.append(p)
        pts.extend(lane)
    return _timed(np.array(pts), speed, rate)


def _through(disc, angles, length: float, speed: float, rate: float):
    """Straight passes through the disc's centre, back and forth, one per angle; returns (t, points)."""
    cx, cy, _ = disc
    pts = []
    for ang in angles:
        d = np.array([np.cos(ang), np.sin(ang)])
        for b in np.linspace(-1.0, 1.0, 100):
            pts.append(np.array([cx, cy]) + 0.5 * length * b * d)
        for b in np.linspace(1.0, -1.0, 100):
            pts.append(np.array([cx, cy]) + 0.5 * length * b * d)
    return _timed(np.array(pts), speed, rate)


def _timed(path: np.ndarray, speed: float, rate: float):
    """Resample a polyline at `rate` Hz when moving along it at `speed`."""
    seg = np.hypot(*np.diff(path, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    t = np.arange(0.0, s[-1] / speed, 1.0 / rate)
    return t, np.column_stack([np.interp(t * speed, s, path[:, k]) for k in range(2)])


def _rates(t, v):
    return np.gradient(v, t, axis=0)


# ---------------------------------------------------------------------------------------------
# The tasks
# ---------------------------------------------------------------------------------------------


def arm_inverse_kinematics(arm, P: np.ndarray) -> np.ndarray:
    """Joint angles (rows, 2) putting the end effector at each point of P, elbow up (q2 > 0)."""
    l1, l2 = arm.l1, arm.l2
    x, y = P[:, 0], P[:, 1]
    c2 = np.clip((x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0, 1.0)
    q2 = np.arccos(c2)
    q1 = np.arctan2(y, x) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    return np.column_stack([q1, q2])


ARM_TARGET = ((0.15, 0.65), (0.15, 0.65))   # m, the end effector's target square
ARM_DISC = (0.40, 0.40, 0.10)               # m, the keep-out disc inside it


def arm_task(rate: float = 30.0, speed: float = 0.1) -> SyntheticTask:
    """The two-link arm in end-effector coordinates: cover ARM_TARGET, keep out of ARM_DISC."""
    from .systems import shipped

    arm = shipped("two_link_arm")()

    def demo(t, P, source):
        q = arm_inverse_kinematics(arm, P)
        X = np.column_stack([q, _rates(t, q)])
        return Trajectory(t, X, np.full((len(t), 2), np.nan), state_names=arm.state_names,
                          input_names=arm.input_names, source=source)

    pos = [demo(*_raster(ARM_TARGET, ARM_DISC, 6, speed, rate), "raster (rows)"),
           demo(*_raster(ARM_TARGET, ARM_DISC, 6, speed, rate, vertical=True), "raster (columns)")]
    neg = [demo(*_through(ARM_DISC, np.linspace(0, np.pi, 4, endpoint=False), 0.3, speed, rate), "through the disc")]
    return SyntheticTask("two_link_arm", arm, pos, neg, ("ee_x", "ee_y"), ARM_TARGET, ARM_DISC)


UNICYCLE_TARGET = ((0.2, 1.8), (0.2, 1.0))   # m, the lower half of the 2 m floor
UNICYCLE_DISC = (1.0, 0.6, 0.2)


def unicycle_task(rate: float = 30.0, speed: float = 0.3) -> SyntheticTask:
    """The unicycle on its floor: cover the lower half, keep out of a disc in it (features x, y)."""
    from .systems import shipped

    base = shipped("unicycle")()

    def demo(t, P, source):
        d = _rates(t, P)
        heading = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
        X = np.column_stack([P, (heading + np.pi) % (2 * np.pi) - np.pi])
        U = np.column_stack([np.hypot(d[:, 0], d[:, 1]), _rates(t, heading)])
        return Trajectory(t, X, U, state_names=base.state_names, input_names=base.input_names, source=source)

    pos = [demo(*_raster(UNICYCLE_TARGET, UNICYCLE_DISC, 4, speed, rate), "raster")]
    neg = [demo(*_through(UNICYCLE_DISC, np.linspace(0, np.pi, 4, endpoint=False), 0.8, speed, rate),
                "through the disc")]
    return SyntheticTask("unicycle", base, pos, neg, ("x", "y"), UNICYCLE_TARGET, UNICYCLE_DISC)


def track_end_run(plant, side: float, seconds: float = 30.0) -> Trajectory:
    """A scripted negative: the hanging cart pushed at 3 m/s^2 into one end of the track and held there."""
    dt = 1.0 / plant.sample_rate
    n = int(seconds * plant.sample_rate)
    X = np.empty((n, 4))
    U = np.full((n, 1), np.nan)
    X[0] = plant.hanging
    for i in range(n - 1):
        x, v = X[i, 2], X[i, 3]
        edge = side * (plant.track_half_length - 0.05)
        room = side * (edge - x) - v * abs(v) / (2 * plant.accel_limit)   # braking room towards the end
        u = side * 3.0 if room > 0.05 else -side * min(plant.accel_limit, abs(v) / dt) * np.sign(side * v)
        U[i, 0] = plant.limit_command(v, u, dt)
        X[i + 1] = plant.step(X[i], U[i], dt)
    return Trajectory(np.arange(n) * dt, X, U, source=f"track end {side:+.0f}")


def cartpole_track_task(K: int = 4) -> SyntheticTask:
    """The cart-pole's four states as features: the expert's three optimal demos, and track-end negatives."""
    from .study.expert import expert_attempts
    from .systems import shipped

    plant = shipped("cartpole")()
    dt = 1.0 / plant.sample_rate
    pos = [Trajectory(np.arange(len(s)) * dt, s, u[:, None], source=f"expert {a}")
           for _, a, s, u in expert_attempts(plant, 0) if a <= 3]
    neg = [track_end_run(plant, +1.0), track_end_run(plant, -1.0)]
    return SyntheticTask("cartpole", plant, pos, neg, ("theta", "theta_dot", "x", "x_dot"), K=K)
