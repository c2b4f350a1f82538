"""Shared fixtures: the real data folder, a fresh store, the test grid, and the report store and
report shared by the report modules (test_reports*.py)."""

from __future__ import annotations

import inspect
import os
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _keep_bytecode() -> None:
    """Under ``PYTHONDONTWRITEBYTECODE`` (this sandbox's environment, perhaps CI's) every test
    process compiled the repository's modules again, and pytest rewrote the asserts of every test
    module in each worker on each run (11 s of collection per worker); the many ``wxops``
    subprocesses of the tests compiled the library each time. The tests write the usual
    ``__pycache__`` (git ignores it) for themselves and their subprocesses. Not a
    ``PYTHONPYCACHEPREFIX``: under a prefix Python ignores the installed packages' own bytecode
    and compiles numpy, pandas and scipy from source."""
    if os.environ.pop("PYTHONDONTWRITEBYTECODE", None):
        import sys

        sys.dont_write_bytecode = False


_keep_bytecode()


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


# ---------------------------------------------------------------- the report tests


@pytest.fixture(scope="session")
def rstore(tmp_path_factory):
    """Store with the bundled series and two forecast issues for nora10 (hindcast-as-forecast).

    Session scope, as the report below: the report modules (test_reports*.py) share one build
    per test process.
    """
    from helpers import ingest_bundled

    from wxops.weather.hindcast_forecast import hindcast_as_forecast
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    d = tmp_path_factory.mktemp("reports")
    store = Store(d / "r.duckdb")
    ingest_bundled(store)
    fc = hindcast_as_forecast(
        store.series("nora10"),
        ["1979-12-15T06:00Z", "1979-12-15T12:00Z"],
        horizon_h=72,
        variables=["hs", "tp", "wind_speed"],
    )
    fc.drop(columns=["source", "lead_h"], errors="ignore").to_csv(d / "fc.csv", index=False)
    ingest_files(store, [d / "fc.csv"], site="nora10", kind="forecast", progress=False)
    yield store
    store.close()


@pytest.fixture(scope="session")
def config_path(tmp_path_factory) -> Path:
    """The example config with absolute paths and a second (Tp) limit table."""
    d = tmp_path_factory.mktemp("cfg")
    (d / "rov.csv").write_text(
        "# name: ROV launch\ntp,hs_max\n4,1.2\n6,1.8\n8,2.2\n12,2.4\n16,2.0\n"
    )
    examples = REPO / "data" / "examples"
    text = (examples / "report.toml").read_text()
    for f in (
        "limit_crane_tip.csv",
        "network_module_lift.toml",
        "network_campaign.toml",
        "operation_spool_lift.toml",
    ):
        text = text.replace(f'"{f}"', f'"{(examples / f).as_posix()}"')
    text = text.replace(
        f'"{(examples / "limit_crane_tip.csv").as_posix()}"]',
        f'"{(examples / "limit_crane_tip.csv").as_posix()}", "{(d / "rov.csv").as_posix()}"]',
    )
    text = text.replace('# table_8_1_by = "month"', 'table_8_1_by = "month"')  # on request
    assert '\ntable_8_1_by = "month"' in text
    p = d / "report.toml"
    p.write_text(text)
    return p


@pytest.fixture(scope="session")
def report(rstore, config_path):
    from wxops.reports.build import build_report

    # figures drawn in forked workers while the next sections build (as `wxops report` does)
    rep = build_report(rstore, "nora10", config_path, render=("html", "pdf"))
    yield rep
    rep.close()


@pytest.fixture(scope="session")
def page(report) -> str:
    return report.html()


@pytest.fixture(scope="session")
def workbook(report):
    import io

    from openpyxl import load_workbook

    return load_workbook(io.BytesIO(report.excel()))


@pytest.fixture(scope="session")
def cfg(config_path):
    from wxops.reports.config import load_config

    return load_config(config_path)


@pytest.fixture(scope="session")
def series(rstore):
    """The nora10 hindcast of ``rstore`` (the report's site)."""
    return rstore.series("nora10")


# The default tier (`python -m pytest`) stays under 120 s on a 2-core machine. Tests that need a
# whole demo or report built (their fixtures below), run a real service in a subprocess, or kill
# processes mid-write belong to the slow tier (`python -m pytest -m slow`, which CI runs too).
_SLOW_FIXTURES = {"demo_dir", "report", "page", "workbook"}

# The peer libraries of the `compare` extra: a test that imports one (always through
# `pytest.importorskip`, so the README's test command passes with only the `test` extra) is a
# peer comparison, marked `peer` so that CI can run them as their own step once the extra is in.
PEERS = ("metocean_stats", "pyextremes", "virocon", "ORBIT")
_PEER_IMPORT = re.compile(r"importorskip\(\s*[\"'](" + "|".join(PEERS) + r")\b")


def _imports_a_peer(item: pytest.Item) -> bool:
    fn = getattr(item, "function", None)
    try:
        source = inspect.getsource(fn) if fn is not None else ""
    except (OSError, TypeError):
        return False
    return _PEER_IMPORT.search(source) is not None


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    for item in items:
        if _SLOW_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)
        if _imports_a_peer(item):
            item.add_marker(pytest.mark.peer)
