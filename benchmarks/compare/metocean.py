"""Peer comparison: our waiting times vs metocean-stats' ``weather_window_length`` on real records.

docs/methods.md 2.5 says that on a gap-free hourly record our waits equal those of
metocean-stats 1.2 (``metocean_stats.stats.general.weather_window_length``),
which reports ``wait + duration`` in days. This script checks it on

1. ERA5 point 15.5N 109.9E, 2000-2010, hourly, gap-free (the METHODS case), and
2. NORA10, 1958-1979, 3-hourly, gap-free (a case where the definitions differ
   slightly, to show the differences are understood),

for several Hs limits and window lengths, for the whole year and for January
and July, and prints mean / P10 / P50 / P90 side by side with the difference.

How the two definitions line up (read from metocean-stats' source):

- window start: theirs ``sum(hs[i:i+od] < thr) == od`` with ``od =
  int(duration / timestep)`` (floor); ours ``n = ceil(d/dt)`` steps all calm.
  Equal when the duration is a whole number of steps (all cases here).
- wait at step t: theirs counts, for each step up to the last window start, the
  steps to the next window start; ours ``k dt`` to the first window start at or
  after t. Equal. Steps after the last window start: theirs dropped, ours
  censored (not averaged). Equal.
- units: theirs ``(wait + duration) / 24`` days; we compare ``(ours + d) / 24``.
  Mean and numpy-linear percentiles commute with that affine map.
- month: both take the month of the step t itself.
- NaN: theirs treats a missing value as "not calm"; ours as a gap (segments).
  No NaN in these records, so no difference.
- Known difference, 3-hourly only: for the steps before the FIRST window of the
  record, metocean-stats appends the first wait as a number of steps rather
  than hours (``wt.append(diff)`` without ``* timestep``); with ``timestep = 3``
  that one value is 3x too small. It changes the mean of the periods holding
  the record's first step (the whole record and January) and can move a
  percentile there by one order statistic. The script emulates the slip on our
  waits and shows that the difference then vanishes; none in the hourly case.

Run: ``python benchmarks/compare/metocean.py`` (needs metocean-stats).
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))  # the tests' independent NORA10 read (helpers.py)

from helpers import nora10_hs

from wxops.weather.windows import window_table

# the real data beside the repository, or where WXOPS_REAL_DATA says (a worktree)
REAL = Path(os.environ.get("WXOPS_REAL_DATA") or ROOT.parent / "shared" / "data" / "real")


def era5() -> pd.DataFrame:
    d = pd.read_csv(
        REAL / "era5-point" / "ERA5_lon109.94_lat15.51_20000101_20101231.csv",
        comment="#",
        index_col=0,
        parse_dates=True,
    )
    df = pd.DataFrame({"hs": d["swh"].astype(float)})
    df.index = pd.DatetimeIndex(df.index, name="time").tz_localize("UTC")
    df.attrs["step_h"] = 1.0
    return df


def nora10() -> pd.DataFrame:
    df = nora10_hs(REAL / "nora10" / "NORA_test.txt")
    df.attrs["step_h"] = 3.0
    return df


def _waits(df, thr, d, month, slip=False):
    """Our uncensored waits [h] (the kernel the table uses), optionally with metocean-stats'
    first-wait slip (the wait of step 0 counted in steps instead of hours)."""
    from wxops.weather.events import prepare
    from wxops.weather.windows import window_arrays

    prep = prepare(df, f"hs < {thr:g}")
    n = int(np.ceil(d / prep.dt_h - 1e-9))
    w = window_arrays(prep, n)["wait_steps"].astype(float)
    sel = w >= 0
    wh = w * prep.dt_h
    if slip:
        wh[0] = w[0]
    if month is not None:
        sel &= df.index.month.to_numpy() == month
    return wh[sel]


def _stats(w, d):
    return (np.array([w.mean(), *np.percentile(w, [10, 50, 90])]) + d) / 24.0


def compare(name: str, df: pd.DataFrame, thresholds, durations, months) -> tuple[float, float]:
    from metocean_stats.stats.general import weather_window_length

    dt = df.attrs["step_h"]
    series = pd.Series(df["hs"].to_numpy(), index=df.index.tz_localize(None))
    print(
        f"\n{name}: {len(df):,} steps of {dt:g} h, {df.index[0]:%Y-%m-%d} to "
        f"{df.index[-1]:%Y-%m-%d}, {df.hs.isna().sum()} missing"
    )
    print(
        f"{'Hs<':>5} {'d[h]':>5} {'month':>5} | {'theirs mean/p10/p50/p90 [days]':>35} | "
        f"{'ours (wait+d)/24 [days]':>35} | max|diff| | with their slip"
    )
    worst = worst_slip = 0.0
    t_theirs = t_ours = 0.0
    for thr in thresholds:
        t0 = time.perf_counter()
        ours = window_table(df, f"hs < {thr:g}", durations, by=("all", "month"))
        t_ours += time.perf_counter() - t0
        for d in durations:
            for m in months:
                t0 = time.perf_counter()
                theirs = np.array(weather_window_length(series, thr, d, dt, month=m))
                t_theirs += time.perf_counter() - t0
                period = "all" if m is None else pd.Timestamp(2000, m, 1).strftime("%b")
                r = ours[(ours.period == period) & (ours.duration_h == d)].iloc[0]
                w = _waits(df, thr, d, m)
                # the table's mean/P50/P90 and the kernel's P10 (not a table column)
                mine = (
                    np.array(
                        [r["wait_mean_h"], np.percentile(w, 10), r["wait_p50_h"], r["wait_p90_h"]]
                    )
                    + d
                ) / 24.0
                assert np.allclose(mine, _stats(w, d), rtol=1e-12)
                slip = _stats(_waits(df, thr, d, m, slip=True), d)
                diff = float(np.max(np.abs(mine - theirs)))
                dslip = float(np.max(np.abs(slip - theirs)))
                worst, worst_slip = max(worst, diff), max(worst_slip, dslip)
                print(
                    f"{thr:>5g} {d:>5g} {period:>5} | "
                    + " ".join(f"{x:8.4f}" for x in theirs)
                    + " | "
                    + " ".join(f"{x:8.4f}" for x in mine)
                    + f" | {diff:9.2e} | {dslip:.2e}"
                )
    print(
        f"largest difference: {worst:.3g} days; with their first-wait slip emulated: "
        f"{worst_slip:.3g} days; time: metocean-stats {t_theirs:.2f} s, ours {t_ours:.2f} s "
        "(ours computes all months and durations per call)"
    )
    return worst, worst_slip


def main() -> None:
    try:
        import metocean_stats  # noqa: F401 - the comparison needs the peer installed
    except ImportError:
        print("metocean-stats is not installed: pip install metocean-stats")
        return
    w1, s1 = compare(
        "ERA5 point (hourly): docs/methods.md 2.5 says equal",
        era5(),
        [1.0, 1.5, 2.0],
        [6, 12, 24, 48],
        [None, 1, 7],
    )
    w2, s2 = compare(
        "NORA10 (3-hourly): metocean-stats' first-wait slip shows",
        nora10(),
        [1.5, 2.5],
        [6, 12, 24],
        [None, 1, 7],
    )
    print(
        f"\nERA5 hourly: max difference {w1:.3g} days: equal (rounding only), as docs/methods.md 2.5 says."
    )
    print(
        f"NORA10 3-hourly: max difference {w2:.3g} days, all of it from one value: "
        "metocean-stats counts the wait of the record's first step in steps, not hours "
        f"(x{1 / 3:.2f} with dt = 3 h); it shifts the mean of the period holding step 0 "
        "(January, 'all') and can move a percentile by one order statistic. With that slip "
        f"emulated on our waits the difference is {s2:.3g} days: nothing else differs."
    )
    assert w1 < 1e-9 and s2 < 1e-9 and s1 < 1e-9


if __name__ == "__main__":
    main()
