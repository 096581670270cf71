"""The simulated study: determinism, structure, honest rollouts, limits and track, learning, experts."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ergimit.cli import main
from ergimit.errors import InputError
from ergimit.evaluation import success_time
from ergimit.study.expert import EXPERT_PROTOCOL, SUBJECT, expert_attempts, write_expert_study
from ergimit.study.format import DEFAULT_PROTOCOL, read_study, read_trials
from ergimit.study.operator import plant_limits, run_operator, safe_command
from ergimit.study.simulate import (Participant, attempt_times, draw_population, simulate_participant,
                                    write_simulated_study)
from ergimit.study.validate import validate_study
from ergimit.systems import load_plant
from ergimit.trajectories import Trajectory

PLANT = load_plant()
SMALL = {**DEFAULT_PROTOCOL, "sets": 2, "attempts_per_set": 2, "attempt_length": 5.0}


def files_of(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def small_study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sim") / "study"
    write_simulated_study(folder, seed=7, n_subjects=3, protocol=SMALL)
    return folder


def test_same_seed_gives_the_same_bytes_whatever_the_worker_count(small_study, tmp_path):
    write_simulated_study(tmp_path / "again", seed=7, n_subjects=3, protocol=SMALL, workers=2)
    assert files_of(tmp_path / "again") == files_of(small_study)
    write_simulated_study(tmp_path / "other", seed=8, n_subjects=3, protocol=SMALL)
    assert files_of(tmp_path / "other")["trials/S01.csv.gz"] != files_of(small_study)["trials/S01.csv.gz"]


def test_a_participant_does_not_depend_on_the_population_size():
    assert draw_population(5, seed=3)[:3] == draw_population(3, seed=3)
    p = draw_population(5, seed=3)[2]
    a = list(simulate_participant(p, 2, PLANT, SMALL, seed=3))
    b = list(simulate_participant(p, 2, PLANT, SMALL, seed=3))
    assert all(np.array_equal(x[2], y[2]) and np.array_equal(x[3], y[3]) for x, y in zip(a, b))


def test_the_study_folder_is_valid_and_complete(small_study):
    report = validate_study(small_study)
    assert report.ok, report.errors
    assert report.warnings == []
    study = read_study(small_study)
    assert study.subjects == ["S01", "S02", "S03"]
    assert study.protocol["sets"] == 2 and study.protocol["attempts_per_set"] == 2
    for trait in ("delay", "refractory", "noise_cv", "skill_start", "skill_end", "learning_attempts"):
        assert trait in study.participants.columns
    delays = study.participants["delay"].astype(float)
    assert ((delays >= 0.2) & (delays <= 0.3)).all()
    rows = study.trials("S02")
    assert len(rows) == 2 * 2 * 300
    assert sorted(set(zip(rows["set"], rows["attempt"]))) == [(1, 1), (1, 2), (2, 1), (2, 2)]
    np.testing.assert_allclose(rows["t"].to_numpy()[:300], np.arange(300) / 60.0, atol=1e-6)


def test_each_row_follows_from_the_previous_by_one_rk4_step(small_study):
    rows = read_trials(small_study / "trials" / "S03.csv.gz")
    states = rows[["theta", "theta_dot", "x", "x_dot"]].to_numpy()
    u = rows["u"].to_numpy()
    same = (np.diff(rows["set"].to_numpy()) == 0) & (np.diff(rows["attempt"].to_numpy()) == 0)
    nxt = np.empty(4)
    worst = 0.0
    for i in np.flatnonzero(same):
        PLANT.kernels().rk4_step(states[i], u[i:i + 1], PLANT.params, 1.0 / 60.0, nxt)
        worst = max(worst, float(np.max(np.abs(nxt - states[i + 1]))))
    assert worst <= 5.1e-7          # the recorded precision, nothing more
    start = rows.groupby(["set", "attempt"]).head(1)
    np.testing.assert_allclose(start[["theta", "theta_dot", "x", "x_dot"]].to_numpy(),
                               np.tile([np.pi, 0, 0, 0], (4, 1)), atol=1e-6)


def test_commands_respect_the_limits_and_the_cart_stays_on_the_track(small_study):
    rows = read_trials(small_study / "trials" / "S01.csv.gz")
    assert np.abs(rows["u"]).max() <= PLANT.accel_limit
    assert np.abs(rows["x_dot"]).max() <= PLANT.speed_limit + 1e-9
    assert np.abs(rows["x"]).max() <= PLANT.track_half_length
    # a reckless operator: full-power pumping, no centring, large noise, braking only at the last moment
    skilled = draw_population(1, seed=1)[0].operator(60, PLANT)
    reckless = dataclasses.replace(skilled, pump_accel=20.0, center_x=0.0, center_v=0.0, noise_cv=0.5,
                                   noise_floor=5.0, edge_margin=0.1, brake_accel=20.0, catch_theta=0.0)
    rng = np.random.default_rng(0)
    for _ in range(5):
        states, u, _ = run_operator(PLANT, reckless, 1800, rng)
        assert np.abs(u).max() <= PLANT.accel_limit
        assert np.abs(states[:, 3]).max() <= PLANT.speed_limit + 1e-9
        assert np.abs(states[:, 2]).max() <= PLANT.track_half_length - 0.1 + 1e-3


def test_the_edge_brake_stops_a_cart_pushed_at_the_edge():
    limits = plant_limits(PLANT)
    dt = limits[3]
    x, v, peak = 2.0, 7.0, 0.0    # at full speed, 2 m before the operator's edge (4 m); it can still stop
    for _ in range(300):          # the operator keeps asking for full acceleration towards the edge
        u = safe_command(20.0, x, v, limits, 1.0, 15.0)
        x, v = x + v * dt + 0.5 * u * dt * dt, v + u * dt
        peak = max(peak, x)
    assert peak <= 4.0 + 1e-9
    assert abs(v) < 0.01            # held at the edge (a tiny back-and-forth that dies out)


def test_skill_follows_the_learning_curve():
    p = Participant("S01", 0.25, 0.2, 0.15, skill_start=0.1, skill_end=0.8, learning_attempts=30.0,
                    kp_error=0.3, kd_error=-0.3)
    assert p.skill(0) == pytest.approx(0.1)
    assert p.skill(30) == pytest.approx(0.8 - 0.7 * np.exp(-1.0))
    assert np.all(np.diff([p.skill(n) for n in range(90)]) > 0)
    novice, skilled = p.operator(0, PLANT), p.operator(10_000, PLANT)
    assert novice.aim_mean > skilled.aim_mean and novice.catch_theta < skilled.catch_theta
    assert novice.anticipation < skilled.anticipation


def test_the_population_gets_better_from_set_1_to_set_3():
    t = attempt_times(DEFAULT_PROTOCOL, PLANT)
    ok = {1: [], 3: []}
    for i, p in enumerate(draw_population(24, seed=1)):
        for set_, _, states, u in simulate_participant(p, i, PLANT, DEFAULT_PROTOCOL, seed=1):
            if set_ in ok:
                ok[set_].append(success_time(Trajectory(t, states, u[:, None])) > 0)
    rate1, rate3 = np.mean(ok[1]), np.mean(ok[3])
    assert rate1 < 0.5 < rate3 < 0.95
    assert rate3 - rate1 > 0.2


@pytest.fixture(scope="module")
def expert_study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("expert") / "expert"
    write_expert_study(folder, seed=1)
    return folder


def test_expert_positives_balance_and_negatives_do_not(expert_study):
    study = read_study(expert_study)
    assert validate_study(expert_study).ok
    assert study.subjects == [SUBJECT] and study.protocol == EXPERT_PROTOCOL
    for set_, attempt, rows in study.attempts(SUBJECT):
        traj = Trajectory(rows["t"].to_numpy(), rows[["theta", "theta_dot", "x", "x_dot"]].to_numpy(),
                          rows[["u"]].to_numpy())
        assert set(rows["label"]) == {"positive" if attempt <= 3 else "negative"}
        if attempt <= 3:
            assert success_time(traj) > 20.0
        else:
            assert success_time(traj) == 0.0
        assert np.abs(rows["x"]).max() <= PLANT.track_half_length
        assert np.abs(rows["u"]).max() <= PLANT.accel_limit


def test_expert_demonstrations_differ_by_seed():
    a = [s for _, _, s, _ in expert_attempts(PLANT, seed=1)]
    b = [s for _, _, s, _ in expert_attempts(PLANT, seed=2)]
    assert not np.array_equal(a[0][0], b[0][0])      # another initial condition
    assert not np.array_equal(a[0][0], a[1][0])      # three different positives


def test_a_folder_that_is_not_a_study_is_never_replaced(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="not a study folder"):
        write_simulated_study(tmp_path, seed=1, n_subjects=1, protocol=SMALL)
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_cli_rejects_bad_arguments_in_one_sentence(tmp_path, capsys):
    assert main(["simulate-study", "--out", str(tmp_path / "s"), "--seed", "1", "--subjects", "0"]) == 2
    err = capsys.readouterr().err
    assert "--subjects 0: must be at least 1." in err and "Traceback" not in err
    assert not (tmp_path / "s").exists()


def test_cli_writes_a_study_and_an_expert_study(tmp_path):
    assert main(["simulate-study", "--out", str(tmp_path / "s"), "--seed", "2", "--subjects", "2", "--sets", "1",
                 "--attempts", "2", "--duration", "3", "--format", "csv", "--jobs", "1"]) == 0
    assert validate_study(tmp_path / "s").ok
    assert (tmp_path / "s" / "trials" / "S02.csv").is_file()
    assert main(["simulate-expert", "--out", str(tmp_path / "e"), "--seed", "2"]) == 0
    assert validate_study(tmp_path / "e").ok
