"""Calibration: the committed real-operator summary, the targets drawn from it, the measures, the report."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.stats import beta

from ergimit.cli import main
from ergimit.errors import InputError
from ergimit.study.calibration import (MEASURES, TARGETS, attempt_measures, calibration_report, check_targets,
                                       population_stats, read_summary, real_reference, reference_trials,
                                       skilled_subjects, summary_path, summarize_recordings, write_summary)
from ergimit.study.expert import write_expert_study
from ergimit.study.format import DEFAULT_PROTOCOL
from ergimit.study.simulate import write_simulated_study
from ergimit.trajectories import Trajectory

RAW = Path("/work/shared/data/real-cartpole")
BY_KEY = {t.key: t for t in TARGETS}


def test_the_committed_summary_is_what_the_raw_recordings_give(tmp_path):
    if not RAW.is_dir():
        pytest.skip("the raw recordings are not on this machine")
    write_summary(summarize_recordings(RAW), tmp_path / "summary.csv")
    assert (tmp_path / "summary.csv").read_bytes() == summary_path().read_bytes()


def test_the_real_operator_targets_are_the_summary_s_numbers():
    ref = reference_trials(read_summary())
    assert len(ref) == 29 and (ref["duration"] >= 9.5).all()
    for measure in ("first_success", "success_time", "x_range", "peak_theta_dot"):
        q1, q3 = np.percentile(ref[measure].dropna(), [25, 75])
        target = BY_KEY[f"skilled_{measure}_median"]
        assert (target.lo, target.hi) == (round(q1, 3), round(q3, 3))
    k, n = int((ref["success_time"] > 0).sum()), len(ref)
    assert BY_KEY["skilled_reach_rate"].lo == round(beta.ppf(0.025, k, n - k + 1), 3)


def trajectory(theta, theta_dot, x, rate=60.0):
    t = np.arange(len(theta)) / rate
    return Trajectory(t, np.column_stack([theta, theta_dot, x, np.zeros_like(x)]), np.zeros((len(t), 1)))


def test_attempt_measures_on_a_known_trajectory():
    n = 900                                   # 15 s at 60 Hz
    theta = np.full(n, np.pi)
    theta[150:420] = 0.1 + 2 * np.pi          # inside from 2.5 s to 7 s (unwrapped angle)
    theta_dot = np.zeros(n)
    theta_dot[300] = 9.0                      # a one-sample spike leaves the set for one sample
    x = np.linspace(-1.0, 2.0, n)
    m = attempt_measures(trajectory(theta, theta_dot, x))
    assert m["first_success"] == pytest.approx(2.5)
    assert m["success_time"] == pytest.approx(4.5 - 1 / 60)
    assert m["x_range"] == pytest.approx(3.0 * 599 / 899)      # first 10 s only
    assert m["peak_theta_dot"] == 0.0 and m["max_abs_theta_dot"] == 9.0
    whole = attempt_measures(trajectory(theta, theta_dot, x), window=None)
    assert whole["x_range"] == pytest.approx(3.0) and whole["max_abs_x"] == pytest.approx(2.0)
    never = attempt_measures(trajectory(np.full(n, np.pi), np.zeros(n), x))
    assert np.isnan(never["first_success"]) and never["success_time"] == 0.0


def test_population_stats_count_as_the_selection_does():
    rows = []
    for subject, times in (("A", ([0, 0, 0, 1], [2, 0, 3, 5])), ("B", ([0, 4, 0, 0], [1, 1, 0, 9]))):
        for set_, per_set in enumerate(times, start=1):
            for attempt, st in enumerate(per_set, start=1):
                rows.append({"subject": subject, "set": set_, "attempt": attempt, "success_time": float(st),
                             **{f"w10_{m}": float(st) for m in MEASURES}})
    stats = population_stats(pd.DataFrame(rows), pd.Series({"A": 0.9, "B": 0.4}), sets=2)
    assert stats["success_rate_by_set"] == [0.25, 0.75]
    assert stats["min_set1_failures"] == 3 and stats["min_last_set_successes"] == 3
    assert stats["best3_success_time_median"] == pytest.approx(np.median([10 / 3, 11 / 3]))
    assert stats["skilled_subjects"] == ["A"] and stats["skilled_attempts"] == 4
    assert stats["skilled_reach_rate"] == 0.75
    assert skilled_subjects(pd.Series({"S02": 0.5, "S01": 0.5, "S03": 0.1, "S04": 0.9})) == ["S04"]
    results = {r["key"]: r["met"] for r in check_targets({**stats, **{t.key: t.lo or 0.0 for t in TARGETS}})}
    assert all(results.values())              # a value on the bound meets it


@pytest.fixture(scope="module")
def small_study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cal") / "study"
    protocol = {**DEFAULT_PROTOCOL, "sets": 3, "attempts_per_set": 3, "attempt_length": 12.0}
    write_simulated_study(folder, seed=5, n_subjects=4, protocol=protocol, suffix=".csv")
    return folder


def test_the_report_is_complete_and_reproducible(small_study, tmp_path):
    report = calibration_report(small_study, tmp_path / "a")
    calibration_report(small_study, tmp_path / "b")
    names = ["calibration.md", "calibration.json", "calibration_attempts.csv", "calibration_population.png",
             "calibration_learning.png", "calibration_skilled.png"]
    for name in names:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    saved = json.loads((tmp_path / "a" / "calibration.json").read_text())
    assert [r["key"] for r in saved["targets"]] == [t.key for t in TARGETS]
    assert saved["stats"]["real_trials"] == 29
    assert saved["stats"]["skilled_subjects"] == report["stats"]["skilled_subjects"]
    attempts = pd.read_csv(tmp_path / "a" / "calibration_attempts.csv")
    assert len(attempts) == 4 * 3 * 3
    rate = (attempts.groupby("set")["success_time"].apply(lambda v: (v > 0).mean())).tolist()
    assert saved["stats"]["success_rate_by_set"] == pytest.approx(rate)
    md = (tmp_path / "a" / "calibration.md").read_text()
    assert md.count("\n| ") >= len(TARGETS) + len(MEASURES) and "calibration_skilled.png" in md


def test_the_real_reference_can_come_from_a_summary_or_a_study(small_study, tmp_path):
    trials, name = real_reference(summary_path())
    assert len(trials) == 29 and "summary" in name
    trials, name = real_reference(small_study)       # a study folder: its attempts of >= 9.5 s
    assert len(trials) == 4 * 3 * 3 and "study folder" in name
    assert set(MEASURES) <= set(trials.columns) and trials.columns.is_unique
    with pytest.raises(InputError, match="no such file or folder"):
        real_reference(tmp_path / "missing")


def test_calibrate_needs_a_simulated_study(tmp_path, capsys):
    write_expert_study(tmp_path / "expert", seed=1)
    assert main(["calibrate", str(tmp_path / "expert"), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "participants.csv: missing column 'delay'" in err and "Traceback" not in err
