"""Reader benchmarks: 350k-row CSV (fast and pandas paths, vs plain pandas) and a
100-point x 10-year hourly NetCDF grid read with all_points (time, peak RSS)."""

import os
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from wxops.weather.readers import iter_read, read_file

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from helpers import peak_rss_mb  # the tests' own-peak RSS (VmHWM)

TMP = Path(os.environ.get("TMPDIR", "/tmp")) / "wxops-bench-readers"
TMP.mkdir(exist_ok=True)


def make_csv(n=350_640):
    p = TMP / "big.csv"
    if not p.exists():
        t = pd.date_range("1985-01-01", periods=n, freq="h")
        rng = np.random.default_rng(1)
        pd.DataFrame(
            {
                "time": t.strftime("%Y-%m-%d %H:%M:%S"),
                "hs": rng.gamma(2, 0.8, n).round(3),
                "tp": rng.uniform(3, 18, n).round(2),
                "tz": rng.uniform(2, 10, n).round(2),
                "wave_dir": rng.uniform(0, 360, n).round(1),
                "wind_speed": rng.gamma(3, 3, n).round(2),
                "wind_dir": rng.uniform(0, 360, n).round(1),
            }
        ).to_csv(p, index=False)
    slow = TMP / "big_comment.csv"
    if not slow.exists():
        slow.write_bytes(p.read_bytes() + b"# a comment line forces the pandas C path\n")
    return p, slow


def make_grid(ny=10, nx=10, years=10):
    import xarray as xr

    p = TMP / "grid.nc"
    if not p.exists():
        t = pd.date_range("2000-01-01", periods=years * 8766, freq="h")
        rng = np.random.default_rng(2)
        shape = (len(t), ny, nx)
        data = {
            k: (
                ("time", "latitude", "longitude"),
                rng.uniform(lo, hi, shape).astype("f4"),
                {"units": u},
            )
            for k, lo, hi, u in [
                ("swh", 0, 8, "m"),
                ("pp1d", 3, 20, "s"),
                ("mwp", 3, 12, "s"),
                ("mwd", 0, 360, "degree"),
                ("u10", -20, 20, "m s**-1"),
                ("v10", -20, 20, "m s**-1"),
            ]
        }
        xr.Dataset(
            data,
            coords={
                "time": t,
                "latitude": np.linspace(60, 55.5, ny),
                "longitude": np.linspace(0, 4.5, nx),
            },
        ).to_netcdf(p)
    return p


def best(f, n=3):
    out = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        out.append(time.perf_counter() - t)
    return min(out)


if __name__ == "__main__":
    fast, slow = make_csv()
    t_fast = best(lambda: read_file(fast))
    t_slow = best(lambda: read_file(slow))
    t_ref = best(lambda: pd.read_csv(fast, parse_dates=["time"]))
    print(
        f"CSV 350,640 rows x 6 variables: reader {t_fast:.3f} s (arrow path), {t_slow:.3f} s (pandas C path); "
        f"plain pd.read_csv(parse_dates) {t_ref:.3f} s; ratio reader/plain {t_fast / t_ref:.2f}"
    )
    grid = make_grid()
    rss0 = peak_rss_mb()
    t = time.perf_counter()
    n = rows = 0
    for r in iter_read(grid, all_points=True):
        n += 1
        rows += len(r.frame)
    dt = time.perf_counter() - t
    rss = peak_rss_mb()
    print(
        f"NetCDF grid 100 points x {rows // max(n, 1):,} h x 6 variables: {n} points, {rows:,} rows in {dt:.2f} s; "
        f"peak RSS {rss:.0f} MB (before the grid: {rss0:.0f} MB)"
    )
    import xarray as xr

    t = time.perf_counter()
    ds = xr.open_dataset(grid)
    for i in range(ds.sizes["latitude"]):
        for j in range(ds.sizes["longitude"]):
            ds.isel(latitude=i, longitude=j).to_dataframe()
    ref = time.perf_counter() - t
    print(
        f"  reference: per-point xarray isel().to_dataframe() loop {ref:.2f} s; ratio reader/reference {dt / ref:.2f}"
    )
