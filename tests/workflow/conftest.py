"""One shared smoke run of the whole DAG (config/smoke.yaml) into a temporary --directory, per session."""

from __future__ import annotations

from pathlib import Path

import pytest
from workflow_helpers import DETERMINISM_TARGETS, smoke_run


@pytest.fixture(scope="session")
def smoke_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The smoke run's working directory (the run must succeed)."""
    d = tmp_path_factory.mktemp("smoke")
    res = smoke_run(d)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return d


@pytest.fixture(scope="session")
def smoke_dir_again(tmp_path_factory: pytest.TempPathFactory, smoke_dir: Path) -> Path:
    """A second, independent smoke run of the table branch (for the determinism test)."""
    d = tmp_path_factory.mktemp("smoke_again")
    res = smoke_run(d, *DETERMINISM_TARGETS)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return d
