"""The cart-pole recorder driven by scripted pygame events (SDL dummy drivers), and the replay."""

from __future__ import annotations

import os

os.environ["SDL_VIDEODRIVER"] = "dummy"
os.environ["SDL_AUDIODRIVER"] = "dummy"
os.environ["PYGAME_HIDE_SUPPORT_PROMPT"] = "1"

import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402

pygame = pytest.importorskip("pygame", reason="the recorder needs pygame (pip install -e .[recorder])")
Image = pytest.importorskip("PIL.Image", reason="the recorder's screenshots need pillow (pip install -e .[recorder])")

from ergimit.errors import InputError  # noqa: E402
from ergimit.recorder.cartpole import (DONE, READY, Joystick, Keyboard, Mouse, Recorder, StudySetup,  # noqa: E402
                                       draw_recorder, open_recorder, run_loop, run_window, study_setup)
from ergimit.recorder.render import NEGATIVE, View  # noqa: E402
from ergimit.recorder.replay import load_replay, write_animation  # noqa: E402
from ergimit.study.format import read_study, read_trials, write_study_yaml, write_trials  # noqa: E402
from ergimit.study.validate import validate_study  # noqa: E402
from ergimit.systems import load_plant  # noqa: E402
from ergimit.trajectories import Trajectory, write_trajectory  # noqa: E402

PLANT = load_plant()
PROTOCOL = {"sets": 1, "attempts_per_set": 2, "attempt_length": 2.0,
            "success": {"theta": 0.4, "theta_dot": 0.75}, "length_tolerance": 0.1}
SETUP = StudySetup("scripted", PLANT, PROTOCOL)
ROWS = 121  # 2 s at 60 Hz, t = 0 .. 2


def key(k, down=True):
    return pygame.event.Event(pygame.KEYDOWN if down else pygame.KEYUP, key=k)


SPACE, ESC = key(pygame.K_SPACE), key(pygame.K_ESCAPE)


def script(n_frames, at):
    """n_frames per-frame event lists, with the events of `at` ({frame: [events]}) on their frames."""
    return [list(at.get(i, [])) for i in range(n_frames)]


def pumping(n_frames, period=40):
    """Space, then the right and left arrows alternately held for `period` frames (a person pumping)."""
    at = {0: [SPACE, key(pygame.K_RIGHT)]}
    for i in range(period, n_frames, period):
        right_now = (i // period) % 2 == 0
        at[i] = [key(pygame.K_LEFT if right_now else pygame.K_RIGHT, down=False),
                 key(pygame.K_RIGHT if right_now else pygame.K_LEFT)]
    return script(n_frames, at)


def record(folder, frames, device=None, negative=False, setup=SETUP, subject="S01"):
    rec = Recorder(folder, subject, device or Keyboard(), setup, negative=negative)
    run_loop(rec, frames, realtime=False)
    return rec


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """S01: attempt 1 in a first session; a second session quits mid-attempt; a third, negative, records attempt 2."""
    folder = tmp_path_factory.mktemp("rec") / "study"
    first = record(folder, pumping(ROWS + 30))
    assert first.trials.recorded == [(1, 1)] and first.phase == READY
    size = (folder / "trials" / "S01.csv").stat().st_size
    quit_early = record(folder, script(60, {0: [SPACE, key(pygame.K_RIGHT)], 50: [ESC]}))
    assert quit_early.closed and (folder / "trials" / "S01.csv").stat().st_size == size
    last = record(folder, pumping(ROWS + 5, period=25), negative=True)
    assert last.trials.recorded == [(1, 1), (1, 2)] and last.phase == DONE
    return folder


def test_the_written_folder_validates(study):
    report = validate_study(study)
    assert report.ok, report.errors
    assert report.subjects == ["S01"] and report.attempts == 2 and report.rows == 2 * ROWS
    assert read_study(study).name == "scripted"
    assert (study / "participants.csv").read_text() == "subject\nS01\n"


def test_rows_are_a_rollout_of_the_recorded_commands(study):
    frame = read_trials(study / "trials" / "S01.csv")
    assert set(frame["x"].round(6)) != {0.0}  # the cart did move
    for (_, _), rows in frame.groupby(["set", "attempt"]):
        x = rows[["theta", "theta_dot", "x", "x_dot"]].to_numpy()
        u = rows["u"].to_numpy()
        np.testing.assert_allclose(rows["t"].to_numpy(), np.arange(ROWS) / 60.0, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(x[0], PLANT.hanging)
        replayed = PLANT.rollout(x[0], u[:-1, None], 1 / 60.0)
        np.testing.assert_allclose(replayed, x, rtol=0, atol=1e-9)
        assert np.all(np.abs(u) <= PLANT.accel_limit) and np.all(np.abs(x[:, 3]) <= PLANT.speed_limit)


def test_labels_and_resumed_attempt_numbers(study):
    frame = read_trials(study / "trials" / "S01.csv")
    labels = frame.groupby("attempt")["label"].agg(set).to_dict()
    assert labels == {1: {""}, 2: {"negative"}}
    assert list(dict.fromkeys(frame["attempt"])) == [1, 2] and set(frame["set"]) == {1}
    done = Recorder(study, "S01", Keyboard(), SETUP)  # a fourth session: nothing is left to record
    assert done.phase == DONE and done.slot is None


def test_the_folder_keeps_its_own_protocol(study, tmp_path):
    other = tmp_path / "other.yaml"
    other.write_text((study / "study.yaml").read_text().replace("attempts_per_set: 2", "attempts_per_set: 5"))
    assert study_setup(study).protocol == PROTOCOL
    with pytest.raises(InputError, match="differs from .*study.yaml, which this folder was recorded with"):
        study_setup(study, other)


def test_recording_into_a_folder_from_elsewhere(study, tmp_path):
    """Metadata columns and a trials file without a label column are kept; other file kinds are not appended to."""
    folder = tmp_path / "lab"
    (folder / "trials").mkdir(parents=True)
    (folder / "study.yaml").write_text((study / "study.yaml").read_text())
    (folder / "participants.csv").write_text("subject,age\nP01,31\nS01,\n")
    rows = read_trials(study / "trials" / "S01.csv")
    first = rows[rows["attempt"] == 1].drop(columns="label")
    write_trials(folder / "trials" / "S01.csv", first)
    write_trials(folder / "trials" / "P01.csv.gz", first.assign(subject="P01"))
    with pytest.raises(InputError, match=r"P01.csv.gz: subject 'P01' already has this trials file"):
        Recorder(folder, "P01", Keyboard(), SETUP)
    rec = record(folder, pumping(ROWS), negative=True)
    assert rec.trials.recorded == [(1, 1), (1, 2)]
    record(folder, pumping(ROWS), subject="S02")
    assert (folder / "participants.csv").read_text() == "subject,age\nP01,31\nS01,\nS02,\n"
    frame = read_trials(folder / "trials" / "S01.csv")
    assert frame.groupby("attempt")["label"].agg(set).to_dict() == {1: {""}, 2: {"negative"}}
    assert validate_study(folder).ok


def test_a_truncated_file_is_not_appended_to(study, tmp_path):
    folder = tmp_path / "cut"
    (folder / "trials").mkdir(parents=True)
    for name in ("study.yaml", "participants.csv"):
        (folder / name).write_text((study / name).read_text())
    lines = (study / "trials" / "S01.csv").read_text().splitlines(keepends=True)
    (folder / "trials" / "S01.csv").write_text("".join(lines[: 1 + ROWS + 50]))  # attempt 2 cut after 50 rows
    with pytest.raises(InputError, match=r"set 1, attempt 2 .* lasts 0.816667 s, shorter .*; fix this before"):
        Recorder(folder, "S01", Keyboard(), SETUP)


@pytest.mark.parametrize("direction", [pygame.K_RIGHT, pygame.K_LEFT])
def test_holding_towards_an_end_brakes_before_it(tmp_path, direction):
    setup = StudySetup("track", PLANT, {**PROTOCOL, "attempts_per_set": 1, "attempt_length": 5.0})
    rec = record(tmp_path / "s", script(302, {0: [SPACE, key(direction)]}), setup=setup)
    x = read_trials(rec.trials.path)["x"].to_numpy()
    X = PLANT.track_half_length
    assert np.abs(x).max() <= X
    assert np.abs(x[-1]) > X - 0.01   # it went all the way, and stopped at the end
    assert validate_study(tmp_path / "s").ok


def test_random_key_mashing_never_leaves_the_track(tmp_path):
    rng = np.random.default_rng(7)
    setup = StudySetup("mash", PLANT, {**PROTOCOL, "attempts_per_set": 1, "attempt_length": 60.0})
    keys = (pygame.K_LEFT, pygame.K_RIGHT)
    at = {0: [SPACE]}
    for i in rng.integers(1, 3600, 400):
        at[int(i)] = [key(keys[rng.integers(2)], down=bool(rng.integers(2)))]
    rec = record(tmp_path / "s", script(3602, at), setup=setup)
    frame = read_trials(rec.trials.path)
    assert np.abs(frame["x"]).max() <= PLANT.track_half_length
    assert np.abs(frame["x"]).max() > 3.0  # the script did drive it around
    assert validate_study(tmp_path / "s").ok


def test_mouse_spring_damper_pulls_the_cart_to_the_pointer(tmp_path):
    view = View((0, 0, 960, 540), PLANT)
    target = 3.0
    px = view.point(target, 0.0)[0]
    assert view.world_x(px) == pytest.approx(target)
    rec = record(tmp_path / "s", script(ROWS, {0: [SPACE, pygame.event.Event(pygame.MOUSEMOTION, pos=(px, 300))]}),
                 device=Mouse(view.world_x))
    rows = read_trials(rec.trials.path)
    x, u = rows["x"].to_numpy(), rows["u"].to_numpy()
    assert u[0] == PLANT.accel_limit  # k (3 - 0) = 300 clipped to the limit
    gap = np.abs(target - x)
    assert gap[30] < 0.5 * target and gap[-1] < 0.01  # there in well under the attempt's 2 s ...
    assert x.max() < target + 0.03                    # ... critically damped: saturation overshoots ~1 cm


def test_joystick_is_graded():
    stick = Joystick(deadzone=0.05)
    stick.handle(pygame.event.Event(pygame.JOYAXISMOTION, joy=0, instance_id=0, axis=0, value=0.5))
    assert stick.command(PLANT.hanging, PLANT) == pytest.approx(20.0 * 0.45 / 0.95)
    stick.handle(pygame.event.Event(pygame.JOYAXISMOTION, joy=0, instance_id=0, axis=0, value=0.03))
    assert stick.command(PLANT.hanging, PLANT) == 0.0


def test_realtime_loop_catches_up_with_fixed_steps(tmp_path):
    """A frame that takes 60 ms is followed by extra physics steps; physics stays within a step of wall time."""
    rec = Recorder(tmp_path / "s", "S01", Keyboard(), StudySetup("rt", PLANT, {**PROTOCOL, "attempts_per_set": 1}))
    frames = []

    def draw(r):
        frames.append(r.k)
        if len(frames) == 11:
            time.sleep(0.06)

    stats = run_loop(rec, script(40, {0: [SPACE]}), draw=draw, realtime=True)
    assert stats.steps[11] >= 3  # 60 ms = 3.6 steps late: 3 or 4 steps at once
    assert np.all((stats.lag >= 0) & (stats.lag < rec.dt))  # every frame in step with wall time ...
    assert stats.physics_time == pytest.approx(stats.starts[-1], abs=rec.dt)  # ... to the end
    assert rec.k == stats.steps.sum()  # every step was a step of the attempt (the first came with space)


def test_the_window_records_in_real_time(tmp_path):
    """The real path: pygame's own event queue and display (dummy driver), space now, esc after 0.6 s."""
    write_study_yaml(tmp_path / "s", "window", PLANT.to_dict(), {**PROTOCOL, "attempts_per_set": 1,
                                                                 "attempt_length": 0.25})
    rec = open_recorder(tmp_path / "s", "S01")  # the folder's own study.yaml: 16 rows an attempt
    pygame.display.init()
    pygame.event.post(SPACE)
    pygame.time.set_timer(ESC, 600, loops=1)
    stats = run_window(rec)
    assert rec.trials.recorded == [(1, 1)] and rec.closed
    assert 0.55 < stats.wall_time < 1.5 and abs(stats.physics_time - stats.starts[-1]) < rec.dt
    assert validate_study(tmp_path / "s").ok


def test_recorder_frames_show_the_mode(tmp_path):
    surface = pygame.Surface((960, 540))
    view = View(surface.get_rect(), PLANT)
    for negative in (False, True):
        rec = Recorder(tmp_path / f"s{negative}", "S01", Keyboard(), SETUP, negative=negative)
        rec.start()
        draw_recorder(surface, view, rec)
        pixels = pygame.surfarray.array3d(surface).reshape(-1, 3)
        assert np.any(np.all(pixels == NEGATIVE, axis=1)) == negative


def test_replay_gif_has_a_frame_per_tick_of_its_clock(study, tmp_path):
    run = tmp_path / "run.csv"
    t = np.arange(181) / 60.0  # a 3 s reconstruction, longer than the 2 s attempt
    states = np.column_stack([np.pi * np.cos(t), -np.pi * np.sin(t), 0.5 * np.sin(t), 0.5 * np.cos(t)])
    write_trajectory(run, Trajectory(t=t, states=states, u=np.zeros((181, 1))))
    replay = load_replay(study, "S01", 1, 2, reconstruction=run)
    assert replay.panels[0].banner == "negative demonstration"
    out, again = tmp_path / "replay.gif", tmp_path / "again.gif"
    assert write_animation(replay, out, fps=10, width=320) == 31
    with Image.open(out) as gif:
        assert gif.n_frames == 31 and gif.size == (320, 360) and gif.info["duration"] == 100
    write_animation(load_replay(study, "S01", 1, 2, reconstruction=run), again, fps=10, width=320)
    assert again.read_bytes() == out.read_bytes()
    assert write_animation(replay, out, fps=15, width=320) == 46
    with Image.open(out) as gif:  # GIF delays are centiseconds: at 15 fps they alternate, keeping the clock
        delays = []
        for i in range(gif.n_frames):
            gif.seek(i)
            delays.append(gif.info["duration"])
    assert len(delays) == 46 and set(delays) == {60, 70} and sum(delays[:15]) == 1000


def test_mp4_frames_are_piped_to_ffmpeg(study, tmp_path, monkeypatch):
    """With a stand-in ffmpeg that stores its input: every frame arrives as raw RGB of the right size."""
    fake = tmp_path / "bin" / "ffmpeg"
    fake.parent.mkdir()
    fake.write_text('#!/bin/sh\nfor last; do :; done\ncat > "$last"\n')
    fake.chmod(0o755)
    monkeypatch.setenv("PATH", f"{fake.parent}{os.pathsep}{os.environ['PATH']}")
    out = tmp_path / "replay.mp4"
    n = write_animation(load_replay(study, "S01", 1, 1), out, fps=30, width=320)
    assert n == 61 and out.stat().st_size == n * 320 * 180 * 3


def ergimit(*args):
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}
    return subprocess.run([sys.executable, "-m", "ergimit", *map(str, args)], capture_output=True, text=True, env=env)


def test_replay_command(study, tmp_path):
    out = tmp_path / "a.gif"
    r = ergimit("replay", study, "--subject", "S01", "--set", 1, "--attempt", 1, "--out", out, "--fps", 5)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == f"wrote {out}: 11 frames, 2.00 s at 5 fps"
    r = ergimit("replay", study, "--subject", "S01", "--set", 2, "--attempt", 1, "--out", out)
    assert r.returncode == 2
    assert r.stderr.strip() == (f"ergimit replay: error: {study / 'trials' / 'S01.csv'}: no attempt 1 in set 2; "
                                f"the file holds set/attempt 1/1, 1/2.")


def test_record_without_a_joystick_says_so(tmp_path):
    r = ergimit("record", "cartpole", "--subject", "S01", "--out", tmp_path / "s", "--input", "joystick")
    assert r.returncode == 2
    assert r.stderr.strip().endswith("--input joystick: no joystick found; plug one in or use --input keyboard "
                                     "or mouse.")
    assert not (tmp_path / "s").exists()
