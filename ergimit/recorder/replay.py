"""Replay a recorded attempt (and a reconstruction beside it) in the recorder's rendering: window, GIF or MP4.

Each trajectory gets its own panel, stacked top to bottom on one time axis; a panel shows the
sample at or before the frame's time (the value held until the next row, as recorded) and holds
its last state once its trajectory ends. Files are rendered off-screen (no window or video driver
needed): GIF through Pillow, MP4 through an ffmpeg executable on PATH.
"""

from __future__ import annotations

import shutil
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pygame

from ..errors import InputError
from ..evaluation import inside_success
from ..study.format import attempt_trajectory, read_study
from ..systems import CartPole
from ..trajectories import Trajectory, read_trajectory
from .display import require_display
from .render import RECONSTRUCTION, RECORDED, Hud, Palette, View, draw_panel

WINDOW = (960, 810)  # px, the largest replay window (two 16:9 panels get 720 x 405 each)
GIF_MAX_FPS = 50     # GIF delays are whole centiseconds, and viewers slow down anything under 2 cs


@dataclass
class Panel:
    """One trajectory to show, with its title, colours and an optional banner (e.g. its label)."""

    title: str
    traj: Trajectory
    palette: Palette = RECORDED
    banner: str = ""

    def index(self, times) -> np.ndarray:
        """Row shown at each time: the last row with t <= time (the first row before it starts)."""
        t = self.traj.t - self.traj.t[0]
        return np.clip(np.searchsorted(t, np.asarray(times) + 1e-9, side="right") - 1, 0, len(t) - 1)

    def inside_time(self, success) -> np.ndarray:
        """Seconds inside the success set before each row (row i counts from t[i] to t[i+1])."""
        inside = inside_success(self.traj.column("theta"), self.traj.column("theta_dot"), *success)
        return np.r_[0.0, np.cumsum(np.diff(self.traj.t) * inside[:-1])]


@dataclass
class Replay:
    """The plant and success set of a study, and the panels to animate on one clock."""

    plant: CartPole
    success: tuple[float, float]
    panels: list[Panel]

    def __post_init__(self):
        self._inside_time = [p.inside_time(self.success) for p in self.panels]

    @property
    def duration(self) -> float:
        return max(p.traj.duration for p in self.panels)

    def frame_times(self, fps: float) -> np.ndarray:
        """Frame times 0, 1/fps, ... up to the longest trajectory's end."""
        return np.arange(int(np.floor(self.duration * fps + 1e-9)) + 1) / fps

    def views(self, size) -> list[View]:
        w, h = size
        n = len(self.panels)
        return [View((0, round(i * h / n), w, round((i + 1) * h / n) - round(i * h / n)), self.plant,
                     hint=(i == n - 1)) for i in range(n)]

    def draw(self, surface: pygame.Surface, views: list[View], t: float, hint: str = "") -> None:
        """Paint every panel at time t (s from the start)."""
        for i, (panel, view) in enumerate(zip(self.panels, views)):
            k = int(panel.index(t))
            inside = bool(inside_success(panel.traj.states[k, 0], panel.traj.states[k, 1], *self.success))
            hud = Hud(title=panel.title, detail=f"t = {t:.2f} s of {panel.traj.duration:.1f} s", inside=inside,
                      inside_time=float(self._inside_time[i][k]), banner=panel.banner,
                      hint=hint if i == len(self.panels) - 1 else "",
                      progress=min(t / panel.traj.duration, 1.0) if panel.traj.duration > 0 else 1.0)
            draw_panel(surface, view, panel.traj.states[k], hud, self.success, palette=panel.palette)


def load_replay(folder, subject: str, set_: int, attempt: int, reconstruction=None) -> Replay:
    """The attempt (set_, attempt) of `subject` in a study folder, and a reconstruction file below it."""
    study = read_study(folder)
    plant = study.config.get("plant")
    system = plant.get("system", "cartpole") if isinstance(plant, dict) else "cartpole"
    if system != "cartpole":
        raise InputError(f"{Path(folder) / 'study.yaml'}: replay draws the cart-pole's attempts; this study's plant is "
                         f"the system {system!r}.")
    frame = study.trials(subject)
    rows = frame[(frame["set"] == set_) & (frame["attempt"] == attempt)].reset_index(drop=True)
    if rows.empty:
        have = ", ".join(f"{s}/{a}" for s, a in dict.fromkeys(zip(frame["set"], frame["attempt"])))
        raise InputError(f"{study.trial_files[subject]}: no attempt {attempt} in set {set_}; "
                         f"the file holds set/attempt {have}.")
    label = str(rows["label"].iloc[0]) if "label" in rows.columns else ""
    success = (float(study.protocol["success"]["theta"]), float(study.protocol["success"]["theta_dot"]))
    panels = [Panel(f"{subject}   set {set_}   attempt {attempt}", attempt_trajectory(rows),
                    banner=f"{label} demonstration" if label else "")]
    if reconstruction is not None:
        panels.append(Panel(f"reconstruction: {Path(reconstruction).name}", read_trajectory(reconstruction),
                            RECONSTRUCTION))
    return Replay(study.plant, success, panels)


def write_animation(replay: Replay, path, fps: float, width: int, progress=None) -> int:
    """Write the replay as a GIF or MP4 about `width` pixels wide (16:9 a panel); the number of frames written.

    `progress(done, total)` is called after each frame is drawn (a long GIF takes a minute)."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"--out {path}: is a folder; name a .gif or .mp4 file to write.")
    kind = path.suffix.lower()
    if kind not in (".gif", ".mp4"):
        raise InputError(f"--out {path}: unknown animation kind {path.suffix!r}; use .gif or .mp4.")
    if not 0 < fps <= (GIF_MAX_FPS if kind == ".gif" else 240):
        raise InputError(f"--fps {fps:g}: use 0 < fps <= {GIF_MAX_FPS if kind == '.gif' else 240} for {kind}.")
    ffmpeg = shutil.which("ffmpeg")
    if kind == ".mp4" and ffmpeg is None:
        raise InputError(f"--out {path}: writing MP4 needs the ffmpeg program on PATH; write a .gif instead.")
    size = (2 * (width // 2), 2 * round(len(replay.panels) * width * 9 / 32))  # even sizes, as video codecs want
    surface = pygame.Surface(size)
    views = replay.views(size)
    times = replay.frame_times(fps)

    def frames():
        for i, t in enumerate(times, start=1):
            replay.draw(surface, views, float(t))
            yield pygame.image.tobytes(surface, "RGB")
            if progress is not None:
                progress(i, len(times))

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{kind}")
    try:
        if kind == ".gif":
            _write_gif(tmp, frames(), size, fps)
        else:
            _write_mp4(ffmpeg, tmp, frames(), size, fps)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    tmp.replace(path)
    return len(times)


def _write_gif(path: Path, frames, size, fps: float) -> None:
    """Palette frames without dithering (flat colours stay flat and compress well), looping forever.

    Fast-octree palettes: a 601-frame 640 px GIF in 4 s of CPU against 13 s with median cut, no visible change.

    GIF delays are whole centiseconds: frame i lasts round(100 (i+1) / fps) - round(100 i / fps) cs,
    so the animation keeps the recording's clock at any fps (15 fps: 7, 6, 7, 7, 6, 7, ... cs).
    """
    from PIL import Image

    images = [Image.frombytes("RGB", size, f).quantize(colors=64, method=Image.Quantize.FASTOCTREE,
                                                        dither=Image.Dither.NONE) for f in frames]
    ends = np.round(np.arange(len(images) + 1) * 100.0 / fps).astype(int)
    images[0].save(path, save_all=True, append_images=images[1:], duration=[10 * int(d) for d in np.diff(ends)],
                   loop=0)


def _write_mp4(ffmpeg: str, path: Path, frames, size, fps: float) -> None:
    """H.264 through ffmpeg, raw RGB frames piped in."""
    cmd = [ffmpeg, "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{size[0]}x{size[1]}",
           "-r", f"{fps:g}", "-i", "-", "-pix_fmt", "yuv420p", "-f", "mp4", str(path)]
    with subprocess.Popen(cmd, stdin=subprocess.PIPE) as proc:
        for f in frames:
            proc.stdin.write(f)
        proc.stdin.close()
        if proc.wait() != 0:
            raise InputError(f"{path}: ffmpeg failed (exit {proc.returncode}) writing the video.")


def play(replay: Replay) -> None:
    """Animate in a window in real time: space pauses and resumes, esc or closing the window stops."""
    from .cartpole import open_window

    require_display("write the animation to a file with --out FILE.gif (or .mp4)")
    n = len(replay.panels)
    width = min(WINDOW[0], round(WINDOW[1] * 16 / (9 * n)))
    size = (width, round(n * width * 9 / 16))
    try:
        screen = open_window("ergimit replay", size)
    except pygame.error as exc:
        pygame.display.quit()
        raise InputError(f"cannot open a window ({exc}); write the animation to a file with --out FILE.gif.") from None
    views = replay.views(size)
    clock = pygame.time.Clock()
    t, paused, last = 0.0, False, time.perf_counter()
    try:
        while True:
            for event in pygame.event.get():
                if event.type == pygame.QUIT or (event.type == pygame.KEYDOWN and event.key == pygame.K_ESCAPE):
                    return
                if event.type == pygame.KEYDOWN and event.key == pygame.K_SPACE:
                    paused = not paused
            now = time.perf_counter()
            if not paused:
                t = min(t + now - last, replay.duration)
            last = now
            replay.draw(screen, views, t, hint="space: pause   esc: close")
            pygame.display.flip()
            clock.tick(replay.plant.sample_rate)
    finally:
        pygame.display.quit()
