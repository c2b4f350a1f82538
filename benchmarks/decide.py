"""Benchmark of campaigns decided on forecasts (docs/methods.md 13) against the plain-loop reference.

Run: ``python benchmarks/decide.py`` from the repository root (``--realisations R`` to change
the 200). On the bundled NORA10 hindcast (22 years, 3-hourly), daily starts, a 6-activity
network, synthetic forecasts issued every 12 h (log error s0=0.15, s1=0.05, rho=0.8), prints:

* the decided run of R = 200 realisations: wall and CPU seconds (goal < 60 s on 2 cores);
* one perfect-foresight simulation (the median of 5) and the ratio per realisation
  (goal: a realisation within 20x of it);
* the plain-loop reference (tests/decide_reference.py, with a bisect for the issue lookup, a
  faster baseline than its scan) timed on a subset of starts of one realisation, scaled to
  all starts and realisations, the ratio (goal >= 100x), and a check that both give the same
  reasons, durations, exceedances, aborts and lost hours on that subset;
* peak traced memory for R = 4 and R = 40 (memory is bounded by the realisation in flight:
  only the per-start outcomes grow with R);
* monotonicity in alpha (0.6 .. 1.0, 20 realisations): exceedance probability and P50.

Times are wall and CPU: on a shared machine the CPU time is the one to judge.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import tempfile
import time
import tomllib
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

from wxops.activities.decide import ErrorModel, SyntheticForecasts, decide, prepare
from wxops.activities.decide.run import sweep
from wxops.activities.network import parse_network
from wxops.activities.simulate import simulate
from wxops.activities.starts import select_starts

NETWORK = """
name = "six"
[[activity]]
name = "load-out"
duration_h = 12
contingency_h = 6
limits = { wind_speed_max = 15 }
[[activity]]
name = "transit"
duration_h = 24
mode = "interruptible"
limits = { hs_max = 3.5 }
[[activity]]
name = "approach"
duration_h = 6
contingency_h = 6
limits = { hs_max = 2.5, wind_speed_max = 15 }
[[activity]]
name = "lift"
duration_h = 9
contingency_h = 9
limits = { hs_max = 2.0, wind_speed_max = 12 }
[[activity]]
name = "set-down"
duration_h = 6
contingency_h = 3
limits = { hs_max = 2.0 }
[[activity]]
name = "return"
duration_h = 24
mode = "interruptible"
limits = { hs_max = 4.5 }
"""


def _reference_module():
    sys.path.insert(0, str(ROOT / "tests"))
    spec = importlib.util.spec_from_file_location(
        "decide_reference", ROOT / "tests" / "decide_reference.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _clock():
    return time.perf_counter(), time.process_time()


def _since(t):
    w, c = _clock()
    return w - t[0], c - t[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--realisations", type=int, default=200)
    args = ap.parse_args()
    from wxops.bundled import BUNDLED
    from wxops.weather.store import Store

    with tempfile.TemporaryDirectory() as d:
        store = Store(Path(d) / "b.duckdb")
        next(b for b in BUNDLED if b.site == "nora10").ingest(store)
        series = store.series("nora10")
        store.close()
    spec = tomllib.loads(NETWORK)
    net = parse_network(spec)
    starts = select_starts(series.index)
    fc = SyntheticForecasts(ErrorModel(0.15, 0.05, 0.8, 0.0), issue_every_h=12.0, seed=1)
    r_all = args.realisations
    print(
        f"NORA10 {series.index[0]:%Y-%m-%d} .. {series.index[-1]:%Y-%m-%d} "
        f"({len(series)} steps of 3 h), {len(starts)} daily starts, 6 activities, "
        f"{r_all} realisations, forecasts every 12 h"
    )
    simulate(series, net, starts=starts)  # warm up imports and caches
    times = []
    for _ in range(5):
        t = _clock()
        simulate(series, net, starts=starts)
        times.append(_since(t))
    perf_w, perf_c = np.median([x[0] for x in times]), np.median([x[1] for x in times])
    print(f"perfect foresight, one simulation: {perf_w:.3f} s wall, {perf_c:.3f} s CPU")

    t = _clock()
    res = decide(series, net, fc, starts=starts, realisations=r_all, alpha=0.8)
    w, c = _since(t)
    per_w, per_c = w / r_all, c / r_all
    print(
        f"decided, {r_all} realisations: {w:.1f} s wall, {c:.1f} s CPU (goal < 60 s); "
        f"per realisation {per_c * 1e3:.0f} ms CPU = {per_c / perf_c:.1f}x one perfect-foresight "
        f"simulation (goal <= 20x; wall {per_w / perf_w:.1f}x)"
    )
    s = res.summary(by="all").iloc[0]
    print(
        f"  all starts: P50 {s.p50_h:.0f} h (perfect {s.p50_h_perfect:.0f} h), P90 {s.p90_h:.0f} h "
        f"(perfect {s.p90_h_perfect:.0f} h), paired d_P50 {s.d_p50_h:.0f} h, P(exceedance) per "
        f"start {s.p_exceed_start:.3f}, lost opportunity {s.lost_opportunity_h_mean:.1f} h"
    )

    # the plain-loop reference on a subset of starts of realisation 0
    ref = _reference_module()
    ctx, _perfect, _ = prepare(series, net, fc, starts=starts, alpha=0.8)
    fset = fc.realise(ctx.frame, ctx.step_h, 0, ctx.horizon, ctx.lead_steps)
    sub = np.arange(0, len(starts), max(len(starts) // 30, 1))
    cols = {c: list(series[c].to_numpy(dtype=float)) for c in ("hs", "wind_speed")}
    values = {v: fset.values[v].tolist() for v in ("hs", "wind_speed")}
    t = _clock()
    out = ref.reference_decide(
        spec,
        cols,
        3.0,
        [int(i) for i in ctx.start_idx[sub]],
        [int(i) for i in fset.issues],
        [int(i) for i in fset.cover],
        values,
        alpha=0.8,
        issue_lookup="bisect",
    )
    rw, rc = _since(t)
    scale = len(starts) * r_all / sub.size
    print(
        f"plain-loop reference: {sub.size} starts of one realisation in {rc:.2f} s CPU, scaled "
        f"to {len(starts)} starts x {r_all} realisations: {rc * scale:.0f} s CPU; the kernel is "
        f"{rc * scale / c:.0f}x faster (goal >= 100x; wall {rw * scale / w:.0f}x)"
    )
    one = decide(series, net, fc, starts=starts[sub], realisations=1, alpha=0.8)
    same = (
        list(one.reason[0]) == [o["reason"] for o in out]
        and all(
            (o["completion"] is None and np.isnan(d)) or (o["completion"] - t0) * 3.0 == d
            for o, d, t0 in zip(out, one.duration_h[0], ctx.start_idx[sub])
        )
        and list(one.n_exceed[0]) == [o["n_exceed"] for o in out]
        and list(one.n_abort[0]) == [o["n_abort"] for o in out]
        and list(one.lost_h[0]) == [o["lost"] * 3.0 for o in out]
    )
    print(f"  identical to the reference on the subset: {same}")

    peaks = {}
    for r in (4, 40):
        tracemalloc.start()
        decide(series, net, fc, starts=starts, realisations=r, alpha=0.8)
        peaks[r] = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
    print(
        f"peak traced memory: {peaks[4]:.0f} MiB with 4 realisations, {peaks[40]:.0f} MiB with "
        f"40 (per-start outcomes ~{len(starts) * 36 / 2**20:.2f} MiB per realisation)"
    )

    values_a = [0.6, 0.7, 0.8, 0.9, 1.0]
    t = _clock()
    table, _ = sweep(series, net, fc, "alpha", values_a, by="all", starts=starts, realisations=20)
    w, c = _since(t)
    t = table[table["period"] == "all"]
    print(f"alpha sweep, 20 realisations ({c:.1f} s CPU):")
    for row in t.itertuples():
        print(
            f"  alpha {row.value:.2f}: P(exceedance) per start {row.p_exceed_start:.3f}, "
            f"P50 {row.p50_h:.0f} h, P90 {row.p90_h:.0f} h, lost {row.lost_opportunity_h_mean:.1f} h"
        )
    mono = bool(np.all(np.diff(t["p_exceed_start"]) > 0) and np.all(np.diff(t["p50_h"]) <= 0))
    print(f"  lowering alpha lowers P(exceedance) and raises P50: {mono}")


if __name__ == "__main__":
    main()
