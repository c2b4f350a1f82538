"""Where a grid's blocks run (this process, a cluster, or ``auto`` between them) never changes a number.

- In process (dask's synchronous scheduler) and on a cluster the same blocks give the same
  part files and the same Dataset (the oracle is the other run, value for value).
- ``auto`` times its first blocks in process and hands the rest to the cluster past
  ``CLUSTER_PAYS_S``: with the threshold at 0 the cluster factory is called and the result is
  the in-process one; with it out of reach the factory is never called.
- One :class:`PointFrames` per block gives, point for point, the frame of the reader's own steps
  (``finish``, the QC ranges, ``regularize``) written out here as the reference.
- Without a terminal, progress lines come at every 10 % in process too, and from the timer
  when a block takes long; a successful run through a local cluster of worker processes
  prints no traceback (slow: a subprocess); month ranges are ranges, and a range reaching
  months the grid has no data in says so.
"""

from __future__ import annotations

import contextlib
import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

PARAMS = {"criteria": ["hs < 1.5"], "durations_h": [12], "by": "month"}


def _grid(shape=(2, 4), chunks=(1, 2), days=30):
    from wxops.grid.source import synthetic_grid

    idx = pd.date_range("2001-01-01", periods=24 * days, freq="h", tz="UTC", name="time")
    rng = np.random.default_rng(5)
    hs = 1.5 + np.sin(np.arange(idx.size) / 40.0) + rng.normal(0, 0.2, idx.size)
    base = pd.DataFrame({"hs": np.clip(hs, 0.05, None)}, index=idx)
    return synthetic_grid(base, shape, seed=4, chunks=chunks)


def _parts(stats) -> dict[str, pd.DataFrame]:
    return {f.name: pd.read_parquet(f) for f in sorted(stats.parts_dir.glob("block_*.parquet"))}


@pytest.mark.slow
def test_in_process_and_cluster_give_identical_results(cluster, tmp_path):
    import xarray as xr
    from distributed import Client

    from wxops.grid.engine import assemble, run_grid

    src = _grid()
    here = run_grid(src, "windows", PARAMS, tmp_path / "here", execution="process")
    with Client(cluster) as client:
        there = run_grid(src, "windows", PARAMS, tmp_path / "there", client)
    assert here.execution == "process" and there.execution == "cluster"
    assert here.n_computed == there.n_computed == 4 and here.n_sea == there.n_sea == 8
    a, b = _parts(here), _parts(there)
    assert list(a) == list(b)
    for name in a:
        pd.testing.assert_frame_equal(a[name], b[name])
    xr.testing.assert_identical(
        assemble(src, "windows", PARAMS, here.parts_dir)[0],
        assemble(src, "windows", PARAMS, there.parts_dir)[0],
    )


@pytest.mark.slow
def test_auto_hands_the_rest_to_the_cluster_only_past_the_threshold(cluster, tmp_path, monkeypatch):
    from distributed import Client

    from wxops.grid import engine
    from wxops.grid.engine import run_grid

    src = _grid()
    ref = run_grid(src, "windows", PARAMS, tmp_path / "ref", execution="process")

    def no_cluster():
        raise AssertionError("auto started a cluster below the threshold")

    monkeypatch.setattr(engine, "CLUSTER_PAYS_S", 1e9)
    stay = run_grid(src, "windows", PARAMS, tmp_path / "stay", no_cluster, execution="auto")
    assert stay.execution == "auto: every block in process" and stay.n_computed == 4
    assert stay.estimate_s is not None and stay.estimate_s >= 0

    calls = []

    @contextlib.contextmanager
    def factory():
        calls.append(1)
        with Client(cluster) as c:
            yield c

    monkeypatch.setattr(engine, "CLUSTER_PAYS_S", 0.0)
    moved = run_grid(src, "windows", PARAMS, tmp_path / "moved", factory, execution="auto")
    # the first block pays the one-off costs, the second is timed, the other two move
    assert calls == [1] and moved.n_computed == 4
    assert moved.execution == "auto: 2 blocks in process, the rest on the cluster"
    for got in (stay, moved):
        a, b = _parts(ref), _parts(got)
        assert list(a) == list(b)
        for name in a:
            pd.testing.assert_frame_equal(a[name], b[name])


def _reference_frame(times, data, step, attrs):
    """The reader's steps one by one, as point_frame did them before PointFrames."""
    from wxops.weather.readers.common import finish
    from wxops.weather.timeaxis import regularize, step_hours
    from wxops.weather.variables import VARIABLES

    present = {v: a for v, a in data.items() if not np.isnan(a).all()}
    if not present:
        return None
    frame, _ = finish("ref", times, present, None)
    for v in frame.columns:
        x = frame[v].to_numpy()
        frame[v] = np.where(VARIABLES[str(v)].valid(x), x, np.nan)
    frame = regularize(frame, step)
    frame.attrs = dict(attrs) | {
        "step_h": step_hours(step),
        "start": frame.index[0],
        "end": frame.index[-1],
        "units": {str(v): VARIABLES[str(v)].units for v in frame.columns},
    }
    return frame


def test_point_frames_equal_the_readers_steps():
    from wxops.grid.source import PointFrames

    # hourly with a missing day (regularize inserts it) and values the QC ranges refuse
    times = pd.date_range("2003-03-01", periods=24 * 6, freq="h", tz="UTC", name="time")
    times = times.delete(np.arange(48, 72))
    step = pd.Timedelta(hours=1)
    rng = np.random.default_rng(3)
    frames = PointFrames(times, step=step, source="ref")
    n = 0
    for k in range(12):
        hs = rng.uniform(0.2, 4.0, times.size)
        hs[rng.integers(0, times.size, 5)] = np.nan
        hs[rng.integers(0, times.size, 2)] = 45.0  # outside the QC range: missing
        wd = rng.choice([0.0, 90.0, 360.0], times.size)  # 360 becomes 0
        data = {"hs": hs, "wind_dir": wd, "tp": np.full(times.size, np.nan)}
        if k == 5:  # land: no variable with a value
            data = {v: np.full(times.size, np.nan) for v in data}
        attrs = {"site": f"p{k}"}
        ref, got = _reference_frame(times, data, step, attrs), frames.frame(data, attrs)
        if ref is None:
            assert got is None
            continue
        pd.testing.assert_frame_equal(got, ref, check_freq=True)
        assert got.attrs == ref.attrs and list(got.columns) == ["hs", "wind_dir"]
        assert got.index.freq == ref.index.freq and len(got) == 24 * 6
        n += 1
    assert n == 11


@pytest.mark.slow
def test_progress_lines_in_process_and_from_the_timer(tmp_path, capsys, monkeypatch):
    from wxops.grid import engine
    from wxops.grid.engine import run_grid

    src = _grid((4, 4), (1, 1), days=10)  # 16 blocks
    run_grid(src, "windows", PARAMS, tmp_path / "a", execution="process", progress="lines")
    lines = [x for x in capsys.readouterr().err.splitlines() if x.startswith("grid: ")]
    done = [int(re.match(r"grid: (\d+)/16 blocks", x).group(1)) for x in lines]
    assert done[-1] == 16 and done == sorted(done) and 6 <= len(done) <= 11

    # no line by share until the end: the lines before it come from the timer
    monkeypatch.setattr(engine, "PROGRESS_SHARE", 1.0)
    monkeypatch.setattr(engine, "PROGRESS_EVERY_S", 0.02)
    src = _grid(days=10)
    run_grid(src, "windows", PARAMS, tmp_path / "b", execution="process", progress="lines")
    lines = [x for x in capsys.readouterr().err.splitlines() if x.startswith("grid: ")]
    assert lines[-1].startswith("grid: 4/4 blocks (100 %)") and len(lines) >= 2


@pytest.mark.slow
def test_cli_in_process_and_a_complete_rerun_starts_no_cluster(grid, monkeypatch):
    from grid_helpers import run

    from wxops.grid import engine

    out = grid["folder"] / "exec.nc"
    opts = ["--hs", "1.5", "--durations", "12", "--by", "all", "--out", str(out)]
    first = run(grid["db"], "grid", "windows", "g", *opts, "--workers", "0")
    assert "4 blocks computed, 0 reused" in first.stderr and "in this process" in first.stderr

    def no_cluster(*args, **kwargs):
        raise AssertionError("a re-run with every block present started a cluster")

    monkeypatch.setattr(engine, "make_client", no_cluster)
    for extra in ([], ["--workers", "2"]):  # auto, and a cluster asked for
        again = run(grid["db"], "grid", "windows", "g", *opts, *extra)
        assert "0 blocks computed, 4 reused" in again.stderr
    bad = run(grid["db"], "grid", "windows", "g", *opts, "--workers", "-1", ok=False)
    assert bad.exit_code == 1 and "--workers -1" in bad.output


def test_the_cluster_pays_from_its_start_over_the_share_it_saves():
    import math

    from wxops.grid.engine import CLUSTER_CPU_FACTOR, CLUSTER_START_S, cluster_pays_s

    # in process W; on n workers start + factor * W / n: equal at start / (1 - factor / n)
    for n in (2, 4, 8, 64):
        w = cluster_pays_s(n)
        assert math.isclose(w, CLUSTER_START_S + CLUSTER_CPU_FACTOR * w / n)
    assert cluster_pays_s(1) == math.inf and cluster_pays_s(2) > cluster_pays_s(8)


def test_month_ranges_are_ranges_and_months_without_data_are_said():
    from wxops.activities.starts import parse_months
    from wxops.commands.grid_run import month_notes
    from wxops.weather.seasons import parse_season

    assert parse_months("June-September") == [6, 7, 8, 9]
    assert parse_months("Nov-Feb") == [1, 2, 11, 12]
    assert parse_season("ops=June-September").months == (6, 7, 8, 9)
    # the ERA-Interim files' span: June and September 2018, daily
    times = pd.DatetimeIndex(
        list(pd.date_range("2018-06-01", "2018-06-30", freq="D", tz="UTC"))
        + list(pd.date_range("2018-09-01", "2018-09-30", freq="D", tz="UTC"))
    )
    notes = month_notes({"start_months": "June-September", "seasons": ["ops=Jun-Sep"]}, times)
    assert notes == [
        "warning: --start-months June-September covers Jun, Jul, Aug, Sep; the grid has no "
        "data in Jul, Aug (it covers Jun, Sep): no result there",
        "warning: --season ops=Jun-Sep covers Jun, Jul, Aug, Sep; the grid has no data in "
        "Jul, Aug (it covers Jun, Sep): no result there",
    ]
    assert month_notes({"seasons": ["ops=Jun-Jun"], "start_months": "Sep"}, times) == []


@pytest.mark.slow
def test_a_successful_run_on_a_local_cluster_prints_no_traceback(grid, tmp_path):
    """Worker processes of a LocalCluster (a subprocess, as a user runs it): stderr holds the
    progress lines and the summary, nothing of dask's (no heartbeat traceback at shutdown)."""
    out = tmp_path / "tb.nc"
    res = subprocess.run(
        [sys.executable, "-c", "from wxops.cli import main; main()", "--db", str(grid["db"])]
        + ["grid", "windows", "g", "--hs", "1.7", "--durations", "12", "--out", str(out)]
        + ["--workers", "2"],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert res.returncode == 0, res.stderr
    assert "Traceback" not in res.stderr and "distributed." not in res.stderr, res.stderr
    kept = [x for x in res.stderr.splitlines() if x.strip()]
    assert all(x.startswith(("grid: ", "wrote ")) for x in kept), kept


@pytest.mark.slow
def test_the_result_file_is_written_without_importing_distributed(tmp_path):
    """xarray's scheduler probe in to_netcdf imports distributed (0.5-1 s, issue 25): under
    without_distributed_lookup the same bytes, distributed never loaded, and importable after."""
    code = f"""
import sys
import numpy as np, xarray as xr
from wxops.grid.engine import without_distributed_lookup
ds = xr.Dataset({{"p": (("lat", "lon"), np.arange(6.0).reshape(2, 3))}}, coords={{"lat": [1.0, 2.0]}})
with without_distributed_lookup():
    ds.to_netcdf({str(tmp_path / "a.nc")!r})
print("distributed" in sys.modules, "dask.distributed" in sys.modules)
ds.to_netcdf({str(tmp_path / "b.nc")!r})  # the probe as xarray makes it
import distributed  # noqa: F401
print("distributed" in sys.modules)
"""
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert res.stdout.split() == ["False", "False", "True"]
    assert (tmp_path / "a.nc").read_bytes() == (tmp_path / "b.nc").read_bytes()
