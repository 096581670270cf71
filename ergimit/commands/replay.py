"""`replay DIR --subject S --set N --attempt A [--reconstruction RUN.csv] [--out FILE.gif|.mp4]`.

Animates a recorded attempt of a study folder (and a reconstruction below it) in the recorder's
rendering, in a window in real time, or writes it to a GIF/MP4 without opening a window.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("folder", type=Path, metavar="DIR", help="study folder (study.yaml, participants.csv, trials/)")
    parser.add_argument("--subject", required=True)
    parser.add_argument("--set", type=int, required=True, dest="set_", metavar="N")
    parser.add_argument("--attempt", type=int, required=True, metavar="A")
    parser.add_argument("--reconstruction", type=Path, metavar="RUN.csv",
                        help="a trajectory file (t,theta,theta_dot,x,x_dot,u) to show below the attempt")
    parser.add_argument("--out", type=Path, metavar="FILE.gif|.mp4", help="write an animation instead of a window")
    parser.add_argument("--fps", type=float, default=20.0, help="frames a second of --out (default 20)")
    parser.add_argument("--width", type=int, default=640, help="pixel width of --out (default 640)")


def run(args) -> int:
    from ..errors import InputError
    from ..recorder.replay import load_replay, play, write_animation

    if args.width < 160:
        raise InputError(f"--width {args.width}: use at least 160 pixels.")
    replay = load_replay(args.folder, args.subject, args.set_, args.attempt, args.reconstruction)
    if args.out is None:
        play(replay)
        return 0
    n = write_animation(replay, args.out, args.fps, args.width)
    print(f"wrote {args.out}: {n} frames, {replay.duration:.2f} s at {args.fps:g} fps")
    return 0
