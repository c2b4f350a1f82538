"""Benchmark of ``wxops grid windows``: 10,000 points x 10 years hourly on dask.distributed (issue 17).

Run: ``python benchmarks/grid.py [--points 10000] [--years 10]`` from the repository root.

The grid is synthetic, built lazily from a REAL hourly series (the ERA5 point
hindcast of ``../shared/data/real/era5-point``, 2000-2009, read with the
normal ingest): point ``p`` holds ``a_p * hs(t + s_p)`` with ``a_p`` uniform
in [0.7, 1.3] and ``s_p`` a circular shift of 0-364 whole days, both from
``numpy.random.default_rng(1)`` (:func:`wxops.grid.source.synthetic_grid`);
blocks are generated on the workers, nothing is written but the results.

Prints, in the same run:

* the full grid, windows for ``hs < 1.5`` x 3 durations (12, 24, 48 h) x 12
  months on a LocalCluster of 2 single-threaded worker processes: wall time
  (goal < 300 s) and the peak resident memory of each worker (goal < 2 GB);
* worker-seconds per point against the site kernel's time per point
  (:func:`wxops.weather.windows.window_table` on a point's series, timed here
  on a sample; goal: within 2x);
* scaling: the same analysis on a sub-grid with 1 and with 2 workers;
* a plain per-point loop over the site API (each sample point ingested as a
  site, ``Store.series`` + ``window_table``), its time per point and the
  ratio, and a check that it gives exactly the grid's numbers.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]

from wxops.grid.engine import MMAP_THRESHOLD_BYTES, assemble, make_client, run_grid
from wxops.grid.source import point_frame, synthetic_grid
from wxops.weather.windows import window_table

ERA5 = "era5-point/ERA5_lon109.94_lat15.51_20000101_20101231.csv"
PARAMS = {
    "criteria": ["hs < 1.5"],
    "durations_h": [12.0, 24.0, 48.0],
    "by": "month",
    "seasons": None,
    "max_gap_h": 6.0,
}


def real_data() -> Path:
    for cand in (
        ROOT.parent / "shared" / "data" / "real",
        ROOT.parents[1] / "shared" / "data" / "real",
    ):
        if cand.is_dir():
            return cand
    sys.exit("real data folder not found beside the repository")


def base_series(years: int, tmp: Path) -> pd.DataFrame:
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    with Store(tmp / "base.duckdb") as s:
        ingest_files(s, [real_data() / ERA5], site="era5")
        df = s.series("era5", ["hs"], start="2000-01-01", end=f"{2000 + years - 1}-12-31T23:00")
    df.attrs = {}
    return df


def peak_rss_mb() -> float:
    """This process's own peak RSS [MB] (VmHWM; ru_maxrss would carry the parent's peak).

    Defined here, not imported from tests/helpers.py: the workers unpickle it by value.
    """
    with open("/proc/self/status") as f:
        return next(int(x.split()[1]) for x in f if x.startswith("VmHWM:")) / 1024


@contextlib.contextmanager
def dask_default_client(n: int):
    """A local cluster in dask's own worker environment (the allocator comparison only)."""
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            memory_limit="4GB",
            silence_logs=logging.ERROR,
        ) as c,
        Client(c) as client,
    ):
        yield client


def timed_run(src, n_workers: int, root: Path, label: str, dask_default_env: bool = False):
    # `wxops grid`'s own cluster (make_client: the workers' mmap threshold raised), or dask's
    clients = dask_default_client if dask_default_env else make_client
    with clients(n_workers, **({} if dask_default_env else {"memory_limit": "4GB"})) as client:
        client.run(lambda: None)
        t0 = time.perf_counter()
        stats = run_grid(src, "windows", PARAMS, root / label, client, progress=sys.stderr.isatty())
        wall = time.perf_counter() - t0
        peaks = sorted(client.run(peak_rss_mb).values())
    return stats, wall, peaks


def site_kernel_per_point(src, sample: list[tuple[int, int]]) -> tuple[float, dict]:
    """The site kernel alone on the sample points' series (frames built beforehand)."""
    frames = {}
    for iy, ix in sample:  # only the sample's columns are generated (one block each)
        data = {v: np.asarray(a[:, iy, ix].compute(scheduler="sync")) for v, a in src.raw.items()}
        frames[(iy, ix)] = point_frame(
            src.times, src.converter.canonical(data), step=src.step, source="bench", attrs={}
        )
    window_table(next(iter(frames.values())), PARAMS["criteria"], PARAMS["durations_h"], by="month")
    t0, c0 = time.perf_counter(), time.process_time()
    for f in frames.values():
        window_table(f, PARAMS["criteria"], PARAMS["durations_h"], by="month")
    return (
        (time.perf_counter() - t0) / len(frames),
        (time.process_time() - c0) / len(frames),
    ), frames


def plain_site_loop(frames: dict, tmp: Path) -> tuple[float, dict]:
    """Each sample point ingested as a site (normal ingest of a CSV), then Store.series + window_table."""
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    out = {}
    with Store(tmp / "sites.duckdb") as s:
        for (iy, ix), f in frames.items():
            csv = tmp / f"p_{iy}_{ix}.csv"
            g = f.copy()
            g.index = g.index.strftime("%Y-%m-%dT%H:%M:%SZ")
            g.to_csv(csv, float_format="%.17g")
            ingest_files(s, [csv], site=f"p_{iy}_{ix}")
        t0 = time.perf_counter()
        for iy, ix in frames:
            df = s.series(f"p_{iy}_{ix}")
            out[(iy, ix)] = window_table(df, PARAMS["criteria"], PARAMS["durations_h"], by="month")
        per_point = (time.perf_counter() - t0) / len(frames)
    return per_point, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=10_000)
    ap.add_argument("--years", type=int, default=10)
    ap.add_argument("--sample", type=int, default=30)
    args = ap.parse_args()
    side = int(round(np.sqrt(args.points)))
    tmp = Path(tempfile.mkdtemp(prefix="wxops-grid-bench-"))
    try:
        base = base_series(args.years, tmp)
        src = synthetic_grid(base, (side, side), seed=1)
        n = side * side
        print(
            f"grid: {side} x {side} = {n} points x {len(base)} hourly steps ({args.years} years, "
            f"from {ERA5.split('/')[0]}), blocks of {src.chunks[0][0]} x {src.chunks[1][0]} points "
            f"({len(src.chunks[0]) * len(src.chunks[1])} blocks), "
            f"windows {PARAMS['criteria'][0]!r} x {len(PARAMS['durations_h'])} durations x 12 months"
        )
        print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at start")

        stats2, wall2, peaks = timed_run(src, 2, tmp, "full")
        per_point_grid = wall2 * 2 / n
        print(
            f"\n2 workers, full grid: {wall2:.1f} s wall (goal < 300 s: {'ok' if wall2 < 300 else 'MISSED'}), "
            f"{stats2.n_sea} points"
        )
        print(
            f"  peak resident memory per worker: {', '.join(f'{p:.0f} MB' for p in peaks)} "
            f"(goal < 2048 MB: {'ok' if max(peaks) < 2048 else 'MISSED'})"
        )
        print(
            f"  in tasks: {stats2.task_s:.1f} worker-s, of which site kernel {stats2.kernel_s:.1f} s "
            f"({100 * stats2.kernel_s / stats2.task_s:.0f} %; the rest: generating the block, building each "
            f"point's series)"
        )
        engine = wall2 * 2 / stats2.kernel_s
        print(
            f"  engine overhead, same run and same machine load: worker-time per point / site-kernel time "
            f"per point (timed inside the tasks) = {engine:.2f} (goal <= 2: {'ok' if engine <= 2 else 'MISSED'})"
        )

        rng = np.random.default_rng(7)
        sample = [(int(i), int(j)) for i, j in rng.integers(0, side, size=(args.sample, 2))]
        (kern, kern_cpu), frames = site_kernel_per_point(src, sample)
        ratio = per_point_grid / kern
        cpu_pp = stats2.task_cpu_s / n
        print(
            f"\nper point: grid {1000 * per_point_grid:.1f} ms worker-time (wall x workers / points), "
            f"site kernel alone {1000 * kern:.1f} ms (wall, in this process after the cluster closed, "
            f"so under less contention): ratio {ratio:.2f}"
        )
        print(
            f"  CPU time (independent of other load): grid {1000 * cpu_pp:.1f} ms per point in the "
            f"tasks, site kernel {1000 * kern_cpu:.1f} ms: ratio {cpu_pp / kern_cpu:.2f}"
        )

        sub = max(400, n // 5)
        sside = int(round(np.sqrt(sub)))
        ssrc = synthetic_grid(base, (sside, sside), seed=1)
        _, w1, _ = timed_run(ssrc, 1, tmp, "s1")
        _, w2, _ = timed_run(ssrc, 2, tmp, "s2")
        print(
            f"\nscaling on {sside * sside} points: 1 worker {w1:.1f} s, 2 workers {w2:.1f} s: speed-up "
            f"{w1 / w2:.2f} (ideal 2 on 2 cores)"
        )

        msrc = synthetic_grid(base, (20, 20), seed=1)
        md, wd, _ = timed_run(msrc, 1, tmp, "m_default", dask_default_env=True)
        mo, wo, _ = timed_run(msrc, 1, tmp, "m_ours")
        print(
            f"\nworker memory allocator on 400 points, 1 worker: dask's default environment "
            f"{1000 * md.kernel_s / md.n_sea:.1f} ms kernel per point ({wd:.1f} s wall), with "
            f"MALLOC_MMAP_THRESHOLD_={MMAP_THRESHOLD_BYTES} (as `wxops grid` starts its workers) "
            f"{1000 * mo.kernel_s / mo.n_sea:.1f} ms ({wo:.1f} s): ratio {wd / wo:.2f}"
        )

        plain, tables = plain_site_loop(frames, tmp)
        ds, _ = assemble(src, "windows", PARAMS, stats2.parts_dir)
        same = 0
        for (iy, ix), t in tables.items():
            p = ds.isel(latitude=iy, longitude=ix)
            for _, r in t.iterrows():
                got = p.sel(
                    criterion=r["criterion"], duration_h=r["duration_h"], period=r["period"]
                )
                for v in (
                    "p_window",
                    "wait_mean_h",
                    "wait_p50_h",
                    "wait_p90_h",
                    "n_windows",
                    "censored",
                ):
                    a, b = float(r[v]), float(got[v])
                    assert (a == b) or (np.isnan(a) and np.isnan(b)), (iy, ix, v, a, b)
                    same += 1
        print(
            f"\nplain per-point loop over the site API ({len(tables)} points ingested as sites; "
            f"Store.series + window_table): {1000 * plain:.1f} ms per point; grid per point "
            f"{1000 * per_point_grid:.1f} ms worker-time: ratio plain/grid {plain / per_point_grid:.2f}; "
            f"on 2 workers the grid does a point every {1000 * wall2 / n:.1f} ms of wall time "
            f"({plain / (wall2 / n):.1f}x the plain loop)"
        )
        print(f"  identical results at the sample points: {same} values compared, all equal")
        print(
            f"\nload average at the end: {os.getloadavg()[0]:.1f} (other processes share these cores)"
        )
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
