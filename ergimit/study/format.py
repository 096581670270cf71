"""The raw study format (documented in data/raw/README.md): study.yaml, participants.csv, trials/.

A study is a folder:
- `study.yaml`: `name`, `plant` (the keys of ergimit/data/cartpole.yaml) and `protocol`
  (`sets`, `attempts_per_set`, `attempt_length` s, `success: {theta, theta_dot}`, `length_tolerance` s);
- `participants.csv`: column `subject` (text id) plus any metadata;
- `trials/<subject>.csv` (or `.csv.gz`, `.parquet`): long format, columns TRIAL_COLUMNS, optional
  column `label` (`positive` / `negative` for deliberate demonstrations, empty otherwise).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from ..trajectories import atomic_write_text, format_rows

TRIAL_COLUMNS = ("subject", "set", "attempt", "t", "theta", "theta_dot", "x", "x_dot", "u")
OPTIONAL_TRIAL_COLUMNS = ("label",)
LABELS = ("", "positive", "negative")

DEFAULT_PROTOCOL = {
    "sets": 3,
    "attempts_per_set": 30,
    "attempt_length": 30.0,
    "success": {"theta": 0.4, "theta_dot": 0.75},
    "length_tolerance": 0.1,
}


def write_study_yaml(folder: str | Path, name: str, plant: dict, protocol: dict) -> None:
    """Write study.yaml (plant parameters as in ergimit/data/cartpole.yaml, without `system`)."""
    plant = {k: v for k, v in plant.items() if k != "system"}
    text = yaml.safe_dump({"name": name, "plant": plant, "protocol": protocol}, sort_keys=False)
    atomic_write_text(Path(folder) / "study.yaml", text)


def format_trial_rows(subject: str, set_: int, attempt: int, t, states, u, label: str | None = None,
                      header: bool = False) -> str:
    """CSV text of one attempt in the long trials format (fixed float format: same numbers, same bytes)."""
    data = np.column_stack([t, states, u])
    body = format_rows(("t", "theta", "theta_dot", "x", "x_dot", "u"), data).split("\n", 1)[1]
    prefix = f"{subject},{int(set_)},{int(attempt)},"
    suffix = "" if label is None else f",{label}"
    lines = [prefix + ln + suffix for ln in body.splitlines()]
    head = ",".join(TRIAL_COLUMNS + (("label",) if label is not None else ())) + "\n" if header else ""
    return head + "\n".join(lines) + "\n"
