"""The raw study validator: each rule, with the exact sentence a person sees, and the reader API."""

from __future__ import annotations

import gzip
import json
import shutil

import numpy as np
import pandas as pd
import pytest
import yaml

from ergimit import cli
from ergimit.study.format import (attempt_trajectory, format_trial_rows, read_study, write_study_yaml,
                                  write_trials)
from ergimit.study.validate import validate_study
from ergimit.systems import load_plant

PROTOCOL = {"sets": 2, "attempts_per_set": 2, "attempt_length": 1.0,
            "success": {"theta": 0.4, "theta_dot": 0.75}, "length_tolerance": 0.05}
HEADER = "subject,set,attempt,t,theta,theta_dot,x,x_dot,u"


def make_study(folder, subjects=("S01", "S02"), label=None):
    """A valid tiny study: 2 sets x 2 attempts of 1 s at 60 Hz (61 rows) a subject; u recorded for t < 0.5."""
    (folder / "trials").mkdir(parents=True)
    write_study_yaml(folder, "tiny", load_plant().to_dict(), PROTOCOL)
    (folder / "participants.csv").write_text("subject,age\n" + "".join(f"{s},3{i}\n" for i, s in enumerate(subjects)))
    t = np.arange(61) / 60
    states = np.column_stack([np.pi - 0.1 * t, np.full_like(t, -0.1), 0.5 * t**2, t])
    u = np.where(t < 0.5, 1.0, np.nan)
    for s in subjects:
        text = [format_trial_rows(s, st, a, t, states, u, label=label, header=(st, a) == (1, 1))
                for st in (1, 2) for a in (1, 2)]
        (folder / "trials" / f"{s}.csv").write_text("".join(text))
    return folder


@pytest.fixture
def study(tmp_path):
    return make_study(tmp_path / "study")


def set_cell(path, row, column, value):
    """Replace one cell of a CSV; `row` counts lines as an editor does (the header is row 1)."""
    lines = path.read_text().split("\n")
    cells = lines[row - 1].split(",")
    cells[lines[0].split(",").index(column)] = value
    lines[row - 1] = ",".join(cells)
    path.write_text("\n".join(lines))


def only_error(folder, **kw):
    report = validate_study(folder, **kw)
    assert len(report.errors) == 1, report.errors
    return report.errors[0]


def s01(folder):
    return folder / "trials" / "S01.csv"


# --- a valid study ------------------------------------------------------------------------------------


def test_valid_study_passes_with_counts_and_no_warnings(study):
    report = validate_study(study)
    assert report.ok and report.errors == [] and report.warnings == []
    assert report.subjects == ["S01", "S02"] and report.attempts == 8 and report.rows == 8 * 61
    assert report.line() == f"{study}: study 'tiny' is valid: 2 subjects, 8 attempts, 488 rows."
    files = report.summary()["files"]
    assert files["S01"]["file"] == "trials/S01.csv" and len(files["S01"]["sha256"]) == 64


@pytest.mark.parametrize("kind", [".csv.gz", ".parquet"])
def test_compressed_and_parquet_trial_files_validate(study, kind):
    for s in ("S01", "S02"):
        path = study / "trials" / f"{s}.csv"
        write_trials(study / "trials" / f"{s}{kind}", pd.read_csv(path, dtype={"subject": str}))
        path.unlink()
    report = validate_study(study)
    assert report.ok, report.errors
    assert report.rows == 488


def test_read_study_gives_config_participants_and_attempts(study):
    st = read_study(study)
    assert st.name == "tiny" and st.protocol["attempt_length"] == 1.0 and st.plant.length == 2.0
    assert st.subjects == ["S01", "S02"] and list(st.participants.columns) == ["subject", "age"]
    attempts = list(st.attempts("S01"))
    assert [(s, a) for s, a, _ in attempts] == [(1, 1), (1, 2), (2, 1), (2, 2)]
    rows = attempts[0][2]
    assert rows["set"].dtype == np.int64 and len(rows) == 61 and rows["u"].isna().sum() == 31
    traj = attempt_trajectory(rows)
    assert traj.duration == pytest.approx(1.0) and traj.states.shape == (61, 4) and np.isnan(traj.u[-1, 0])
    assert sum(1 for _ in st.iter_attempts()) == 8


def test_write_trials_round_trips_byte_identically(study, tmp_path):
    frame = pd.read_csv(s01(study), dtype={"subject": str})
    write_trials(tmp_path / "again.csv", frame)
    assert (tmp_path / "again.csv").read_bytes() == s01(study).read_bytes()
    write_trials(tmp_path / "a.csv.gz", frame)
    write_trials(tmp_path / "b.csv.gz", frame)
    assert (tmp_path / "a.csv.gz").read_bytes() == (tmp_path / "b.csv.gz").read_bytes()
    assert gzip.decompress((tmp_path / "a.csv.gz").read_bytes()) == s01(study).read_bytes()


# --- files and columns --------------------------------------------------------------------------------


@pytest.mark.parametrize("name, message", [
    ("study.yaml", "{f}: missing study.yaml; a study folder holds study.yaml, participants.csv and trials/ "
                   "(see data/raw/README.md)."),
    ("participants.csv", "{f}: missing participants.csv; it lists one subject a row, in a column 'subject'."),
    ("trials", "{f}: missing trials/ folder; it holds one file a subject, trials/<subject>.csv "
               "(or .csv.gz, .parquet)."),
])
def test_missing_file(study, name, message):
    path = study / name
    shutil.rmtree(path) if path.is_dir() else path.unlink()
    assert message.format(f=study) in validate_study(study).errors


def test_missing_column(study):
    s01(study).write_text(s01(study).read_text().replace("x_dot", "xdot", 1))
    assert only_error(study) == (f"{s01(study)}: missing column 'x_dot'; the header must hold "
                                 f"{HEADER} (and optionally label).")


def test_participants_without_subject_column(study):
    (study / "participants.csv").write_text("id\nS01\nS02\n")
    assert only_error(study) == f"{study / 'participants.csv'}: missing column 'subject'; the header has id."


# --- types ------------------------------------------------------------------------------------------


def test_non_numeric_value(study):
    set_cell(s01(study), 5, "theta", "abc")
    assert only_error(study) == f"{s01(study)}: row 5, column 'theta': 'abc' is not a number."


@pytest.mark.parametrize("column, value, message", [
    ("set", "1.5", "row 5, column 'set': 1.5 is not a whole number."),
    ("attempt", "one", "row 5, column 'attempt': 'one' is not a whole number."),
    ("attempt", "", "row 5, column 'attempt' is empty; every row needs its attempt number."),
])
def test_set_and_attempt_must_be_integers(study, column, value, message):
    set_cell(s01(study), 5, column, value)
    assert only_error(study) == f"{s01(study)}: {message}"


def test_wrong_field_count(study):
    lines = s01(study).read_text().split("\n")
    lines[4] += ",9"
    s01(study).write_text("\n".join(lines))
    assert only_error(study) == f"{s01(study)}: row 5 has 10 fields, the header has 9."


# --- NaN / inf ----------------------------------------------------------------------------------------


def test_empty_state_value(study):
    set_cell(s01(study), 5, "x", "")
    assert only_error(study) == (f"{s01(study)}: row 5 (set 1, attempt 1), column 'x' is empty; "
                                 f"only 'u' may be left empty.")


def test_u_may_be_empty_but_not_inf_or_nan(study):
    assert validate_study(study).ok          # the fixture leaves u empty for t >= 0.5 s
    set_cell(s01(study), 5, "u", "inf")
    assert only_error(study) == (f"{s01(study)}: row 5 (set 1, attempt 1), column 'u' is inf; values must be "
                                 f"finite numbers (leave u empty where it was not recorded).")
    set_cell(s01(study), 5, "u", "nan")
    assert only_error(study) == f"{s01(study)}: row 5, column 'u': 'nan' is not a number."


# --- time ---------------------------------------------------------------------------------------------


def test_time_going_backwards(study):
    set_cell(s01(study), 6, "t", "0.01")
    assert only_error(study) == (f"{s01(study)}: row 6 (set 1, attempt 1), column 't': time goes backwards "
                                 f"(t = 0.01 s after 0.05 s in row 5); t must increase within an attempt.")


def test_duplicate_subject_set_attempt_t(study):
    set_cell(s01(study), 6, "t", "0.05")
    assert only_error(study) == (f"{s01(study)}: row 6 (set 1, attempt 1, t = 0.05 s) repeats row 5; "
                                 f"each (subject, set, attempt, t) must appear once.")


def test_short_attempt_and_tolerance_override(study):
    lines = s01(study).read_text().split("\n")
    s01(study).write_text("\n".join(lines[:40] + lines[62:]))   # set 1 attempt 1 ends at t = 0.633 s
    assert only_error(study) == (f"{s01(study)}: set 1, attempt 1 (from row 2) lasts 0.633333 s, shorter than "
                                 f"attempt_length 1 s minus length_tolerance 0.05 s in study.yaml.")
    assert validate_study(study, tolerance=0.5).ok


# --- protocol and participants --------------------------------------------------------------------------


@pytest.mark.parametrize("column, value, message", [
    ("set", "3", "row 5, column 'set': set 3 is outside the protocol (sets 1 to 2 in study.yaml)."),
    ("attempt", "0", "row 5, column 'attempt': attempt 0 is outside the protocol (attempts per set 1 to 2 "
                     "in study.yaml)."),
])
def test_set_or_attempt_outside_protocol(study, column, value, message):
    set_cell(s01(study), 5, column, value)
    assert only_error(study) == f"{s01(study)}: {message}"


def test_subjects_of_trials_and_participants_must_match(study):
    (study / "participants.csv").write_text("subject,age\nS01,30\nS03,40\n")
    assert validate_study(study).errors == [
        f"{study / 'trials' / 'S02.csv'}: subject 'S02' is not listed in {study / 'participants.csv'}.",
        f"{study / 'participants.csv'}: row 3, subject 'S03' has no trials file {study / 'trials' / 'S03.csv'} "
        f"(or .csv.gz, .parquet).",
    ]


def test_repeated_participant(study):
    (study / "participants.csv").write_text("subject\nS01\nS02\nS01\n")
    assert only_error(study) == f"{study / 'participants.csv'}: row 4, subject 'S01' repeats row 2; ids must be unique."


def test_subject_column_must_match_file_name(study):
    set_cell(s01(study), 5, "subject", "S02")
    assert only_error(study) == (f"{s01(study)}: row 5, column 'subject': 'S02' does not match the file name; "
                                 f"every row of this file must be 'S01'.")


def test_two_files_for_one_subject(study):
    shutil.copy(s01(study), study / "trials" / "S01.csv.gz")
    assert only_error(study) == (f"{study / 'trials'}: subject 'S01' has 2 trial files (S01.csv, S01.csv.gz); "
                                 f"keep one.")


# --- empty, truncated and corrupt files -------------------------------------------------------------------


def test_empty_file_and_header_only(study):
    s01(study).write_text("")
    assert only_error(study) == f"{s01(study)}: the file is empty; it needs a header line and data rows."
    s01(study).write_text(HEADER + "\n")
    assert only_error(study) == f"{s01(study)}: no data rows after the header."


def test_blank_lines(study):
    s01(study).write_text(s01(study).read_text() + "\n\n")       # blank lines at the end are fine
    assert validate_study(study).ok
    lines = s01(study).read_text().split("\n")
    s01(study).write_text("\n".join(lines[:3] + [""] + lines[3:]))
    assert only_error(study) == f"{s01(study)}: row 4 is blank; remove the empty line."


def test_truncated_csv(study):
    s01(study).write_bytes(s01(study).read_bytes()[:-30])
    assert only_error(study) == (f"{s01(study)}: row 245, the last line, is cut short (no newline at the end, "
                                 f"cells missing); the file looks truncated.")


def test_truncated_and_corrupt_gzip(study):
    gz = study / "trials" / "S01.csv.gz"
    data = gzip.compress(s01(study).read_bytes())
    s01(study).unlink()
    gz.write_bytes(data[: len(data) // 2])
    assert only_error(study) == (f"{gz}: the file is truncated or corrupt (Compressed file ended before the "
                                 f"end-of-stream marker was reached).")
    gz.write_bytes(data[:10] + b"garbage" * 20)
    assert only_error(study).startswith(f"{gz}: the file is truncated or corrupt (")
    gz.write_bytes(b"not gzip at all")
    assert only_error(study) == f"{gz}: the file is truncated or corrupt (Not a gzipped file (b'no'))."


def test_corrupt_parquet(study):
    pq = study / "trials" / "S01.parquet"
    s01(study).unlink()
    pq.write_bytes(b"PAR1garbage")
    assert only_error(study).startswith(f"{pq}: the file is truncated or corrupt (Could not open Parquet input")


# --- labels -------------------------------------------------------------------------------------------


def test_labels(tmp_path):
    folder = make_study(tmp_path / "study", label="")
    assert validate_study(folder).ok
    set_cell(s01(folder), 2, "label", "good")
    assert only_error(folder) == (f"{s01(folder)}: row 2, column 'label': 'good' is not a label; use positive, "
                                  f"negative or leave it empty.")
    set_cell(s01(folder), 2, "label", "")
    set_cell(s01(folder), 3, "label", "positive")
    assert only_error(folder) == (f"{s01(folder)}: row 3, column 'label': set 1, attempt 1 mixes labels "
                                  f"('positive' here, another label on its earlier rows); one attempt has one label.")


def test_negative_labels_without_positive_warn(tmp_path):
    folder = make_study(tmp_path / "study", subjects=("expert",), label="negative")
    report = validate_study(folder)
    assert report.ok
    assert report.warnings == [f"{folder / 'trials' / 'expert.csv'}: attempts are labelled negative but none "
                               f"positive; posonly and posneg task definitions need positive demonstrations."]


# --- study.yaml ---------------------------------------------------------------------------------------


def edit_yaml(folder, change):
    config = yaml.safe_load((folder / "study.yaml").read_text())
    change(config)
    (folder / "study.yaml").write_text(yaml.safe_dump(config))


KEYS = "mass, length, damping, gravity, accel_limit, speed_limit, track_half_length, sample_rate"


@pytest.mark.parametrize("change, message", [
    (lambda c: c["plant"].pop("speed_limit"), f"plant is missing key 'speed_limit'; it needs {KEYS}."),
    (lambda c: c["plant"].update(mas=1.0), f"unknown plant key 'mas' for system 'cartpole'; known keys are {KEYS}."),
    (lambda c: c["plant"].update(length=0), "plant key 'length' must be a positive finite number, got 0."),
    (lambda c: c["protocol"].pop("sets"), "protocol: missing key 'sets'."),
    (lambda c: c["protocol"].update(attempt_length=-1),
     "protocol: attempt_length must be a number > 0 (seconds), got -1."),
    (lambda c: c.pop("name"), "missing key 'name'; study.yaml needs name, plant and protocol."),
])
def test_study_yaml_errors(study, change, message):
    edit_yaml(study, change)
    assert only_error(study) == f"{study / 'study.yaml'}: {message}"


def test_study_yaml_not_yaml(study):
    (study / "study.yaml").write_text("name: [\n")
    assert only_error(study) == (f"{study / 'study.yaml'}: not valid YAML at line 2, column 1 (expected the "
                                 f"node content, but found '<stream end>').")


# --- what the plant can do ----------------------------------------------------------------------------


@pytest.mark.parametrize("column, value, message", [
    ("u", "25", "|u| = 25 m/s^2 exceeds accel_limit 20 m/s^2"),
    ("x_dot", "-7.5", "|x_dot| = 7.5 m/s exceeds speed_limit 7 m/s"),
    ("x", "5.2", "|x| = 5.2 m exceeds track_half_length 5 m"),
])
def test_values_beyond_the_plant(study, column, value, message):
    set_cell(s01(study), 5, column, value)
    assert only_error(study) == (f"{s01(study)}: row 5 (set 1, attempt 1, t = 0.05 s), column {column!r}: "
                                 f"{message} of the plant in study.yaml.")


def test_values_at_the_limit_pass(study):
    set_cell(s01(study), 5, "u", "-20.0")
    set_cell(s01(study), 6, "x_dot", "7.0000000001")
    assert validate_study(study).ok


# --- warnings -----------------------------------------------------------------------------------------


def test_theta_in_degrees_is_refused(study):
    for s in ("S01", "S02"):
        path = study / "trials" / f"{s}.csv"
        frame = pd.read_csv(path, dtype={"subject": str})
        frame["theta"] = np.degrees(frame["theta"])
        write_trials(path, frame)
    report = validate_study(study)
    assert not report.ok
    assert f"{s01(study)}: theta starts near 180 in 4 of 4 attempts; theta looks like degrees, the format " \
           f"wants radians (hanging = pi)." in report.errors


def test_other_sample_rate_warns(study):
    edit_yaml(study, lambda c: c["plant"].update(sample_rate=30.0))
    report = validate_study(study)
    assert report.ok
    assert report.warnings[0] == (f"{s01(study)}: the median sample interval is 0.01667 s (60 Hz), not the 30 Hz "
                                  f"of sample_rate in study.yaml.")


def test_extra_column_and_stray_file_warn(study):
    frame = pd.read_csv(s01(study), dtype={"subject": str})
    frame["note"] = "x"
    frame.to_csv(s01(study), index=False)
    (study / "trials" / "notes.txt").write_text("hello")
    report = validate_study(study)
    assert report.ok
    assert report.warnings == [f"{study / 'trials' / 'notes.txt'}: not a trial file (.csv, .csv.gz, .parquet); "
                               f"ignored.",
                               f"{s01(study)}: column 'note' is not part of the format and is ignored."]


# --- the command line ---------------------------------------------------------------------------------


@pytest.fixture
def main(monkeypatch):
    """cli.main with only this module's command registered (other commands may not be importable yet)."""
    monkeypatch.setattr(cli, "COMMANDS", {"validate": cli.COMMANDS["validate"]})
    return cli.main


def test_cli_success_prints_summary_and_writes_json(study, main, capsys, tmp_path):
    out = tmp_path / "validated.json"
    assert main(["validate", str(study), "--summary", str(out)]) == 0
    assert capsys.readouterr().out == f"{study}: study 'tiny' is valid: 2 subjects, 8 attempts, 488 rows.\n"
    summary = json.loads(out.read_text())
    assert summary["valid"] and summary["attempts"] == 8 and summary["subjects"] == ["S01", "S02"]


def test_cli_failure_prints_errors_exits_nonzero_and_writes_no_summary(study, main, capsys, tmp_path):
    set_cell(s01(study), 6, "t", "0.01")
    out = tmp_path / "validated.json"
    assert main(["validate", str(study), "--summary", str(out)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [f"ergimit validate: error: {s01(study)}: row 6 (set 1, attempt 1), column 't': time goes "
                   f"backwards (t = 0.01 s after 0.05 s in row 5); t must increase within an attempt.",
                   f"ergimit validate: {study}: 1 error(s); the study is not valid."]
    assert not out.exists()
