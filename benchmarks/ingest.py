"""Ingest benchmarks (issue 2): print figures and ratios against a straightforward reference.

1. 40 years of hourly data (350,640 rows x 6 variables) from CSV into the store:
   goal < 3 s wall; then ``wxops info`` on it: goal < 1 s (library call, and the
   whole CLI process). Reference: pandas ``read_csv`` + one ``INSERT`` per row,
   timed on a slice and scaled to the full file (it takes minutes in full).
2. A NetCDF grid of 100 points x 10 years hourly (8.76 million rows per variable)
   with ``--all-points``: goal < 60 s and peak memory < 2 GB (run in a child
   process so its peak RSS is its own).

Run: ``python benchmarks/ingest.py [--quick]`` (``--quick`` shrinks both cases).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import duckdb
import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
TESTS = ROOT / "tests"
sys.path.insert(0, str(TESTS))  # the tests' peak_rss_mb (helpers.py)

from helpers import peak_rss_mb

from wxops.weather.info import site_info
from wxops.weather.ingest import ingest_files
from wxops.weather.store import Store

VARS = ["hs", "tp", "tz", "wave_dir", "wind_speed", "wind_dir"]


def make_csv(path: Path, n: int, seed: int = 1) -> None:
    rng = np.random.default_rng(seed)
    t = pd.date_range("1985-01-01", periods=n, freq="h")
    hs = np.exp(np.cumsum(rng.normal(0, 0.05, n)) * 0.1 + rng.normal(0, 0.1, n)).round(3)
    df = pd.DataFrame(
        {
            "time": t.strftime("%Y-%m-%dT%H:%M:%SZ"),
            "hs": hs,
            "tp": (6 + 3 * hs**0.5).round(2),
            "tz": (4.5 + 2 * hs**0.5).round(2),
            "wave_dir": rng.uniform(0, 360, n).round(1),
            "wind_speed": (5 + 4 * hs).round(2),
            "wind_dir": rng.uniform(0, 360, n).round(1),
        }
    )
    df.to_csv(path, index=False)


def reference_ingest(csv: Path, db: Path, rows: int) -> float:
    """pandas read_csv + per-row INSERT of the first ``rows`` rows; seconds."""
    t0 = time.perf_counter()
    df = pd.read_csv(csv, nrows=rows)
    con = duckdb.connect(str(db))
    con.execute(
        "CREATE TABLE samples (time TIMESTAMP, " + ", ".join(f"{v} DOUBLE" for v in VARS) + ")"
    )
    con.execute("BEGIN")
    for rec in df.itertuples(index=False):
        con.execute(
            "INSERT INTO samples VALUES (?, ?, ?, ?, ?, ?, ?)",
            [pd.Timestamp(rec.time).tz_convert(None), *rec[1:]],
        )
    con.execute("COMMIT")
    con.close()
    return time.perf_counter() - t0


def bench_csv(tmp: Path, n: int) -> None:
    csv = tmp / "hourly.csv"
    make_csv(csv, n)
    db = tmp / "bench.duckdb"
    t0 = time.perf_counter()
    with Store(db) as store:
        (r,) = ingest_files(store, [csv], site="bench", progress=False)
    t_ingest = time.perf_counter() - t0
    assert r.n_inserted == n
    with Store(db, read_only=True) as store:
        t0 = time.perf_counter()
        info = site_info(store, "bench")
        t_info = time.perf_counter() - t0
    assert info["n_steps"] == n
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "wxops.cli", "--db", str(db), "info", "bench", "--format", "json"],
        check=True,
        capture_output=True,
        cwd=ROOT,
    )
    t_cli = time.perf_counter() - t0

    sub = min(n, 5_000)
    t_ref_sub = reference_ingest(csv, tmp / "ref.duckdb", sub)
    t_ref = t_ref_sub * n / sub
    print(f"CSV ingest, {n:,} rows x {len(VARS)} variables ({csv.stat().st_size / 1e6:.1f} MB)")
    print(f"  wxops ingest        {t_ingest:7.2f} s   (goal < 3 s)")
    print(f"  site_info           {t_info:7.3f} s   (goal < 1 s)")
    print(f"  `wxops info` CLI    {t_cli:7.2f} s   (whole process, imports included)")
    print(
        f"  reference           {t_ref:7.1f} s   (read_csv + per-row INSERT: {t_ref_sub:.2f} s for {sub:,} rows, scaled)"
    )
    print(f"  speed-up            {t_ref / t_ingest:7.0f} x")


def make_grid(path: Path, n_time: int, ny: int, nx: int) -> None:
    import xarray as xr

    rng = np.random.default_rng(2)
    t = pd.date_range("2010-01-01", periods=n_time, freq="h")
    base = np.exp(np.cumsum(rng.normal(0, 0.02, n_time)) * 0.2)[:, None, None]
    hs = (base * (1 + 0.1 * rng.random((1, ny, nx)))).astype("float32")
    ds = xr.Dataset(
        {
            "swh": (("time", "latitude", "longitude"), hs, {"units": "m"}),
            "pp1d": (
                ("time", "latitude", "longitude"),
                (6 + 3 * np.sqrt(hs)).astype("float32"),
                {"units": "s"},
            ),
        },
        coords={
            "time": t,
            "latitude": np.linspace(56, 55.1, ny),
            "longitude": np.linspace(2, 2.9, nx),
        },
    )
    enc = {
        v: {"dtype": "int16", "scale_factor": 0.001, "add_offset": 15.0, "_FillValue": -32767}
        for v in ds
    }
    ds.to_netcdf(path, encoding=enc)


def bench_grid(tmp: Path, n_time: int, ny: int, nx: int) -> None:
    nc = tmp / "grid.nc"
    make_grid(nc, n_time, ny, nx)
    db = tmp / "grid.duckdb"
    code = (
        f"import sys, time\nsys.path.insert(0, {str(TESTS)!r})\nfrom helpers import peak_rss_mb\n"
        "from wxops.weather.store import Store\nfrom wxops.weather.ingest import ingest_files\n"
        "t0 = time.perf_counter()\n"
        f"with Store({str(db)!r}) as s:\n"
        f"    reps = ingest_files(s, [{str(nc)!r}], site='g', all_points=True, progress=False)\n"
        "print(time.perf_counter() - t0, sum(r.n_inserted for r in reps), len(reps),"
        " peak_rss_mb())\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True
    ).stdout.split()
    secs, rows, points, peak_mb = float(out[0]), int(out[1]), int(out[2]), float(out[3])
    print(
        f"NetCDF grid, {ny * nx} points x {n_time:,} hourly steps ({nc.stat().st_size / 1e6:.0f} MB, int16 packed)"
    )
    print(
        f"  wxops ingest --all-points  {secs:6.1f} s   (goal < 60 s), {points} sites, {rows:,} rows"
    )
    print(f"  peak memory                {peak_mb:6.0f} MB  (goal < 2048 MB)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller cases (a smoke run)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        bench_csv(tmp, 35_064 if args.quick else 350_640)
        bench_grid(tmp, 8_760 if args.quick else 87_600, 10, 10)
    print(f"(this process peak RSS {peak_rss_mb():.0f} MB)")


if __name__ == "__main__":
    main()
