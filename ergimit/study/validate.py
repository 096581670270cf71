"""Validation of a raw study folder: every rule of data/raw/README.md, one sentence per broken rule.

`validate_study` reads each file once and checks it with vectorised numpy (a 24-subject study of
~4M rows takes seconds). Each message names the file, the row (or attempt and time), the column and
the rule, so a lab can fix its export without reading code. Errors stop the pipeline; warnings
(theta that looks like degrees, another sample rate, ...) are printed and the study is still valid.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from ..errors import InputError
from ..systems import CartPole, plant_from_dict
from ..yamlio import safe_load
from .format import (LABELS, TRIAL_COLUMNS, TRIAL_SUFFIXES, find_trial_files, read_table, read_trials,
                     yaml_problem)

PLANT_KEYS = ("mass", "length", "damping", "gravity", "accel_limit", "speed_limit", "track_half_length",
              "sample_rate")
PROTOCOL_KEYS = ("sets", "attempts_per_set", "attempt_length", "success", "length_tolerance")
# stop_at_success: an attempt ends when the pole reaches the success set (shorter attempts that end there count)
OPTIONAL_PROTOCOL_KEYS = ("stop_at_success",)
SUCCESS_KEYS = ("theta", "theta_dot")
LIMIT_SLACK = 1e-6   # relative slack on plant limits (float rounding of a value clipped to the limit)
TIME_SLACK = 1e-9    # s, slack on start times
FLOAT32_EPS = 2.0 ** -23   # a clock stored as float32 (ROS exports) is exact to this relative step
RATE_SLACK = 0.05    # relative difference of sample rates worth a warning

# recorded column -> (plant limit, unit) checked as |value| <= limit
LIMITS = {"u": ("accel_limit", "m/s^2"), "x_dot": ("speed_limit", "m/s"), "x": ("track_half_length", "m")}


@dataclass
class ValidationReport:
    """What `validate_study` found: errors (the study is unusable), warnings, and what the study holds."""

    folder: str
    errors: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    name: str = ""
    files: dict[str, dict] = field(default_factory=dict)   # subject -> file, attempts, rows, sha256

    @property
    def ok(self) -> bool:
        return not self.errors

    @property
    def subjects(self) -> list[str]:
        return list(self.files)

    @property
    def attempts(self) -> int:
        return sum(f["attempts"] for f in self.files.values())

    @property
    def rows(self) -> int:
        return sum(f["rows"] for f in self.files.values())

    def line(self) -> str:
        """The one-line summary printed on success."""
        return (f"{self.folder}: study {self.name!r} is valid: {len(self.files)} subjects, "
                f"{self.attempts} attempts, {self.rows} rows.")

    def shown_as(self, folder: str) -> "ValidationReport":
        """The report with its study folder written as `folder`, in the summary and in every message."""
        from dataclasses import replace

        old = self.folder
        return replace(self, folder=folder, errors=[m.replace(old, folder) for m in self.errors],
                       warnings=[m.replace(old, folder) for m in self.warnings])

    def summary(self) -> dict:
        """Machine-readable summary (the pipeline's 'validated' marker); no timestamps, so reproducible."""
        return {"folder": self.folder, "name": self.name, "valid": self.ok, "subjects": self.subjects,
                "attempts": self.attempts, "rows": self.rows, "files": self.files,
                "warnings": self.warnings, "errors": self.errors}


def validate_study(folder: str | Path, tolerance: float | None = None,
                   tolerance_from: str = "--tolerance") -> ValidationReport:
    """Check a study folder against the raw format; `tolerance` overrides study.yaml's length_tolerance
    (messages say it came from `tolerance_from`)."""
    folder = Path(folder)
    report = ValidationReport(folder=str(folder))
    if not folder.is_dir():
        report.errors.append(f"{folder}: the study folder does not exist.")
        return report
    plant, protocol = _check_study_yaml(folder / "study.yaml", report)
    if protocol is not None and tolerance is not None:
        protocol = {**protocol, "length_tolerance": float(tolerance)}
    subjects = _check_participants(folder / "participants.csv", report)
    trials_dir = folder / "trials"
    if not trials_dir.is_dir():
        report.errors.append(f"{folder}: missing trials/ folder; it holds one file a subject, "
                             f"trials/<subject>.csv (or .csv.gz, .parquet).")
        return report
    found = find_trial_files(trials_dir)
    files = _trial_files(trials_dir, found, report)
    if subjects is not None:
        for s, paths in found.items():
            if s not in subjects:
                report.errors.append(f"{paths[0]}: subject {s!r} is not listed in {folder / 'participants.csv'}.")
        for s, row in subjects.items():
            if s not in found:
                report.errors.append(f"{folder / 'participants.csv'}: row {row}, subject {s!r} has no trials "
                                     f"file {trials_dir / s}.csv (or .csv.gz, .parquet).")
    for subject, path in files.items():
        try:
            frame = read_trials(path)
        except InputError as exc:
            report.errors.append(str(exc))
            continue
        errors, warnings = check_trials(frame, path, subject, plant, protocol,
                                        tolerance_from=None if tolerance is None else tolerance_from)
        report.errors += errors
        report.warnings += warnings
        report.files[subject] = {"file": str(path.relative_to(folder)), "attempts": _count_attempts(frame),
                                 "rows": len(frame), "sha256": hashlib.sha256(path.read_bytes()).hexdigest()}
    return report


# ---------------------------------------------------------------------------------------------
# study.yaml, participants.csv, trials/
# ---------------------------------------------------------------------------------------------


def _check_study_yaml(path: Path, report: ValidationReport) -> tuple[CartPole | None, dict | None]:
    """The plant and protocol of study.yaml, or None where a rule is broken (the error is reported)."""
    if not path.is_file():
        report.errors.append(f"{path.parent}: missing study.yaml; a study folder holds study.yaml, "
                             f"participants.csv and trials/ (see data/raw/README.md).")
        return None, None
    try:
        config = safe_load(path.read_bytes().decode("utf-8"))
    except UnicodeDecodeError as exc:
        report.errors.append(f"{path}: byte {exc.start} is not UTF-8 text; study.yaml must be a UTF-8 YAML file.")
        return None, None
    except yaml.YAMLError as exc:
        report.errors.append(f"{path}: {yaml_problem(exc)}.")
        return None, None
    if not isinstance(config, dict):
        report.errors.append(f"{path}: expected a mapping with keys name, plant and protocol.")
        return None, None
    for key in ("name", "plant", "protocol"):
        if key not in config:
            report.errors.append(f"{path}: missing key {key!r}; study.yaml needs name, plant and protocol.")
    for key in config:
        if key not in ("name", "plant", "protocol", "design", "selection"):
            report.warnings.append(f"{path}: key {key!r} is not part of the format and is ignored.")
    report.name = str(config.get("name", ""))
    plant = _check_plant(path, config.get("plant"), report) if "plant" in config else None
    protocol = _check_protocol(path, config.get("protocol"), report) if "protocol" in config else None
    if protocol is not None:
        _check_design(path, config, protocol, report)
    return plant, protocol


def _check_design(path: Path, config: dict, protocol: dict, report: ValidationReport) -> None:
    """design and selection (optional) against the protocol: a study's rule that takes demonstrations from a set
    it does not have, or more than a set holds, is an error."""
    from .design import RuleError, check_design, check_rule, study_rule

    try:
        check_design(config, str(path))
    except RuleError as exc:
        report.errors.append(str(exc))
    if "selection" not in config:
        return                   # the pipeline checks the paper's rule, or the rule its config names, at start-up
    try:
        rule, where = study_rule(config, None, str(path))
        check_rule(rule, where, int(protocol["sets"]), int(protocol["attempts_per_set"]), str(path))
    except RuleError as exc:
        report.errors.append(str(exc))


def _check_plant(path: Path, spec, report: ValidationReport) -> CartPole | None:
    if not isinstance(spec, dict):
        report.errors.append(f"{path}: 'plant' must be a mapping of {', '.join(PLANT_KEYS)}.")
        return None
    if spec.get("system", "cartpole") != "cartpole":
        report.errors.append(f"{path}: plant system {spec['system']!r} is not a cart-pole; a study's plant "
                             f"is the cart-pole of ergimit/data/cartpole.yaml.")
        return None
    missing = [k for k in PLANT_KEYS if k not in spec]
    if missing:
        report.errors.append(f"{path}: plant is missing key{'s' if len(missing) > 1 else ''} "
                             f"{', '.join(repr(k) for k in missing)}; it needs {', '.join(PLANT_KEYS)}.")
        return None
    try:
        return plant_from_dict(dict(spec), source=str(path))
    except InputError as exc:
        report.errors.append(str(exc))
        return None


def _check_protocol(path: Path, spec, report: ValidationReport) -> dict | None:
    if not isinstance(spec, dict):
        report.errors.append(f"{path}: 'protocol' must be a mapping of {', '.join(PROTOCOL_KEYS)}.")
        return None
    problems = [f"unknown key {k!r}" for k in spec if k not in PROTOCOL_KEYS + OPTIONAL_PROTOCOL_KEYS]
    if not isinstance(spec.get("stop_at_success", False), bool):
        problems.append(f"stop_at_success must be true or false, got {spec['stop_at_success']!r}")
    problems += [f"missing key {k!r}" for k in PROTOCOL_KEYS if k not in spec]
    for key in ("sets", "attempts_per_set"):
        v = spec.get(key, 1)
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            problems.append(f"{key} must be a whole number >= 1, got {v!r}")
    for key, low in (("attempt_length", "> 0"), ("length_tolerance", ">= 0")):
        v = spec.get(key, 1.0)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or \
                (v <= 0 if low == "> 0" else v < 0):
            problems.append(f"{key} must be a number {low} (seconds), got {v!r}")
    success = spec.get("success", dict.fromkeys(SUCCESS_KEYS, 1.0))
    if not isinstance(success, dict) or sorted(success) != sorted(SUCCESS_KEYS) or any(
            isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0 for v in success.values()):
        problems.append(f"success must map theta and theta_dot to positive numbers, got {success!r}")
    if problems:
        report.errors.append(f"{path}: protocol: {problems[0]}" + (f" (and {len(problems) - 1} more problems)"
                                                                     if len(problems) > 1 else "") + ".")
        return None
    return dict(spec)


def _check_participants(path: Path, report: ValidationReport) -> dict[str, int] | None:
    """participants.csv subjects -> row number, or None if the file is unusable (the error is reported)."""
    if not path.is_file():
        report.errors.append(f"{path.parent}: missing participants.csv; it lists one subject a row, "
                             f"in a column 'subject'.")
        return None
    try:
        table = read_table(path, text_columns=None)
    except InputError as exc:
        report.errors.append(str(exc))
        return None
    if "subject" not in table.columns:
        report.errors.append(f"{path}: missing column 'subject'; the header has {', '.join(table.columns)}.")
        return None
    subjects: dict[str, int] = {}
    for i, s in enumerate(table["subject"], start=2):
        if s.strip() == "":
            report.errors.append(f"{path}: row {i}, column 'subject' is empty; every participant needs an id.")
        elif s in subjects:
            report.errors.append(f"{path}: row {i}, subject {s!r} repeats row {subjects[s]}; ids must be unique.")
        else:
            subjects[s] = i
    return subjects


def _trial_files(trials_dir: Path, found: dict[str, list[Path]], report: ValidationReport) -> dict[str, Path]:
    """The one trial file of each subject; two files for one subject and stray files are reported."""
    files = {}
    for subject, paths in found.items():
        if len(paths) > 1:
            report.errors.append(f"{trials_dir}: subject {subject!r} has {len(paths)} trial files "
                                 f"({', '.join(p.name for p in paths)}); keep one.")
        else:
            files[subject] = paths[0]
    for p in sorted(trials_dir.iterdir()):
        if not p.name.startswith(".") and not any(p.name.endswith(s) for s in TRIAL_SUFFIXES):
            report.warnings.append(f"{p}: not a trial file ({', '.join(TRIAL_SUFFIXES)}); ignored.")
    return files


# ---------------------------------------------------------------------------------------------
# The rows of one subject
# ---------------------------------------------------------------------------------------------


def _count_attempts(frame: pd.DataFrame) -> int:
    return int(frame.groupby(["set", "attempt"]).ngroups)


def check_trials(frame: pd.DataFrame, source: str | Path, subject: str, plant: CartPole | None,
                 protocol: dict | None, tolerance_from: str | None = None) -> tuple[list[str], list[str]]:
    """Errors and warnings of one subject's rows (a frame from `read_trials`).

    Protocol and plant rules are skipped when `protocol` / `plant` is None (a broken study.yaml).
    Each rule reports its first offending row; the importer calls this on rows before writing them.
    `tolerance_from` names where length_tolerance came from when not from study.yaml (e.g. a flag).
    """
    errors: list[str] = []
    warnings: list[str] = [f"{source}: column {c!r} is not part of the format and is ignored."
                           for c in frame.columns if c not in TRIAL_COLUMNS and c not in ("label", "u_rig")]
    r0 = frame.attrs.get("first_row", 2)
    sets = frame["set"].to_numpy(np.int64)
    att = frame["attempt"].to_numpy(np.int64)
    t = frame["t"].to_numpy(np.float64)
    finite_t = bool(np.isfinite(t).all())

    def at(i, with_t=True):
        time = f", t = {t[i]:g} s" if with_t else ""
        return f"{source}: row {i + r0} (set {sets[i]}, attempt {att[i]}{time})"

    _check_subject(frame["subject"], subject, source, r0, errors)
    _check_finite(frame, at, errors)
    in_protocol = protocol is None or _check_numbering(sets, att, source, r0, protocol, errors)
    if finite_t:
        time_ok = _check_time(t, sets, att, r0, at, errors)
        groups = _attempt_groups(sets, att)
        if protocol is not None and time_ok and in_protocol:
            ended_up = None
            if protocol.get("stop_at_success"):
                theta, theta_dot = frame["theta"].to_numpy(np.float64), frame["theta_dot"].to_numpy(np.float64)
                last = np.array([g[np.argmax(t[g])] for g in groups])
                ok = np.isfinite(theta[last]) & np.isfinite(theta_dot[last])
                wrapped = np.where(ok, (theta[last] + np.pi) % (2 * np.pi) - np.pi, np.inf)
                ended_up = ok & (np.abs(wrapped) < protocol["success"]["theta"]) & \
                    (np.abs(np.where(ok, theta_dot[last], np.inf)) < protocol["success"]["theta_dot"])
            _check_lengths(t, groups, sets, att, source, r0, protocol, errors, warnings, tolerance_from, ended_up)
        _check_units(frame["theta"].to_numpy(np.float64), t, groups, plant, source, warnings, errors)
    if plant is not None:
        _check_limits(frame, plant, lambda i: at(i, finite_t), errors)
    if "label" in frame.columns:
        _check_labels(frame["label"].to_numpy(str), sets, att, source, r0, errors, warnings)
    return errors, warnings


def _check_subject(names: pd.Series, subject: str, source, r0, errors) -> None:
    """Every row names the subject of the file."""
    bad = np.flatnonzero((names != subject).to_numpy(bool))
    if bad.size:
        i = bad[0]
        got = " is empty" if names.iloc[i] == "" else f": {names.iloc[i]!r} does not match the file name"
        errors.append(f"{source}: row {i + r0}, column 'subject'{got}; every row of this file must "
                      f"be {subject!r}.")


def _check_finite(frame: pd.DataFrame, at, errors) -> None:
    """Finite numbers everywhere; only u may be empty (NaN), and not even u may be inf."""
    first = None  # (row, column, value) of the first bad cell
    for c in ("t", "theta", "theta_dot", "x", "x_dot", "u"):
        v = frame[c].to_numpy(np.float64)
        bad = np.flatnonzero(np.isinf(v) if c == "u" else ~np.isfinite(v))
        if bad.size and (first is None or bad[0] < first[0]):
            first = (bad[0], c, v[bad[0]])
    if first is not None:
        i, c, v = first
        place = f"{at(i, False)}, column {c!r}"
        errors.append(f"{place} is empty; only 'u' may be left empty." if np.isnan(v) else
                      f"{place} is {float(v):g}; values must be finite numbers"
                      + (" (leave u empty where it was not recorded)." if c == "u" else "."))


def _check_numbering(sets, att, source, r0, protocol, errors) -> bool:
    """Set and attempt numbers within the protocol; True if they are."""
    ok = True
    for col, values, limit, unit in (("set", sets, protocol["sets"], "sets"),
                                     ("attempt", att, protocol["attempts_per_set"], "attempts per set")):
        bad = np.flatnonzero((values < 1) | (values > limit))
        if bad.size:
            i = bad[0]
            errors.append(f"{source}: row {i + r0}, column {col!r}: {col} {values[i]} is outside the "
                          f"protocol ({unit} 1 to {limit} in study.yaml).")
            ok = False
    return ok


def _check_units(theta, t, groups, plant, source, warnings, errors=None) -> None:
    """Refuse theta in degrees; warn about a sample rate other than study.yaml's."""
    theta0 = np.abs(theta[[g[0] for g in groups]])
    near = np.count_nonzero(np.abs(theta0 - 180.0) < 30.0)
    if near > len(groups) / 2:
        (errors if errors is not None else warnings).append(
            f"{source}: theta starts near 180 in {near} of {len(groups)} attempts; theta looks like degrees, the "
            f"format wants radians (hanging = pi).")
    steps = [np.diff(t[g]) for g in groups if len(g) > 1]
    if plant is None or not steps:
        return
    dt = float(np.median(np.concatenate(steps)))
    if dt > 0 and abs(1.0 / dt - plant.sample_rate) > RATE_SLACK * plant.sample_rate:
        warnings.append(f"{source}: the median sample interval is {dt:.4g} s ({1 / dt:.4g} Hz), "
                        f"not the {plant.sample_rate:g} Hz of sample_rate in study.yaml.")


def _check_limits(frame: pd.DataFrame, plant: CartPole, at, errors) -> None:
    """|u|, |x_dot| and |x| within what the plant can do."""
    for col, (key, unit) in LIMITS.items():
        v = np.abs(frame[col].to_numpy(np.float64))
        limit = getattr(plant, key)
        bad = np.flatnonzero(np.isfinite(v) & (v > limit * (1 + LIMIT_SLACK)))
        if bad.size:
            i = bad[0]
            errors.append(f"{at(i)}, column {col!r}: |{col}| = {v[i]:g} {unit} exceeds {key} "
                          f"{limit:g} {unit} of the plant in study.yaml.")


def _attempt_groups(sets, att) -> list[np.ndarray]:
    """Row indices of each attempt, in file order within the attempt, attempts by first appearance."""
    order = np.lexsort((att, sets))                      # stable: file order within an attempt
    key = sets[order] * (1 << 32) + att[order]
    cuts = np.flatnonzero(key[1:] != key[:-1]) + 1
    groups = np.split(order, cuts)
    return sorted(groups, key=lambda g: g[0])


def _check_time(t, sets, att, r0, at, errors) -> bool:
    """No repeated (set, attempt, t); t increasing within each attempt (in file order). True if both hold."""
    order = np.lexsort((t, att, sets))
    same = (sets[order][1:] == sets[order][:-1]) & (att[order][1:] == att[order][:-1])
    dup = same & (t[order][1:] == t[order][:-1])
    if dup.any():
        pairs = np.stack([order[:-1][dup], order[1:][dup]])
        later, earlier = pairs.max(axis=0), pairs.min(axis=0)
        k = np.argmin(later)
        errors.append(f"{at(later[k])} repeats row {earlier[k] + r0}; each (subject, set, attempt, t) "
                      f"must appear once.")
    order = np.lexsort((att, sets))
    same = (sets[order][1:] == sets[order][:-1]) & (att[order][1:] == att[order][:-1])
    back = same & (t[order][1:] < t[order][:-1])
    if back.any():
        k = np.argmin(order[1:][back])
        i, j = order[1:][back][k], order[:-1][back][k]
        errors.append(f"{at(i, False)}, column 't': time goes backwards (t = {t[i]:g} s after {t[j]:g} s "
                      f"in row {j + r0}); t must increase within an attempt.")
    return not (dup.any() or back.any())


def _check_lengths(t, groups, sets, att, source, r0, protocol, errors, warnings, tolerance_from=None,
                   ended_up=None) -> None:
    """Each attempt lasts at least attempt_length - length_tolerance, unless the protocol stops attempts at
    success and it ends in the success set (`ended_up`); warn if one starts late or runs long."""
    length, tol = float(protocol["attempt_length"]), float(protocol["length_tolerance"])
    where = "in study.yaml" if tolerance_from is None else f"(attempt_length in study.yaml, length_tolerance from {tolerance_from})"
    starts = np.array([t[g].min() for g in groups])
    durations = np.array([t[g].max() for g in groups]) - starts
    short = np.flatnonzero(too_short(durations, length, tol) & (True if ended_up is None else ~ended_up))
    if ended_up is not None:
        where += ", and it does not end in the success set (stop_at_success)"
    if short.size:
        g = groups[short[0]]
        more = f"; {short.size - 1} more attempts are too short" if short.size > 1 else ""
        errors.append(f"{source}: set {sets[g[0]]}, attempt {att[g[0]]} (from row {g[0] + r0}) lasts "
                      f"{durations[short[0]]:g} s, shorter than attempt_length {length:g} s minus "
                      f"length_tolerance {tol:g} s {where}{more}.")
    long_ = np.flatnonzero(durations > length + tol + length_slack(length))
    if long_.size:
        g = groups[long_[0]]
        warnings.append(f"{source}: {_attempts(long_.size)} longer than attempt_length {length:g} s plus "
                        f"length_tolerance {tol:g} s; the first, set {sets[g[0]]}, attempt {att[g[0]]}, lasts "
                        f"{durations[long_[0]]:g} s.")
    late = np.flatnonzero(starts > TIME_SLACK)
    if late.size:
        g = groups[late[0]]
        warnings.append(f"{source}: {_attempts(late.size)} after t = 0; the first, set {sets[g[0]]}, attempt "
                        f"{att[g[0]]}, starts at t = {starts[late[0]]:g} s (t counts from the attempt's start).")


def length_slack(length: float) -> float:
    """Slack on attempt lengths: a float32 clock's rounding (29.99999987 s is a complete 30 s attempt)."""
    return max(TIME_SLACK, 4 * FLOAT32_EPS * abs(float(length)))


def too_short(duration, length: float, tol: float):
    """True where an attempt of `duration` s is shorter than attempt_length - length_tolerance."""
    return np.asarray(duration) < length - tol - length_slack(length)


def _attempts(n: int) -> str:
    """'1 attempt runs' / '3 attempts run': the subject of a warning about attempts."""
    return "1 attempt runs" if n == 1 else f"{n} attempts run"


def _check_labels(labels, sets, att, source, r0, errors, warnings) -> None:
    """Labels are empty, positive or negative, and one attempt has one label."""
    bad = np.flatnonzero(~np.isin(labels, LABELS))
    if bad.size:
        i = bad[0]
        errors.append(f"{source}: row {i + r0}, column 'label': {str(labels[i])!r} is not a label; use positive, "
                      f"negative or leave it empty.")
        return
    order = np.lexsort((att, sets))
    same = (sets[order][1:] == sets[order][:-1]) & (att[order][1:] == att[order][:-1])
    mixed = same & (labels[order][1:] != labels[order][:-1])
    if mixed.any():
        i = order[1:][mixed].min()
        errors.append(f"{source}: row {i + r0}, column 'label': set {sets[i]}, attempt {att[i]} mixes labels "
                      f"({str(labels[i])!r} here, another label on its earlier rows); one attempt has one label.")
    if (labels == "negative").any() and not (labels == "positive").any():
        warnings.append(f"{source}: attempts are labelled negative but none positive; posonly and posneg "
                        f"task definitions need positive demonstrations.")
