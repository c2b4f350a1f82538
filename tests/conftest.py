"""Shared fixtures: the real data folder and a fresh store."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
# $WXOPS_REAL_DATA points elsewhere (e.g. from a worktree that is not beside ../shared)
REAL_DATA = Path(os.environ.get("WXOPS_REAL_DATA") or REPO.parent / "shared" / "data" / "real")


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


# The default tier (`python -m pytest`) stays under 120 s on a 2-core machine. Tests that need a
# whole demo or report built (their fixtures below), run a real service in a subprocess, or kill
# processes mid-write belong to the slow tier (`python -m pytest -m slow`, which CI runs too).
_SLOW_FIXTURES = {"demo_dir", "report", "page", "workbook"}


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    for item in items:
        if _SLOW_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)
