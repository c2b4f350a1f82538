"""wxops grid: registration, lazy reading, and exact agreement with the site commands (docs/methods.md 12).

The oracle is the site path itself: points drawn at random from a grid are
ingested with the normal ``wxops ingest FILES --lat --lon`` (the NetCDF
reader's nearest sea point), the site command runs on them with the same
options, and every field of its JSON must equal the grid result at that
point exactly (NaN where the site gives null).

The test grid is built from a real hourly series (NORA3, 2000) with
documented variation between points: scaled heights, shifted times, short
(<= 6 h, filled) and long (unfilled) gaps, one all-missing point (land), one
point with values outside the QC range, wind as u10/v10 components (the
reader's conversion), split into two files along time as hindcasts are
delivered.
"""

from __future__ import annotations

import json
import logging
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from wxops.cli import cli

NORA3 = "nora3/NORA3_wind_wave_lon1.32_lat53.324_20000101_20001231.csv"
EXAMPLES = Path(__file__).resolve().parents[1] / "data" / "examples"
LAND = (0, 0)
QC_POINT = (2, 3)


@pytest.fixture(scope="module")
def real_data() -> Path:
    """The shared real data beside the repository, or beside the worktrees' folder."""
    here = Path(__file__).resolve().parents[1]
    for cand in (
        here.parent / "shared" / "data" / "real",
        here.parents[1] / "shared" / "data" / "real",
    ):
        if cand.is_dir():
            return cand
    pytest.skip("real data folder not found beside the repository")


def run(db: Path, *args: str, ok: bool = True):
    res = CliRunner().invoke(cli, ["--db", str(db), *args], catch_exceptions=False)
    if ok:
        assert res.exit_code == 0, res.output
    return res


def _base_series(real_data: Path, tmp: Path) -> pd.DataFrame:
    from wxops.weather.store import Store

    db = tmp / "base.duckdb"
    run(db, "ingest", str(real_data / NORA3), "--site", "n3")
    with Store(db, read_only=True) as s:
        return s.series("n3", ["hs", "tp", "tz", "wind_speed", "wind_dir"])


def build_grid_files(real_data: Path, folder: Path) -> list[Path]:
    """Two NetCDF files (Jan-Jun, Jul-Dec 2000) of a 3 x 4 grid; see the module docstring."""
    import xarray as xr

    base = _base_series(real_data, folder)
    n = len(base)
    rng = np.random.default_rng(17)
    lats, lons = np.array([56.0, 55.5, 55.0]), np.array([2.0, 2.5, 3.0, 3.5])
    shape = (n, lats.size, lons.size)
    out = {k: np.empty(shape) for k in ("swh", "pp1d", "mp2", "u10", "v10")}
    for i in range(lats.size):
        for j in range(lons.size):
            shift = int(rng.integers(0, n))
            a = float(rng.uniform(0.6, 1.4))

            def roll(c, shift=shift):
                return np.roll(base[c].to_numpy(), shift)

            hs = roll("hs") * a
            for _ in range(6):  # short gaps (filled: <= 6 h) and long ones (not filled)
                k, ln = int(rng.integers(0, n - 50)), int(rng.choice([2, 5, 30]))
                hs[k : k + ln] = np.nan
            ws, wd = roll("wind_speed") * a, np.radians(roll("wind_dir"))
            out["swh"][:, i, j] = hs
            out["pp1d"][:, i, j] = roll("tp")
            out["mp2"][:, i, j] = roll("tz")
            out["u10"][:, i, j] = -ws * np.sin(wd)
            out["v10"][:, i, j] = -ws * np.cos(wd)
    for v in out.values():
        v[:, LAND[0], LAND[1]] = np.nan
    out["swh"][100:400:7, QC_POINT[0], QC_POINT[1]] = 45.0  # outside the QC range: missing
    units = {"swh": "m", "pp1d": "s", "mp2": "s", "u10": "m s**-1", "v10": "m s**-1"}
    times = base.index.tz_localize(None)
    ds = xr.Dataset(
        {k: (("time", "latitude", "longitude"), v, {"units": units[k]}) for k, v in out.items()},
        coords={
            "time": times,
            "latitude": ("latitude", lats, {"units": "degrees_north"}),
            "longitude": ("longitude", lons, {"units": "degrees_east"}),
        },
    )
    files = []
    for k, (a, b) in enumerate([("2000-01-01", "2000-06-30T23"), ("2000-07-01", "2000-12-31T23")]):
        f = folder / f"grid_{k}.nc"
        ds.sel(time=slice(a, b)).to_netcdf(f)
        files.append(f)
    return files


@pytest.fixture(scope="module")
def cluster():
    """An in-process dask cluster, reached by address as `--scheduler` does for a real one."""
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=False,
        dashboard_address=":0",
        silence_logs=logging.ERROR,
    ) as c:
        yield c.scheduler_address


@pytest.fixture(scope="module")
def grid(real_data, tmp_path_factory):
    folder = tmp_path_factory.mktemp("grid")
    files = build_grid_files(real_data, folder)
    db = folder / "w.duckdb"
    run(db, "grid", "add", "g", *map(str, files), "--chunks", "2,2")
    return {"db": db, "files": files, "folder": folder}


def _xr(path: Path):
    import xarray as xr

    with xr.open_dataset(path) as ds:
        return ds.load()


def _site(grid, iy: int, ix: int, ds) -> str:
    """Ingest the grid point as a site with the normal ingest (nearest sea point to its coordinates)."""
    name = f"p{iy}{ix}"
    from wxops.weather.store import Store

    with Store(grid["db"], read_only=True) as s:
        if name in set(s.sites()["site"]):
            return name
    lat, lon = float(ds["latitude"][iy]), float(ds["longitude"][ix])
    run(
        grid["db"],
        "ingest",
        *map(str, grid["files"]),
        "--site",
        name,
        "--lat",
        str(lat),
        "--lon",
        str(lon),
    )
    return name


def _points(ds, k: int = 3, seed: int = 5) -> list[tuple[int, int]]:
    sea = np.argwhere(ds["point_status"].values != 1)
    rng = np.random.default_rng(seed)
    pick = [tuple(map(int, sea[i])) for i in rng.choice(len(sea), size=k, replace=False)]
    return sorted(set(pick) | {QC_POINT})


def _same(a, b) -> bool:
    if a is None or (isinstance(a, float) and math.isnan(a)):
        return b is None or (isinstance(b, float) and math.isnan(b))
    return b is not None and float(a) == float(b)


def _compare(ds, iy, ix, rows: list[dict], keys: tuple[str, ...]) -> int:
    """Every numeric field of the site's rows equals the grid's value at (iy, ix); returns the count."""
    n = 0
    point = ds.isel(latitude=iy, longitude=ix)
    for row in rows:
        sel = point.sel({k: row[k] for k in keys})
        for field, value in row.items():
            if field in keys or field not in ds.data_vars or isinstance(value, str):
                continue
            got = float(sel[field].values)
            assert _same(value, got), (field, row, got)
            n += 1
    return n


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


def test_windows_equal_the_site_command_at_random_points(grid, cluster):
    out = grid["folder"] / "w.nc"
    opts = ["--hs", "1.5", "--durations", "6,24", "--by", "month"]
    run(
        grid["db"],
        "grid",
        "windows",
        "g",
        *opts,
        "--out",
        str(out),
        "--scheduler",
        cluster,
        "--points",
        str(grid["folder"] / "w.csv"),
    )
    ds = _xr(out)
    assert ds["p_window"].dims == ("criterion", "duration_h", "period", "latitude", "longitude")
    assert list(ds["period"].values) == [
        "Jan",
        "Feb",
        "Mar",
        "Apr",
        "May",
        "Jun",
        "Jul",
        "Aug",
        "Sep",
        "Oct",
        "Nov",
        "Dec",
    ]
    assert ds["wait_mean_h"].attrs["units"] == "h" and ds.attrs["Conventions"] == "CF-1.8"
    # land: missing results and its flag, not an error
    assert int(ds["point_status"][LAND]) == 1 and np.isnan(ds["p_window"][..., 0, 0]).all()
    assert (
        ds["point_status"].values[np.arange(3)[:, None] * 4 + np.arange(4) != 0] == 3
    ).all()  # 1 year < 5
    n = 0
    for iy, ix in _points(ds, k=1):
        site = _site(grid, iy, ix, ds)
        rows = json.loads(run(grid["db"], "windows", site, *opts, "--format", "json").stdout)
        n += _compare(ds, iy, ix, rows, ("criterion", "duration_h", "period"))
    assert n > 2 * 2 * 12 * 10  # a random point and the QC point, every field
    pts = pd.read_csv(grid["folder"] / "w.csv")
    assert {"latitude", "longitude", "status", "p_window", "wait_p90_h"} <= set(pts.columns)


@pytest.mark.slow  # a few seconds: a grid run and a site ingest
def test_windows_with_several_hs_and_own_seasons_equal_the_site_command(grid, cluster):
    out = grid["folder"] / "w2.nc"
    # several --hs values (the grid took one) and --season definitions, as the site takes them
    opts = ["--hs", "1,2.5", "--durations", "12", "--by", "season"]
    opts += ["--season", "summer=Apr-Sep", "--season", "winter=Oct-Mar", "--max-gap-h", "2"]
    run(grid["db"], "grid", "windows", "g", *opts, "--out", str(out), "--scheduler", cluster)
    ds = _xr(out)
    assert list(ds["period"].values) == ["summer", "winter"] and ds["criterion"].size == 2
    n = 0
    for iy, ix in _points(ds, k=1, seed=11):
        site = _site(grid, iy, ix, ds)
        rows = json.loads(run(grid["db"], "windows", site, *opts, "--format", "json").stdout)
        n += _compare(ds, iy, ix, rows, ("criterion", "duration_h", "period"))
    assert n > 2 * 2 * 8


@pytest.mark.slow  # a few seconds: several grid runs and site ingests
def test_persistence_equal_the_site_command(grid, cluster):
    out = grid["folder"] / "p.nc"
    # --max-gap-h (the site's name; the grid had only --max-gap) and --mode interpolate
    opts = ["--hs", "1,2", "--by", "season", "--max-gap-h", "3", "--mode", "interpolate"]
    run(grid["db"], "grid", "persistence", "g", *opts, "--out", str(out), "--scheduler", cluster)
    ds = _xr(out)
    assert list(ds["period"].values) == ["DJF", "MAM", "JJA", "SON"]
    n = 0
    for iy, ix in _points(ds, k=2, seed=9):
        site = _site(grid, iy, ix, ds)
        rows = json.loads(run(grid["db"], "persistence", site, *opts, "--format", "json").stdout)
        for (
            r
        ) in rows:  # the site's nested Weibull fits are the grid's wc_*/ws_* fields (its CSV form)
            for col, pre in (("weibull_calm", "wc"), ("weibull_storm", "ws")):
                for k, v in (r.pop(col) or {}).items():
                    r[f"{pre}_{k}"] = v
        n += _compare(ds, iy, ix, rows, ("criterion", "period"))
    assert {"tau_c_h", "Nc", "wc_scale_h"} <= set(ds.data_vars) and n > 100


@pytest.mark.slow  # a few seconds: several grid runs and site ingests
def test_operability_equal_the_site_command(grid, cluster):
    out = grid["folder"] / "o.nc"
    opts = [
        "--limit",
        str(EXAMPLES / "limit_crane_tip.csv"),
        "--limit",
        "wind_speed_max=12",
        "--combine",
        "--by",
        "month",
        "--cell",  # and the site's default --method (both; the grid's was series)
        "conservative",
        "--hs-step",
        "0.25",
    ]
    run(grid["db"], "grid", "operability", "g", *opts, "--out", str(out), "--scheduler", cluster)
    ds = _xr(out)
    assert ds["operability"].dims[:3] == ("limit", "method", "period")
    assert set(ds["method"].values) == {"series", "scatter"}
    n = 0
    for iy, ix in _points(ds, k=2, seed=3):
        site = _site(grid, iy, ix, ds)
        rows = json.loads(run(grid["db"], "operability", site, *opts, "--format", "json").stdout)
        n += _compare(ds, iy, ix, rows, ("limit", "method", "period"))
    assert n > 50


@pytest.mark.slow  # a few seconds: several grid runs and site ingests
def test_simulate_equal_the_site_command(grid, cluster):
    out = grid["folder"] / "s.nc"
    opts = [str(EXAMPLES / "network_module_lift.toml"), "--by", "month", "--deadline-h", "120"]
    # --gaps and --standard: offered on the grid since it takes the site command's options
    opts += ["--gaps", "unworkable", "--alpha", "os-h101-4-1", "--standard", "rp-h103-2010"]
    run(grid["db"], "grid", "simulate", "g", *opts, "--out", str(out), "--scheduler", cluster)
    ds = _xr(out)
    n = 0
    for iy, ix in _points(ds, k=1, seed=4):
        site = _site(grid, iy, ix, ds)
        res = json.loads(run(grid["db"], "simulate", site, *opts, "--format", "json").stdout)
        n += _compare(ds, iy, ix, res["by_period"], ("period",))
        assert (
            float(ds["base_duration_h"].isel(latitude=iy, longitude=ix)[0])
            == res["base_duration_h"]
        )
    assert n > 12 * 5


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
    suffix = run(
        grid["db"],
        "grid",
        "windows",
        "g",
        "--hs",
        "2",
        "--durations",
        "6",
        "--out",
        str(grid["folder"] / "e.txt"),
        ok=False,
    )
    assert suffix.exit_code == 1 and "write a .nc or .zarr file" in suffix.output
    chunks = run(
        grid["db"],
        "grid",
        "windows",
        "g",
        "--hs",
        "2",
        "--durations",
        "6",
        "--out",
        out,
        "--chunks",
        "x",
        ok=False,
    )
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

    out = grid["folder"] / "w.nc"  # the same options as the windows test: its blocks are reused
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
