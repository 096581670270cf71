"""The raw study format (documented in data/raw/README.md): study.yaml, participants.csv, trials/.

A study is a folder:
- `study.yaml`: `name`, `plant` (the keys of ergimit/data/cartpole.yaml) and `protocol`
  (`sets`, `attempts_per_set`, `attempt_length` s, `success: {theta, theta_dot}`, `length_tolerance` s);
- `participants.csv`: column `subject` (text id) plus any metadata;
- `trials/<subject>.csv` (or `.csv.gz`, `.parquet`): long format, columns TRIAL_COLUMNS, optional
  column `label` (`positive` / `negative` for deliberate demonstrations, empty otherwise) and optional
  column `u_rig` (a rig's own recorded command, in the rig's units, where an importer kept it).

This module reads and writes the files and checks their *types* (a number where a number belongs);
the rules on values (finite, time increasing, protocol, plant limits) live in `validate.py`.
"""

from __future__ import annotations

import gzip
import io
import re
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Iterator

import numpy as np
import yaml

from ..errors import InputError
from ..trajectories import Trajectory
from ..fileio import atomic_write_bytes, atomic_write_text, format_rows
from ..yamlio import safe_load, yaml_problem  # noqa: F401 (yaml_problem: readers import it from here)

if TYPE_CHECKING:
    import pandas as pd

    from ..systems import CartPole

TRIAL_COLUMNS = ("subject", "set", "attempt", "t", "theta", "theta_dot", "x", "x_dot", "u")
OPTIONAL_TRIAL_COLUMNS = ("u_rig", "label")
LABELS = ("", "positive", "negative")
INTEGER_COLUMNS = ("set", "attempt")
FLOAT_COLUMNS = ("t", "theta", "theta_dot", "x", "x_dot", "u")
TRIAL_SUFFIXES = (".csv", ".csv.gz", ".parquet")

DEFAULT_PROTOCOL = {
    "sets": 3,
    "attempts_per_set": 30,
    "attempt_length": 30.0,
    "success": {"theta": 0.4, "theta_dot": 0.75},
    "length_tolerance": 0.1,
}


# ---------------------------------------------------------------------------------------------
# Writers
# ---------------------------------------------------------------------------------------------


def write_study_yaml(folder: str | Path, name: str, plant: dict, protocol: dict, **extra) -> None:
    """Write study.yaml (plant parameters as in ergimit/data/cartpole.yaml, without `system`; `extra`:
    the study's other keys, e.g. its design and selection rule, kept as they are)."""
    plant = {k: v for k, v in plant.items() if k != "system"}
    text = yaml.safe_dump({"name": name, "plant": plant, "protocol": protocol, **extra}, sort_keys=False)
    atomic_write_text(Path(folder) / "study.yaml", text)


def subject_ids(n: int) -> list[str]:
    """The participants of a simulated study: S01..SN."""
    return [f"S{i:02d}" for i in range(1, n + 1)]


def format_trial_rows(subject: str, set_: int, attempt: int, t, states, u, label: str | None = None,
                      header: bool = False, u_rig=None) -> str:
    """CSV text of one attempt in the long trials format (fixed float format: same numbers, same bytes)."""
    extra = () if u_rig is None else ("u_rig",)
    data = np.column_stack([t, states, u] + ([] if u_rig is None else [u_rig]))
    body = format_rows(("t", "theta", "theta_dot", "x", "x_dot", "u") + extra, data).split("\n", 1)[1]
    prefix = f"{subject},{int(set_)},{int(attempt)},"
    suffix = "" if label is None else f",{label}"
    lines = [prefix + ln + suffix for ln in body.splitlines()]
    head = ",".join(TRIAL_COLUMNS + extra + (("label",) if label is not None else ())) + "\n" if header else ""
    return head + "\n".join(lines) + "\n"


def write_trials(path: str | Path, frame: pd.DataFrame) -> None:
    """Write one subject's trials (rows in the frame's order) atomically, as .csv, .csv.gz or .parquet.

    Floats are written by `format_trial_rows`, gzip without a timestamp: same rows, same bytes.
    """
    import pandas as pd

    path = Path(path)
    kind = trial_kind(path)
    if kind is None:
        raise InputError(f"{path}: unknown trial file kind; use one of {', '.join(TRIAL_SUFFIXES)}.")
    has_label = "label" in frame.columns
    has_rig = "u_rig" in frame.columns
    if kind == ".parquet":
        columns = list(TRIAL_COLUMNS) + (["u_rig"] if has_rig else []) + (["label"] if has_label else [])
        buf = io.BytesIO()
        frame[columns].reset_index(drop=True).to_parquet(buf, index=False)
        _atomic_write_bytes(path, buf.getvalue())
        return
    parts = [",".join(TRIAL_COLUMNS + (("u_rig",) if has_rig else ()) + (("label",) if has_label else ())) + "\n"]
    key = frame["set"].to_numpy(np.int64) * (1 << 32) + frame["attempt"].to_numpy(np.int64)
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    for a, b in zip(starts, np.r_[starts[1:], len(frame)]):
        block = frame.iloc[a:b]
        first = block.iloc[0]
        label = None  # one attempt has one label: its first row's, written on every row
        if has_label:
            label = "" if pd.isna(first["label"]) else str(first["label"])
        parts.append(format_trial_rows(first["subject"], first["set"], first["attempt"],
                                       block["t"].to_numpy(float),
                                       block[["theta", "theta_dot", "x", "x_dot"]].to_numpy(float),
                                       block["u"].to_numpy(float), label=label,
                                       u_rig=block["u_rig"].to_numpy(float) if has_rig else None))
    text = "".join(parts)
    if kind == ".csv":
        atomic_write_text(path, text)
    else:
        _atomic_write_bytes(path, gzip.compress(text.encode(), compresslevel=6, mtime=0))


def write_participants(folder: str | Path, participants: pd.DataFrame) -> None:
    """Write participants.csv (all columns as text, empty cells kept empty)."""
    atomic_write_text(Path(folder) / "participants.csv", participants.to_csv(index=False, lineterminator="\n"))


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    """Binary twin of `atomic_write_text`: write a temporary sibling, then rename (no .tmp left on failure)."""
    atomic_write_bytes(path, data)


# ---------------------------------------------------------------------------------------------
# Readers
# ---------------------------------------------------------------------------------------------


def trial_kind(path: str | Path) -> str | None:
    """The trial file kind of a path ('.csv', '.csv.gz' or '.parquet'), None if it is none of them."""
    name = Path(path).name
    return next((s for s in TRIAL_SUFFIXES if name.endswith(s)), None)


def trial_subject(path: str | Path) -> str:
    """The subject id a trial file is named after (trials/S01.csv.gz -> S01)."""
    name = Path(path).name
    return name[: -len(trial_kind(path) or "")]


def find_trial_files(trials_dir: str | Path) -> dict[str, list[Path]]:
    """Trial files under trials/ by subject (hidden files, e.g. half-written temporaries, are skipped)."""
    found: dict[str, list[Path]] = {}
    for p in sorted(Path(trials_dir).iterdir()):
        if not p.name.startswith(".") and p.is_file() and trial_kind(p):
            found.setdefault(trial_subject(p), []).append(p)
    return found


def read_table(path: str | Path, text_columns: tuple[str, ...] | None = ("subject", "label")) -> pd.DataFrame:
    """Read a CSV (.csv, .csv.gz) or parquet table; only an empty cell counts as missing.

    `text_columns` are read as text ('' where empty); None reads every column as text.

    `frame.attrs["first_row"]` is the row number of the first record in messages: 2 in a CSV
    (the header is row 1, as an editor counts lines), 1 in a parquet file.
    """
    import pandas as pd

    path = Path(path)
    try:
        if trial_kind(path) == ".parquet":
            frame = pd.read_parquet(path)
            first_row = 1
        else:
            dtype = str if text_columns is None else {c: str for c in text_columns}
            frame = pd.read_csv(path, dtype=dtype, keep_default_na=False, na_values=[""],
                                skip_blank_lines=False)
            first_row = 2
    except FileNotFoundError:
        raise InputError(f"{path}: the file does not exist.") from None
    except pd.errors.EmptyDataError:
        raise InputError(f"{path}: the file is empty; it needs a header line and data rows.") from None
    except pd.errors.ParserError as exc:
        raise InputError(f"{path}: {_parser_problem(str(exc))}.") from None
    except (EOFError, gzip.BadGzipFile, zlib.error, UnicodeDecodeError, ValueError) as exc:
        detail = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(f"{path}: the file is truncated or corrupt ({detail}).") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read the file ({exc.strerror or exc}).") from None
    blank = frame.isna().all(axis=1).to_numpy()
    kept = len(blank) - np.argmin(blank[::-1]) if not blank.all() else 0
    frame = frame.iloc[:kept]                            # blank lines at the end are not rows
    if len(frame) == 0:
        raise InputError(f"{path}: no data rows after the header.")
    if blank[:kept].any():
        raise InputError(f"{path}: row {np.argmax(blank) + first_row} is blank; remove the empty line.")
    for c in frame.columns if text_columns is None else text_columns:
        if c in frame.columns:  # empty text is "", never NaN or None
            frame[c] = frame[c].where(frame[c].notna(), "").astype(str)
    frame.attrs["first_row"] = first_row
    return frame


def _parser_problem(message: str) -> str:
    """pandas' 'Expected 9 fields in line 5, saw 10' as a sentence about the row."""
    m = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", message)
    if m:
        return f"row {m.group(2)} has {m.group(3)} fields, the header has {m.group(1)}"
    return f"not a readable CSV table ({message.splitlines()[-1]})"


def read_trials(path: str | Path) -> pd.DataFrame:
    """One subject's trials with checked types: subject/label text, set/attempt int64, the rest float64.

    Empty cells become NaN (only `u` may be empty; `validate.check_trials` enforces the rest).
    Raises InputError naming the file, row and column of the first cell of a wrong type.
    """
    path = Path(path)
    frame = read_table(path)
    missing = [c for c in TRIAL_COLUMNS if c not in frame.columns]
    if missing:
        raise InputError(f"{path}: missing column{'s' if len(missing) > 1 else ''} "
                         f"{', '.join(repr(c) for c in missing)}; the header must hold "
                         f"{','.join(TRIAL_COLUMNS)} (and optionally label).")
    first_row = frame.attrs["first_row"]
    required = ["subject", *INTEGER_COLUMNS, *FLOAT_COLUMNS[:-1]]
    if trial_kind(path) == ".csv" and _cut_short(path) and (frame[required].iloc[-1].isna().any()
                                                            or frame["subject"].iloc[-1] == ""):
        raise InputError(f"{path}: row {len(frame) - 1 + first_row}, the last line, is cut short (no newline "
                         f"at the end, cells missing); the file looks truncated.")
    for c in INTEGER_COLUMNS + FLOAT_COLUMNS + (("u_rig",) if "u_rig" in frame.columns else ()):
        frame[c] = numeric_column(frame[c], path, c, first_row, whole=c in INTEGER_COLUMNS)
    frame.attrs["first_row"] = first_row
    return frame


def _cut_short(path: Path) -> bool:
    """True if a text file does not end with a newline (as a file cut off mid-write does not)."""
    with path.open("rb") as fh:
        fh.seek(-1, 2)
        return fh.read(1) not in (b"\n", b"\r")


def numeric_column(col: pd.Series, path: Path, name: str, first_row: int, whole: bool) -> pd.Series:
    """A column as float64 (int64 if `whole`); the first non-number is an InputError."""
    import pandas as pd

    if pd.api.types.is_bool_dtype(col.dtype) or not pd.api.types.is_numeric_dtype(col.dtype):
        text = col.astype(str).where(col.notna(), "")
        values = pd.to_numeric(text, errors="coerce")
        bad = np.flatnonzero(values.isna().to_numpy() & (text.str.strip() != "").to_numpy())
        if bad.size:
            i = bad[0]
            kind = "a whole number" if whole else "a number"
            raise InputError(f"{path}: row {i + first_row}, column {name!r}: {text.iloc[i]!r} is not {kind}.")
        col = values
    if not whole:
        return col.astype(np.float64)
    if pd.api.types.is_integer_dtype(col.dtype):
        return col.astype(np.int64)
    v = col.to_numpy(np.float64)
    bad = np.flatnonzero(~np.isfinite(v) | (v != np.round(v)))
    if bad.size:
        i = bad[0]
        where = f"{path}: row {i + first_row}, column {name!r}"
        if np.isnan(v[i]):
            raise InputError(f"{where} is empty; every row needs its {name} number.")
        raise InputError(f"{where}: {float(v[i])!r} is not a whole number.")
    return col.astype(np.int64)


@dataclass
class StudyFile:
    """A study folder's study.yaml as a dict (name, plant, protocol), without its participants and trials."""

    folder: Path
    config: dict

    @property
    def name(self) -> str:
        return str(self.config["name"])

    @property
    def plant(self) -> CartPole:
        from ..systems import plant_from_dict

        return plant_from_dict(dict(self.config["plant"]), source=f"{self.folder / 'study.yaml'}: plant")

    @property
    def protocol(self) -> dict:
        return dict(self.config["protocol"])


@dataclass
class Study(StudyFile):
    """A study folder read for analysis: study.yaml as a dict, participants, and trials by subject.

    Reading does not validate; run `validate_study` (or `python -m ergimit validate`) first.
    """

    participants: pd.DataFrame
    trial_files: dict[str, Path]

    @property
    def subjects(self) -> list[str]:
        """Subject ids in participants.csv order."""
        return list(self.participants["subject"])

    def trials(self, subject: str) -> pd.DataFrame:
        """All rows of one subject (file order), types as in `read_trials`."""
        if subject not in self.trial_files:
            raise InputError(f"{self.folder / 'trials'}: no trials file for subject {subject!r}.")
        return read_trials(self.trial_files[subject])

    def attempts(self, subject: str) -> Iterator[tuple[int, int, pd.DataFrame]]:
        """(set, attempt, rows) of one subject, ordered by set then attempt."""
        for (s, a), rows in self.trials(subject).groupby(["set", "attempt"], sort=True):
            yield int(s), int(a), rows.reset_index(drop=True)

    def iter_attempts(self) -> Iterator[tuple[str, int, int, pd.DataFrame]]:
        """(subject, set, attempt, rows) over the whole study."""
        for subject in self.subjects:
            for s, a, rows in self.attempts(subject):
                yield subject, s, a, rows


def read_study_file(folder: str | Path) -> StudyFile:
    """Open a study folder's study.yaml only."""
    folder = Path(folder)
    path = folder / "study.yaml"
    try:
        config = safe_load(path.read_text())
    except OSError as exc:
        raise InputError(f"{path}: cannot read the study file ({exc.strerror}).") from None
    except yaml.YAMLError as exc:
        raise InputError(f"{path}: {yaml_problem(exc)}.") from None
    if not isinstance(config, dict):
        raise InputError(f"{path}: expected a mapping with name, plant and protocol.")
    return StudyFile(folder=folder, config=config)


def read_study(folder: str | Path) -> Study:
    """Open a study folder: study.yaml, participants.csv, and the trial file of each subject."""
    folder = Path(folder)
    config = read_study_file(folder).config
    participants = read_table(folder / "participants.csv", text_columns=None)
    if "subject" not in participants.columns:
        raise InputError(f"{folder / 'participants.csv'}: missing column 'subject'.")
    trials_dir = folder / "trials"
    if not trials_dir.is_dir():
        raise InputError(f"{trials_dir}: the trials folder does not exist.")
    files = {s: paths[0] for s, paths in find_trial_files(trials_dir).items()}
    return Study(folder=folder, config=config, participants=participants, trial_files=files)


def attempt_trajectory(rows: pd.DataFrame, source: str = "") -> Trajectory:
    """One attempt's rows as a Trajectory (t, [theta, theta_dot, x, x_dot], u; NaN where u is empty)."""
    return Trajectory(t=rows["t"].to_numpy(float),
                      states=rows[["theta", "theta_dot", "x", "x_dot"]].to_numpy(float),
                      u=rows[["u"]].to_numpy(float), source=source)
