"""One run of the small pipeline (config/small.yaml, the cart-pole study) per test session, shared by every
test module that imports `small_run`, on every pytest-xdist worker.

The first worker that asks builds the run in a folder beside the workers' own temporary folders (xdist gives
each worker `<basetemp>/<worker>`, so `<basetemp>` is the session's); the others wait on a file lock and reuse
it. Tests that only read the run may run on any worker at the same time; a test that changes the run's folder
(removes outputs and rebuilds them, runs more targets into it) is marked `mutates_small_run` and holds the
folder alone (tests/conftest.py takes a shared lock for the readers and an exclusive one for it).
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "config" / "small.yaml"
BUILD_TIMEOUT_S = 3600
_RUNS: dict[str, Path] = {}


def snakemake(work: Path, *args: str, timeout: float = 900) -> subprocess.CompletedProcess:
    """Snakemake on the repository's Snakefile with `work` as its working directory (own .snakemake/)."""
    return subprocess.run([sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory", str(work),
                           *args], cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def small_args(work: Path, *config: str, targets=("cartpole_all",)) -> list[str]:
    """Arguments of a config/small.yaml run into <work>/results; by default of the cart-pole study (target
    cartpole_all: the arm branch has its own tests)."""
    return [*map(str, targets), "--cores", "2", "--configfile", str(SMALL), "--config",
            f"results_dir={work / 'results'}", *config]


def session_root(tmp_path_factory) -> Path:
    """The folder every worker of this session shares: the session's basetemp (a worker's is one below it)."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


@contextlib.contextmanager
def locked(path: Path, mode: int):
    """`path` locked with flock (fcntl.LOCK_SH or LOCK_EX) for the block; the OS frees it if the process dies."""
    with open(path, "a+") as handle:
        fcntl.flock(handle, mode)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def small_run(tmp_path_factory) -> Path:
    """The working directory of the session's small run (results in <work>/results); built once a session."""
    if "small" not in _RUNS:
        root = session_root(tmp_path_factory)
        work, done = root / "small-pipeline", root / "small-pipeline.json"
        with locked(root / "small-pipeline.build.lock", fcntl.LOCK_EX):
            if not done.exists():
                if work.exists():               # a worker died while building: start again
                    shutil.rmtree(work)
                work.mkdir()
                try:                            # a guard against a hang only: a loaded machine may take long
                    out = snakemake(work, *small_args(work), timeout=BUILD_TIMEOUT_S)
                    record = {"returncode": out.returncode, "stdout": out.stdout[-2000:], "stderr": out.stderr[-4000:]}
                except subprocess.TimeoutExpired:     # recorded, so that the other tests fail at once, not rebuild
                    record = {"returncode": None, "stdout": "", "stderr": f"no result after {BUILD_TIMEOUT_S} s"}
                done.write_text(json.dumps(record))
        _RUNS["small"] = work
    work = _RUNS["small"]
    done = json.loads((work.parent / "small-pipeline.json").read_text())
    assert done["returncode"] == 0, f"the small pipeline failed:\n{done['stdout']}\n{done['stderr']}"
    return work


def small_run_lock(tmp_path_factory, exclusive: bool):
    """The lock a test holds on the session's small run: shared to read it, exclusive to change it."""
    root = session_root(tmp_path_factory)
    return locked(root / "small-pipeline.rw.lock", fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
