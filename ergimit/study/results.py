"""The pipeline's results contract: reconstruction file names and the metrics table.

- `reconstructions/<subject>/<definition>_<seed>.csv`: trajectory CSVs (t,theta,theta_dot,x,x_dot,u);
- `metrics.csv`: one row per evaluated trajectory, METRICS_COLUMNS (`ergimit.registry.METRICS` says what each
  holds); `source` is one of SOURCES, `item` names the attempt of a demonstration (s<set>a<attempt>) or the
  seed of a reconstruction.
Both outcomes come from `ergimit.evaluation`: success time in the study's success set, and the ergodic
metric against the true task definition (a delta at the upright) under the pipeline's one basis; beside
them, the stays in the success set (first entry, longest stay with short gaps merged), which the reports
show and do not recompute.
"""

from __future__ import annotations

import csv
import io
import re
from pathlib import Path

from typing import TYPE_CHECKING

import numpy as np

from .. import registry
from ..baselines import BASELINE_SOURCES
from ..definitions import FeatureSpace, TaskDefinition, upright
from ..errors import InputError
from ..evaluation import ergodic_metric_of, stays
from ..trajectories import Trajectory, atomic_write_text, read_trajectory
from .select import demo_paths, read_selection

if TYPE_CHECKING:
    import pandas as pd

METRICS_COLUMNS = tuple(registry.METRICS)
NUMBER_COLUMNS = METRICS_COLUMNS[3:]          # outcomes, then the stays (empty: never entered)
DEMO_SOURCES = registry.DEMO_SOURCES
DEFINITION_SOURCES = registry.ALL_DEFINITIONS
SOURCES = tuple(DEMO_SOURCES.values()) + DEFINITION_SOURCES + BASELINE_SOURCES   # baselines: ergimit/baselines
_RECONSTRUCTION = re.compile(r"^(?P<definition>[a-z]+)_(?P<seed>\d+)\.csv$")


def reconstruction_name(definition: str, seed: int) -> str:
    return f"{definition}_{int(seed)}.csv"


def reconstruction_files(folder: str | Path) -> list[tuple[str, int, Path]]:
    """(definition, seed, path) of a subject's reconstructions, by definition (SOURCES order) then seed."""
    found = []
    for p in Path(folder).iterdir():
        m = _RECONSTRUCTION.match(p.name)
        if m and m["definition"] in DEFINITION_SOURCES:
            found.append((m["definition"], int(m["seed"]), p))
    return sorted(found, key=lambda f: (DEFINITION_SOURCES.index(f[0]), f[1]))


def subject_metrics(selection_csv: str | Path, reconstruction_dir: str | Path | None, space: FeatureSpace,
                    success: tuple[float, float], baseline_dir: str | Path | None = None,
                    gap: float = 0.0) -> list[tuple]:
    """Metric rows of one subject: its demonstrations (positive, then negative), its reconstructions, then
    its baselines' runs (results/baselines/<subject>/runs, ergimit.baselines.study). `gap`: stays separated
    by less than this (s) count as one longest stay."""
    truth = upright(space)
    subject = read_selection(selection_csv).subject

    def row(source, item, path):
        traj = read_trajectory(path)
        s = stays(traj, *success, gap=gap)
        return (subject, source, item, s["time_inside_s"], ergodic_metric_of(traj, truth), s["first_entry_s"],
                s["longest_stay_s"])

    rows = [row(source, Path(p).stem, p) for role, source in DEMO_SOURCES.items()
            for p in demo_paths(selection_csv, role)]
    if reconstruction_dir is not None:
        rows += [row(d, str(seed), p) for d, seed, p in reconstruction_files(reconstruction_dir)]
    if baseline_dir is not None:
        from ..baselines.study import baseline_runs

        rows += [row(b, str(seed), p) for b, seed, p in baseline_runs(baseline_dir)]
    return rows


def write_metrics(path: str | Path, rows: list[tuple]) -> None:
    """metrics.csv with floats written as repr (same numbers, same bytes), a missing number as an empty cell.
    A row is (subject, source, item, success time, ergodic metric[, first entry, longest stay]): without its
    stays, they are left empty."""
    def cell(v):
        v = float(v)
        return repr(v) if np.isfinite(v) else ""

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(METRICS_COLUMNS)
    for subject, source, item, *numbers in rows:
        numbers = list(numbers) + [np.nan] * (len(NUMBER_COLUMNS) - len(numbers))
        w.writerow([subject, source, item, *map(cell, numbers)])
    atomic_write_text(path, buf.getvalue())


def read_metrics(path: str | Path) -> pd.DataFrame:
    """metrics.csv as a frame (subject, source, item as text), checked against the contract."""
    import pandas as pd

    path = Path(path)
    try:
        frame = pd.read_csv(path, dtype={"subject": str, "source": str, "item": str}, keep_default_na=False)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise InputError(f"{path}: cannot read the metrics table ({exc}).") from None
    if list(frame.columns) != list(METRICS_COLUMNS):
        raise InputError(f"{path}: the header must be {','.join(METRICS_COLUMNS)}.")
    bad = ~frame["source"].isin(SOURCES)
    if bad.any():
        i = int(np.flatnonzero(bad.to_numpy())[0])
        raise InputError(f"{path}: row {i + 2}, column 'source': {frame['source'].iloc[i]!r} is not one of "
                         f"{', '.join(SOURCES)}.")
    for c in NUMBER_COLUMNS:
        frame[c] = pd.to_numeric(frame[c].replace("", np.nan), errors="raise").astype(float)
    return frame


def read_metric_rows(path: str | Path, subject: str | None = None) -> list[dict]:
    """The rows of metrics.csv (of one subject, or all) as {column: value}, outcomes as floats, checked as
    `read_metrics` checks them: for a page of a few rows, without pandas."""
    path = Path(path)
    try:
        with path.open(newline="") as fh:
            lines = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"{path}: cannot read the metrics table ({exc}).") from None
    if not lines or lines[0] != list(METRICS_COLUMNS):
        raise InputError(f"{path}: the header must be {','.join(METRICS_COLUMNS)}.")
    rows = []
    for line, cells in enumerate(lines[1:], start=2):
        if not cells:
            continue
        if len(cells) != len(METRICS_COLUMNS):
            raise InputError(f"{path}: row {line} has {len(cells)} fields, the header has {len(METRICS_COLUMNS)}.")
        row = dict(zip(METRICS_COLUMNS, cells))
        if row["source"] not in SOURCES:
            raise InputError(f"{path}: row {line}, column 'source': {row['source']!r} is not one of "
                             f"{', '.join(SOURCES)}.")
        for c in NUMBER_COLUMNS:
            try:
                row[c] = float(row[c]) if row[c].strip() else float("nan")
            except ValueError:
                raise InputError(f"{path}: row {line}, column {c!r}: {row[c]!r} is not a number.") from None
        if subject is None or row["subject"] == subject:
            rows.append(row)
    return rows


def load_reconstructions(*folders: str | Path) -> dict[str, dict[int, Trajectory]]:
    """A subject's reconstructions (none or one folder) as {definition: {seed: Trajectory}}."""
    out: dict[str, dict] = {}
    for folder in folders:
        for definition, seed, path in reconstruction_files(folder):
            out.setdefault(definition, {})[seed] = read_trajectory(path)
    return out


def load_definitions(paths) -> dict[str, TaskDefinition]:
    """Task definition files by name (the file's stem: posonly, negonly, posneg, expert)."""
    return {Path(p).stem: TaskDefinition.load(p) for p in paths}


def subject_panels(selection_csv: str | Path, definition_files, reconstruction_dirs=()) -> dict:
    """{definition: (TaskDefinition | None, first seed's reconstruction | None, note)} of one subject, in
    plan order: the per-subject and Fig. 3 figures draw one column each."""
    selection = read_selection(selection_csv)
    definitions = load_definitions(definition_files)
    runs = load_reconstructions(*reconstruction_dirs)
    panels = {}
    for name, reason in selection.definitions().items():
        seeds = runs.get(name, {})
        first = seeds[min(seeds)] if seeds else None
        note = reason or (f"seed {min(seeds)} of {len(seeds)} shown" if seeds else "not reconstructed")
        panels[name] = (definitions.get(name) if reason is None else None, first, note)
    return panels
