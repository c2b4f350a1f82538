"""Benchmark: scatter diagrams and operability of 10 limit tables x 12 months on 40 years hourly.

Goal (issue 4): under 1 s of compute for 350,640 steps. A plain-loop reference
(one Python loop over the steps per table, the textbook way) runs in the same
process on the same data; the results must agree exactly and the ratio is printed.

Run: ``python benchmarks/operability.py [--loop-tables N]`` (default: loop over all 10 tables).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pandas as pd

from wxops.operability.limits import LimitTable
from wxops.operability.operability import operability_scatter, operability_series
from wxops.operability.scatter import scatter_diagram


def synthetic(years: int = 40, seed: int = 1) -> pd.DataFrame:
    """Hourly Hs/Tz with a seasonal cycle, storms (AR(1) in log Hs) and Tz ~ steepness, 5 % gaps."""
    rng = np.random.default_rng(seed)
    idx = pd.date_range("1980-01-01", periods=years * 8766, freq="h", tz="UTC", name="time")
    n = idx.size
    doy = idx.day_of_year.to_numpy()
    season = 0.35 * np.cos(2 * np.pi * (doy - 15) / 365.25)
    e = rng.normal(0, 0.08, n)
    x = np.empty(n)
    x[0] = 0.0
    phi = 0.985
    for k in range(1, n):  # data generation only, not timed
        x[k] = phi * x[k - 1] + e[k]
    hs = np.exp(0.1 + season + x) * 0.9
    tz = 3.2 + 1.9 * np.sqrt(hs) + rng.normal(0, 0.5, n)
    hs[rng.random(n) < 0.05] = np.nan
    df = pd.DataFrame({"hs": hs, "tz": np.clip(tz, 2.0, 16.0)}, index=idx)
    df.attrs["step_h"] = 1.0
    return df


def tables(k: int = 10) -> list[LimitTable]:
    rng = np.random.default_rng(7)
    out = []
    for i in range(k):
        tz = np.arange(3.0, 15.0)
        hs = np.clip(
            1.0 + 0.15 * i + 0.25 * (tz - 3) - 0.02 * (tz - 3) ** 2 + rng.normal(0, 0.05, tz.size),
            0.3,
            None,
        )
        out.append(LimitTable(f"limit {i}", "tz", tz, hs))
    return out


def loop_series(df: pd.DataFrame, t: LimitTable) -> np.ndarray:
    """Operable / valid per month by a plain loop over the steps."""
    months = df.index.month.to_numpy()
    hs_a, tz_a = df["hs"].to_numpy(), df["tz"].to_numpy()
    p, h = t.periods_s.tolist(), t.hs_max_m.tolist()
    ok = [0] * 12
    n = [0] * 12
    for m, hs, tz in zip(months, hs_a, tz_a):
        if hs != hs or tz != tz:
            continue
        n[m - 1] += 1
        if tz < p[0] or tz > p[-1]:
            continue
        for i in range(len(p) - 1):
            if tz <= p[i + 1]:
                lim = h[i] + (tz - p[i]) / (p[i + 1] - p[i]) * (h[i + 1] - h[i])
                break
        if hs < lim:
            ok[m - 1] += 1
    return np.array(ok) / np.array(n)


def loop_scatter(df: pd.DataFrame, he: np.ndarray, te: np.ndarray) -> np.ndarray:
    months = df.index.month.to_numpy()
    c = np.zeros((12, he.size - 1, te.size - 1), dtype=np.int64)
    h0, dh, t0, dt = he[0], he[1] - he[0], te[0], te[1] - te[0]
    for m, hs, tz in zip(months, df["hs"].to_numpy(), df["tz"].to_numpy()):
        if hs != hs or tz != tz:
            continue
        i, j = int((hs - h0) // dh), int((tz - t0) // dt)
        if 0 <= i < he.size - 1 and 0 <= j < te.size - 1:
            c[m - 1, i, j] += 1
    return c


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument(
        "--loop-tables", type=int, default=10, help="tables in the plain-loop reference"
    )
    args = ap.parse_args()
    df = synthetic()
    tabs = tables()
    print(
        f"data: {len(df):,} hourly steps ({len(df) / 8766:.0f} years), {int(df['hs'].isna().sum()):,} missing;"
        f" {len(tabs)} limit tables; 12 months"
    )

    t0 = time.perf_counter()
    sd = scatter_diagram(df, period="tz", by="month")
    t1 = time.perf_counter()
    ser = operability_series(df, tabs, by="month")
    t2 = time.perf_counter()
    sca = operability_scatter(df, tabs, by="month")
    t3 = time.perf_counter()
    fast = t3 - t0
    print(
        f"vectorised: scatter by month {t1 - t0:.3f} s, series operability {t2 - t1:.3f} s, "
        f"scatter operability {t3 - t2:.3f} s; total {fast:.3f} s (goal < 1 s: {'OK' if fast < 1 else 'MISSED'})"
    )

    nloop = max(1, min(args.loop_tables, len(tabs)))
    t4 = time.perf_counter()
    ref_counts = loop_scatter(df, sd.hs_edges, sd.t_edges)
    t5 = time.perf_counter()
    ref_ops = [loop_series(df, t) for t in tabs[:nloop]]
    t6 = time.perf_counter()
    assert np.array_equal(ref_counts, sd.counts[:, 0]), "scatter counts differ from the loop"
    for k, r in enumerate(ref_ops):
        got = ser[(ser["limit"] == tabs[k].name) & (ser["period"] != "all")][
            "operability"
        ].to_numpy()
        assert np.allclose(got, r, rtol=0, atol=1e-12), f"operability of {tabs[k].name} differs"
    loop_s = (t5 - t4) + (t6 - t5) * len(tabs) / nloop
    print(
        f"plain loop: scatter {t5 - t4:.2f} s, series operability {t6 - t5:.2f} s for {nloop} table(s)"
        f" -> {loop_s:.2f} s for the same work (scatter + {len(tabs)} tables)"
    )
    vec_same = (t1 - t0) + (t2 - t1)
    print(
        f"ratio loop / vectorised (scatter + series operability): {loop_s / vec_same:.0f}x; results identical"
    )
    diff = sca["operability"].to_numpy() - ser["operability"].to_numpy()
    bound = sca["binning_bound"].to_numpy()
    print(
        f"scatter vs series: max |difference| {np.abs(diff).max():.4f}, every row within its binning bound:"
        f" {bool(np.all(np.abs(diff) <= bound + 1e-12))}"
    )


if __name__ == "__main__":
    main()
