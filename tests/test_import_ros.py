"""Import of the lab's ROS recordings: cleaning, mapping, appending, and the real files end to end."""

from __future__ import annotations

import csv
import gzip
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from ergimit import cli
from ergimit.errors import InputError
from ergimit.study.format import read_study
from ergimit.study.import_ros import import_ros, read_ros_export
from ergimit.study.validate import validate_study

REPO = Path(__file__).resolve().parents[1]
EXAMPLE = REPO / "data" / "raw" / "example-real-operator"
REAL = next((p for p in (REPO.parent / "shared" / "data" / "real-cartpole", Path("/work/shared/data/real-cartpole"))
             if p.is_dir()), None)
needs_real = pytest.mark.skipif(REAL is None, reason="the real recordings (shared/data/real-cartpole) are not here")

OLD = "%time,field.sys_time,field.theta,field.y,field.dtheta,field.dy,field.sac"
NEW = "%time,field.sys_time,field.q0,field.q1,field.dq0,field.dq1,field.sac0,field.u0"


_X0 = iter(np.arange(0.5, 2.5, 0.001))


def ros_trial(n, x0=None, placeholder=True, new=True):
    """Rows of one synthetic trial as the simulator exports them: clock from dt/2, hanging start; each trial
    starts at its own cart position unless `x0` is given (one recording is imported once)."""
    x0 = float(next(_X0)) if x0 is None else x0
    rows = [[0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.5]] if placeholder and new else []
    for i in range(n):
        st = (i + 0.5) / 60
        rows.append([1000 + i, st, np.pi - 0.01 * i, x0 + 0.001 * i, -0.6, 0.06, 0.0, 0.25])
    return [r if new else r[:7] for r in rows]


def write_ros(path, trials, new=True):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow((NEW if new else OLD).split(","))
        for rows in trials:
            w.writerows(rows)
    return path


@pytest.fixture
def main(monkeypatch):
    """cli.main with only the data-layer commands registered (other commands may not be importable yet)."""
    monkeypatch.setattr(cli, "COMMANDS", {k: cli.COMMANDS[k] for k in ("validate", "import-ros", "export")})
    return cli.main


# --- reading one export ---------------------------------------------------------------------------------


def test_new_export_split_placeholder_and_repeats(tmp_path):
    first = ros_trial(61, x0=0.5)
    first.insert(10, list(first[9]))            # a repeated sys_time row
    path = write_ros(tmp_path / "two.csv", [first, ros_trial(31, x0=-1.0)])
    trials = read_ros_export(path)
    assert [len(tr.frame) for tr in trials] == [61, 31]
    assert [tr.placeholder for tr in trials] == [True, True] and [tr.repeats for tr in trials] == [1, 0]
    assert [tr.first_row for tr in trials] == [3, 66]        # header row 1, placeholder rows 2 and 65
    a, b = trials[0].frame, trials[1].frame
    assert list(a.columns) == ["t", "theta", "theta_dot", "x", "x_dot", "u", "u_rig"]
    assert a["t"].iloc[0] == 0.0 and a["t"].iloc[-1] == pytest.approx(1.0) and b["t"].iloc[0] == 0.0
    assert a["theta"].iloc[0] == pytest.approx(np.pi) and a["x"].iloc[0] == -0.5 and b["x"].iloc[0] == 1.0  # cart axis negated (RIG_SIGN)
    assert (a["theta_dot"] == -0.6).all() and (a["x_dot"] == -0.06).all()  # cart axis negated
    assert a["u"].isna().all()                  # field.u0 is not the acceleration command
    assert (a["u_rig"] == 0.25).all()           # it is kept as recorded, as u_rig
    assert [tr.recorded for tr in trials] == [1000, 1000] and [tr.count for tr in trials] == [2, 2]


def test_old_export_has_no_placeholder(tmp_path):
    path = write_ros(tmp_path / "old.csv", [ros_trial(20, new=False), ros_trial(20, new=False)], new=False)
    trials = read_ros_export(path)
    assert [len(tr.frame) for tr in trials] == [20, 20] and not any(tr.placeholder for tr in trials)


def test_lone_placeholder_at_the_end_is_skipped_with_a_note(tmp_path):
    path = write_ros(tmp_path / "stub.csv", [ros_trial(20), ros_trial(0)])
    notes = []
    assert len(read_ros_export(path, notes)) == 1
    assert notes == [f"{path}: row 23: skipped trial 2, 0 sample(s) after cleaning (an attempt needs at least 2)."]


def test_export_errors(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time,theta\n1,2\n")
    with pytest.raises(InputError) as exc:
        read_ros_export(bad)
    assert str(exc.value) == (f"{bad}: not an export of the rig's state; the header needs field.sys_time and "
                              f"field.q0,field.q1,field.dq0,field.dq1 or field.theta,field.y,field.dtheta,field.dy.")
    path = write_ros(tmp_path / "text.csv", [ros_trial(5, x0=0.5)])
    path.write_text(path.read_text().replace("0.5,", "half,", 1))
    with pytest.raises(InputError) as exc:
        read_ros_export(path)
    assert str(exc.value) == f"{path}: row 3, column 'field.q1': 'half' is not a number."


# --- writing and extending a study ------------------------------------------------------------------------


def test_import_creates_then_extends_without_clobbering(tmp_path):
    out = tmp_path / "study"
    a = write_ros(tmp_path / "a.csv", [ros_trial(61), ros_trial(61)])
    b = write_ros(tmp_path / "b.csv", [ros_trial(61)])
    c = write_ros(tmp_path / "c.csv", [ros_trial(61)])
    first = import_ros([a], out, "R01", 1)
    assert [n for _, n in first.trials] == [1, 2]
    before = (out / "trials" / "R01.csv").read_bytes()
    import_ros([b], out, "R01", 1)                       # next free attempt: 3
    with pytest.raises(InputError, match="a recording is imported once"):
        import_ros([b], out, "R01", 2)                   # the same export twice into one subject
    import_ros([c], out, "R01", 2)
    import_ros([a], out, "R02", 1)
    after = (out / "trials" / "R01.csv").read_bytes()
    assert after.startswith(before)
    report = validate_study(out)
    assert report.ok, report.errors
    assert report.subjects == ["R01", "R02"] and report.attempts == 6
    st = read_study(out)
    assert st.subjects == ["R01", "R02"]
    assert [(s, a) for s, a, _ in st.attempts("R01")] == [(1, 1), (1, 2), (1, 3), (2, 1)]
    # the protocol: 2 sets, up to 3 attempts, 1 s long (the recordings' most common trial), two samples of tolerance
    assert st.protocol == {"sets": 2, "attempts_per_set": 3, "attempt_length": 1.0,
                           "success": {"theta": 0.4, "theta_dot": 0.75}, "length_tolerance": 0.033333}
    assert st.plant.speed_limit == 7.0 and st.plant.length == 2.0


def test_attempt_clash_is_refused_and_nothing_is_written(tmp_path):
    out = tmp_path / "study"
    a = write_ros(tmp_path / "a.csv", [ros_trial(61), ros_trial(61)])
    import_ros([a], out, "R01", 1)
    before = {p.name: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    with pytest.raises(InputError) as exc:
        import_ros([a], out, "R01", 1, attempt_start=2)
    assert str(exc.value) == (f"{out / 'trials' / 'R01.csv'}: set 1 already holds attempt 2; choose another "
                              f"--attempt-start (the next free one is 3) or another --set.")
    assert {p.name: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before


def test_restarts_are_fragments_and_a_short_last_trial_is_incomplete(tmp_path):
    out = tmp_path / "study"
    a = write_ros(tmp_path / "a.csv", [ros_trial(61), ros_trial(37), ros_trial(61), ros_trial(37)])
    result = import_ros([a], out, "R01", 1, attempt_length=1.0, length_tolerance=0.1)
    assert [tr.index for tr, _ in result.trials] == [1, 3]
    assert [result.dropped[id(tr)] for tr in result.fragments] == [
        "a fragment: restarted (trial 3 of the same recording follows), 0.600 s of attempt_length 1 s",
        "incomplete: it stops at 0.600 s, before attempt_length 1 s minus length_tolerance 0.1 s, "
        "and the protocol does not stop attempts at success"]
    assert result.protocol["attempt_length"] == 1.0 and result.protocol["length_tolerance"] == 0.1
    # a restart is a fragment whatever its length: a restarted 0.95 s trial under a 1 s +- 0.1 s protocol is not
    b = write_ros(tmp_path / "b.csv", [ros_trial(58), ros_trial(61)])
    result = import_ros([b], tmp_path / "other", "R01", 1, attempt_length=1.0, length_tolerance=0.01)
    assert [tr.index for tr, _ in result.trials] == [2] and [tr.index for tr in result.fragments] == [1]


def test_extending_a_study_never_changes_its_protocol(tmp_path):
    out = tmp_path / "study"
    import_ros([write_ros(tmp_path / "a.csv", [ros_trial(61)])], out, "R01", 1)
    before = (out / "study.yaml").read_bytes()
    short = write_ros(tmp_path / "b.csv", [ros_trial(31), ros_trial(31)])
    with pytest.raises(InputError) as exc:
        import_ros([short], out, "R01", 1, attempt_length=0.5)
    assert str(exc.value) == (f"--attempt-length 0.5: {out / 'study.yaml'} declares attempt_length 1 s; extending "
                              f"a study keeps its protocol (import into a new folder for attempts of another length).")
    with pytest.raises(InputError, match=r"no complete attempt among 2 trials; the longest, trial 1, lasts 0.5 s "
                                         r"of attempt_length 1 s \(the study\)"):
        import_ros([short], out, "R01", 1)                 # the study's 1 s, never shrunk to fit
    assert (out / "study.yaml").read_bytes() == before


def test_an_attempt_that_ends_at_success_is_an_attempt_where_the_protocol_stops_there(tmp_path):
    up = ros_trial(31)
    for r in up[-3:]:
        r[2], r[4] = 0.1, 0.2                            # the last samples upright, slow
    a = write_ros(tmp_path / "a.csv", [ros_trial(61)])
    b = write_ros(tmp_path / "b.csv", [up])
    plain = import_ros([a, b], tmp_path / "plain", "R01", attempt_length=1.0)
    assert len(plain.trials) == 1 and "does not stop attempts at success" in plain.dropped[id(plain.fragments[0])]
    stop = import_ros([a, b], tmp_path / "stop", "R01", attempt_length=1.0, stop_at_success=True)
    assert [stop.kept_why.get(id(tr), "") for tr, _ in stop.trials] == ["", "ended at success"]
    assert stop.protocol["stop_at_success"] is True and validate_study(tmp_path / "stop").ok
    with pytest.raises(InputError, match="stop_at_success True"):
        import_ros([write_ros(tmp_path / "c.csv", [ros_trial(61)])], tmp_path / "stop", "R01", stop_at_success=False)


def float32_trial(seconds, placeholder=True):
    """A trial whose clock is stored as float32, as the simulator's is: 30 s comes out as 29.99999987 s."""
    rows = ros_trial(int(round(seconds * 60)) + 1, placeholder=placeholder)
    for r in rows[1 if placeholder else 0:]:
        r[1] = float(np.float32(r[1]))
    return rows


def test_complete_float32_attempts_are_kept_and_restart_fragments_dropped(tmp_path, main, capsys):
    """30 s attempts on a float32 clock, fragments of 3.2, 6.1 and 3.2 s left by restarts of the simulator."""
    lab = tmp_path / "lab"
    (lab / "day2").mkdir(parents=True)
    write_ros(lab / "a.csv", [float32_trial(3.2), float32_trial(30)])
    write_ros(lab / "day2" / "b.csv", [float32_trial(30), float32_trial(6.1)])
    write_ros(lab / "day2" / "c.csv", [float32_trial(3.2), float32_trial(30), float32_trial(30)])
    durations = [d for f in sorted(lab.rglob("*.csv")) for d in clock_segments(f)]
    assert 29.9999998 < min(d for d in durations if d > 20) < 30.0          # float32: just short of 30 s
    # one file of a fragment and a complete attempt: the attempt length is the complete one's
    single = import_ros([lab / "a.csv"], tmp_path / "single", "R01")
    assert single.protocol["attempt_length"] == 30.0 and [tr.index for tr in single.fragments] == [1]
    for extra in ([], ["--attempt-length", "30"], ["--attempt-length", "30", "--length-tolerance", "0"]):
        out = tmp_path / f"study{len(extra)}"
        assert main(["import-ros", str(lab), "--subject", "R01", "--out", str(out), *extra]) == 0, capsys.readouterr()
        printed = capsys.readouterr().out
        protocol = yaml.safe_load((out / "study.yaml").read_text())["protocol"]
        assert protocol["attempt_length"] == 30.0
        assert protocol["length_tolerance"] == (0.0 if "0" in extra else 0.033333)
        assert validate_study(out).attempts == 4
        dropped = [line for line in printed.splitlines() if "-> dropped" in line]
        assert [line.split(": ")[0] for line in dropped] == [f"{lab / 'a.csv'} trial 1 (rows 3-195)",
                                                           f"{lab / 'day2' / 'b.csv'} trial 2 (rows 1805-2171)",
                                                           f"{lab / 'day2' / 'c.csv'} trial 1 (rows 3-195)"]
        assert ["restarted" in line for line in dropped] == [True, False, True]
        assert "incomplete" in dropped[1]


def test_validate_names_where_the_tolerance_came_from(tmp_path, main, capsys):
    out = tmp_path / "study"
    import_ros([write_ros(tmp_path / "a.csv", [ros_trial(61)])], out, "R01")
    assert main(["validate", str(out), "--tolerance", "0"]) == 0
    capsys.readouterr()
    (out / "study.yaml").write_text((out / "study.yaml").read_text().replace("attempt_length: 1.0", "attempt_length: 1.5"))
    assert main(["validate", str(out), "--tolerance", "0.1"]) == 2
    err = capsys.readouterr().err
    assert err.splitlines()[0] == (f"ergimit validate: error: {out / 'trials' / 'R01.csv'}: set 1, attempt 1 (from row "
                                   f"2) lasts 1 s, shorter than attempt_length 1.5 s minus length_tolerance 0.1 s "
                                   f"(attempt_length in study.yaml, length_tolerance from --tolerance).")
    assert main(["validate", str(out)]) == 2
    assert "length_tolerance 0.033333 s in study.yaml." in capsys.readouterr().err


def test_limits_the_recording_exceeds_are_widened_with_a_note(tmp_path):
    rows = ros_trial(61, x0=5.5)
    rows[20][5] = 9.3                            # one x_dot sample at 9.3 m/s
    path = write_ros(tmp_path / "fast.csv", [rows])
    result = import_ros([path], tmp_path / "study", "R01", 1)
    assert result.plant["speed_limit"] == 10.0 and result.plant["track_half_length"] == 6.0
    assert result.notes[1] == (f"{path} (trial 1, t = 0.316667 s): |x_dot| reaches 9.3 m/s, over speed_limit 7 m/s; "
                               f"study.yaml gets speed_limit: 10 so that the plant describes the rig.")
    assert validate_study(tmp_path / "study").ok


def test_import_is_deterministic_and_gzip_option(tmp_path):
    a = write_ros(tmp_path / "a.csv", [ros_trial(61), ros_trial(40)])
    for name in ("one", "two"):
        import_ros([a], tmp_path / name, "R01", 1, gzip=True, name="same")
    files = sorted(p.relative_to(tmp_path / "one") for p in (tmp_path / "one").rglob("*") if p.is_file())
    assert [str(f) for f in files] == ["participants.csv", "study.yaml", "trials/R01.csv.gz"]
    for f in files:
        assert (tmp_path / "one" / f).read_bytes() == (tmp_path / "two" / f).read_bytes()
    assert gzip.decompress((tmp_path / "one" / "trials" / "R01.csv.gz").read_bytes()).startswith(b"subject,set,")


def test_cli_import_then_validate(tmp_path, main, capsys):
    a = write_ros(tmp_path / "a.csv", [ros_trial(61)])
    out = tmp_path / "study"
    assert main(["import-ros", str(a), "--subject", "R01", "--set", "1", "--out", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines == [f"{a} trial 1 (rows 3-63): 61 samples, 1.000 s -> set 1, attempt 1 (placeholder row dropped)",
                     f"{out / 'trials' / 'R01.csv'}: attempts written: 1, trials dropped: 0, files skipped: 0; "
                     f"protocol: sets 1, "
                     f"attempts_per_set 1, attempt_length 1 s, length_tolerance 0.033333 s.",
                     f"{out}: study 'study' is valid: 1 subjects, 1 attempts, 61 rows."]
    assert main(["import-ros", str(a), "--subject", "R01", "--set", "1", "--attempt-start", "1",
                 "--out", str(out)]) == 2
    assert capsys.readouterr().err == (f"ergimit import-ros: error: {out / 'trials' / 'R01.csv'}: set 1 already "
                                       f"holds attempt 1; choose another --attempt-start (the next free one is 2) "
                                       f"or another --set.\n")


# --- the real recordings --------------------------------------------------------------------------------


def clock_segments(path):
    """Durations of the trials of a raw export, read from the file itself: the simulation clock from one
    fall-back to the next (the clock-0 placeholder row of newer files left out)."""
    with open(path) as fh:
        clock = [float(row["field.sys_time"]) for row in csv.DictReader(fh)]
    segments, current = [], [clock[0]]
    for a, b in zip(clock, clock[1:]):
        if b < a:
            segments.append(current)
            current = []
        current.append(b)
    segments.append(current)
    return [max(s) - min([c for c in s if c > 0] or s) for s in segments]


@needs_real
def test_every_real_recording_imports_in_one_command_by_the_protocol(tmp_path, main, capsys):
    out = tmp_path / "real"
    exports = [str(REAL / "timed-10"), str(REAL / "successes")]
    assert main(["import-ros", *exports, "--subject", "R01", "--stop-at-success", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    report = validate_study(out)
    assert report.ok, report.errors
    # the trials counted from the files: clock fall-backs split a file; a trial followed by another in its
    # file is a restart; a last trial shorter than 10 s is an attempt only if it ends in the success set
    files = sorted(REAL.glob("timed-10/*.csv")) + sorted(REAL.glob("successes/*.csv"))
    segments = [(f, i, n, d) for f in files for i, d in enumerate(clock_segments(f), 1)
                for n in [len(clock_segments(f))]]
    restarts = [s for s in segments if s[1] < s[2] and s[3] < 10 - 0.04]
    assert len(segments) == 34 and len(restarts) == 3
    assert printed.count("-> dropped, a fragment: restarted") == 3
    assert printed.count("-> dropped, incomplete") == 1 and "lazy.csv trial 1 (rows 2-592): 591 samples, 9.833 s" in printed
    assert printed.count("(ended at success)") == 2 and report.attempts == 30
    frame = read_study(out).trials("R01")
    config = yaml.safe_load((out / "study.yaml").read_text())
    assert config["protocol"]["length_tolerance"] == pytest.approx(2 / 60, abs=1e-6)   # never widened
    assert config["protocol"]["attempt_length"] == 10.0                                 # never shrunk
    firsts = frame.groupby(["set", "attempt"]).head(1)
    assert (firsts["t"] == 0).all()
    placeholder = (frame["t"] == 0) & (frame["theta"] == 0) & (frame["x"] == 0)
    assert not placeholder.any()
    assert (np.abs(firsts["theta"] - np.pi) < 0.05).all()        # every attempt starts hanging
    assert frame["theta"].min() < -100                           # kept unwrapped (one swing-up spins ~50 turns)
    assert frame["u"].isna().all() and frame["u_rig"].notna().any()
    assert config["plant"]["speed_limit"] >= frame["x_dot"].abs().max()
    assert config["plant"]["track_half_length"] == 5.0 and frame["x"].abs().max() < 5.0
    # the whole shared folder holds the lab folder's bags of the same recordings: refused, nothing written
    assert main(["import-ros", str(REAL), "--subject", "R01", "--out", str(tmp_path / "twice")]) == 2
    assert "a recording is imported once" in capsys.readouterr().err and not (tmp_path / "twice").exists()


@needs_real
def test_u0_is_the_negated_previous_velocity_step_not_a_command():
    """The fact behind leaving u empty: u0[i] = dq1[i-2] - dq1[i-1] in every row of every new-format file."""
    for path in sorted((REAL / "timed-10").glob("*.csv")):
        raw = pd.read_csv(path)
        if "field.u0" not in raw:
            continue
        dq1, u0 = raw["field.dq1"].to_numpy(), raw["field.u0"].to_numpy()
        inside = np.r_[False, False, np.diff(raw["field.sys_time"].to_numpy())[:-1] > 0]  # no clock restart
        inside &= np.r_[False, False, np.diff(raw["field.sys_time"].to_numpy())[1:] > 0]
        assert np.allclose(u0[inside], (np.r_[np.nan, np.nan, dq1[:-2]] - np.r_[np.nan, dq1[:-1]])[inside], atol=1e-5)


def test_committed_example_study_validates():
    report = validate_study(EXAMPLE)
    assert report.ok, report.errors
    assert report.subjects == ["R01"] and report.attempts == 30
    protocol = yaml.safe_load((EXAMPLE / "study.yaml").read_text())["protocol"]
    assert protocol["length_tolerance"] == 0.033333 and protocol["attempt_length"] == 10.0
    assert protocol["stop_at_success"] is True


@needs_real
def test_committed_example_is_what_the_importer_builds(tmp_path):
    out = tmp_path / "example-real-operator"
    import_ros([REAL / "timed-10", REAL / "successes"], out, "R01", gzip=True, stop_at_success=True,
               name="example-real-operator")
    for name in ("participants.csv", "trials/R01.csv.gz"):
        assert (out / name).read_bytes() == (EXAMPLE / name).read_bytes(), name
    # study.yaml is the importer's, with the study's design and selection rule added by hand (its README)
    built, committed = (out / "study.yaml").read_text(), (EXAMPLE / "study.yaml").read_text()
    assert committed.startswith(built.replace("name: example-real-operator", "name: example-real-operator", 1))
    assert set(yaml.safe_load(committed)) - set(yaml.safe_load(built)) == {"design", "selection"}


# --- from a study folder to the trajectories `learn` takes ------------------------------------------------


def test_export_one_attempt_a_set_or_a_subject(tmp_path, main, capsys):
    from ergimit.systems import load_plant
    from ergimit.trajectories import read_trajectory

    study = tmp_path / "study"
    import_ros([write_ros(tmp_path / "a.csv", [ros_trial(61), ros_trial(61, x0=-1.0)])], study, "R01", 1)
    import_ros([write_ros(tmp_path / "b.csv", [ros_trial(61, x0=2.0)])], study, "R01", 2)
    one = tmp_path / "one.csv"
    assert main(["export", str(study), "--subject", "R01", "--set", "1", "--attempt", "2", "--out", str(one)]) == 0
    assert one.read_text().splitlines()[0] == "t,theta,theta_dot,x,x_dot,u"
    traj = read_trajectory(one)
    rows = [r for s, a, r in read_study(study).attempts("R01") if (s, a) == (1, 2)][0]
    assert np.array_equal(traj.t, rows["t"]) and np.array_equal(traj.states[:, 2], rows["x"])
    assert np.isnan(traj.u).all()
    assert main(["export", str(study), "--subject", "R01", "--out", str(tmp_path / "all")]) == 0
    assert sorted(p.name for p in (tmp_path / "all").iterdir()) == ["R01_s1a1.csv", "R01_s1a2.csv", "R01_s2a1.csv"]
    assert (tmp_path / "all" / "R01_s1a2.csv").read_bytes() == one.read_bytes()
    assert main(["export", str(study), "--subject", "R01", "--set", "2", "--out", str(tmp_path / "set2")]) == 0
    assert [p.name for p in (tmp_path / "set2").iterdir()] == ["R01_s2a1.csv"]
    capsys.readouterr()
    for argv, message in (
            (["--attempt", "1"], "--attempt 1: give its --set too (attempts are numbered within a set)."),
            (["--set", "3"], f"{study / 'trials' / 'R01.csv'}: subject 'R01' has no set 3."),
            (["--set", "1", "--attempt", "9"], f"{study / 'trials' / 'R01.csv'}: subject 'R01' has no set 1, attempt 9.")):
        out = tmp_path / "refused.csv"
        assert main(["export", str(study), "--subject", "R01", *argv, "--out", str(out)]) == 2
        assert capsys.readouterr().err == f"ergimit export: error: {message}\n" and not out.exists()
    # --plant of reconstruct (load_plant) takes the study folder or its study.yaml
    assert load_plant(study) == load_plant(study / "study.yaml") == read_study(study).plant


# --- the pipeline on an imported study --------------------------------------------------------------------


def pipeline(work, *args, timeout=900):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "--directory", str(work),
                           *args], cwd=REPO, capture_output=True, text=True, timeout=timeout)


def job_counts(stdout):
    """rule -> count of a dry run's job table."""
    table = stdout.split("Job stats:", 1)[1].split("total", 1)[0]
    return {w[0]: int(w[1]) for w in (ln.split() for ln in table.splitlines()) if len(w) == 2 and w[1].isdigit()}


def test_a_users_study_runs_its_own_analysis_only(tmp_path):
    out = pipeline(tmp_path, "--dry-run", "--config", f"raw_dir={EXAMPLE}", f"results_dir={tmp_path / 'results'}")
    assert out.returncode == 0, out.stderr[-3000:]
    jobs = job_counts(out.stdout)
    assert jobs["validate_study"] == 2 and jobs["select_demos"] == 2 and "simulate_study" not in jobs
    assert not [rule for rule in jobs if rule.startswith("arm_")], jobs
    embedded = pipeline(tmp_path, "--dry-run", "--config", f"results_dir={tmp_path / 'results'}")
    assert embedded.returncode == 0 and "arm_run" in job_counts(embedded.stdout)   # `all` of the embedded study


@needs_real
def test_the_imported_real_recordings_are_analysed_by_the_pipeline(tmp_path, main, capsys):
    """A one-session real study, its rule given on the command line (nested config keys), analysed as what it
    is; the same study without a rule stops before its first job, in one sentence."""
    study = tmp_path / "real"
    assert main(["import-ros", str(REAL / "timed-10"), str(REAL / "successes"), "--subject", "R01",
                 "--stop-at-success", "--out", str(study)]) == 0
    capsys.readouterr()
    results = tmp_path / "results"
    refused = pipeline(tmp_path, "--cores", "2", "--config", f"raw_dir={study}", f"results_dir={results}")
    assert refused.returncode != 0 and not results.exists()
    assert (f"{study}/study.yaml: the study has one session (set 1), but the selection rule (the paper's rule, the "
            f"default) takes positives from set 3; state the study's rule under selection:") in refused.stderr
    common = ["--cores", "2", "--config", f"raw_dir={study}", f"results_dir={results}",
              "selection={rule: extremes, positives: {set: 1, count: 3}, negatives: {set: 1, count: 3}}",
              "reconstruction={duration: 4.0, seeds: [0]}"]
    dry = pipeline(tmp_path, "--dry-run", *common)
    assert dry.returncode == 0, dry.stderr[-3000:]
    assert not [rule for rule in job_counts(dry.stdout) if rule.startswith("arm_")]
    done = pipeline(tmp_path, *common)
    assert done.returncode == 0, done.stderr[-3000:]
    selection = pd.read_csv(results / "selection" / "R01" / "selection.csv", dtype=str, keep_default_na=False)
    assert list(selection["rule"]) == ["best_of_set_1"] * 3 + ["worst_of_set_1"] * 3
    frame = read_study(study).trials("R01")
    for item in selection.loc[selection["role"] == "negative", "item"]:   # no attempt that ended at the goal
        rows = frame[frame["attempt"] == int(item.split("a")[1])]
        assert not (abs(rows["theta"].iloc[-1] % (2 * np.pi)) < 0.4 or abs(rows["theta"].iloc[-1] % (2 * np.pi)) > 2 * np.pi - 0.4)
    for name in ("posonly", "negonly", "posneg"):
        assert (results / "definitions" / "R01" / f"{name}.json").is_file()
        assert (results / "reconstructions" / "R01" / f"{name}_0.csv").is_file()
    metrics = pd.read_csv(results / "metrics.csv", dtype={"subject": str})
    assert {"R01", "expert"} <= set(metrics["subject"])
    summary = (results / "summary.md").read_text()
    assert summary.startswith("# Study summary: real\n\nDesign: one session; demonstrations chosen by the "
                              "config's selection: positives the 3 best attempts of set 1 by success time, negatives "
                              "the 3 worst of set 1. Participants: the study folder's recorded participants. The "
                              "expert is simulated: an optimal controller's demonstrations.")
    assert "## Claims this study cannot test" in summary and "only 1 subjects" not in summary
    page = (results / "report" / "expert.html").read_text()
    assert "This page's subject is the expert" in page and "<b>simulated</b>: an optimal controller" in page
    assert not (results / "arm").exists()
