"""wxops grid: registration, runs and re-runs, errors and outputs (docs/methods.md 12).

Registration with its provenance, re-runs that reuse finished blocks, one-line errors, a
result refused at every sea point, the map, zarr output and a rechunked zarr store, the report's
regional section, and the seeded synthetic grid. The test grid (``grid``, ``cluster``: see
``tests/grid_helpers.py``) is shared with ``tests/test_grid_equals_site.py``, where every grid
analysis is checked against the site command at random points.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from grid_helpers import _site, _xr, run


def test_add_registers_provenance_and_refuses_a_second_name(grid):
    from wxops.weather.ingest import sha256_of

    res = run(grid["db"], "grid", "info", "g", "--format", "json")
    info = json.loads(res.stdout)
    assert (info["n_latitude"], info["n_longitude"], info["n_times"]) == (3, 4, 8784)
    assert info["n_sea"] == 11  # every point but the land one
    assert info["step_h"] == 1.0 and info["chunks"] == {"latitude": 2, "longitude": 2}
    assert set(info["variables"]) == {"hs", "tp", "tz", "wind_speed", "wind_dir"}
    assert info["variables"]["wind_speed"]["source"] == "u10,v10"
    files = {Path(f["path"]).name: f for f in info["files"]}
    for f in grid["files"]:
        assert (
            files[f.name]["sha256"] == sha256_of(f)
            and files[f.name]["size_bytes"] == f.stat().st_size
        )
    again = run(grid["db"], "grid", "add", "g", *map(str, grid["files"]), ok=False)
    assert again.exit_code == 1 and "already registered" in again.output
    missing = run(
        grid["db"],
        "grid",
        "windows",
        "nope",
        "--hs",
        "2",
        "--durations",
        "6",
        "--out",
        str(grid["folder"] / "x.nc"),
        ok=False,
    )
    assert missing.exit_code == 1 and missing.output.startswith("error: unknown grid 'nope'")


@pytest.mark.slow  # a few seconds: several grid runs and site ingests
def test_rerun_recomputes_only_missing_blocks(grid, cluster):
    out = grid["folder"] / "r.nc"
    args = [
        "grid",
        "windows",
        "g",
        "--hs",
        "2",
        "--durations",
        "12",
        "--out",
        str(out),
        "--scheduler",
        cluster,
    ]
    first = run(grid["db"], *args)
    assert "4 blocks computed, 0 reused" in first.output  # 3 x 4 points in 2 x 2 blocks
    before = _xr(out)
    parts = sorted((out.parent / (out.name + ".parts")).glob("*/block_*.parquet"))
    assert len(parts) == 4
    parts[2].unlink()
    again = run(grid["db"], *args)
    assert "1 blocks computed, 3 reused" in again.output
    after = _xr(out)
    for v in before.data_vars:
        np.testing.assert_array_equal(before[v].values, after[v].values)
    other = run(grid["db"], *args[:4], "3", *args[5:])  # other options: another job, all blocks
    assert "4 blocks computed" in other.output


def test_errors_are_one_line(grid, cluster):
    out = str(grid["folder"] / "e.nc")
    bad = run(
        grid["db"],
        "grid",
        "windows",
        "g",
        "--criterion",
        "current_speed < 1",
        "--durations",
        "6",
        "--out",
        out,
        "--scheduler",
        cluster,
        ok=False,
    )
    assert (
        bad.exit_code == 1
        and bad.output.startswith("error: ")
        and len(bad.output.splitlines()) == 1
    )
    windows = ["grid", "windows", "g", "--hs", "2", "--durations", "6"]
    suffix = run(grid["db"], *windows, "--out", str(grid["folder"] / "e.txt"), ok=False)
    assert suffix.exit_code == 1 and "write a .nc or .zarr file" in suffix.output
    chunks = run(grid["db"], *windows, "--out", out, "--chunks", "x", ok=False)
    assert chunks.exit_code == 1 and "--chunks" in chunks.output


@pytest.mark.slow  # a few seconds: several grid runs and site ingests
def test_map_png_and_zarr_output(grid, cluster, tmp_path):
    out = tmp_path / "w.zarr"
    run(
        grid["db"],
        "grid",
        "windows",
        "g",
        "--hs",
        "2",
        "--durations",
        "12,24",
        "--by",
        "month",
        "--out",
        str(out),
        "--scheduler",
        cluster,
    )
    png = tmp_path / "m.png"
    res = run(
        grid["db"],
        "grid",
        "map",
        str(out),
        "--var",
        "wait_mean_h",
        "--period",
        "Jan",
        "--duration",
        "24",
        "--out",
        str(png),
    )
    assert png.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "duration_h=24" in res.output
    wrong = run(
        grid["db"], "grid", "map", str(out), "--var", "wait_mean_h", "--period", "Foo", ok=False
    )
    assert wrong.exit_code == 1 and "period 'Foo' is not in the result" in wrong.output


def test_synthetic_grid_is_seeded_scaled_and_shifted():
    from wxops.grid.source import synthetic_grid

    idx = pd.date_range("2001-01-01", periods=24 * 400, freq="h", tz="UTC", name="time")
    base = pd.DataFrame(
        {"hs": np.linspace(0.5, 3.0, idx.size), "tp": np.linspace(5, 12, idx.size)}, index=idx
    )
    g = synthetic_grid(base, (3, 5), seed=2, chunks=(2, 2))
    h = g.raw["hs"].compute()
    t = g.raw["tp"].compute()
    again = synthetic_grid(base, (3, 5), seed=2, chunks=(3, 5)).raw["hs"].compute()
    np.testing.assert_array_equal(h, again)  # the same grid whatever the chunking
    x, y = base["hs"].to_numpy(), base["tp"].to_numpy()
    for i in range(3):
        for j in range(5):
            # one shift s (whole days) and one scale a per point: tp unscaled, hs = a * x(t + s)
            s = int(np.flatnonzero(np.isclose(y, t[0, i, j]))[0])
            assert s % 24 == 0
            np.testing.assert_allclose(t[:, i, j], np.roll(y, -s))
            a = h[0, i, j] / x[s]
            assert 0.7 <= a <= 1.3
            np.testing.assert_allclose(h[:, i, j], a * np.roll(x, -s))


@pytest.mark.slow  # a few seconds: several grid runs and site ingests
def test_report_regional_section(grid, cluster, tmp_path):
    from wxops.reports.build import build_report
    from wxops.weather.store import Store

    # the same options as the windows test of test_grid_equals_site.py: where it ran first in
    # this process (the grid is shared), its blocks are reused
    out = grid["folder"] / "w.nc"
    run(
        grid["db"],
        "grid",
        "windows",
        "g",
        "--hs",
        "1.5",
        "--durations",
        "6,24",
        "--by",
        "month",
        "--out",
        str(out),
        "--scheduler",
        cluster,
    )
    ds = _xr(out)
    site = _site(grid, 1, 1, ds)
    cfg = {
        "sections": ["regional"],
        "regional": {
            "result": str(out),
            "periods": ["Jan", "Jul"],
            "select": ["duration_h=24"],
            "best": 3,
        },
    }
    with Store(grid["db"], read_only=True) as s:
        sec = build_report(s, site, cfg).section("regional")
    assert len(sec.figures) == 2 and sec.warnings  # one map per period; 1 year of data: warned
    spread = sec.tables[0].frame
    jan = ds["wait_mean_h"].sel(duration_h=24.0, period="Jan").values.ravel()
    row = spread[spread["period"] == "Jan"].iloc[0]
    assert row["points"] == np.isfinite(jan).sum() and row["p50"] == np.nanpercentile(jan, 50)
    best = sec.tables[1].frame
    b = best[best["period"] == "Jan"]["value"].to_numpy()
    np.testing.assert_array_equal(b, np.sort(jan[np.isfinite(jan)])[:3])  # shortest waits first


@pytest.mark.slow  # a few seconds: several grid runs and site ingests
def test_zarr_rechunked_once_gives_the_same_result(grid, cluster, tmp_path):
    store = tmp_path / "g.zarr"
    info = json.loads(
        run(
            grid["db"],
            "grid",
            "add",
            "gz",
            *map(str, grid["files"]),
            "--zarr",
            str(store),
            "--chunks",
            "3,2",
            "--format",
            "json",
        ).stdout
    )[0]
    assert info["format"] == "zarr" and info["files"] == 2 and info["chunks"] == "3 x 2"
    opts = ["--hs", "1.5", "--durations", "6,24", "--by", "month", "--scheduler", cluster]
    run(grid["db"], "grid", "windows", "g", *opts, "--out", str(tmp_path / "a.nc"))
    run(grid["db"], "grid", "windows", "gz", *opts, "--out", str(tmp_path / "b.nc"))
    a, b = _xr(tmp_path / "a.nc"), _xr(tmp_path / "b.nc")
    for v in a.data_vars:
        np.testing.assert_array_equal(a[v].values, b[v].values)


def test_every_point_refused_is_said_not_hidden(grid, cluster):
    out = grid["folder"] / "refused.nc"
    res = run(
        grid["db"],
        "grid",
        "operability",
        "g",
        "--limit",
        "current_speed_max=1",
        "--by",
        "all",
        "--out",
        str(out),
        "--scheduler",
        cluster,
    )
    assert "warning: the site kernel refused every sea point" in res.stderr
    ds = _xr(out)
    status = ds["point_status"].values
    assert (status == 2).sum() == 11 and (
        status == 1
    ).sum() == 1  # no_result at sea, no_data on land
