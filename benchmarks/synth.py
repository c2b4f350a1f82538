"""Benchmark of the synthetic-record generator (docs/methods.md 14).

Run: ``python benchmarks/synth.py [STORE]`` from the repository root. Fits the model on an hourly
record of 3 variables (the ERA5 point record of the real-data folder: Hs, Tp, wave direction,
11 years; or STORE's site ``era5``), then generates and stores 1,000 synthetic years hourly
(``run_synthetic``, one transaction, block by block), and prints:

* the time to generate and store them [s] (goal: under 60 s on 2 cores; wall time, and the CPU
  time of all the process's threads, which is what a shared machine cannot inflate) and the
  process's peak resident memory [MB] (goal: under 1 GB);
* the generation alone against the plain step-by-step VAR recursion of the tests
  (``simulate_loop``, timed on 20,000 steps and scaled): the ratio;
* the check's score and its groups (the Monte Carlo test of docs/methods.md 14).
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from helpers import peak_rss_mb

from wxops.weather.ingest import ingest_files
from wxops.weather.store import Store
from wxops.weather.synth.simulate import simulate_blocks
from wxops.weather.synth.site import check_site, fit_site
from wxops.weather.synth.storage import run_synthetic
from wxops.weather.synth.var import simulate_loop

REAL = Path(__file__).resolve().parents[2] / "shared" / "data" / "real"
ERA5 = "era5-point/ERA5_lon109.94_lat15.51_20000101_20101231.csv"
YEARS = 1000


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        path = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(d) / "bench.duckdb"
        store = Store(path)
        if "era5" not in set(store.sites()["site"]):
            real = next(p for p in (REAL, Path("/work/shared/data/real")) if p.is_dir())
            ingest_files(store, [real / ERA5], site="era5", kind="hindcast", progress=False)
        t0 = time.perf_counter()
        _, model = fit_site(store, "era5", variables=["hs", "tp", "wave_dir"], order_max=24)
        t_fit = time.perf_counter() - t0
        print(
            f"fit: VAR({model.var.order}) on {', '.join(model.columns)}, "
            f"{model.record['years']:.1f} years hourly, {t_fit:.1f} s"
        )
        t0, c0 = time.perf_counter(), time.process_time()
        rep = run_synthetic(store, "era5", years=YEARS, seed=1, dataset="bench1000")
        t_run, c_run = time.perf_counter() - t0, time.process_time() - c0
        print(
            f"generate and store {YEARS} synthetic years hourly of 3 variables: {t_run:.1f} s "
            f"wall, {c_run:.1f} s CPU of all threads ({rep.n_steps:,} steps; goal < 60 s on 2 "
            f"cores); peak RSS {peak_rss_mb():.0f} MB (goal < 1024)"
        )
        # generation alone against the plain recursion (same innovations per step)
        t0 = time.perf_counter()
        n_gen = 0
        for block in simulate_blocks(model, 100, seed=2):
            n_gen += block.time.size
        t_gen = (time.perf_counter() - t0) / n_gen
        e = np.random.default_rng(0).standard_normal((20_000, model.var.k))
        t0 = time.perf_counter()
        simulate_loop(model.var, e)
        t_loop = (time.perf_counter() - t0) / e.shape[0]
        print(
            f"generation: {t_gen * 1e6:.2f} us/step (transform included) against the plain "
            f"recursion's {t_loop * 1e6:.2f} us/step (VAR only): {t_loop / t_gen:.0f}x"
        )
        t0 = time.perf_counter()
        res = check_site(store, "era5", "bench1000")
        print(
            f"check: {res.n_blocks} blocks of {res.block_steps} steps in "
            f"{time.perf_counter() - t0:.1f} s; score {res.score:.1%}"
        )
        for _, g in res.groups.iterrows():
            print(f"  {g['group']:<13} {g['passed']:>4} of {g['of']:<4} {g['share']:.1%}")
        store.close()


if __name__ == "__main__":
    main()
