"""Import the lab's ROS recordings (`rostopic echo -p` CSV exports) into a raw study folder.

The exports (fitzsi28/trep_omni_cart, see data/raw/README.md) hold `%time` (wall clock, ns),
`field.sys_time` (simulation clock, s) and the state under one of two header variants. A file can
hold several trials back to back (the simulation clock falls back), rows can repeat a clock value,
and newer files start each trial with an all-zero placeholder row before the simulator runs.

What the importer writes, and why:
- theta and theta_dot as recorded (theta unwrapped), x and x_dot negated (the rig's cart axis points
  the other way, see RIG_SIGN), t from 0 at each trial's first sample;
- `u` empty: `field.u0` is not the cart acceleration command. In every recording it equals the
  previous step's change of the recorded cart velocity, negated (u0[i] = dq1[i-2] - dq1[i-1], m/s);
- the plant of study.yaml describes the rig: the nominal plant (default ergimit/data/cartpole.yaml,
  the rig's parameters), with a limit widened (to the next whole unit) where the recordings exceed
  it, because the cart followed the stylus kinematically and nothing enforced the 7 m/s speed limit;
- the protocol describes what was recorded: sets and attempts as imported, attempt_length the
  longest attempt and length_tolerance enough for the shortest one (both rounded up to 1 ms),
  unless given. Extending a folder only ever widens them, so earlier attempts stay valid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from ..errors import InputError
from ..systems import CartPole, load_plant
from .format import (DEFAULT_PROTOCOL, TRIAL_COLUMNS, find_trial_files, numeric_column, read_table,
                     read_trials, write_participants, write_study_yaml, write_trials, yaml_problem)
from .validate import LIMITS, LIMIT_SLACK, check_trials

CLOCK = "field.sys_time"
# header variant -> {ROS column: study column}; the first is the 2016 export, the second the newer one
VARIANTS = (
    {"field.theta": "theta", "field.y": "x", "field.dtheta": "theta_dot", "field.dy": "x_dot"},
    {"field.q0": "theta", "field.q1": "x", "field.dq0": "theta_dot", "field.dq1": "x_dot"},
)
STATE = ("theta", "theta_dot", "x", "x_dot")
# The rig's cart axis points the other way: its recordings obey theta_ddot = w0^2 sin(theta) - b theta_dot
# + (x_ddot / l) cos(theta) (correlation 0.9996 on pump.csv and pump1.csv, against -0.997 for ergimit's
# "- (u / l) cos(theta)"), so x and x_dot are negated to put them on the plant's axis.
RIG_SIGN = {"theta": 1.0, "theta_dot": 1.0, "x": -1.0, "x_dot": -1.0}
PHYSICAL_KEYS = ("mass", "length", "damping", "gravity", "sample_rate")


@dataclass
class RosTrial:
    """One trial of a ROS export: rows t, theta, theta_dot, x, x_dot, u (u all NaN), t from 0."""

    source: Path
    index: int              # 1-based trial number within the file
    first_row: int          # file row of its first kept sample (the header is row 1)
    frame: pd.DataFrame
    repeats: int = 0        # rows dropped because they repeated the previous sys_time
    placeholder: bool = False

    @property
    def duration(self) -> float:
        return float(self.frame["t"].iloc[-1])


def read_ros_export(path: str | Path, notes: list[str] | None = None) -> list[RosTrial]:
    """The trials of one export, cleaned: split where the clock falls back, repeats and placeholders dropped.

    A trial left with fewer than 2 samples (a restart just before the recording stopped) is skipped
    and said so in `notes`.
    """
    path = Path(path)
    raw = read_table(path, text_columns=())
    variant = next((v for v in VARIANTS if all(c in raw.columns for c in v)), None)
    if CLOCK not in raw.columns or variant is None:
        raise InputError(f"{path}: not a trep_omni_cart export; the header needs {CLOCK} and either "
                         f"{','.join(VARIANTS[0])} or {','.join(VARIANTS[1])}.")
    columns = [CLOCK, *variant]
    values = {}
    for c in columns:
        v = numeric_column(raw[c], path, c, 2, whole=False).to_numpy()
        bad = np.flatnonzero(~np.isfinite(v))
        if bad.size:
            what = "empty" if np.isnan(v[bad[0]]) else f"{v[bad[0]]:g}"
            raise InputError(f"{path}: row {bad[0] + 2}, column {c!r} is {what}; the recording needs finite numbers.")
        values[variant.get(c, c)] = v
    clock = values[CLOCK]
    cuts = np.flatnonzero(np.diff(clock) < 0) + 1
    trials = []
    for index, (a, b) in enumerate(zip(np.r_[0, cuts], np.r_[cuts, len(clock)]), start=1):
        rows = np.arange(a, b)
        keep = np.r_[True, np.diff(clock[rows]) != 0]
        repeats = int(np.count_nonzero(~keep))
        rows = rows[keep]
        # the placeholder: clock 0, state all zero, then the simulator's first state (theta jumps to ~pi)
        placeholder = (clock[rows[0]] == 0.0 and all(values[s][rows[0]] == 0.0 for s in STATE)
                       and (len(rows) == 1 or abs(values["theta"][rows[1]]) > 1.0))
        if placeholder:
            rows = rows[1:]
        if len(rows) < 2:
            if notes is not None:
                notes.append(f"{path}: row {a + 2}: skipped trial {index}, {len(rows)} sample(s) after "
                             f"cleaning (an attempt needs at least 2).")
            continue
        frame = pd.DataFrame({"t": clock[rows] - clock[rows[0]],
                              **{s: RIG_SIGN[s] * values[s][rows] for s in STATE},
                              "u": np.full(len(rows), np.nan)})
        trials.append(RosTrial(path, index, int(rows[0]) + 2, frame, repeats, bool(placeholder)))
    return trials


@dataclass
class ImportResult:
    """What `import_ros` wrote: each trial with its attempt number, the trials file, and notes to print."""

    trials: list[tuple[RosTrial, int]]
    trials_file: Path
    plant: dict
    protocol: dict
    notes: list[str] = field(default_factory=list)


def import_ros(files, folder: str | Path, subject: str, set_: int, attempt_start: int | None = None,
               attempt_length: float | None = None, length_tolerance: float | None = None,
               plant_path: str | Path | None = None, name: str | None = None,
               gzip: bool = False) -> ImportResult:
    """Import ROS exports as attempts of one subject and set, creating or extending a study folder.

    Attempts are numbered in the order of `files` (and of the trials inside each file) from
    `attempt_start` (default: the next free attempt of that set). Nothing is written if any file is
    unreadable or the new rows would break a rule of the format.
    """
    folder = Path(folder)
    if not subject or any(ch in subject for ch in "/\\,") or subject.startswith("."):
        raise InputError(f"--subject {subject!r}: a subject id is a non-empty name without '/', '\\' or ','.")
    if set_ < 1:
        raise InputError(f"--set {set_}: sets are numbered from 1.")
    notes: list[str] = []
    trials = [trial for f in files for trial in read_ros_export(f, notes)]
    if not trials:
        raise InputError(f"{', '.join(map(str, files)) or 'no files given'}: no trial to import.")

    config = _existing_config(folder)
    plant = _plant(config, plant_path, folder)
    trials_file, existing = _subject_trials(folder, subject, gzip)

    taken = set(existing.loc[existing["set"] == set_, "attempt"]) if existing is not None else set()
    start = attempt_start if attempt_start is not None else max(taken, default=0) + 1
    if start < 1:
        raise InputError(f"--attempt-start {start}: attempts are numbered from 1.")
    numbers = list(range(start, start + len(trials)))
    clash = sorted(taken.intersection(numbers))
    if clash:
        raise InputError(f"{trials_file}: set {set_} already holds attempt {clash[0]}; choose another "
                         f"--attempt-start (the next free one is {max(taken) + 1}) or another --set.")

    new = pd.concat([pd.DataFrame({"subject": subject, "set": set_, "attempt": a, **tr.frame})
                     for tr, a in zip(trials, numbers)], ignore_index=True)
    if existing is not None and "label" in existing.columns:
        new["label"] = ""
    frame = new if existing is None else pd.concat([existing, new], ignore_index=True)
    frame = frame[[c for c in (*TRIAL_COLUMNS, "label") if c in frame.columns]]

    for col in ("x_dot", "x"):                           # u is never imported
        key, unit = LIMITS[col]
        magnitude = np.abs(new[col].to_numpy())
        peak = float(magnitude.max())
        if peak > plant[key] * (1 + LIMIT_SLACK):
            i = int(magnitude.argmax())
            tr = trials[new["attempt"].iloc[i] - start]
            notes.append(f"{tr.source} (trial {tr.index}, t = {new['t'].iloc[i]:g} s): |{col}| reaches "
                         f"{peak:g} {unit}, over {key} {plant[key]:g} {unit}; study.yaml gets "
                         f"{key}: {math.ceil(peak):g} so that the plant describes the rig.")
            plant[key] = float(math.ceil(peak))

    durations = [tr.duration for tr in trials]
    protocol = _protocol(config, frame, durations, attempt_length, length_tolerance)
    errors, _ = check_trials(frame, trials_file, subject, CartPole(**plant), protocol)
    if errors:
        raise InputError(errors[0])

    write_trials(trials_file, frame)
    _add_participant(folder, subject)
    write_study_yaml(folder, config["name"] if config else (name or folder.resolve().name), plant, protocol)
    return ImportResult(list(zip(trials, numbers)), trials_file, plant, protocol, notes)


def _existing_config(folder: Path) -> dict | None:
    """study.yaml of an existing study folder, None for a new one."""
    path = folder / "study.yaml"
    if not path.exists():
        return None
    try:
        config = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise InputError(f"{path}: {yaml_problem(exc)}; fix it before importing into this folder.") from None
    if not isinstance(config, dict) or not all(k in config for k in ("name", "plant", "protocol")):
        raise InputError(f"{path}: expected name, plant and protocol; run `python -m ergimit validate` on the folder.")
    return config


def _plant(config: dict | None, plant_path, folder: Path) -> dict:
    """The plant to write: the existing study's, or the nominal one (--plant, default the rig's)."""
    nominal = load_plant(plant_path)
    if not isinstance(nominal, CartPole):
        raise InputError(f"{plant_path}: the plant of a cart-pole study must be a cartpole.")
    nominal = {k: v for k, v in nominal.to_dict().items() if k != "system"}
    if config is None:
        return nominal
    plant = {k: float(v) for k, v in dict(config["plant"]).items() if k != "system"}
    if plant_path is not None:
        differ = [k for k in PHYSICAL_KEYS if not math.isclose(plant.get(k, math.nan), nominal[k])]
        if differ:
            raise InputError(f"{plant_path}: {differ[0]} {nominal[differ[0]]:g} differs from "
                             f"{plant.get(differ[0])!r} in {folder / 'study.yaml'}; one study has one plant.")
    return plant


def _subject_trials(folder: Path, subject: str, gzip: bool) -> tuple[Path, pd.DataFrame | None]:
    """The subject's trials file (existing, else new .csv or .csv.gz) and its rows if it exists."""
    trials_dir = folder / "trials"
    existing = find_trial_files(trials_dir).get(subject, []) if trials_dir.is_dir() else []
    if len(existing) > 1:
        raise InputError(f"{trials_dir}: subject {subject!r} has {len(existing)} trial files; keep one.")
    if existing:
        return existing[0], read_trials(existing[0])
    return trials_dir / f"{subject}.csv{'.gz' if gzip else ''}", None


def _ceil_ms(x: float) -> float:
    """Round a duration up to whole milliseconds (ignoring float noise below a microsecond)."""
    return math.ceil(round(x * 1000.0, 3)) / 1000.0


def _protocol(config: dict | None, frame: pd.DataFrame, durations: list[float],
              attempt_length: float | None, length_tolerance: float | None) -> dict:
    """The protocol describing all recorded attempts (see the module docstring)."""
    old = dict(config["protocol"]) if config else {}
    length = attempt_length if attempt_length is not None else max(_ceil_ms(max(durations)),
                                                                   float(old.get("attempt_length", 0.0)))
    if length_tolerance is not None:
        tol = length_tolerance
    else:
        widened = float(old.get("length_tolerance", 0.0)) + length - float(old.get("attempt_length", length))
        tol = max(_ceil_ms(max(length - min(durations), 0.0)), widened)
    return {
        "sets": max(int(frame["set"].max()), int(old.get("sets", 1))),
        "attempts_per_set": max(int(frame["attempt"].max()), int(old.get("attempts_per_set", 1))),
        "attempt_length": float(length),
        "success": old.get("success", dict(DEFAULT_PROTOCOL["success"])),
        "length_tolerance": float(round(tol, 6)),
    }


def _add_participant(folder: Path, subject: str) -> None:
    """List the subject in participants.csv (other rows and metadata columns kept as they are)."""
    path = folder / "participants.csv"
    table = read_table(path, text_columns=None) if path.exists() else pd.DataFrame({"subject": []}, dtype=str)
    if subject not in set(table["subject"]):
        row = pd.DataFrame([{c: (subject if c == "subject" else "") for c in table.columns}])
        write_participants(folder, pd.concat([table, row], ignore_index=True))
