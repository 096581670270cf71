"""Whether a window can open here, checked before pygame touches the display (it imports nothing heavy)."""

from __future__ import annotations

import os
import sys

from ..errors import InputError


def display_problem(environ=None, platform: str | None = None) -> str | None:
    """Why no window can open here (None if one can): on Linux and BSD, SDL needs an X11 or Wayland display.

    Without one, SDL falls back to drivers that print XDG_RUNTIME_DIR warnings and may never return,
    so the check comes before pygame touches the display. SDL_VIDEODRIVER set by the user is trusted.
    """
    environ = os.environ if environ is None else environ
    platform = sys.platform if platform is None else platform
    if environ.get("SDL_VIDEODRIVER") or not platform.startswith(("linux", "freebsd", "openbsd", "netbsd")):
        return None
    if environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"):
        return None
    return "no display to open a window on (neither DISPLAY nor WAYLAND_DISPLAY is set)"


def require_display(instead: str) -> None:
    """Raise the one-sentence InputError of `display_problem`, saying what to do `instead`."""
    problem = display_problem()
    if problem:
        raise InputError(f"{problem}; {instead}.")
