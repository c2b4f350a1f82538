"""Benchmark of the fleet campaign simulation (docs/methods.md 9) against the hour-by-hour reference.

Run: ``python benchmarks/fleet.py`` from the repository root. Prints, on 40 years of
synthetic hourly data with gaps (benchmarks/simulate.py's record):

* 60 items, capacity 4, two vessels, daily starts (~14,600): seconds (goal < 5 s);
* the same with hourly starts (~350,000): seconds (goal < 60 s) and peak traced memory
  (goal < 2 GB);
* the hour-by-hour reference of the tests (tests/fleet_reference.py) on a subset of the daily
  starts, scaled to all of them, the ratio (goal >= 100x), and a check that both agree
  exactly on that subset (reason, duration, hours per vessel and state);
* the shipped feeder example (data/examples/campaign_fleet.toml), daily starts.
"""

from __future__ import annotations

import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from fleet_reference import STATES, reference
from simulate import synthetic

from wxops.activities.fleet.io import load_fleet, parse_fleet
from wxops.activities.fleet.simulate import simulate_fleet
from wxops.activities.starts import select_starts

SPEC = {
    "name": "60 items, two vessels",
    "port": {"distance_nm": 60},
    "vessel": [
        {
            "name": "a",
            "speed_kn": 10,
            "capacity": 4,
            "transit_limits": {"hs_max": 3.0, "wind_speed_max": 18},
            "rates": {"working": 180000, "waiting": 150000, "transit": 160000, "port": 120000},
            "fuel_t_per_day": {"working": 12, "waiting": 6, "transit": 30, "port": 3},
            "mobilisation": 750000,
        },
        {
            "name": "b",
            "speed_kn": 9,
            "capacity": 4,
            "mobilisation_h": 48,
            "transit_limits": {"hs_max": 2.8},
            "transit_mode": "continuous",
            "rates": {"working": 150000, "waiting": 120000, "transit": 130000, "port": 100000},
            "fuel_t_per_day": {"working": 10, "waiting": 5, "transit": 26, "port": 3},
            "mobilisation": 600000,
        },
    ],
    "items": {
        "count": 60,
        "load": {"duration_h": 6},
        "activity": [
            {"name": "position", "duration_h": 6, "limits": {"hs_max": 2.5}},
            {
                "name": "upend",
                "duration_h": 4,
                "contingency_h": 2,
                "limits": {"hs_max": 2.0, "wind_speed_max": 14},
            },
            {
                "name": "pile",
                "duration_h": 14,
                "contingency_h": 6,
                "limits": {"hs_max": 2.2, "wind_speed_max": 15},
            },
            {"name": "move", "duration_h": 4, "mode": "interruptible", "limits": {"hs_max": 2.5}},
        ],
    },
}


def main() -> None:
    series = synthetic(40)
    fleet = parse_fleet(SPEC)
    daily = select_starts(series.index, "daily")
    hourly = select_starts(series.index, "hourly")
    print(
        f"record: {len(series)} hourly steps (40 years, with gaps); {fleet.n_items} items, "
        f"capacity 4, {len(fleet.vessels)} vessels"
    )

    t = time.perf_counter()
    res = simulate_fleet(series, fleet, starts=daily)
    t_daily = time.perf_counter() - t
    print(
        f"daily starts:  {len(daily):7d} starts in {t_daily:6.2f} s (goal < 5 s); "
        f"censored {res.n_censored_end} end, {res.n_censored_gap} gap"
    )

    tracemalloc.start()
    t = time.perf_counter()
    simulate_fleet(series, fleet, starts=hourly)
    t_hourly = time.perf_counter() - t
    peak = tracemalloc.get_traced_memory()[1] / 2**30
    tracemalloc.stop()
    print(
        f"hourly starts: {len(hourly):7d} starts in {t_hourly:6.2f} s (goal < 60 s); "
        f"peak traced memory {peak:.2f} GB (goal < 2 GB)"
    )

    # The reference on a subset of the daily starts (spread over the record), scaled.
    pos = np.linspace(0, len(daily) - 1, 12).astype(int)
    idx = series.index.get_indexer(daily[pos])
    cols = {c: series[c].tolist() for c in ("hs", "wind_speed")}
    t = time.perf_counter()
    ref = reference(SPEC, cols, 1.0, list(idx))
    t_ref = (time.perf_counter() - t) / len(pos) * len(daily)
    agree = 0
    for j, r in zip(pos, ref):
        same = res.reason[j] == r["reason"]
        if same and not r["reason"]:
            same = res.duration_h[j] == r["completion"] - idx[list(pos).index(j)]
            for i, v in enumerate(res.vessels):
                same &= all(res.state_h[i, k, j] == r["state"][v][s] for k, s in enumerate(STATES))
        agree += bool(same)
    print(
        f"reference (hour by hour): {t_ref:8.1f} s for the daily starts (scaled from {len(pos)}); "
        f"ratio {t_ref / t_daily:.0f}x (goal >= 100x); agreement {agree}/{len(pos)} starts exactly "
        f"({sum(not r['reason'] for r in ref)} of them complete, the rest censored)"
    )

    ex = load_fleet(ROOT / "data" / "examples" / "campaign_fleet.toml")
    t = time.perf_counter()
    simulate_fleet(series, ex, starts=daily)
    print(
        f"feeder example (jack-up + feeder, 60 monopiles), daily starts: {time.perf_counter() - t:.2f} s"
    )


if __name__ == "__main__":
    main()
