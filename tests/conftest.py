"""Session settings of the test suite.

The suite runs on every core (pytest-xdist, `-n auto --dist loadgroup` in pyproject.toml). Each test
module stays on one worker, so that its module-scoped fixtures are built once, and every module that
uses the session's small pipeline run (tests/small_pipeline.py) goes to the same worker, which runs
the pipeline once for all of them.
"""

from __future__ import annotations

import pytest


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    for item in items:
        module = item.module
        group = "small-pipeline" if hasattr(module, "small_run") else module.__name__
        item.add_marker(pytest.mark.xdist_group(group))
