"""Trajectory files: CSV with header t,theta,theta_dot,x,x_dot,u (s, rad, rad/s, m, m/s, m/s^2).

theta = 0 is upright; unwrapped angles are accepted (features wrap them). `u` may be empty where it
was not recorded. A gzip-compressed file (e.g. `.csv.gz`) is read transparently. Every reading error
is one sentence naming the file, the row and the rule broken.
"""

from __future__ import annotations

import gzip
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError
from .fileio import atomic_write_text, format_rows

CARTPOLE_COLUMNS = ("t", "theta", "theta_dot", "x", "x_dot", "u")


@dataclass
class Trajectory:
    """Sampled states with their real timestamps; `u[i]` is held from t[i] to t[i+1] (NaN if unknown)."""

    t: np.ndarray          # (N,)
    states: np.ndarray     # (N, n_states)
    u: np.ndarray          # (N, n_inputs), NaN where not recorded
    state_names: tuple[str, ...] = CARTPOLE_COLUMNS[1:5]
    input_names: tuple[str, ...] = ("u",)
    source: str = ""

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0]) if len(self.t) > 1 else 0.0

    def column(self, name: str) -> np.ndarray:
        if name in self.state_names:
            return self.states[:, self.state_names.index(name)]
        if name in self.input_names:
            return self.u[:, self.input_names.index(name)]
        if name == "t":
            return self.t
        raise KeyError(name)


def wrap_angle(theta):
    """Wrap angles to [-pi, pi) so that upright (0) sits at the centre of the feature box."""
    return (np.asarray(theta) + np.pi) % (2.0 * np.pi) - np.pi


def _parse_float(text: str, path, row: int, column: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise InputError(f"{path}: row {row}, column {column!r}: {text!r} is not a number.") from None


def read_text(path: str | Path, what: str = "trajectory file") -> str:
    """A text file's contents, gunzipped if it starts with the gzip magic; unreadable bytes are an InputError."""
    path = Path(path)
    check_regular(path, what)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(f"{path}: cannot read the {what} ({exc.strerror or exc}).") from None
    if data[:2] == b"\x1f\x8b":
        try:
            data = gzip.decompress(data)
        except (EOFError, gzip.BadGzipFile, zlib.error) as exc:
            raise InputError(f"{path}: the gzip-compressed {what} is truncated or corrupt ({exc}).") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: byte {exc.start} is not UTF-8 text; the {what} must be a CSV text file "
                         f"(or gzip-compressed CSV).") from None
    if "\x00" in text:
        raise InputError(f"{path}: character {text.index(chr(0))} is a NUL byte; the {what} must be a CSV "
                         f"text file (or gzip-compressed CSV).")
    return text


def check_regular(path: Path, what: str = "file") -> None:
    """Refuse a FIFO, socket or device before opening it (reading one blocks, or never ends)."""
    import stat

    try:
        mode = path.stat().st_mode
    except OSError:
        return                                           # the reader names a missing file itself
    if not stat.S_ISREG(mode) and not stat.S_ISDIR(mode):
        kind = ("a FIFO" if stat.S_ISFIFO(mode) else "a socket" if stat.S_ISSOCK(mode) else "a device")
        raise InputError(f"{path}: is {kind}, not a regular file; give the {what} as a file.")


# Beyond these no cart-pole demonstration goes (a float's garbage, or another unit): |theta| in rad (1600 turns),
# |theta_dot| rad/s, |x| m, |x_dot| m/s, |u| m/s^2.
MAGNITUDES = {"theta": 1e4, "theta_dot": 1e3, "x": 1e4, "x_dot": 1e3, "u": 1e5}
GAP_FACTOR = 10.0     # a clock step this many times the median step is a gap in the recording


def check_cartpole(traj: Trajectory, path: Path) -> None:
    """What a cart-pole trajectory must be to be weighed and evaluated: a clock from t >= 0 without gaps (a demo
    is weighted by its duration), theta in radians (hanging = pi), magnitudes a cart-pole can have."""
    t = traj.t
    if t[0] < 0:
        raise InputError(f"{path}: row 2: the clock starts at t = {t[0]:g} s; t counts from the start of the "
                         f"recording (t >= 0).")
    if len(t) > 2:
        steps = np.diff(t)
        median = float(np.median(steps))
        gap = int(np.argmax(steps))
        if steps[gap] > GAP_FACTOR * median:
            raise InputError(f"{path}: rows {gap + 2}-{gap + 3}: the clock jumps {steps[gap]:g} s (from t = "
                             f"{t[gap]:g} s), {steps[gap] / median:.0f} times its median step of {median:.4g} s; a "
                             f"recording with a gap is two recordings (a demo is weighted by its duration).")
    columns = ("t",) + tuple(traj.state_names) + tuple(traj.input_names)
    data = np.column_stack([traj.states, traj.u])
    for j, name in enumerate(columns[1:]):
        v = np.abs(data[:, j])
        bad = np.flatnonzero(np.isfinite(v) & (v > MAGNITUDES.get(name, np.inf)))
        if bad.size:
            raise InputError(f"{path}: row {bad[0] + 2}, column {name!r} is {data[bad[0], j]:g}, beyond any "
                             f"cart-pole (|{name}| <= {MAGNITUDES[name]:g}); check the file's units.")
    theta0 = traj.states[0, 0]
    if abs(abs(theta0) - 180.0) < 30.0:   # hanging +- 30 degrees (in radians: 24 to 33 turns, at a start)
        raise InputError(f"{path}: row 2, column 'theta' is {theta0:g}: theta looks like degrees; the format "
                         f"wants radians (hanging = pi, upright = 0).")


def read_trajectory(path: str | Path, columns=CARTPOLE_COLUMNS, optional=("u",)) -> Trajectory:
    """Read and validate a trajectory CSV (the first of `columns` is time; plain or gzip-compressed)."""
    path = Path(path)
    text = read_text(path)
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if not lines:
        raise InputError(f"{path}: the file is empty; expected a header {','.join(columns)}.")
    header = [h.strip() for h in lines[0].split(",")]
    repeated = sorted({h for h in header if header.count(h) > 1 and h in columns})
    if repeated:
        raise InputError(f"{path}: the header names column {repeated[0]!r} twice; each column must appear once.")
    missing = [c for c in columns if c not in header]
    if missing:
        raise InputError(f"{path}: missing column{'s' if len(missing) > 1 else ''} "
                         f"{', '.join(repr(c) for c in missing)}; the header must be {','.join(columns)}.")
    if len(lines) < 2:
        raise InputError(f"{path}: no data rows after the header.")
    index = [header.index(c) for c in columns]
    data = np.empty((len(lines) - 1, len(columns)))
    for r, line in enumerate(lines[1:], start=2):
        cells = line.split(",")
        if len(cells) != len(header):
            raise InputError(f"{path}: row {r} has {len(cells)} fields, the header has {len(header)}.")
        for j, (c, i) in enumerate(zip(columns, index)):
            cell = cells[i].strip()
            if cell == "" and c in optional:
                data[r - 2, j] = np.nan
                continue
            if cell == "":
                raise InputError(f"{path}: row {r}, column {c!r} is empty; only {', '.join(optional)} may be left empty.")
            value = _parse_float(cell, path, r, c)
            if not np.isfinite(value):
                raise InputError(f"{path}: row {r}, column {c!r} is {cell!r}; values must be finite numbers.")
            data[r - 2, j] = value
    t = data[:, 0]
    back = np.flatnonzero(np.diff(t) < 0)
    if back.size:
        r = back[0] + 3
        raise InputError(f"{path}: row {r}: time goes backwards (t = {t[back[0] + 1]:g} s after {t[back[0]]:g} s).")
    same = np.flatnonzero(np.diff(t) == 0)
    if same.size:
        r = same[0] + 3
        raise InputError(f"{path}: row {r} repeats the time of row {r - 1} (t = {t[same[0]]:g} s); "
                         f"each t must appear once.")
    n_in = sum(1 for c in columns[1:] if c in optional)
    states = data[:, 1: len(columns) - n_in]
    u = data[:, len(columns) - n_in:]
    traj = Trajectory(t=t, states=states, u=u, state_names=tuple(columns[1: len(columns) - n_in]),
                      input_names=tuple(columns[len(columns) - n_in:]), source=str(path))
    if tuple(columns) == CARTPOLE_COLUMNS:
        check_cartpole(traj, path)
    return traj




def trajectory_text(traj: Trajectory) -> str:
    """The CSV text `write_trajectory` writes."""
    columns = ("t",) + tuple(traj.state_names) + tuple(traj.input_names)
    return format_rows(columns, np.column_stack([traj.t, traj.states, traj.u]))


def write_trajectory(path: str | Path, traj: Trajectory) -> None:
    """Write a trajectory CSV atomically (a partial file never looks complete)."""
    atomic_write_text(Path(path), trajectory_text(traj))
