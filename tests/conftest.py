"""Shared fixtures: the real data folder and a fresh store."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _real_data_dir() -> Path:
    """``$WXOPS_REAL_DATA``, else ``shared/data/real`` beside the repository or beside the folder
    of its worktrees (``/work/wt/NAME`` finds ``/work/shared``)."""
    if os.environ.get("WXOPS_REAL_DATA"):
        return Path(os.environ["WXOPS_REAL_DATA"])
    beside = [p / "shared" / "data" / "real" for p in (REPO.parent, REPO.parents[1])]
    return next((p for p in beside if p.is_dir()), beside[0])


REAL_DATA = _real_data_dir()


@pytest.fixture(scope="session")
def real_data() -> Path:
    """``../shared/data/real`` beside the repository (present on developer machines and in CI)."""
    if not REAL_DATA.is_dir():
        pytest.skip(f"real data folder not found at {REAL_DATA}")
    return REAL_DATA


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO


@pytest.fixture
def store(tmp_path):
    """An empty store in a temporary folder, closed after the test."""
    from wxops.weather.store import Store

    s = Store(tmp_path / "test.duckdb")
    yield s
    s.close()


@pytest.fixture(scope="session")
def cluster():
    """An in-process dask cluster, reached by address as `--scheduler` does for a real one."""
    import logging

    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=False,
        dashboard_address=":0",
        silence_logs=logging.ERROR,
    ) as c:
        yield c.scheduler_address


@pytest.fixture(scope="session")
def grid(real_data, tmp_path_factory):
    """The test grid of ``tests/grid_helpers.py`` registered as ``g`` in a store.

    Session scope: the grid modules (test_grid.py, test_grid_equals_site.py) share one build per
    test process. Tests add sites, grids and results to it; none removes what another made.
    """
    from grid_helpers import build_grid_files, run

    folder = tmp_path_factory.mktemp("grid")
    files = build_grid_files(real_data, folder)
    db = folder / "w.duckdb"
    run(db, "grid", "add", "g", *map(str, files), "--chunks", "2,2")
    return {"db": db, "files": files, "folder": folder}


# The default tier (`python -m pytest`) stays under 120 s on a 2-core machine. Tests that need a
# whole demo or report built (their fixtures below), run a real service in a subprocess, or kill
# processes mid-write belong to the slow tier (`python -m pytest -m slow`, which CI runs too).
_SLOW_FIXTURES = {"demo_dir", "report", "page", "workbook"}


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    for item in items:
        if _SLOW_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)
