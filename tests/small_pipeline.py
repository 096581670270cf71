"""One run of the small pipeline (config/small.yaml) per test session, shared by test_pipeline.py and
test_reports.py: the run is cached in this module, which both import (pytest imports it once)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "config" / "small.yaml"
_RUNS: dict[str, tuple[Path, subprocess.CompletedProcess]] = {}


def snakemake(work: Path, *args: str, timeout: float = 900) -> subprocess.CompletedProcess:
    """Snakemake on the repository's Snakefile with `work` as its working directory (own .snakemake/)."""
    return subprocess.run([sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory", str(work),
                           *args], cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def small_args(work: Path, *config: str, targets=("cartpole_all",)) -> list[str]:
    """Arguments of a config/small.yaml run into <work>/results; by default of the cart-pole study (target
    cartpole_all: the arm branch has its own tests)."""
    return [*map(str, targets), "--cores", "2", "--configfile", str(SMALL), "--config",
            f"results_dir={work / 'results'}", *config]


def small_run(tmp_path_factory) -> Path:
    """The working directory of the session's small run (results in <work>/results); runs it once."""
    if "small" not in _RUNS:
        work = tmp_path_factory.mktemp("small-pipeline")
        _RUNS["small"] = (work, snakemake(work, *small_args(work)))
    work, done = _RUNS["small"]
    assert done.returncode == 0, f"the small pipeline failed:\n{done.stdout[-2000:]}\n{done.stderr[-4000:]}"
    return work
