"""Session settings of the test suite.

The suite runs on every core (pytest-xdist, `-n auto --dist loadgroup` in pyproject.toml). Each test
module stays on one worker, so that its module-scoped fixtures are built once, except the modules in
SPREAD, whose module fixtures only look up the session's small run: their tests go to any worker.

The session's small pipeline run (tests/small_pipeline.py) is built once for all workers. A test of a module
that imports `small_run` holds a shared lock on it while it runs (its setup, call and teardown); a test marked `mutates_small_run` (it
removes or adds outputs in the run's folder) holds it alone, so that no reader sees the folder half rebuilt
and no two snakemake runs lock the same working directory.
"""

from __future__ import annotations

import pytest

from small_pipeline import small_run_lock

SPREAD = {"test_pipeline", "test_baselines"}


def pytest_configure(config):
    config.addinivalue_line("markers", "mutates_small_run: changes the session's small run (holds it alone)")


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    for item in items:
        name = item.module.__name__
        if name not in SPREAD:
            item.add_marker(pytest.mark.xdist_group(name))


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    """The small run's lock around a test's setup, call and teardown (module fixtures that read the run are
    set up in their module's first test and torn down in its last: inside the lock too)."""
    mutates = item.get_closest_marker("mutates_small_run") is not None
    if not (mutates or hasattr(item.module, "small_run")):
        yield
        return
    # the tmp_path_factory fixture's object (the session's basetemp, the worker's under xdist)
    with small_run_lock(item.config._tmp_path_factory, exclusive=mutates):
        yield
