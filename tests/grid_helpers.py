"""The test grid of the grid tests and the comparison of grid results with the site commands.

The test grid is built from a real hourly series (NORA3, 2000) with
documented variation between points: scaled heights, shifted times, short
(<= 6 h, filled) and long (unfilled) gaps, one all-missing point (land), one
point with values outside the QC range, wind as u10/v10 components (the
reader's conversion), split into two files along time as hindcasts are
delivered. ``tests/conftest.py`` builds it once per test process (the ``grid``
fixture) beside an in-process dask cluster (``cluster``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from click.testing import CliRunner

from wxops.cli import cli

NORA3 = "nora3/NORA3_wind_wave_lon1.32_lat53.324_20000101_20001231.csv"
LAND = (0, 0)
QC_POINT = (2, 3)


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
