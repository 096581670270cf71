"""The cart-pole recorder: a person drives the study plant in real time and every attempt is written.

`Recorder` is the protocol state machine (ready -> running -> ready ... -> done) with the physics:
one RK4 step of 1/sample_rate per tick with the command held, the command limited by the plant
(acceleration, speed) and braked before the track ends. Input devices turn pygame events into a
wanted command. `run_loop` feeds per-frame event lists to a recorder and keeps physics in step
with wall time (fixed time step, accumulator, catch-up steps when a frame is late); with
`realtime=False` it runs one step a frame as fast as possible, for scripted events in tests.

Written rows are exactly the simulated states: row k holds t_k = k / sample_rate, the state x_k and
the command u_k that was held from t_k to t_{k+1}, so RK4 of the recorded u reproduces the next
row. An attempt of length T has T * sample_rate + 1 rows (t = 0 .. T); it is appended to
trials/<subject>.csv in one write, flushed and fsynced, so a crash loses at most the attempt in
progress; a second session with the same subject continues after the last recorded attempt.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Iterator

import numpy as np
import pandas as pd
import pygame

from ..errors import InputError
from ..evaluation import inside_success, success_time
from ..study.format import (DEFAULT_PROTOCOL, find_trial_files, format_trial_rows, read_table, read_trials,
                            write_participants, write_study_yaml, write_trials)
from ..study.operator import plant_limits, safe_command
from ..study.validate import ValidationReport, _check_study_yaml, check_trials
from ..systems import CartPole, load_plant
from ..trajectories import Trajectory
from .render import Hud, View, draw_panel

MOUSE_STIFFNESS = 100.0  # 1/s^2: u = k (x_target - x) - c x_dot, the spring of the haptic stylus ...
MOUSE_DAMPING = 20.0     # 1/s: ... critically damped (c = 2 sqrt(k)), settling in about 0.5 s
JOYSTICK_DEADZONE = 0.05  # share of the stick's travel read as zero (a resting stick is never exactly 0)
WINDOW = (960, 540)
LEFT_KEYS = (pygame.K_LEFT, pygame.K_a)
RIGHT_KEYS = (pygame.K_RIGHT, pygame.K_d)


# ---------------------------------------------------------------------------------------------
# The study a session records into
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class StudySetup:
    """name, plant and protocol of the study folder being recorded."""

    name: str
    plant: CartPole
    protocol: dict

    @property
    def rows_per_attempt(self) -> int:
        return int(round(float(self.protocol["attempt_length"]) * self.plant.sample_rate)) + 1

    @property
    def slots(self) -> list[tuple[int, int]]:
        """(set, attempt) of the whole protocol, in the order they are run."""
        return [(s, a) for s in range(1, int(self.protocol["sets"]) + 1)
                for a in range(1, int(self.protocol["attempts_per_set"]) + 1)]


def read_setup(path: Path) -> StudySetup:
    """A study.yaml checked by the validator's rules; the first broken rule is an InputError."""
    report = ValidationReport(folder=str(path.parent))
    plant, protocol = _check_study_yaml(path, report)
    if report.errors:
        raise InputError(report.errors[0])
    return StudySetup(report.name, plant, protocol)


def study_setup(folder: Path, study: Path | None = None) -> StudySetup:
    """The study of `folder`: its own study.yaml if it has one, else `study`, else the study's defaults.

    A folder that already has a study.yaml keeps it; a different `study` is refused rather than
    mixing two protocols in one folder.
    """
    own = folder / "study.yaml"
    if own.is_file():
        setup = read_setup(own)
        if study is not None and Path(study).resolve() != own.resolve():
            other = read_setup(Path(study))
            if (other.plant, other.protocol) != (setup.plant, setup.protocol):
                raise InputError(f"{study}: its plant or protocol differs from {own}, which this folder was "
                                 f"recorded with; record into a new folder or drop --study.")
        return setup
    if study is not None:
        return read_setup(Path(study))
    return StudySetup(folder.resolve().name, load_plant(), dict(DEFAULT_PROTOCOL))


class TrialsFile:
    """trials/<subject>.csv of one subject: what it already holds, and appending whole attempts."""

    def __init__(self, folder: Path, subject: str, setup: StudySetup):
        self.folder, self.subject, self.setup = folder, subject, setup
        self.path = folder / "trials" / f"{subject}.csv"
        others = [p for p in find_trial_files(self.path.parent).get(subject, []) if p != self.path] \
            if self.path.parent.is_dir() else []
        if others:
            raise InputError(f"{others[0]}: subject {subject!r} already has this trials file; the recorder appends "
                             f"to {self.path.name} only, so record under another subject id.")
        self.recorded: list[tuple[int, int]] = []
        if self.path.exists():
            self._read_existing()
            self.list_subject()

    def _read_existing(self) -> None:
        frame = read_trials(self.path)
        errors, _ = check_trials(frame, self.path, self.subject, self.setup.plant, self.setup.protocol)
        if errors:  # e.g. an attempt cut short: appending to a broken file would hide the problem
            raise InputError(f"{errors[0].rstrip('.')}; fix this before recording more attempts into the file.")
        self.recorded = list(dict.fromkeys(zip(frame["set"].tolist(), frame["attempt"].tolist())))
        if "label" not in frame.columns:  # a file from elsewhere: give it the (empty) label column we append
            frame["label"] = ""
            write_trials(self.path, frame)

    def remaining(self) -> list[tuple[int, int]]:
        """Protocol slots after the last recorded attempt (a session resumes where the last one stopped)."""
        slots = self.setup.slots
        if not self.recorded:
            return slots
        last = max(self.recorded)
        return [s for s in slots if s > last]

    def append(self, set_: int, attempt: int, states: np.ndarray, u: np.ndarray, label: str) -> None:
        """Append one attempt in a single write, flush and fsync it, then list the subject (`list_subject`)."""
        new = not self.path.exists()
        t = np.arange(len(states)) / self.setup.plant.sample_rate
        text = format_trial_rows(self.subject, set_, attempt, t, states, u, label=label, header=new)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with open(self.path, "a", newline="\n") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        if new:  # the new directory entry must survive a crash too
            fd = os.open(self.path.parent, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        self.recorded.append((set_, attempt))
        self.list_subject()

    def list_subject(self) -> None:
        """Make sure participants.csv lists the subject and study.yaml exists (repairs an interrupted session)."""
        if not (self.folder / "study.yaml").exists():
            write_study_yaml(self.folder, self.setup.name, self.setup.plant.to_dict(), self.setup.protocol)
        path = self.folder / "participants.csv"
        table = read_table(path, text_columns=None) if path.exists() else pd.DataFrame({"subject": []}, dtype=str)
        if self.subject not in set(table["subject"]):
            row = pd.DataFrame([{c: (self.subject if c == "subject" else "") for c in table.columns}])
            write_participants(self.folder, pd.concat([table, row], ignore_index=True))


# ---------------------------------------------------------------------------------------------
# Input devices: pygame events -> the command the person asks for
# ---------------------------------------------------------------------------------------------


class Keyboard:
    """Left/right arrows (or A/D) held: -/+ the acceleration limit; both or none: no push."""

    name = "keyboard"
    target = None  # no track position to mark (the mouse has one)

    def __init__(self):
        self.left = self.right = False

    def handle(self, event) -> None:
        if event.type in (pygame.KEYDOWN, pygame.KEYUP):
            down = event.type == pygame.KEYDOWN
            if event.key in LEFT_KEYS:
                self.left = down
            elif event.key in RIGHT_KEYS:
                self.right = down

    def command(self, state, plant: CartPole) -> float:
        return plant.accel_limit * (float(self.right) - float(self.left))


class Mouse:
    """The cart follows the pointer through a spring-damper, like the haptic stylus of the original rig."""

    name = "mouse"

    def __init__(self, to_world: Callable[[float], float], stiffness: float = MOUSE_STIFFNESS,
                 damping: float = MOUSE_DAMPING):
        self.to_world, self.stiffness, self.damping = to_world, stiffness, damping
        self.target: float | None = None  # no pull until the pointer first moves over the window

    def handle(self, event) -> None:
        if event.type == pygame.MOUSEMOTION:
            self.target = self.to_world(event.pos[0])

    def command(self, state, plant: CartPole) -> float:
        if self.target is None:
            return 0.0
        return self.stiffness * (self.target - state[2]) - self.damping * state[3]


class Joystick:
    """The first stick's horizontal axis, graded: full travel = the acceleration limit."""

    name = "joystick"
    target = None

    def __init__(self, deadzone: float = JOYSTICK_DEADZONE, stick=None):
        self.deadzone, self.axis = deadzone, 0.0
        self.stick = stick  # the pygame.joystick.Joystick, kept open while recording

    def handle(self, event) -> None:
        if event.type == pygame.JOYAXISMOTION and event.axis == 0:
            v = float(np.clip(event.value, -1.0, 1.0))
            self.axis = float(np.sign(v) * max(abs(v) - self.deadzone, 0.0) / (1.0 - self.deadzone))

    def command(self, state, plant: CartPole) -> float:
        return plant.accel_limit * self.axis


def track_command(plant: CartPole, state, u: float) -> float:
    """u within the plant's acceleration and speed limits, braked so the cart stops before the track end.

    The brake (at the acceleration limit a) aims a dt^2 / 8 inside the end: the most that the last,
    gentler step, which stops the cart within one dt, travels beyond the continuous stopping point.
    """
    dt = 1.0 / plant.sample_rate
    return float(safe_command(float(u), float(state[2]), float(state[3]), plant_limits(plant),
                              plant.accel_limit * dt * dt / 8.0, plant.accel_limit))


# ---------------------------------------------------------------------------------------------
# The protocol state machine
# ---------------------------------------------------------------------------------------------

READY, RUNNING, DONE = "ready", "running", "done"


class Recorder:
    """One session of one subject: runs the remaining protocol attempts and appends each when it ends.

    `handle(event)` takes pygame events (space starts the next attempt, esc or closing the window
    quits, the rest goes to the device); `tick()` advances one physics step while an attempt runs.
    """

    def __init__(self, folder, subject: str, device, setup: StudySetup | None = None, negative: bool = False):
        if not subject or any(c in subject for c in ',/\\\n"') or subject.startswith("."):
            raise InputError(f"--subject {subject!r}: a subject id must be non-empty text without commas, "
                             f"slashes or quotes, not starting with a dot.")
        self.folder = Path(folder)
        self.setup = setup or study_setup(self.folder)
        self.plant = self.setup.plant
        self.dt = 1.0 / self.plant.sample_rate
        self.success = (float(self.setup.protocol["success"]["theta"]),
                        float(self.setup.protocol["success"]["theta_dot"]))
        self.trials = TrialsFile(self.folder, subject, self.setup)
        self.subject, self.device, self.negative = subject, device, negative
        self.label = "negative" if negative else ""
        self.queue = self.trials.remaining()
        self.phase = READY if self.queue else DONE
        self.closed = False
        self.state = self.plant.hanging
        n = self.setup.rows_per_attempt
        self.states, self.u = np.empty((n, 4)), np.empty(n)
        self.k = 0                       # rows recorded in the running attempt
        self.inside_steps = 0            # of them, inside the success set
        self.last: tuple[int, int, float] | None = None  # (set, attempt, success time) just written
        self.plant.step(self.state, track_command(self.plant, self.state, 0.0), self.dt)  # load the numba
        # kernels now: the first frame of the first attempt would otherwise stall for a few hundred ms

    @property
    def slot(self) -> tuple[int, int] | None:
        """(set, attempt) running now or next."""
        return self.queue[0] if self.queue else None

    @property
    def inside(self) -> bool:
        return bool(inside_success(self.state[0], self.state[1], *self.success))

    @property
    def time_left(self) -> float:
        """Seconds left in the running attempt."""
        return (len(self.u) - 1 - self.k) * self.dt

    def handle(self, event) -> None:
        if event.type == pygame.QUIT or (event.type == pygame.KEYDOWN and event.key == pygame.K_ESCAPE):
            self.closed = True
        elif event.type == pygame.KEYDOWN and event.key == pygame.K_SPACE and self.phase == READY:
            self.start()
        self.device.handle(event)

    def start(self) -> None:
        """Begin the next attempt from hanging at rest."""
        self.phase, self.state, self.k, self.inside_steps = RUNNING, self.plant.hanging, 0, 0

    def tick(self) -> None:
        """One physics step of dt with the command held (nothing happens unless an attempt runs)."""
        if self.phase != RUNNING:
            return
        u = track_command(self.plant, self.state, self.device.command(self.state, self.plant))
        self.states[self.k], self.u[self.k] = self.state, u
        self.k += 1
        if self.k == len(self.u):
            self._finish()
            return
        self.inside_steps += self.inside
        self.state = self.plant.step(self.state, u, self.dt)

    def _finish(self) -> None:
        set_, attempt = self.queue.pop(0)
        self.trials.append(set_, attempt, self.states, self.u, self.label)
        traj = Trajectory(t=np.arange(len(self.u)) * self.dt, states=self.states, u=self.u[:, None])
        self.last = (set_, attempt, success_time(traj, *self.success))
        self.phase = READY if self.queue else DONE


def recorder_hud(rec: Recorder) -> Hud:
    """The HUD of the recorder: where in the protocol, time left, the success indicator, the mode."""
    p = rec.setup.protocol
    banner = "WHAT NOT TO DO: negative demonstrations" if rec.negative else ""
    if rec.phase == DONE:
        return Hud(title=f"{rec.subject}: all {len(rec.setup.slots)} attempts recorded", banner=banner,
                   message=("Study complete", f"saved in {rec.trials.path}"), hint="esc: close")
    s, a = rec.slot
    title = f"{rec.subject}   set {s}/{p['sets']}   attempt {a}/{p['attempts_per_set']}"
    if rec.phase == RUNNING:
        keys = {"keyboard": "left/right arrows push the cart", "mouse": "the cart follows the mouse",
                "joystick": "the stick pushes the cart"}[rec.device.name]
        return Hud(title=title, detail=f"{rec.time_left:4.1f} s left   ({rec.device.name})", inside=rec.inside,
                   inside_time=rec.inside_steps * rec.dt, banner=banner, hint=f"{keys}   esc: quit",
                   progress=rec.k / (len(rec.u) - 1))
    message = (f"Press space to start attempt {a} of set {s}",)
    if rec.last is not None:
        message += (f"attempt {rec.last[1]} of set {rec.last[0]} saved: {rec.last[2]:.1f} s inside the success set",)
    else:
        message += (f"{p['attempt_length']:g} s from hanging at rest: swing the pole up and balance it",)
    return Hud(title=title, detail=f"{p['attempt_length']:g} s an attempt   ({rec.device.name})", banner=banner,
               message=message, hint="space: start   esc: quit")


def draw_recorder(surface: pygame.Surface, view: View, rec: Recorder) -> None:
    """Paint the recorder's state and HUD into the view's panel of `surface`."""
    draw_panel(surface, view, rec.state, recorder_hud(rec), rec.success, marker=rec.device.target)


# ---------------------------------------------------------------------------------------------
# The loop
# ---------------------------------------------------------------------------------------------


@dataclass
class LoopStats:
    """Timing of a run: per frame its start (s from the loop's start), work time and physics steps."""

    starts: np.ndarray
    work: np.ndarray
    steps: np.ndarray
    dt: float
    wall_time: float      # s from the loop's start to its end

    @property
    def physics_time(self) -> float:
        """Seconds of physics stepped (attempt running or not)."""
        return float(self.steps.sum() * self.dt)

    @property
    def frame_times(self) -> np.ndarray:
        return np.diff(self.starts)

    @property
    def lag(self) -> np.ndarray:
        """Per frame, its start minus the time its last physics step was due: in [0, dt) while in step."""
        return self.starts - (np.cumsum(self.steps) - 1) * self.dt


def run_loop(rec: Recorder, frames: Iterable[list], draw: Callable[[Recorder], None] | None = None,
             realtime: bool = True, clock: Callable[[], float] = time.perf_counter) -> LoopStats:
    """Run the recorder over per-frame event lists until they end or the person quits.

    Real time: physics step k is due at k dt of wall time; each frame runs every step due by now
    (more than one when a frame was late; dt never changes), then draws and sleeps until the next
    step is due. Otherwise: one step a frame, no waiting.
    """
    dt = rec.dt
    starts, work, steps_per = [], [], []
    t0 = clock()
    steps = 0
    for events in frames:
        begin = clock()
        for event in events:
            rec.handle(event)
        if rec.closed:
            break
        due = int((begin - t0) / dt) + 1 if realtime else steps + 1
        for _ in range(due - steps):
            rec.tick()
        steps_per.append(max(due - steps, 0))
        steps = max(due, steps)
        if draw is not None:
            draw(rec)
        end = clock()
        starts.append(begin - t0)
        work.append(end - begin)
        if realtime:
            time.sleep(max(0.0, t0 + steps * dt - clock()))
    return LoopStats(np.array(starts), np.array(work), np.array(steps_per, int), dt, clock() - t0)


def window_frames() -> Iterator[list]:
    """The events of a person at the window, one list a frame (never ends; the person quits)."""
    while True:
        yield pygame.event.get()


def open_window(title: str, size=WINDOW) -> pygame.Surface:
    """The display surface (SDL_VIDEODRIVER=dummy gives an invisible one, for tests and benchmarks)."""
    pygame.display.init()
    pygame.font.init()
    pygame.display.set_caption(title)
    return pygame.display.set_mode(size)


def make_device(kind: str, view: View):
    """The input device named on the command line (a joystick only when one is plugged in)."""
    if kind == "keyboard":
        return Keyboard()
    if kind == "mouse":
        return Mouse(view.world_x)
    pygame.joystick.init()
    if pygame.joystick.get_count() == 0:
        raise InputError("--input joystick: no joystick found; plug one in or use --input keyboard or mouse.")
    stick = pygame.joystick.Joystick(0)
    stick.init()
    return Joystick(stick=stick)


def open_recorder(folder, subject: str, study=None, negative: bool = False, device: str = "keyboard") -> Recorder:
    """The session of `subject` in `folder` (checked: study.yaml, the trials file so far), before any window opens."""
    folder = Path(folder)
    setup = study_setup(folder, None if study is None else Path(study))
    return Recorder(folder, subject, make_device(device, View((0, 0, *WINDOW), setup.plant)), setup, negative)


def run_window(rec: Recorder) -> LoopStats:
    """Record in a window in real time until the person quits (esc, or closing the window)."""
    screen = open_window(f"ergimit recorder: {rec.subject}")
    view = View(screen.get_rect(), rec.plant)  # WINDOW-sized: the geometry the mouse device maps with

    def draw(r: Recorder) -> None:
        draw_recorder(screen, view, r)
        pygame.display.flip()

    try:
        return run_loop(rec, window_frames(), draw)
    finally:
        pygame.display.quit()
