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
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from ..errors import InputError
from ..systems import CartPole, load_plant
from ..trajectories import wrap_angle
from ..yamlio import safe_load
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
    """One trial of a recording: rows t, theta, theta_dot, x, x_dot, u (u all NaN), u_rig; t from 0."""

    source: Path
    index: int              # 1-based trial number within the recording
    first_row: int          # file row (export; the header is row 1) or message number (bag) of its first sample
    frame: pd.DataFrame
    last_row: int = 0       # file row or message number of its last sample
    repeats: int = 0        # rows dropped because they repeated the previous sys_time
    placeholder: bool = False
    recorded: int | None = None   # wall clock of its first sample, ns (%time, or the bag's record time)
    count: int = 1          # trials in its recording
    unit: str = "rows"      # "rows" (an export) or "messages" (a bag)

    @property
    def duration(self) -> float:
        return float(self.frame["t"].iloc[-1])

    @property
    def last(self) -> bool:
        """The recording's last trial (no restart follows it)."""
        return self.index == self.count

    def where(self) -> str:
        return f"{self.source} trial {self.index} ({self.unit} {self.first_row}-{self.last_row})"


def read_ros_export(path: str | Path, notes: list[str] | None = None, profile=None) -> list[RosTrial]:
    """The trials of one export, cleaned: split where the clock falls back, repeats and placeholders dropped.

    `%time` (the wall clock, ns) gives each trial its recording time; `field.u0` (newer files) is kept as
    u_rig. A trial left with fewer than 2 samples (a restart just before the recording stopped) is
    skipped and said so in `notes`.
    """
    path = Path(path)
    if path.exists() and not path.is_file():
        raise InputError(f"{path}: not a regular file (a FIFO, socket or device); give a recording file.")
    if profile is None:
        from .rig import load_profile
        profile = load_profile()
    variants = profile.export_variants()
    clock_column = f"field.{profile.clock}"
    raw = read_table(path, text_columns=())
    variant = next((v for v in variants if all(c in raw.columns for c in v if not v[c] == "u_rig")), None)
    if clock_column not in raw.columns or variant is None:
        raise InputError(f"{path}: not an export of the rig's state; the header needs {clock_column} and "
                         + " or ".join(",".join(c for c in v if v[c] != "u_rig") for v in variants) + ".")
    values = {}
    for c in [clock_column, *variant]:
        if c not in raw.columns:
            continue
        v = numeric_column(raw[c], path, c, 2, whole=False).to_numpy()
        bad = np.flatnonzero(~np.isfinite(v))
        if bad.size:
            what = "empty" if np.isnan(v[bad[0]]) else f"{v[bad[0]]:g}"
            raise InputError(f"{path}: row {bad[0] + 2}, column {c!r} is {what}; the recording needs finite numbers.")
        values[variant.get(c, "clock")] = v
    wall = None
    if "%time" in raw.columns:
        text = raw["%time"].astype(str).str.strip()
        if text.str.fullmatch(r"\d+").all():
            wall = text.astype("int64").to_numpy()
    return split_trials(path, values.pop("clock"), values, profile.sign, wall, first_row=2, unit="rows", notes=notes)


def read_bag_trials(path: str | Path, profile, notes: list[str] | None = None) -> list[RosTrial]:
    """The trials of one bag (ROS 1, or ROS 2 sqlite3/MCAP): its state topic split as an export is,
    and also where the start button was pressed after the trial's first message (a restart whose clock
    did not fall back)."""
    from .rig import read_bag

    rec = read_bag(path, profile)
    cuts = []
    if rec.starts.size:
        # the first state message after each press starts a trial (the first press starts the first one)
        after = np.searchsorted(rec.stamps, rec.starts[rec.starts > rec.stamps[0]], side="left")
        cuts = sorted(set(int(i) for i in after if 0 < i < len(rec.stamps)))
        if rec.stamps[0] < rec.starts.min() and notes is not None:
            early = int(np.count_nonzero(rec.stamps < rec.starts.min()))
            notes.append(f"{rec.path}: {early} state message(s) recorded before the first start press.")
    return split_trials(rec.path, rec.clock, dict(rec.columns), profile.sign, rec.stamps, first_row=1,
                        unit="messages", notes=notes, extra_cuts=cuts)


def split_trials(path: Path, clock, values: dict, sign: dict, wall, first_row: int, unit: str,
                 notes: list[str] | None = None, extra_cuts=()) -> list[RosTrial]:
    """A recording's samples as trials: cut where the clock falls back (and at `extra_cuts`), a
    sample repeating the previous clock value dropped, the all-zero placeholder that starts a newer
    trial dropped, t from 0, the rig's axis signs applied."""
    clock = np.asarray(clock, float)
    for c in STATE:
        if c not in values:
            raise InputError(f"{path}: no {c} in the recording.")
    cuts = sorted(set((np.flatnonzero(np.diff(clock) < 0) + 1).tolist()) | set(extra_cuts))
    pieces = []
    for index, (a, b) in enumerate(zip([0, *cuts], [*cuts, len(clock)]), start=1):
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
                notes.append(f"{path}: {unit[:-1]} {a + first_row}: skipped trial {index}, {len(rows)} sample(s) "
                             f"after cleaning (an attempt needs at least 2).")
            continue
        u_rig = values.get("u_rig")
        frame = pd.DataFrame({"t": clock[rows] - clock[rows[0]],
                              **{s: sign.get(s, 1.0) * values[s][rows] + 0.0 for s in STATE},   # no -0.0
                              "u": np.full(len(rows), np.nan),
                              "u_rig": (sign.get("u_rig", 1.0) * u_rig[rows] + 0.0 if u_rig is not None
                                        else np.full(len(rows), np.nan))})
        pieces.append(RosTrial(path, index, int(rows[0]) + first_row, frame, int(rows[-1]) + first_row, repeats,
                               bool(placeholder), int(wall[rows[0]]) if wall is not None else None, unit=unit))
    for tr in pieces:
        tr.count = len(cuts) + 1
    return pieces


def find_exports(paths) -> list[Path]:
    """The export files of `paths`: a file as given, a folder's *.csv files (recursively, by relative path)."""
    from .rig import find_sources, load_profile

    return find_sources(paths, load_profile()).exports


@dataclass
class ImportResult:
    """What `import_ros` wrote: each kept trial with its attempt number, the trials dropped and why, notes."""

    trials: list[tuple[RosTrial, int]]
    trials_file: Path
    plant: dict
    protocol: dict
    fragments: list[RosTrial] = field(default_factory=list)
    order: list[RosTrial] = field(default_factory=list)     # every trial read, in recording order
    min_duration: float = 0.0
    notes: list[str] = field(default_factory=list)
    dropped: dict = field(default_factory=dict)              # id(trial) -> why it is not an attempt
    kept_why: dict = field(default_factory=dict)             # id(trial) -> "ended at success" where so
    skipped: list = field(default_factory=list)              # (path, why) of files not read


def import_ros(paths, folder: str | Path, subject: str, set_: int = 1, attempt_start: int | None = None,
               attempt_length: float | None = None, length_tolerance: float | None = None,
               min_duration: float | None = None, plant_path: str | Path | None = None,
               name: str | None = None, gzip: bool = False, stop_at_success: bool | None = None,
               rig: str | Path | None = None, progress=None) -> ImportResult:
    """Import a rig's recordings (bags, exports, or folders as the lab publishes them) as attempts of one
    subject and set.

    Creates or extends a study folder. What is an attempt follows the protocol, declared once: a trial
    that lasts attempt_length (within length_tolerance) is one; a trial followed by another in the same
    recording (a restart) is a fragment, whatever its length; the last trial of a recording that stops
    short is an attempt only where the protocol stops attempts at success and it ends in the success set,
    else it is dropped as incomplete. Kept trials are numbered in recording order (the wall clock of their
    first sample) from `attempt_start` (default: the next free attempt of that set). Extending a study
    never changes its protocol: a conflicting option is refused. Nothing is written if any file is
    unreadable or a kept trial breaks the protocol.
    """
    from .rig import find_sources, load_profile

    folder = Path(folder)
    if not subject or any(ch in subject for ch in "/\\,") or subject.startswith("."):
        raise InputError(f"--subject {subject!r}: a subject id is a non-empty name without '/', '\\' or ','.")
    if set_ < 1:
        raise InputError(f"--set {set_}: sets are numbered from 1.")
    for flag, value, low in (("--attempt-length", attempt_length, "> 0"), ("--length-tolerance", length_tolerance, ">= 0"),
                             ("--min-duration", min_duration, ">= 0")):
        if value is not None and not (math.isfinite(value) and (value > 0 if low == "> 0" else value >= 0)):
            raise InputError(f"{flag} {value:g}: it must be a finite number of seconds {low}.")
    if attempt_length is not None and attempt_length > 86400:
        raise InputError(f"--attempt-length {attempt_length:g}: an attempt longer than a day is not a protocol; "
                         f"give it in seconds.")
    profile = load_profile(rig)
    config = _existing_config(folder)
    old = dict(config["protocol"]) if config else {}
    _refuse_protocol_change(folder, old, attempt_length, length_tolerance, stop_at_success)
    sources = find_sources(paths, profile)
    notes: list[str] = []
    trials: list[RosTrial] = []
    files = sources.bags + sources.exports
    began = time.monotonic()
    for i, f in enumerate(files, start=1):
        if progress is not None and time.monotonic() - began > 1.0:   # only an import that takes a while
            progress(f"reading {f} ({i} of {len(files)})")
        trials += (read_bag_trials(f, profile, notes) if f in sources.bags else read_ros_export(f, notes, profile))
    if not trials:
        raise InputError(f"{', '.join(map(str, files)) or 'no files given'}: no trial to import.")
    if all(tr.recorded is not None for tr in trials):
        trials.sort(key=lambda tr: (tr.recorded, str(tr.source)))
    else:
        notes.append("attempts in file order: some recordings carry no wall clock (%time) to order them by.")

    plant = _plant(config, plant_path, folder)
    rate = float(plant["sample_rate"])
    if attempt_length is not None:
        length = float(attempt_length)
    elif "attempt_length" in old:
        length = float(old["attempt_length"])
    else:
        whole = [tr.duration for tr in trials if tr.last] or [tr.duration for tr in trials]
        length = _typical_length(np.array(whole), rate)
        notes.append(f"attempt_length {length:g} s: the recordings' most common trial length (restarts aside); "
                     f"give --attempt-length to declare the protocol's.")
    if length_tolerance is not None:
        tol = float(length_tolerance)
    elif "length_tolerance" in old:
        tol = float(old["length_tolerance"])
    else:
        tol = round(2.0 / rate, 6)                       # two samples: a recording may start or stop late
    at_success = bool(stop_at_success if stop_at_success is not None else old.get("stop_at_success", False))
    success = old.get("success", dict(DEFAULT_PROTOCOL["success"]))
    minimum = float(min_duration) if min_duration is not None else 0.0

    kept, fragments, dropped, kept_why = [], [], {}, {}
    for tr in trials:
        last = tr.frame.iloc[-1]   # the success set of the protocol (as evaluation.inside_success)
        ends_up = bool(abs(wrap_angle(float(last["theta"]))) < success["theta"]
                       and abs(float(last["theta_dot"])) < success["theta_dot"])
        if tr.duration < minimum:
            dropped[id(tr)] = f"a fragment (shorter than --min-duration {minimum:g} s)"
        elif not too_short(tr.duration, length, tol):
            kept.append(tr)
        elif not tr.last:
            dropped[id(tr)] = (f"a fragment: restarted (trial {tr.index + 1} of the same recording follows), "
                               f"{tr.duration:.3f} s of attempt_length {length:g} s")
        elif at_success and ends_up:
            kept.append(tr)
            kept_why[id(tr)] = "ended at success"
        else:
            dropped[id(tr)] = (f"incomplete: it stops at {tr.duration:.3f} s, before attempt_length {length:g} s "
                               f"minus length_tolerance {tol:g} s, "
                               + ("outside the success set" if at_success else
                                  "and the protocol does not stop attempts at success"))
        if id(tr) in dropped:
            fragments.append(tr)
    if not kept:
        longest = max(trials, key=lambda tr: tr.duration)
        raise InputError(f"{longest.source}: no complete attempt among {len(trials)} trials; the longest, trial "
                         f"{longest.index}, lasts {longest.duration:g} s of attempt_length {length:g} s "
                         f"({'--attempt-length' if attempt_length is not None else 'the study' if old else 'the recordings'}).")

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
    _refuse_repeats(kept, existing, trials_file)

    new = pd.concat([pd.DataFrame({"subject": subject, "set": set_, "attempt": a, **tr.frame})
                     for tr, a in zip(kept, numbers)], ignore_index=True)
    if existing is not None and "label" in existing.columns:
        new["label"] = ""
    if existing is not None and "u_rig" not in existing.columns:
        existing = existing.assign(u_rig=np.nan)
    frame = new if existing is None else pd.concat([existing, new], ignore_index=True)
    if frame["u_rig"].isna().all():
        frame = frame.drop(columns="u_rig")
    frame = frame[[c for c in (*TRIAL_COLUMNS, "u_rig", "label") if c in frame.columns]]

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
        "success": success,
        "length_tolerance": float(round(tol, 6)),
    }
    if at_success:
        protocol["stop_at_success"] = True
    errors, _ = check_trials(frame, trials_file, subject, CartPole(**plant), protocol)
    if errors:
        raise InputError(errors[0])

    write_trials(trials_file, frame)
    _add_participant(folder, subject)
    extra = {k: v for k, v in (config or {}).items() if k not in ("name", "plant", "protocol")}
    write_study_yaml(folder, config["name"] if config else (name or folder.resolve().name), plant, protocol, **extra)
    return ImportResult(list(zip(kept, numbers)), trials_file, plant, protocol, fragments, trials, minimum, notes,
                        dropped, kept_why, sources.skipped)


def _refuse_protocol_change(folder: Path, old: dict, attempt_length, length_tolerance, stop_at_success) -> None:
    """Extending a study keeps its protocol: an option that says otherwise is refused, naming both values."""
    if not old:
        return
    path = folder / "study.yaml"
    for flag, given, key in (("--attempt-length", attempt_length, "attempt_length"),
                             ("--length-tolerance", length_tolerance, "length_tolerance")):
        if given is not None and key in old and not math.isclose(float(given), float(old[key]), abs_tol=1e-6):
            raise InputError(f"{flag} {given:g}: {path} declares {key} {float(old[key]):g} s; extending a study "
                             f"keeps its protocol (import into a new folder for attempts of another length).")
    if stop_at_success is not None and bool(stop_at_success) != bool(old.get("stop_at_success", False)):
        raise InputError(f"--stop-at-success: {path} declares stop_at_success {bool(old.get('stop_at_success', False))}; "
                         f"extending a study keeps its protocol.")


def _fingerprint(frame: pd.DataFrame) -> bytes:
    """The states of an attempt to float32 precision: the same recording read from a bag or an export."""
    import hashlib

    data = frame[["theta", "theta_dot", "x", "x_dot"]].to_numpy(np.float64).astype(np.float32)
    return hashlib.sha1(data.tobytes()).digest()


def _refuse_repeats(kept: list[RosTrial], existing: pd.DataFrame | None, trials_file: Path) -> None:
    """The same recording is imported once: a trial equal to an attempt already there, or to another trial
    of this import (an export given beside its bag), is refused."""
    seen: dict[bytes, str] = {}
    if existing is not None:
        for (s, a), rows in existing.groupby(["set", "attempt"], sort=False):
            seen[_fingerprint(rows)] = f"set {s}, attempt {a} of {trials_file}"
    sources: dict[tuple, RosTrial] = {}
    for tr in kept:
        key = _fingerprint(tr.frame)
        twin = sources.get((tr.recorded, key)) if tr.recorded is not None else None
        if key in seen or (twin is not None and twin.source != tr.source):
            raise InputError(f"{tr.where()}: the same states as {seen.get(key) or twin.where()}; a recording is "
                             f"imported once (an export and its bag are one recording).")
        sources[(tr.recorded, key)] = tr


def _existing_config(folder: Path) -> dict | None:
    """study.yaml of an existing study folder, None for a new one."""
    path = folder / "study.yaml"
    if not path.exists():
        return None
    try:
        config = safe_load(path.read_text())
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
