"""The two table-top tasks of the arm test bed (paper §IV): reaching around an obstacle, cleaning around an object.

All lengths are in metres in the robot's base frame: the Panda's base sits on the table top at the
origin, x points away from the robot, y to its left, z up (z = 0 is the table top). The planner
moves the end effector (the grasp point between the fingertips, link `panda_grasptarget`) in the
plane z = z_d; the workspace box is the ergodic domain. The paper gives no numbers; these are
chosen for the Panda (reach ~0.85 m from the shoulder at 0.33 m height) and checked in
tests/test_arm.py: every point of each workspace is reachable with the gripper pointing down, within
the joint limits, to within a few millimetres.

Why the obstacles are low: at z_d the fingertips hang ~1 cm below the grasp point and the bottom of
the 21 cm wide hand is ~3.5 cm above it. Each obstacle's top lies between the two, so only the
fingers (6 x 3 cm) can touch it, and the contacts agree with what the planner controls, the grasp
point (a tall obstacle would be hit by the hand 15 cm sideways of the grasp point).

The keyboard speeds are not in the paper either: 5 cm/s for careful reaching, 8 cm/s for wiping,
so that the scripted demonstrations last as long as the paper's (10-15 s and 40-50 s).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

Box = tuple[tuple[float, float], tuple[float, float]]  # ((x_lo, x_hi), (y_lo, y_hi))


@dataclass(frozen=True)
class Cylinder:
    """An upright cylinder standing on the table: the obstacle (reaching) or the object (cleaning)."""

    x: float
    y: float
    radius: float
    height: float

    def surface_distance(self, xy) -> np.ndarray:
        """Horizontal distance from points (..., 2) to the cylinder's side, negative inside it."""
        xy = np.asarray(xy, float)
        return np.hypot(xy[..., 0] - self.x, xy[..., 1] - self.y) - self.radius


@dataclass(frozen=True)
class TaskLayout:
    """What the two tasks share: the workspace (ergodic domain), z_d, the obstacle and where runs start."""

    name: str
    workspace: Box        # the planar box the end effector works in; the ergodic domain over (x, y)
    z_d: float            # height of the end effector above the table
    obstacle: Cylinder    # the body not to touch
    start_box: Box        # random initial positions are drawn here ...
    start_clearance: float  # ... at least this far from the obstacle's side
    key_speed: float      # m/s of the desired end effector per held arrow key in teleoperation

    @property
    def bounds(self) -> np.ndarray:
        """The workspace as a (2, 2) array [[x_lo, x_hi], [y_lo, y_hi]]."""
        return np.array(self.workspace, float)

    def contains(self, xy) -> np.ndarray:
        """Whether points (..., 2) lie inside the workspace box."""
        xy = np.asarray(xy, float)
        b = self.bounds
        return np.all((xy >= b[:, 0]) & (xy <= b[:, 1]), axis=-1)

    def clip(self, xy) -> np.ndarray:
        """Points moved to the nearest point of the workspace box."""
        b = self.bounds
        return np.clip(np.asarray(xy, float), b[:, 0], b[:, 1])

    def random_start(self, rng: np.random.Generator) -> np.ndarray:
        """A uniform random start position in `start_box`, at least `start_clearance` from the obstacle."""
        box = np.array(self.start_box, float)
        while True:
            xy = box[:, 0] + rng.random(2) * (box[:, 1] - box[:, 0])
            if self.obstacle.surface_distance(xy) >= self.start_clearance:
                return xy


@dataclass(frozen=True)
class ReachingTask(TaskLayout):
    """Reach the target without touching the obstacle that stands between the usual start and it."""

    start: tuple[float, float]   # where the demonstrator usually starts
    target: tuple[float, float]  # the target marker on the table
    tolerance: float             # success: the end effector comes this close (horizontally) to the target


@dataclass(frozen=True)
class CleaningTask(TaskLayout):
    """Wipe the workspace at table height while keeping `safety_distance` from the object's side."""

    safety_distance: float
    grid: tuple[int, int] = (5, 5)  # cells along x and y over which coverage is counted

    @property
    def keep_out_radius(self) -> float:
        """Radius around the object's axis the end effector must stay out of."""
        return self.obstacle.radius + self.safety_distance

    def cell_edges(self) -> tuple[np.ndarray, np.ndarray]:
        """Edges of the coverage grid along x and y."""
        b = self.bounds
        return (np.linspace(b[0, 0], b[0, 1], self.grid[0] + 1),
                np.linspace(b[1, 0], b[1, 1], self.grid[1] + 1))

    def cell_index(self, xy) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Grid indices (i along x, j along y) of points (N, 2) and whether each is inside the workspace."""
        xy = np.atleast_2d(np.asarray(xy, float))
        b = self.bounds
        frac = (xy - b[:, 0]) / (b[:, 1] - b[:, 0])
        inside = np.all((frac >= 0.0) & (frac <= 1.0), axis=1)
        ij = np.minimum((frac * np.array(self.grid)).astype(int), np.array(self.grid) - 1)
        return ij[:, 0], ij[:, 1], inside

    def reachable_cells(self) -> np.ndarray:
        """(grid) bool: cells with some part outside the keep-out disk (a cell's farthest point is a corner)."""
        ex, ey = self.cell_edges()
        cx = np.maximum(np.abs(ex[:-1] - self.obstacle.x), np.abs(ex[1:] - self.obstacle.x))
        cy = np.maximum(np.abs(ey[:-1] - self.obstacle.y), np.abs(ey[1:] - self.obstacle.y))
        return np.hypot(cx[:, None], cy[None, :]) > self.keep_out_radius


# Reaching: the robot sweeps sideways from y = -0.25 to a target at y = +0.25 past an obstacle in the
# middle; it can go round the near side (x < 0.5) or the far side (x > 0.5). The obstacle's top
# (0.10 m) lies between the fingertips (z_d - 0.011) and the hand (z_d + 0.035).
REACHING = ReachingTask(
    name="reaching",
    workspace=((0.30, 0.70), (-0.30, 0.30)),
    z_d=0.08,
    obstacle=Cylinder(x=0.50, y=0.00, radius=0.05, height=0.10),
    start_box=((0.40, 0.60), (-0.28, -0.20)),
    start_clearance=0.10,
    key_speed=0.05,
    start=(0.50, -0.25),
    target=(0.50, 0.25),
    tolerance=0.03,
)

# Cleaning: a 0.4 x 0.4 m patch of table (5 x 5 cells of 8 cm) with a low bowl (r = 5 cm, 5 cm high)
# in its middle. The end effector wipes 3 cm above the table (fingertips ~2 cm above it); coming
# within 5 cm of the bowl's side fails the run. The fingers touch the bowl when the grasp point is
# 6 cm (along x) to 8.4 cm (along y) from its axis, so the keep-out radius of 10 cm is crossed first.
CLEANING = CleaningTask(
    name="cleaning",
    workspace=((0.30, 0.70), (-0.20, 0.20)),
    z_d=0.03,
    obstacle=Cylinder(x=0.50, y=0.00, radius=0.05, height=0.05),
    start_box=((0.30, 0.70), (-0.20, 0.20)),
    start_clearance=0.07,
    key_speed=0.08,
    safety_distance=0.05,
)

TASKS = {t.name: t for t in (REACHING, CLEANING)}


def get_task(name: str) -> TaskLayout:
    """The layout of a task by name ('reaching' or 'cleaning')."""
    if name not in TASKS:
        raise InputError(f"unknown arm task {name!r}; the tasks are {', '.join(TASKS)}.")
    return TASKS[name]
