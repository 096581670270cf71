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
- the protocol is the lab's, never stretched to fit: attempt_length from --attempt-length, else the
  study's, else the recordings (their most common trial length, to a whole sample); length_tolerance two samples
  unless given. A trial shorter than --min-duration (default half the attempt length) is a fragment,
  left by a restart of the simulator: it is dropped and listed, never made an attempt.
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
from .validate import LIMITS, LIMIT_SLACK, check_trials, too_short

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
    last_row: int = 0       # file row of its last sample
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
                              **{s: RIG_SIGN[s] * values[s][rows] + 0.0 for s in STATE},   # no -0.0
                              "u": np.full(len(rows), np.nan)})
        trials.append(RosTrial(path, index, int(rows[0]) + 2, frame, int(rows[-1]) + 2, repeats, bool(placeholder)))
    return trials


def find_exports(paths) -> list[Path]:
    """The export files of `paths`: a file as given, a folder's *.csv files (recursively, by relative path)."""
    files: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            found = sorted((f for f in p.rglob("*.csv") if f.is_file()
                            and not any(part.startswith(".") for part in f.relative_to(p).parts)),
                           key=lambda f: f.relative_to(p).as_posix())
            if not found:
                raise InputError(f"{p}: no ROS export (*.csv) in this folder or below it.")
            files += found
        elif p.is_file():
            files.append(p)
        else:
            raise InputError(f"{p}: no such file or folder.")
    return files


@dataclass
class ImportResult:
    """What `import_ros` wrote: each kept trial with its attempt number, the fragments dropped, notes."""

    trials: list[tuple[RosTrial, int]]
    trials_file: Path
    plant: dict
    protocol: dict
    fragments: list[RosTrial] = field(default_factory=list)
    order: list[RosTrial] = field(default_factory=list)     # every trial read, in file order
    min_duration: float = 0.0
    notes: list[str] = field(default_factory=list)


def import_ros(paths, folder: str | Path, subject: str, set_: int = 1, attempt_start: int | None = None,
               attempt_length: float | None = None, length_tolerance: float | None = None,
               min_duration: float | None = None, plant_path: str | Path | None = None,
               name: str | None = None, gzip: bool = False) -> ImportResult:
    """Import ROS exports (files, or folders of them) as attempts of one subject and set.

    Creates or extends a study folder. Kept trials are numbered in file order (folders by relative
    path) from `attempt_start` (default: the next free attempt of that set); fragments (shorter than
    `min_duration`) are dropped. Nothing is written if any file is unreadable or a kept trial breaks
    the protocol.
    """
    folder = Path(folder)
    if not subject or any(ch in subject for ch in "/\\,") or subject.startswith("."):
        raise InputError(f"--subject {subject!r}: a subject id is a non-empty name without '/', '\\' or ','.")
    if set_ < 1:
        raise InputError(f"--set {set_}: sets are numbered from 1.")
    for flag, value, low in (("--attempt-length", attempt_length, "> 0"), ("--length-tolerance", length_tolerance, ">= 0"),
                             ("--min-duration", min_duration, ">= 0")):
        if value is not None and not (math.isfinite(value) and (value > 0 if low == "> 0" else value >= 0)):
            raise InputError(f"{flag} {value:g}: it must be a number of seconds {low}.")
    files = find_exports(paths)
    notes: list[str] = []
    trials = [trial for f in files for trial in read_ros_export(f, notes)]
    if not trials:
        raise InputError(f"{', '.join(map(str, files)) or 'no files given'}: no trial to import.")

    config = _existing_config(folder)
    plant = _plant(config, plant_path, folder)
    rate = float(plant["sample_rate"])
    old = dict(config["protocol"]) if config else {}
    durations = np.array([tr.duration for tr in trials])
    length_given = attempt_length is not None or "attempt_length" in old
    if attempt_length is not None:
        length = float(attempt_length)
    elif "attempt_length" in old:
        length = float(old["attempt_length"])
    else:
        length = _typical_length(durations, rate)
    if length_tolerance is not None:
        tol = float(length_tolerance)
    elif "length_tolerance" in old:
        tol = float(old["length_tolerance"])
    else:
        tol = round(2.0 / rate, 6)                       # two samples: a recording may start or stop late
    minimum = float(min_duration) if min_duration is not None else length / 2

    fragments = [tr for tr in trials if tr.duration < minimum]
    kept = [tr for tr in trials if tr.duration >= minimum]
    if not kept:
        longest = max(trials, key=lambda tr: tr.duration)
        raise InputError(f"{longest.source}: trial {longest.index} (from row {longest.first_row}), the longest "
                         f"recorded, lasts {longest.duration:g} s, shorter than --min-duration {minimum:g} s; "
                         f"every trial would be dropped as a fragment.")
    short = [tr for tr in kept if too_short(tr.duration, length, tol)]
    if short and not length_given:                      # the recordings set the length: their shortest attempt
        shortest = min(short, key=lambda tr: tr.duration)
        length = _to_sample(shortest.duration, rate)
        longer = sum(tr.duration > length + tol for tr in kept)
        notes.append(f"attempt_length {length:g} s: the shortest trial kept ({shortest.source}, trial "
                     f"{shortest.index}) is shorter than the most common trial; {longer} of {len(kept)} attempts run "
                     f"longer than attempt_length + length_tolerance.")
    elif short:
        tr = short[0]
        origin = "--attempt-length" if attempt_length is not None else f"{folder / 'study.yaml'}"
        raise InputError(f"{tr.source}: trial {tr.index} (rows {tr.first_row}-{tr.last_row}) lasts {tr.duration:g} s, "
                         f"shorter than attempt_length {length:g} s ({origin}) minus length_tolerance {tol:g} s, "
                         f"yet not shorter than --min-duration {minimum:g} s, below which a trial is a fragment; "
                         f"raise --min-duration to drop it or give the attempt length it was recorded with"
                         + (f" ({len(short) - 1} more trials are as short)." if len(short) > 1 else "."))

    trials_file, existing = _subject_trials(folder, subject, gzip)
    taken = set(existing.loc[existing["set"] == set_, "attempt"]) if existing is not None else set()
    start = attempt_start if attempt_start is not None else max(taken, default=0) + 1
    if start < 1:
        raise InputError(f"--attempt-start {start}: attempts are numbered from 1.")
    numbers = list(range(start, start + len(kept)))
    clash = sorted(taken.intersection(numbers))
    if clash:
        raise InputError(f"{trials_file}: set {set_} already holds attempt {clash[0]}; choose another "
                         f"--attempt-start (the next free one is {max(taken) + 1}) or another --set.")

    new = pd.concat([pd.DataFrame({"subject": subject, "set": set_, "attempt": a, **tr.frame})
                     for tr, a in zip(kept, numbers)], ignore_index=True)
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
            tr = kept[new["attempt"].iloc[i] - start]
            notes.append(f"{tr.source} (trial {tr.index}, t = {new['t'].iloc[i]:g} s): |{col}| reaches "
                         f"{peak:g} {unit}, over {key} {plant[key]:g} {unit}; study.yaml gets "
                         f"{key}: {math.ceil(peak):g} so that the plant describes the rig.")
            plant[key] = float(math.ceil(peak))

    protocol = {
        "sets": max(int(frame["set"].max()), int(old.get("sets", 1))),
        "attempts_per_set": max(int(frame["attempt"].max()), int(old.get("attempts_per_set", 1))),
        "attempt_length": float(round(length, 6)),
        "success": old.get("success", dict(DEFAULT_PROTOCOL["success"])),
        "length_tolerance": float(round(tol, 6)),
    }
    errors, _ = check_trials(frame, trials_file, subject, CartPole(**plant), protocol)
    if errors:
        raise InputError(errors[0])

    write_trials(trials_file, frame)
    _add_participant(folder, subject)
    write_study_yaml(folder, config["name"] if config else (name or folder.resolve().name), plant, protocol)
    return ImportResult(list(zip(kept, numbers)), trials_file, plant, protocol, fragments, trials, minimum, notes)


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
    if nominal.name != "cartpole":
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


def _typical_length(durations, rate: float) -> float:
    """The recordings' attempt length: their most common trial duration to a whole sample, the longest of
    those equally common (a file of one complete attempt and one fragment gives the complete one)."""
    lengths, counts = np.unique([_to_sample(float(d), rate) for d in durations], return_counts=True)
    return float(lengths[counts == counts.max()].max())


def _to_sample(x: float, rate: float) -> float:
    """A duration to the nearest whole sample (a float32 clock's 29.99999987 s is 30 s at 60 Hz)."""
    return round(round(x * rate) / rate, 6)


def _add_participant(folder: Path, subject: str) -> None:
    """List the subject in participants.csv (other rows and metadata columns kept as they are)."""
    path = folder / "participants.csv"
    table = read_table(path, text_columns=None) if path.exists() else pd.DataFrame({"subject": []}, dtype=str)
    if subject not in set(table["subject"]):
        row = pd.DataFrame([{c: (subject if c == "subject" else "") for c in table.columns}])
        write_participants(folder, pd.concat([table, row], ignore_index=True))
