"""Keyboard teleoperation: the arrow keys move the desired end effector in (x, y) at z_d (paper §IV).

A held arrow key moves the desired position at the task's constant `key_speed` along its axis;
two keys held give the diagonal (each axis at that speed). The desired position stays inside the task's
workspace box. The loop polls a *key source* every 60 Hz control tick: in the GUI that is
`pybullet.getKeyboardEvents`, in tests and for the scripted demonstrations it is an operator
model (ergimit/arm/operator.py) that returns the same kind of event dictionary.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import pybullet as p

from ..errors import InputError
from ..trajectories import Trajectory, read_trajectory
from ..fileio import atomic_write_text, format_rows
from .sim import CONTROL_DT, ArmSim

# Arrow key -> direction in the base frame, for a camera behind the robot looking along +x.
ARROWS = {p.B3G_UP_ARROW: (1.0, 0.0), p.B3G_DOWN_ARROW: (-1.0, 0.0),
          p.B3G_LEFT_ARROW: (0.0, 1.0), p.B3G_RIGHT_ARROW: (0.0, -1.0)}
FINISH_KEYS = (p.B3G_RETURN, ord("q"))  # end the recording
HELD = p.KEY_IS_DOWN | p.KEY_WAS_TRIGGERED
DEMO_COLUMNS = ("t", "x", "y", "x_dot", "y_dot", "ee_x", "ee_y", "ee_z", "contact")
STATE_COLUMNS = DEMO_COLUMNS[:5]
LABEL_PREFIXES = {"pos": "positive", "neg": "negative"}  # demo folder files: pos_XX.csv, neg_XX.csv

KeySource = Callable[[float, np.ndarray], dict]  # (t, desired xy) -> {key code: pybullet key state bits}


def key_velocity(events: dict, speed: float) -> np.ndarray:
    """Desired end-effector velocity (x_dot, y_dot) from the arrow keys held in `events`."""
    v = np.zeros(2)
    for key, direction in ARROWS.items():
        if events.get(key, 0) & HELD:
            v += direction
    return speed * np.clip(v, -1.0, 1.0)


@dataclass
class Recording:
    """One teleoperated run, sampled every control tick.

    Row k: desired position `xy[k]` at t[k], the key velocity `xy_dot[k]` held from t[k] to
    t[k+1] (zero in the last row), the measured grasp point `ee[k]` at t[k], and whether the arm
    touched the obstacle during the tick that ended at t[k].
    """

    t: np.ndarray        # (N,)
    xy: np.ndarray       # (N, 2)
    xy_dot: np.ndarray   # (N, 2)
    ee: np.ndarray       # (N, 3)
    contact: np.ndarray  # (N,) bool

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    def csv_text(self) -> str:
        """The demonstration file's text (DEMO_COLUMNS; the same numbers always give the same bytes)."""
        data = np.column_stack([self.t, self.xy, self.xy_dot, self.ee, self.contact.astype(float)])
        return format_rows(DEMO_COLUMNS, data)

    def trajectory(self, source: str = "") -> Trajectory:
        """The demonstration's states [x, y, x_dot, y_dot] (the desired end effector) as a Trajectory."""
        return Trajectory(t=self.t, states=np.column_stack([self.xy, self.xy_dot]), u=np.empty((len(self.t), 0)),
                          state_names=STATE_COLUMNS[1:], input_names=(), source=source)

    def write(self, path) -> None:
        atomic_write_text(path, self.csv_text())


def teleop_loop(sim: ArmSim, key_source: KeySource, max_duration: float, start=None,
                realtime: bool = False) -> Recording:
    """Drive the arm from a key source until a finish key or `max_duration` s; the recorded run.

    The arm starts at rest at `start` (default: the task's usual start, or the workspace centre).
    `realtime` paces the ticks to the wall clock (for a person at the GUI).
    """
    task = sim.task
    xy = task.clip(start if start is not None else getattr(task, "start", task.bounds.mean(axis=1)))
    sim.reset(xy)
    rows_t, rows_xy, rows_v, rows_ee, rows_c = [], [], [], [], []
    touched = sim.in_contact()
    wall0 = time.perf_counter()
    for k in range(int(round(max_duration / CONTROL_DT)) + 1):
        t = k * CONTROL_DT
        events = key_source(t, xy.copy())
        finish = any(events.get(key, 0) & HELD for key in FINISH_KEYS) or k * CONTROL_DT >= max_duration
        v = np.zeros(2) if finish else key_velocity(events, task.key_speed)
        free = xy + v * CONTROL_DT
        nxt = task.clip(free)
        v = np.where(nxt == free, v, (nxt - xy) / CONTROL_DT)  # slowed where the workspace edge stops it
        rows_t.append(t)
        rows_xy.append(xy)
        rows_v.append(v)
        rows_ee.append(sim.ee_position())
        rows_c.append(touched)
        if finish:
            break
        touched = sim.drive(nxt)
        xy = nxt
        if realtime:
            time.sleep(max(0.0, wall0 + (k + 1) * CONTROL_DT - time.perf_counter()))
    return Recording(t=np.array(rows_t), xy=np.array(rows_xy), xy_dot=np.array(rows_v),
                     ee=np.array(rows_ee), contact=np.array(rows_c, bool))


def gui_keys(sim: ArmSim) -> KeySource:
    """The key source of a person at the pybullet GUI."""
    return lambda t, xy: p.getKeyboardEvents(physicsClientId=sim.client_id)


def read_recording(path) -> Recording:
    """Read a demonstration file written by `Recording.write` (or by hand with the same columns)."""
    traj = read_trajectory(path, columns=DEMO_COLUMNS, optional=())
    s = traj.states
    contact = s[:, 7]
    bad = np.flatnonzero((contact != 0) & (contact != 1))
    if bad.size:
        raise InputError(f"{path}: row {bad[0] + 2}, column 'contact' is {contact[bad[0]]:g}; it must be 0 or 1.")
    return Recording(t=traj.t, xy=s[:, 0:2], xy_dot=s[:, 2:4], ee=s[:, 4:7], contact=contact.astype(bool))


def demo_files(folder) -> list[tuple[Path, str]]:
    """The demonstration files of a folder with their labels: pos_*.csv (positive) then neg_*.csv (negative)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise InputError(f"{folder}: not a folder of demonstrations (pos_XX.csv, neg_XX.csv).")
    files = [(f, label) for prefix, label in LABEL_PREFIXES.items() for f in sorted(folder.glob(f"{prefix}_*.csv"))]
    if not files:
        raise InputError(f"{folder}: no demonstrations; expected files named pos_XX.csv and neg_XX.csv.")
    return files


def load_demos(folder) -> list[tuple[Trajectory, str]]:
    """The demonstrations of a folder as (Trajectory of [x, y, x_dot, y_dot], label) pairs, positives first."""
    return [(read_recording(f).trajectory(source=str(f)), label) for f, label in demo_files(folder)]
