"""``wxops grid`` against a plain per-point loop, by grid size, and where a cluster starts to pay (issue 25).

Run: ``python benchmarks/compare/grid.py [--full]`` from the repository root (the default run
takes about 3 minutes on 2 quiet cores).

The grids are the bundled ERA-Interim files (``data/erai_test.nc`` + ``data/erai_ecmwf.nc``:
87 x 107 points, 3,434 sea, daily, June and September 2018), whole and cut to rectangles
from the north-west corner holding about 10, 100 and 1,000 sea points (the same two
files, cropped). The analysis is ``wxops grid windows --hs 2 --durations 24,48 --by month``.
For each size it prints, in the same run:

* ``wxops grid`` as a whole process (the installed ``wxops grid windows``: imports, store,
  run, result file), with its own choice of where the blocks run (``auto``);
* the engine inside this process, once with every block in process (``execution="process"``)
  and once on a local cluster of 2 workers started and stopped for the run
  (``execution="cluster"``): the crossover is where the second gets ahead, measured here
  and printed as seconds of in-process work against the engine's
  :data:`wxops.grid.engine.CLUSTER_PAYS_S`;
* the plain per-point loop, also as a whole process: the files read with xarray
  (``open_mfdataset``, the variable loaded once), and per sea point a DataFrame, the
  site's regular step (``regularize``) and the site kernel
  (:func:`wxops.weather.windows.window_table`); its numbers are checked equal to the grid's
  at every point;
* the ratio plain / ``wxops grid`` (goal: >= 1 at every size).

``--full`` adds 10,000 points x 10 years hourly (the synthetic grid of ``benchmarks/grid.py``
from the ERA5 point hindcast): the ``auto`` run's worker-seconds per point against the site
kernel's time per point on a sample (goal: within 2x), and the plain loop's time per point
on that sample.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[2]
FILES = [ROOT / "data" / "erai_test.nc", ROOT / "data" / "erai_ecmwf.nc"]
OPTS = ["--hs", "2", "--durations", "24,48", "--by", "month"]
PARAMS = {
    "criteria": ["hs < 2"],
    "durations_h": [24.0, 48.0],
    "by": "month",
    "seasons": None,
    "max_gap_h": 6.0,
}
VALUES = ("p_window", "wait_mean_h", "wait_p50_h", "wait_p90_h", "n_windows", "censored")


# ---------------------------------------------------------------- the plain loop


def plain_loop(files: list[Path], out: Path) -> float:
    """xarray read + site kernel per sea point; the long table to ``out``; seconds (after imports)."""
    import xarray as xr

    from wxops.weather.timeaxis import infer_step, regularize, step_hours
    from wxops.weather.windows import window_table

    t0 = time.perf_counter()
    ds = xr.open_mfdataset([str(f) for f in files], combine="by_coords")
    hs = np.asarray(ds["swh"].values, dtype=np.float64)  # (time, lat, lon), read once
    times = pd.DatetimeIndex(ds["time"].values).tz_localize("UTC").rename("time")
    step = infer_step(times)
    tables = []
    for i in range(hs.shape[1]):
        for j in range(hs.shape[2]):
            x = hs[:, i, j]
            if np.isnan(x).all():  # land
                continue
            frame = regularize(pd.DataFrame({"hs": x}, index=times), step)
            frame.attrs = {"step_h": step_hours(step)}
            t = window_table(frame, PARAMS["criteria"], PARAMS["durations_h"], by="month")
            tables.append(t.assign(iy=i, ix=j))
    res = pd.concat(tables, ignore_index=True)
    res[["iy", "ix", "criterion", "duration_h", "period", *VALUES]].to_parquet(out)
    return time.perf_counter() - t0


# ---------------------------------------------------------------- the grids


def crop_files(n_sea: int, folder: Path) -> tuple[list[Path], int, tuple[int, int]]:
    """The two files cut to the rectangle from the north-west corner closest to ``n_sea`` sea
    points (at least 2 x 2: a grid has two axes)."""
    import xarray as xr

    dss = [xr.open_dataset(f) for f in FILES]
    sea = np.isfinite(np.concatenate([d["swh"].values for d in dss])).any(axis=0)
    cum = sea.cumsum(0).cumsum(1)  # sea points in [0:r+1, 0:c+1]
    cand = [(r, c) for r in range(1, sea.shape[0]) for c in range(1, sea.shape[1])]
    near = [rc for rc in cand if abs(int(cum[rc]) - n_sea) <= max(1, n_sea // 10)]
    # within 10 % of the count: the squarest rectangle (a grid, not a strip), then the smallest
    r, c = min(
        near or cand,
        key=lambda rc: (
            0 if near else abs(int(cum[rc]) - n_sea),
            max(rc) / min(rc),
            (rc[0] + 1) * (rc[1] + 1),
        ),
    )
    out = []
    for f, d in zip(FILES, dss, strict=True):
        p = folder / f"{f.stem}_{n_sea}.nc"
        d.isel(latitude=slice(0, r + 1), longitude=slice(0, c + 1)).to_netcdf(p)
        out.append(p)
        d.close()
    return out, int(cum[r, c]), (r + 1, c + 1)


def whole_process(args: list[str]) -> tuple[float, float, str]:
    """Wall and CPU seconds (user + system, the process and every process it started) of a
    command, and its stderr. CPU time is what another load on the machine changes least."""
    import resource

    def cpu() -> float:
        r = resource.getrusage(resource.RUSAGE_CHILDREN)
        return r.ru_utime + r.ru_stime

    c0, t0 = cpu(), time.perf_counter()
    res = subprocess.run(args, capture_output=True, text=True, check=False, cwd=ROOT)
    wall, used = time.perf_counter() - t0, cpu() - c0
    if res.returncode:
        sys.exit(f"failed: {' '.join(args)}\n{res.stderr}")
    return wall, used, res.stderr


def same_numbers(grid_nc: Path, plain: Path) -> int:
    """Every value of the plain loop equals the grid's at its point; the count compared."""
    import xarray as xr

    ds = xr.open_dataset(grid_nc)
    t = pd.read_parquet(plain)
    n = 0
    for v in VALUES:
        got = ds[v].sel(criterion="hs < 2").values  # (duration, period, lat, lon)
        d = {x: k for k, x in enumerate(ds["duration_h"].values)}
        p = {x: k for k, x in enumerate(ds["period"].values)}
        g = got[
            t["duration_h"].map(d).to_numpy(),
            t["period"].map(p).to_numpy(),
            t["iy"].to_numpy(),
            t["ix"].to_numpy(),
        ]
        a = t[v].to_numpy(dtype=float)
        ok = (a == g) | (np.isnan(a) & np.isnan(g))
        assert ok.all(), (v, int((~ok).sum()))
        n += ok.size
    return n


def engine_times(src, tmp: Path, params=PARAMS) -> tuple[float, float, float, float]:
    """In this process: every block here (wall [s], CPU [s]), on a 2-worker local cluster
    started for it (wall [s]), the cluster's start + stop alone (wall [s]). Also prints the
    cluster run's CPU (tasks + this process) over the in-process run's: CLUSTER_CPU_FACTOR."""
    from wxops.grid.engine import assemble, make_client, run_grid

    out, cpus = {}, {}
    for how in ("process", "cluster"):
        t0, c0 = time.perf_counter(), time.process_time()
        stats = run_grid(
            src,
            "windows",
            params,
            tmp / how,
            None if how == "process" else (lambda: make_client(2)),
            execution=how,
        )
        assemble(src, "windows", params, stats.parts_dir)
        out[how] = time.perf_counter() - t0
        here = time.process_time() - c0
        cpus[how] = here if how == "process" else here + stats.task_cpu_s
    cpu = cpus["process"]
    print(f"  (cluster CPU / in-process CPU: {cpus['cluster'] / cpu:.2f})", flush=True)
    t0 = time.perf_counter()
    with make_client(2) as client:
        client.run(lambda: None)
    return out["process"], cpu, out["cluster"], time.perf_counter() - t0


# ---------------------------------------------------------------- main


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="also 10,000 points x 10 years")
    ap.add_argument("--sizes", default="10,100,1000,3434", help="sea points per grid")
    ap.add_argument(
        "--synthetic",
        default=None,
        metavar="SIDE,YEARS",
        help="also, for the crossover only: the engine in process and on a cluster on a "
        "SIDE x SIDE synthetic grid of YEARS hourly (more work than the ERA-Interim grid)",
    )
    ap.add_argument("--plain-loop", nargs="+", metavar="OUT FILES", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.plain_loop:  # the plain loop's own process
        out, *files = args.plain_loop
        print(json.dumps({"s": plain_loop([Path(f) for f in files], Path(out))}))
        return

    from wxops.grid.engine import CLUSTER_PAYS_S
    from wxops.grid.source import open_grid

    py = sys.executable
    script = Path(py).with_name("wxops")  # the installed command, as a user runs it
    wx = [str(script)] if script.exists() else [py, "-c", "from wxops.cli import main; main()"]
    tmp = Path(tempfile.mkdtemp(prefix="wxops-compare-grid-"))
    print(
        f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at start; "
        f"grid windows {' '.join(OPTS)}; ERA-Interim daily, 61 days"
    )
    rows = []
    try:
        for n in (int(x) for x in args.sizes.split(",")):
            folder = tmp / str(n)
            folder.mkdir()
            files, n_sea, shape = (FILES, 3434, (87, 107)) if n >= 3434 else crop_files(n, folder)
            db = folder / "w.duckdb"
            whole_process([*wx, "--db", str(db), "grid", "add", "g", *map(str, files)])
            nc = folder / "g.nc"
            w_grid, c_grid, err = whole_process(
                [*wx, "--db", str(db), "grid", "windows", "g", *OPTS]
                + ["--out", str(nc), "--no-progress"]
            )
            where = "cluster" if "on the cluster" in err else "process"
            w_plain, c_plain, _ = whole_process(
                [py, __file__, "--plain-loop", str(folder / "plain.parquet"), *map(str, files)]
            )
            compared = same_numbers(nc, folder / "plain.parquet")
            e_proc, e_cpu, e_clu, start_stop = engine_times(open_grid(files, name="g"), folder)
            rows.append(
                {
                    "sea_points": n_sea,
                    "grid": f"{shape[0]}x{shape[1]}",
                    "wxops_s": w_grid,
                    "auto": where,
                    "plain_s": w_plain,
                    "plain/wxops": w_plain / w_grid,
                    "wxops_cpu_s": c_grid,
                    "plain_cpu_s": c_plain,
                    "cpu plain/wxops": c_plain / c_grid,
                    "in_process_s": e_proc,
                    "in_process_cpu_s": e_cpu,
                    "cluster_s": e_clu,
                    "start_stop_s": start_stop,
                    "equal_values": compared,
                }
            )
            r = rows[-1]
            print(
                f"{n_sea:5d} sea points ({r['grid']}): wxops grid {w_grid:6.1f} s whole process "
                f"(blocks {where}), plain loop {w_plain:6.1f} s: plain/wxops {w_plain / w_grid:.2f} "
                f"(goal >= 1: {'ok' if w_plain >= w_grid else 'MISSED'}); CPU {c_grid:.1f} s against "
                f"{c_plain:.1f} s: {c_plain / c_grid:.2f}; engine in process "
                f"{e_proc:.1f} s, on a 2-worker cluster {e_clu:.1f} s (start+stop {start_stop:.1f} s); "
                f"{compared} values equal",
                flush=True,
            )
        if args.synthetic:
            rows.append(_synthetic_row(args.synthetic, tmp))
        _crossover(rows, CLUSTER_PAYS_S)
        if args.full:
            _full(tmp)
        print(f"load average at the end: {os.getloadavg()[0]:.1f}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _crossover(rows: list[dict], pays_s: float) -> None:
    """Where the cluster run gets ahead of the in-process run, in CPU seconds of in-process work
    (what ``auto`` projects from its first blocks)."""
    print()
    print(pd.DataFrame(rows).to_string(index=False, float_format=lambda x: f"{x:.2f}"))
    x = np.array([r["in_process_cpu_s"] for r in rows])
    gain = np.array([r["in_process_s"] - r["cluster_s"] for r in rows])
    order = np.argsort(x)
    x, gain = x[order], gain[order]
    up = np.flatnonzero((gain[:-1] <= 0) & (gain[1:] > 0))
    if up.size:
        k = int(up[0])  # linear between the last size behind and the first ahead
        cross = x[k] + (x[k + 1] - x[k]) * (-gain[k]) / (gain[k + 1] - gain[k])
        text = f"measured crossover: about {cross:.0f} CPU s of in-process work"
    elif (gain > 0).all():
        text = f"the cluster was ahead at every size (from {x[0]:.1f} s of work)"
    else:
        text = f"the cluster was behind at every size (up to {x[-1]:.1f} s of work)"
    print(
        f"\n{text}; wxops grid (auto) hands the blocks to a cluster when its first blocks "
        f"project more than CLUSTER_PAYS_S = {pays_s:.0f} CPU s in process for the rest"
    )


def _synthetic_row(spec: str, tmp: Path) -> dict:
    """The engine's two executions on a synthetic grid (benchmarks/grid.py's), for the crossover."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from grid import PARAMS as P10
    from grid import base_series

    from wxops.grid.source import synthetic_grid

    side, years = (int(x) for x in spec.split(","))
    src = synthetic_grid(base_series(years, tmp), (side, side), seed=1)
    e_proc, e_cpu, e_clu, start_stop = engine_times(src, tmp, P10)
    print(
        f"{side * side:5d} synthetic points x {years} years hourly: engine in process {e_proc:.1f} s "
        f"({e_cpu:.1f} CPU s), on a 2-worker cluster {e_clu:.1f} s (start+stop {start_stop:.1f} s)",
        flush=True,
    )
    return {
        "sea_points": side * side,
        "grid": f"{side}x{side}, {years} y",
        "in_process_s": e_proc,
        "in_process_cpu_s": e_cpu,
        "cluster_s": e_clu,
        "start_stop_s": start_stop,
    }


def _full(tmp: Path, side: int = 100, years: int = 10) -> None:
    """``side`` x ``side`` points (10,000) x ``years`` (10) hourly, synthetic from the ERA5 point
    hindcast, run as ``wxops grid`` runs it (``auto``)."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from grid import PARAMS as P10
    from grid import base_series, plain_site_loop, site_kernel_per_point

    from wxops.grid.engine import make_client, run_grid
    from wxops.grid.source import synthetic_grid

    base = base_series(years, tmp)
    src = synthetic_grid(base, (side, side), seed=1)
    n = side * side
    t0 = time.perf_counter()
    stats = run_grid(src, "windows", P10, tmp / "full", lambda: make_client(2), execution="auto")
    wall = time.perf_counter() - t0
    rng = np.random.default_rng(7)
    sample = [(int(i), int(j)) for i, j in rng.integers(0, side, size=(30, 2))]
    (kern, _), frames = site_kernel_per_point(src, sample)
    worker_pp = wall * 2 / n if "cluster" in stats.execution else wall / n
    plain, _ = plain_site_loop(frames, tmp)
    print(
        f"\n{n:,} points x {years} years hourly: {wall:.1f} s wall ({stats.execution}); "
        f"{1000 * worker_pp:.1f} ms worker-time per point against the site kernel's "
        f"{1000 * kern:.1f} ms: ratio {worker_pp / kern:.2f} (goal <= 2: "
        f"{'ok' if worker_pp / kern <= 2 else 'MISSED'}); plain per-point loop over the site "
        f"API {1000 * plain:.1f} ms per point ({plain * n:.0f} s for the grid, "
        f"{plain * n / wall:.1f}x the grid's wall time)"
    )


if __name__ == "__main__":
    main()
