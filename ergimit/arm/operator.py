"""A scripted person at the keyboard, and the paper's demonstration sets recorded with it (§IV).

The operator follows a route of waypoints with the arrow keys the way a person does: after a
reaction time it looks at the desired end effector, presses the key of each axis that is still
off (both for a diagonal, the second a little later), holds each until it judges the waypoint
reached (error `aim_sd`) and releases late by a reaction lag, so it over- or undershoots and then
corrects with short presses; it sometimes pauses at a waypoint, dwells at the goal and
then ends the recording. Everything random comes from the seeded generator it is given.

A route per task and label (reach_around, circle_obstacle, wipe_around, dwell_on_object) and the
paper's counts and durations (`DEMO_SETS`) give the demonstration sets; a drawn demonstration is
kept only if it lasts as long as the paper's and does what its label says on the simulated arm (as
an experimenter discards a botched one), and the number of draws is reported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p

from .. import fpmath as fp
from .scores import cleaning_score, reaching_score
from .sim import ArmSim
from .tasks import CleaningTask, ReachingTask, TaskLayout
from .teleop import ARROWS, FINISH_KEYS, Recording, teleop_loop


@dataclass(frozen=True)
class OperatorModel:
    """Timing habits of the scripted person (seconds unless noted; (lo, hi) pairs are uniform ranges)."""

    first_reaction: tuple = (0.4, 0.9)        # recording start -> first key press
    look: tuple = (0.15, 0.35)                # keys released -> next decision
    second_key: tuple = (0.0, 0.12)           # delay of the second key of a diagonal
    aim_sd: tuple = (0.05, 0.002)             # error of judging the remaining distance d: sd = a * d + b (m)
    release_lag: tuple = (0.06, 0.04)         # mean, sd of releasing late (overshoot = speed * lag)
    pause_probability: float = 0.2            # chance of a longer pause on reaching a waypoint ...
    pause: tuple = (0.4, 1.2)                 # ... and its length
    via_tolerance: float = 0.02               # m, close enough to a waypoint on the way
    goal_tolerance: float = 0.008             # m, close enough to the route's last waypoint
    max_corrections: int = 6                  # moves towards one waypoint before moving on regardless
    final_dwell: tuple = (0.5, 1.0)           # still at the goal before ending the recording


class ScriptedOperator:
    """A key source (see teleop.KeySource) that drives the desired end effector along `waypoints`."""

    def __init__(self, waypoints, speed: float, rng: np.random.Generator, model: OperatorModel = OperatorModel()):
        self.waypoints = [np.asarray(w, float) for w in waypoints]
        self.speed = speed          # m/s per held key, the interface's
        self.model = model
        self.rng = rng
        self._i = 0                 # current waypoint
        self._moves = 0             # moves made towards it
        self._holds: list = []      # (key, press time, release time) of the current move
        self._decide_at = None      # time of the next look-and-decide
        self._finish_at = np.inf
        self._was_held: set = set()

    def _uniform(self, bounds) -> float:
        return float(self.rng.uniform(*bounds))

    def __call__(self, t: float, xy) -> dict:
        m = self.model
        if self._decide_at is None:
            self._decide_at = t + self._uniform(m.first_reaction)
        if t >= self._finish_at:
            return {FINISH_KEYS[0]: p.KEY_WAS_TRIGGERED | p.KEY_IS_DOWN}
        if t >= self._decide_at:
            self._decide(t, np.asarray(xy, float))
        held = {key for key, on, off in self._holds if on <= t < off}
        events = {key: p.KEY_IS_DOWN | (0 if key in self._was_held else p.KEY_WAS_TRIGGERED) for key in held}
        events.update({key: p.KEY_WAS_RELEASED for key in self._was_held - held})
        self._was_held = held
        return events

    def _decide(self, t: float, xy: np.ndarray) -> None:
        """Look at the desired end effector and plan the next key presses (or move on, or finish)."""
        m = self.model
        while True:
            last = self._i == len(self.waypoints) - 1
            error = self.waypoints[self._i] - xy
            tol = m.goal_tolerance if last else m.via_tolerance
            if np.all(np.abs(error) <= tol) or self._moves >= m.max_corrections:
                if last:
                    self._finish_at = t + self._uniform(m.final_dwell)
                    self._decide_at = np.inf
                    return
                self._i += 1
                self._moves = 0
                if self.rng.random() < m.pause_probability:
                    self._decide_at = t + self._uniform(m.pause)
                    return
                continue
            break
        self._moves += 1
        press, self._holds = t, []
        for axis in np.argsort(-np.abs(error)):   # the larger offset's key first
            if abs(error[axis]) <= tol:
                continue
            direction = np.zeros(2)
            direction[axis] = np.sign(error[axis])
            key = next(k for k, d in ARROWS.items() if np.array_equal(d, direction))
            distance = abs(error[axis])
            judged = distance + (m.aim_sd[0] * distance + m.aim_sd[1]) * self.rng.standard_normal()
            lag = m.release_lag[0] + m.release_lag[1] * self.rng.standard_normal()
            hold = max(judged / self.speed + lag, 0.02)   # a tap is at least 20 ms
            self._holds.append((key, press, press + hold))
            press += self._uniform(m.second_key)
        self._decide_at = max(off for _, _, off in self._holds) + self._uniform(m.look)


# -- routes -------------------------------------------------------------------------------------


def _octagon(centre, radius, first_angle, steps, direction) -> list:
    """`steps` vertices of an octagon around `centre`, from `first_angle`, turning by `direction` (+1 ccw)."""
    angles = first_angle + direction * np.pi / 4 * np.arange(steps)
    return [np.asarray(centre) + radius * np.array([fp.cos(a), fp.sin(a)]) for a in angles]


def _heading(centre, point) -> float:
    """Direction from `centre` to `point`, rounded to a multiple of 45 degrees (an octagon vertex)."""
    d = np.asarray(point, float) - centre
    return float(np.round(np.arctan2(d[1], d[0]) / (np.pi / 4)) * (np.pi / 4))


def reach_around(task: ReachingTask, rng, side: int) -> list:
    """Positive reaching: sideways past the obstacle on its near (side -1, smaller x) or far (+1) side to the target."""
    ob = task.obstacle
    x_side = ob.x + side * rng.uniform(0.10, 0.16)
    return [(x_side, ob.y - rng.uniform(0.05, 0.13)), (x_side, ob.y + rng.uniform(0.05, 0.13)), task.target]


def circle_obstacle(task: ReachingTask, rng, start) -> list:
    """Negative reaching: go to the obstacle and circle it (4-5 octagon edges, half a turn or more), not the target."""
    centre = np.array([task.obstacle.x, task.obstacle.y])
    radius = rng.uniform(0.09, 0.12)
    return _octagon(centre, radius, _heading(centre, start), int(rng.integers(5, 7)), rng.choice([-1, 1]))


def wipe_around(task: CleaningTask, rng, start) -> list:
    """Positive cleaning: back-and-forth strokes, one per grid row or column, detouring around the object.

    Strokes run along x or y (random), from the side of the start; a stroke that would pass within
    the keep-out radius plus a margin steps sideways where it meets that circle, passes the object
    on the lane's side and steps back.
    """
    b = task.bounds
    ob = np.array([task.obstacle.x, task.obstacle.y])
    along = int(rng.integers(2))             # 0: strokes along x, 1: along y
    across = 1 - along
    n = task.grid[across]
    lanes = np.linspace(b[across, 0], b[across, 1], 2 * n + 1)[1::2] + rng.uniform(-0.01, 0.01, n)
    if start[across] > ob[across]:
        lanes = lanes[::-1]
    margin = rng.uniform(0.015, 0.03)
    ends = [b[along, 0] + margin, b[along, 1] - margin]
    if start[along] > ob[along]:
        ends = ends[::-1]
    route = []
    for lane in lanes:
        offset = lane - ob[across]
        stroke = [ends[0], ends[1]]
        points = [(stroke[0], lane)]
        radius = task.keep_out_radius + rng.uniform(0.015, 0.035)   # how wide the person goes round
        if abs(offset) < radius:
            entry = np.sqrt(radius**2 - offset**2)   # along-distance from the object where the lane meets the circle
            side = np.sign(offset) if offset != 0 else rng.choice([-1.0, 1.0])
            aside = ob[across] + side * radius
            d = np.sign(stroke[1] - stroke[0])
            points += [(ob[along] - d * entry, lane), (ob[along] - d * entry, aside),
                       (ob[along] + d * entry, aside), (ob[along] + d * entry, lane)]
        points.append((stroke[1], lane))
        route += points
        ends = ends[::-1]
    return [np.array([a, c]) if along == 0 else np.array([c, a]) for a, c in route]


def dwell_on_object(task: CleaningTask, rng, start) -> list:
    """Negative cleaning: go to the object and wipe round it, inside the safety distance (13-18 octagon edges)."""
    ob = task.obstacle
    centre = np.array([ob.x, ob.y])
    radius = ob.radius + rng.uniform(0.02, 0.045)
    return _octagon(centre, radius, _heading(centre, start), int(rng.integers(14, 20)), rng.choice([-1, 1]))


@dataclass(frozen=True)
class DemoSpec:
    """How many demonstrations of one label a set has and how long each lasts (s)."""

    label: str
    count: int
    duration: tuple[float, float]


DEMO_SETS = {  # the paper's sets (§IV): reaching 13 + 3 of 10-15 s; cleaning 5 of 40-50 s + 2 of 18-25 s
    "reaching": (DemoSpec("positive", 13, (10.0, 15.0)), DemoSpec("negative", 3, (10.0, 15.0))),
    "cleaning": (DemoSpec("positive", 5, (40.0, 50.0)), DemoSpec("negative", 2, (18.0, 25.0))),
}
MAX_DRAWS = 50  # per demonstration; more means the routes or the operator no longer fit the spec


@dataclass
class Demo:
    """A recorded demonstration with its label and how many draws it took to get a qualifying one."""

    recording: Recording
    label: str
    draws: int
    side: int = 0                           # reaching positives: -1 near side, +1 far side


def _route(task: TaskLayout, label: str, rng, start, side: int) -> list:
    if isinstance(task, ReachingTask):
        return reach_around(task, rng, side) if label == "positive" else circle_obstacle(task, rng, start)
    return wipe_around(task, rng, start) if label == "positive" else dwell_on_object(task, rng, start)


def qualifies(task: TaskLayout, label: str, rec: Recording) -> bool:
    """Whether a recording does what its label says, judged on the arm's measured end effector and contacts."""
    if isinstance(task, ReachingTask):
        reached = reaching_score(task, rec.ee[:, :2], rec.contact).reached
        return (reached and not rec.contact.any()) if label == "positive" else not reached
    score = cleaning_score(task, rec.ee[:, :2], rec.contact)
    return score.score > 0.0 if label == "positive" else score.too_near


def record_demo(task: TaskLayout, label: str, index: int, seed: int, model: OperatorModel = OperatorModel()) -> Demo:
    """Demonstration `index` (from 0) of a label in a task's set: the first qualifying draw.

    Draw d of demonstration i uses the generator seeded with (seed, label, i, d), so each
    demonstration can be recorded on its own and always comes out the same.
    """
    specs = {s.label: (n, s) for n, s in enumerate(DEMO_SETS[task.name])}
    spec_index, spec = specs[label]
    side = int(_sides(spec.count, seed)[index]) if isinstance(task, ReachingTask) and label == "positive" else 0
    for draw in range(1, MAX_DRAWS + 1):
        rng = np.random.default_rng([seed, spec_index, index, draw])
        start = task.random_start(rng)
        route = _route(task, label, rng, start, side)
        with ArmSim(task) as sim:
            rec = teleop_loop(sim, ScriptedOperator(route, task.key_speed, rng, model),
                              spec.duration[1] + 5.0, start=start)
        if spec.duration[0] <= rec.duration <= spec.duration[1] and qualifies(task, label, rec):
            return Demo(rec, label, draw, side)
    raise RuntimeError(f"{task.name}: no qualifying {label} demonstration {index + 1} "
                       f"in {MAX_DRAWS} draws (seed {seed}).")


def _sides(count: int, seed: int) -> np.ndarray:
    """Which side each positive reaching demonstration passes the obstacle: a seeded, balanced mix."""
    sides = np.resize([-1, 1], count)
    np.random.default_rng([seed, 999]).shuffle(sides)
    return sides


def demo_set(task: TaskLayout, seed: int, model: OperatorModel = OperatorModel()) -> list[Demo]:
    """The paper's demonstration set of a task, recorded on the simulated arm (positives first)."""
    return [record_demo(task, spec.label, i, seed, model) for spec in DEMO_SETS[task.name] for i in range(spec.count)]
