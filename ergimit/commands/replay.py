"""`replay DIR --subject S --set N --attempt A [--reconstruction RUN.csv] [--out FILE.gif|.mp4]`.

Animates a recorded attempt of a study folder (and a reconstruction below it) in the recorder's
rendering, in a window in real time, or writes it to a GIF/MP4 without opening a window.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("folder", type=Path, metavar="DIR", help="study folder (study.yaml, participants.csv, trials/)")
    parser.add_argument("--subject", required=True, help="subject id (as in participants.csv)")
    parser.add_argument("--set", type=int, required=True, dest="set_", metavar="N", help="set number (from 1)")
    parser.add_argument("--attempt", type=int, required=True, metavar="A", help="attempt number within the set")
    parser.add_argument("--reconstruction", type=Path, metavar="RUN.csv",
                        help="a trajectory file (t,theta,theta_dot,x,x_dot,u) to show below the attempt")
    parser.add_argument("--out", type=Path, metavar="FILE.gif|.mp4", help="write an animation instead of a window")
    parser.add_argument("--fps", type=float, default=20.0, help="frames a second of --out")
    parser.add_argument("--width", type=int, default=640, help="pixel width of --out")


class Progress:
    """Frames drawn so far, on stderr: a line at every tenth of the animation (a 30 s GIF takes a while)."""

    def __init__(self, out, stream=None):
        self.out, self.stream, self.shown = out, stream or sys.stderr, -1

    def __call__(self, done: int, total: int) -> None:
        tenth = 10 * done // total
        if tenth > self.shown:
            self.shown = tenth
            print(f"ergimit replay: {self.out}: {done} of {total} frames drawn", file=self.stream, flush=True)


def run(args) -> int:
    from ..errors import InputError
    from ..recorder.display import require_display

    if args.width < 160:
        raise InputError(f"--width {args.width}: use at least 160 pixels.")
    if args.out is None:  # before pygame and the study are loaded: without a display, say so at once
        require_display("write the animation to a file with --out FILE.gif (or .mp4)")
    from ..recorder.replay import load_replay, play, write_animation

    replay = load_replay(args.folder, args.subject, args.set_, args.attempt, args.reconstruction)
    if args.out is None:
        play(replay)
        return 0
    n = write_animation(replay, args.out, args.fps, args.width, progress=Progress(args.out))
    print(f"wrote {args.out}: {n} frames, {replay.duration:.2f} s at {args.fps:g} fps")
    return 0
