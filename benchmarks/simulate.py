"""Benchmark of wxops.activities.simulate against the plain hour-by-hour reference of the tests.

Run: ``python benchmarks/simulate.py`` from the repository root. Prints:

* 20-activity network (continuous / interruptible / independent, with parallel
  branches), every hourly start over 40 years of synthetic hourly data with
  gaps (~350,000 starts): seconds, and peak traced memory (goal < 1 s, < 2 GB);
* the same with daily starts (goal < 0.1 s);
* the hour-by-hour reference (tests/simulate_reference.py) timed on a subset of
  starts, scaled to all starts, the ratio (goal >= 100x), and a check that
  both give identical durations on that subset;
* a 60-repeat campaign (302 activities), daily starts (goal < 5 s);
* docs/methods.md 8: the same 20 activities with daylight, working hours, a back-to-back
  group and one restart rule, every hourly start: < 2 s, within 3x the plain
  network, >= 100x the hour-by-hour reference (tests/simulate_reference.py), and
  identical to it on a subset of starts.
"""

from __future__ import annotations

import importlib.util
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]

from wxops.activities.network import load_network, parse_network
from wxops.activities.simulate import simulate
from wxops.activities.starts import select_starts


def _reference_module():
    """tests/simulate_reference.py (the plain hour-by-hour reference), importable with tests/."""
    sys.path.insert(0, str(ROOT / "tests"))
    spec = importlib.util.spec_from_file_location(
        "simulate_reference", ROOT / "tests" / "simulate_reference.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def synthetic(years: int = 40, seed: int = 7) -> pd.DataFrame:
    """Hourly hs / tp / wind_speed with a seasonal cycle, AR(1) storms and gaps."""
    rng = np.random.default_rng(seed)
    idx = pd.date_range(
        "1980-01-01", periods=int(years * 365.25 * 24), freq="h", tz="UTC", name="time"
    )
    n = len(idx)
    season = 1.0 + 0.45 * np.cos(2 * np.pi * (idx.day_of_year.to_numpy() - 15) / 365.25)
    e = rng.normal(size=n)
    x = np.empty(n)
    x[0] = 0.0
    phi = 0.995  # hourly persistence: storms last days
    # AR(1) by the closed-form filter on blocks keeps this setup fast.
    from scipy.signal import lfilter

    x = lfilter([np.sqrt(1 - phi**2)], [1, -phi], e)
    hs = np.exp(0.25 + 0.5 * x) * season
    wind = 3.0 + 3.2 * hs + rng.normal(0, 1.5, n)
    tp = 4.0 + 2.2 * np.sqrt(hs) + rng.normal(0, 0.8, n)
    df = pd.DataFrame({"hs": hs, "tp": tp, "wind_speed": np.abs(wind)}, index=idx)
    # Gaps: 2,000 short (1-5 h, filled) and 60 long (1-20 days, not filled).
    for k, lo, hi in ((2000, 1, 6), (60, 24, 480)):
        starts = rng.integers(0, n - hi, k)
        for s, ln in zip(starts, rng.integers(lo, hi, k)):
            df.iloc[s : s + ln] = np.nan
    df.attrs["step_h"] = 1.0
    return df


def network_20() -> dict:
    acts = [
        {"name": "mobilise", "duration_h": 24},
        {
            "name": "load-out",
            "duration_h": 12,
            "contingency_h": 6,
            "limits": {"wind_speed_max": 15},
        },
        {"name": "sea-fasten", "duration_h": 8},
        {
            "name": "transit",
            "duration_h": 30,
            "mode": "interruptible",
            "limits": {"hs_max": 3.5, "wind_speed_max": 20},
        },
        {
            "name": "survey",
            "duration_h": 12,
            "mode": "interruptible",
            "limits": {"hs_max": 2.5},
            "after": ["mobilise"],
        },
        {
            "name": "anchor",
            "duration_h": 10,
            "contingency_h": 5,
            "limits": {"hs_max": 2.5},
            "after": ["transit", "survey"],
        },
        {"name": "ballast", "duration_h": 6},
        {
            "name": "rig",
            "duration_h": 6,
            "contingency_h": 6,
            "limits": {"hs_max": 2.0, "wind_speed_max": 15},
        },
        {
            "name": "lift 1",
            "duration_h": 8,
            "contingency_h": 8,
            "limits": {"hs_max": 1.8, "wind_speed_max": 12, "tp_min": 5},
        },
        {"name": "set-down 1", "duration_h": 4, "contingency_h": 4, "limits": {"hs_max": 2.0}},
        {"name": "grout 1", "duration_h": 12, "mode": "interruptible", "limits": {"hs_max": 2.5}},
        {
            "name": "lift 2",
            "duration_h": 8,
            "contingency_h": 8,
            "limits": {"hs_max": 1.8, "wind_speed_max": 12, "tp_min": 5},
            "after": ["set-down 1"],
        },
        {"name": "set-down 2", "duration_h": 4, "contingency_h": 4, "limits": {"hs_max": 2.0}},
        {"name": "grout 2", "duration_h": 12, "mode": "interruptible", "limits": {"hs_max": 2.5}},
        {
            "name": "hook-up",
            "duration_h": 36,
            "mode": "interruptible",
            "limits": {"wind_speed_max": 18},
            "after": ["grout 1", "grout 2"],
        },
        {
            "name": "ROV check",
            "duration_h": 6,
            "contingency_h": 3,
            "limits": {"hs_max": 3.0},
            "after": ["set-down 2"],
        },
        {"name": "de-ballast", "duration_h": 6, "after": ["ROV check"]},
        {
            "name": "recover anchors",
            "duration_h": 10,
            "contingency_h": 5,
            "limits": {"hs_max": 2.5},
            "after": ["hook-up", "de-ballast"],
        },
        {"name": "return", "duration_h": 30, "mode": "interruptible", "limits": {"hs_max": 4.5}},
        {"name": "demobilise", "duration_h": 12},
    ]
    return {"name": "benchmark 20", "activity": acts}


def network_20_calendar() -> dict:
    """network_20 with docs/methods.md 8 constraints: lift 2 in civil daylight and back to back with
    set-down 2, the ROV check in daylight, a 06:00-18:00 shift (Europe/Oslo) for the hook-up
    crew, and lift 1 giving up after 48 h (back to port, 12 h, then transit again)."""
    spec = network_20()
    by = {a["name"]: a for a in spec["activity"]}
    by["lift 1"].update(max_wait_h=48, on_timeout="restart:transit", restart_delay_h=12)
    by["lift 2"].update(daylight="civil", group="lift-2")
    by["ROV check"].update(daylight=True)
    by["set-down 2"].update(group="lift-2")
    by["hook-up"].update(hours="06:00-18:00")
    spec["tz"] = "Europe/Oslo"
    spec["name"] = "benchmark 20, calendars"
    return spec


def best_of(fn, repeat: int = 3) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    t0 = time.perf_counter()
    df = synthetic()
    print(
        f"synthetic hourly series: {len(df):,} steps ({len(df) / 8766:.1f} years), "
        f"{df['hs'].isna().mean():.1%} missing; built in {time.perf_counter() - t0:.1f} s"
    )
    spec = network_20()
    net = parse_network(spec)
    hourly = select_starts(df.index, "hourly")
    daily = select_starts(df.index, "daily")

    t_h, res = best_of(lambda: simulate(df, net, starts=hourly))
    tracemalloc.start()
    simulate(df, net, starts=hourly)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    print(
        f"20 activities, hourly starts ({len(hourly):,}): {t_h:.3f} s  (goal < 1 s); "
        f"peak traced memory {peak / 2**20:.0f} MiB (goal < 2048); "
        f"{res.n_censored} censored, P50 {np.nanmedian(res.duration_h):.0f} h"
    )
    t_d, _ = best_of(lambda: simulate(df, net, starts=daily), repeat=7)
    print(f"20 activities, daily starts ({len(daily):,}): {t_d:.3f} s  (goal < 0.1 s)")

    ref = _reference_module()
    cols = {c: df[c].to_list() for c in ("hs", "tp", "wind_speed")}
    t1 = time.perf_counter()
    filled = {k: ref.ref_fill_h(v, 1.0, 6.0) for k, v in cols.items()}
    t_fill = time.perf_counter() - t1
    rng = np.random.default_rng(1)
    sub = sorted(rng.choice(len(df) - 24 * 60, 200, replace=False).tolist())
    t1 = time.perf_counter()
    got = ref.reference(spec, filled, 1.0, sub, max_gap_h=None)  # filled above, once
    t_ref = time.perf_counter() - t1
    per = t_ref / len(sub)
    fast = simulate(df, net, starts=df.index[sub])
    want = np.array([np.nan if g is None else g - s for g, s in zip(got, sub)], dtype=float)
    same = np.array_equal(fast.duration_h, want, equal_nan=True)
    scaled = t_fill + per * len(hourly)
    print(
        f"hour-by-hour reference: {per * 1e3:.2f} ms per start on {len(sub)} starts "
        f"(+ {t_fill:.2f} s gap filling) -> {scaled:,.0f} s for all hourly starts; "
        f"ratio {scaled / t_h:,.0f}x (goal >= 100x); identical on the subset: {same}"
    )

    # docs/methods.md 8: calendars, a group and a restart rule.
    df.attrs.update(lat=56.5, lon=3.2)
    cspec = network_20_calendar()
    cnet = parse_network(cspec)
    t1 = time.perf_counter()
    rcal = simulate(df, cnet, starts=hourly)
    t_first = time.perf_counter() - t1
    t_cal, rcal = best_of(lambda: simulate(df, cnet, starts=hourly))
    n_restart = int((rcal.reason == "restarts").sum())
    print(
        f"20 activities with daylight, hours, a group and a restart, hourly starts: {t_cal:.3f} s "
        f"(first call {t_first:.3f} s with the daylight/hours masks; goal < 2 s); "
        f"{t_cal / t_h:.2f}x the plain network (goal <= 3x); censored {rcal.n_censored} "
        f"(end {rcal.n_censored_by('end')}, gap {rcal.n_censored_by('gap')}, restarts {n_restart}); "
        f"P50 {np.nanmedian(rcal.duration_h):.0f} h, calendar_h P50 {np.nanmedian(rcal.calendar_h):.0f} h"
    )
    sub_c = sub[:40]
    t1 = time.perf_counter()
    got_c = ref.reference(
        cspec, filled, 1.0, sub_c, max_gap_h=None, t_first=str(df.index[0]), lat=56.5, lon=3.2
    )
    per_c = (time.perf_counter() - t1) / len(sub_c)
    fast_c = simulate(df, cnet, starts=df.index[sub_c])
    want_c = np.array([np.nan if g is None else g - s for g, s in zip(got_c, sub_c)], dtype=float)
    same_c = np.array_equal(fast_c.duration_h, want_c, equal_nan=True)
    scaled_c = t_fill + per_c * len(hourly)
    print(
        f"hour-by-hour reference with calendars and restarts: {per_c * 1e3:.1f} ms per start -> "
        f"{scaled_c:,.0f} s for all hourly starts; ratio {scaled_c / t_cal:,.0f}x (goal >= 100x); "
        f"identical on {len(sub_c)} starts: {same_c}"
    )

    camp = load_network(ROOT / "data" / "examples" / "network_campaign.toml")
    t_c, rc = best_of(lambda: simulate(df, camp, starts=daily), repeat=2)
    print(
        f"campaign, {len(camp)} activities (60 repeats), daily starts ({len(daily):,}): "
        f"{t_c:.3f} s (goal < 5 s); P50 {np.nanmedian(rc.duration_h):.0f} h, "
        f"{rc.n_censored} censored"
    )


if __name__ == "__main__":
    main()
