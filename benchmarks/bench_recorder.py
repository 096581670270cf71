"""Benchmark: does the recorder's real-time loop hold 60 Hz, with physics in step with wall time?

Runs one attempt of the study plant in real time (SDL's dummy video driver, every frame drawn) with
a scripted hand on the joystick: energy pumping to swing the pole up, then a balance feedback law,
as axis events each frame. Prints the frame-time distribution (median, p95, p99, max), the work per
frame, the frames that needed catch-up steps, and physics time minus wall time at the end.
--screenshot PNG saves the window once the pole has been inside the success set for a second;
--keep DIR keeps the recorded study folder (`python -m ergimit replay DIR --subject hand ...`).
Usage: python benchmarks/bench_recorder.py [--seconds 10] [--screenshot PNG] [--keep DIR]
"""

import argparse
import os
import platform
import tempfile
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import numpy as np  # noqa: E402
import pygame  # noqa: E402

from ergimit.recorder.cartpole import (JOYSTICK_DEADZONE, RUNNING, Joystick, Recorder, StudySetup,  # noqa: E402
                                       draw_recorder, open_window, run_loop)
from ergimit.recorder.render import View  # noqa: E402
from ergimit.study.format import DEFAULT_PROTOCOL  # noqa: E402
from ergimit.systems import load_plant  # noqa: E402
from ergimit.trajectories import wrap_angle  # noqa: E402

BALANCE = (10.0, 4.5, 0.5, 1.2)   # kp, kd (x l), kx, kv: a practised operator's gains (study/simulate.py)
PUMP, PUMP_GAIN, CENTER_X, CENTER_V = 15.0, 3.0, 1.5, 1.5


def hand(plant, state) -> float:
    """Wanted cart acceleration: pump energy towards the upright's, catch and balance near it."""
    th, thd, x, v = float(wrap_angle(state[0])), state[1], state[2], state[3]
    w0sq = plant.gravity / plant.length
    if abs(th) < 0.5 and abs(thd) < 2.0:
        kp, kd, kx, kv = BALANCE
        return plant.length * (kp * th + kd * thd) + kx * x + kv * v
    energy = (0.5 * thd * thd + w0sq * (np.cos(th) - 1.0)) / (2.0 * w0sq)  # -1 hanging at rest, 0 upright
    drive = np.clip(PUMP_GAIN * (0.05 - energy), -1.0, 1.0)
    swing = np.tanh(thd * np.cos(th) / 0.5) if abs(thd) > 0.05 else -1.0  # at rest: an opening push
    return -PUMP * drive * swing - CENTER_X * x - CENTER_V * v


def stick(u: float, accel_limit: float) -> float:
    """Stick deflection that the joystick reads as u (its dead zone added back)."""
    a = float(np.clip(u / accel_limit, -1.0, 1.0))
    return float(np.sign(a) * (JOYSTICK_DEADZONE + abs(a) * (1.0 - JOYSTICK_DEADZONE))) if a else 0.0


def hand_frames(rec: Recorder):
    """Space, then one axis event a frame until the attempt ends."""
    yield [pygame.event.Event(pygame.KEYDOWN, key=pygame.K_SPACE)]
    while rec.phase == RUNNING:
        value = stick(hand(rec.plant, rec.state), rec.plant.accel_limit)
        yield [pygame.event.Event(pygame.JOYAXISMOTION, joy=0, instance_id=0, axis=0, value=value)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0, help="attempt length, run in real time")
    ap.add_argument("--screenshot", type=Path)
    ap.add_argument("--keep", type=Path, help="study folder to record into (default: a temporary one)")
    args = ap.parse_args()
    plant = load_plant()
    protocol = {**DEFAULT_PROTOCOL, "sets": 1, "attempts_per_set": 1, "attempt_length": args.seconds}
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.keep or Path(tmp) / "bench"
        screen = open_window("bench")
        view = View(screen.get_rect(), plant)
        rec = Recorder(folder, "hand", Joystick(), StudySetup("recorder-benchmark", plant, protocol))
        shot = {}  # the frame to save, copied in the loop and written after it (saving a PNG takes long)

        def draw(r):
            draw_recorder(screen, view, r)
            pygame.display.flip()
            if args.screenshot and not shot and r.phase == RUNNING and r.inside_steps * r.dt >= 1.0:
                shot.update(image=screen.copy(), t=r.k * r.dt)

        stats = run_loop(rec, hand_frames(rec), draw)
        pygame.display.quit()
        if shot:
            pygame.image.save(shot["image"], str(args.screenshot))
            print(f"screenshot at t = {shot['t']:.2f} s: {args.screenshot}")
    ft = stats.frame_times * 1e3
    work = stats.work * 1e3
    late = np.flatnonzero(stats.steps > 1)
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"SDL video driver {os.environ['SDL_VIDEODRIVER']}")
    print(f"{len(stats.starts)} frames over {stats.wall_time:.3f} s of wall time, {stats.steps.sum()} physics steps")
    print(f"frame time ms: median {np.median(ft):.3f}  p95 {np.percentile(ft, 95):.3f}  "
          f"p99 {np.percentile(ft, 99):.3f}  max {ft.max():.3f}  (target {1e3 / plant.sample_rate:.3f})")
    print(f"work per frame ms (events, physics, drawing): median {np.median(work):.3f}  "
          f"p99 {np.percentile(work, 99):.3f}  max {work.max():.3f}")
    print(f"frames with catch-up steps: {late.size} (most steps in one frame: {stats.steps.max()})")
    lag = stats.lag * 1e3
    print(f"frame start - due time of its last physics step, ms: median {np.median(lag):.3f}  "
          f"max {lag.max():.3f}  (in step while < {1e3 / plant.sample_rate:.3f})")
    print(f"physics time {stats.physics_time:.4f} s at the last frame's start {stats.starts[-1]:.4f} s "
          f"(wall time); loop end {stats.wall_time:.4f} s")
    print(f"attempt: {rec.last[2]:.2f} s inside the success set" if rec.last else "attempt not finished")


if __name__ == "__main__":
    main()
