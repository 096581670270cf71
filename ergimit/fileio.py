"""File helpers of every module, one way: outputs written atomically (a reader never sees half a file, a failed
write leaves nothing behind), folders swapped in whole, and tables written with a fixed float format (the
same numbers always give the same bytes, on any machine).

Examples
--------
>>> import numpy as np
>>> print(format_rows(("t", "x"), np.array([[0.0, 1.5], [0.1, float("nan")]])), end="")
t,x
0.0,1.5
0.1,
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .errors import InputError

__all__ = ["atomic_write_bytes", "atomic_write_text", "check_output", "format_rows", "format_table", "swap_in_folder"]

def format_rows(columns, data: np.ndarray) -> str:
    """CSV text with a fixed float format, so that the same numbers always give the same bytes."""
    lines = [",".join(columns)]
    for row in np.asarray(data, float).tolist():
        lines.append(",".join(repr(v) if math.isfinite(v) else "" for v in row))
    return "\n".join(lines) + "\n"

def check_output(path: str | Path, option: str = "--out", inputs=()) -> Path:
    """Refuse an output path that cannot be a file (a folder, or under a file), or that is one of the command's
    `inputs` (it would overwrite them), before any work is done."""
    import os

    path = Path(path)
    if path.is_dir():
        raise InputError(f"{option} {path}: is a folder; name a file to write.")
    if path.exists():
        for given in inputs:
            try:
                if os.path.samefile(path, given):
                    raise InputError(f"{option} {path}: is also an input of this command ({given}); writing it "
                                     f"would overwrite it, so name another file.")
            except OSError:
                continue
    parent = next((p for p in path.parents if p.exists()), None)
    if parent is not None and not parent.is_dir():
        raise InputError(f"{option} {path}: {parent} is a file, not a folder; name a file in a folder.")
    return path

def atomic_write_text(path: str | Path, text: str) -> None:
    """Write to a temporary sibling and rename, so readers never see half a file."""
    atomic_write_bytes(path, text.encode())

def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write to a temporary sibling and rename; on failure nothing is left behind (no partial file, no .tmp)."""
    path = check_output(path, "output")
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_bytes(data)
        tmp.replace(path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise InputError(f"{path}: cannot write the file ({exc.strerror or exc}).") from None

def swap_in_folder(tmp: str | Path, out: str | Path) -> None:
    """Put the finished folder `tmp` in the place of `out` (replacing an older one whole)."""
    import shutil

    tmp, out = Path(tmp), Path(out)
    if out.exists():
        old = out.with_name(f".{out.name}.old")
        shutil.rmtree(old, ignore_errors=True)
        out.rename(old)
        tmp.rename(out)
        shutil.rmtree(old)
    else:
        tmp.rename(out)

def format_table(frame) -> str:
    """CSV text of a DataFrame with floats as repr and NaN as an empty cell (same numbers, same bytes)."""
    import csv
    import io

    def cell(v):
        if isinstance(v, (float, np.floating)):
            return repr(float(v)) if np.isfinite(v) else ""
        return str(v)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(frame.columns)
    for row in frame.itertuples(index=False):
        w.writerow([cell(v) for v in row])
    return buf.getvalue()
