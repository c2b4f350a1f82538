"""Go/no-go and alpha-fit benchmarks (issue 6): vectorised kernels against plain loops.

1. ``wxops.activities.gonogo.decision.decide`` on the whole NORA10 record (22 years, 3-hourly,
   64,280 steps) taken as one long "forecast": every step is a candidate start,
   so the earliest GO and the GO windows need the window check at 64,280
   starts. Reference: a plain loop over candidate starts checking each
   window's values. Goal: < 0.5 s, and the same GO starts.
2. ``wxops.weather.alpha_fit.error_statistics`` on 1 million forecast/truth pairs.
   Reference: a plain loop accumulating per (band, lead) group, timed on a
   slice and scaled. Goal: < 2 s.
3. ``alpha_from_error_stats`` for the 20 cells of Table 4-1 (quadrature + root finding).

Run: ``python benchmarks/gonogo.py``
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]

from wxops.activities.gonogo.decision import decide
from wxops.activities.gonogo.operation import parse_operation
from wxops.weather.alpha_fit import alpha_from_error_stats, error_statistics

NORA = ROOT.parent / "shared" / "data" / "real" / "nora10" / "NORA_test.txt"


def _nora10() -> pd.DataFrame:
    raw = pd.read_csv(
        NORA,
        sep=r"\s+",
        skiprows=4,
        header=None,
        usecols=[0, 1, 2, 3, 8, 16, 17],
        names=["y", "m", "d", "h", "wind_speed", "hs", "tp"],
    )
    t = pd.to_datetime(dict(year=raw.y, month=raw.m, day=raw.d, hour=raw.h), utc=True)
    return raw[["hs", "tp", "wind_speed"]].set_index(pd.DatetimeIndex(t, name="time")).astype(float)


def bench_decide(h: pd.DataFrame) -> None:
    op = parse_operation(
        {
            "name": "lift",
            "t_pop_h": 12,
            "t_c_h": 6,
            "limits": {
                "hs": {"op_lim": 2.5, "alpha": "os-h101-4-1"},
                "wind_speed": {"op_lim": 15, "alpha": 0.85},
            },
        }
    )
    fc = h.copy()
    fc.attrs["issued"] = fc.index[0]
    t0 = time.perf_counter()
    r = decide(op, fc, start=fc.index[0], now=fc.index[0])
    t_vec = time.perf_counter() - t0
    # plain loop reference over every candidate start (steps on the grid)
    t0 = time.perf_counter()
    hs, w = fc["hs"].to_numpy(), fc["wind_speed"].to_numpy()
    opwf_hs, opwf_w = r.limits["hs"]["op_wf"], r.limits["wind_speed"]["op_wf"]
    n_r = int(round(op.t_r_h / 3.0))
    go_ref = []
    for k in range(len(hs) - n_r):
        ok = True
        for j in range(k, k + n_r + 1):
            if not (hs[j] < opwf_hs and w[j] < opwf_w):
                ok = False
                break
        go_ref.append(ok)
    t_loop = time.perf_counter() - t0
    n_go = sum(
        1 + int((x["latest_start"] - x["start"]) / pd.Timedelta(hours=3)) for x in r.go_windows
    )
    same = n_go == sum(go_ref) and r.earliest_go == fc.index[go_ref.index(True)]
    print(
        f"1. decide on {len(fc):,} steps ({len(fc):,} candidate starts): {t_vec:.3f} s "
        f"(goal < 0.5 s); plain loop {t_loop:.3f} s; ratio {t_loop / t_vec:.0f}x; "
        f"{n_go:,} GO starts, same as loop: {same}"
    )


def bench_stats(h: pd.DataFrame) -> None:
    rng = np.random.default_rng(0)
    n = 1_000_000
    idx = rng.integers(0, len(h), n)
    truth = h[["hs"]]
    arch = pd.DataFrame({"time": h.index[idx], "lead_h": rng.choice([6.0, 12, 24, 36, 48, 72], n)})
    arch["hs"] = truth["hs"].to_numpy()[idx] + rng.normal(0.1, 0.5, n)
    t0 = time.perf_counter()
    st = error_statistics(arch, truth)
    t_vec = time.perf_counter() - t0
    m = 50_000
    o_all = truth["hs"].to_numpy()[idx[:m]]
    f_all, l_all = arch["hs"].to_numpy()[:m], arch["lead_h"].to_numpy()[:m]
    t0 = time.perf_counter()
    acc: dict = {}
    for o, f, lead in zip(o_all, f_all, l_all):
        key = (np.floor(o + 0.5), lead)
        s = acc.setdefault(key, [0, 0.0, 0.0])
        s[0] += 1
        s[1] += f - o
        s[2] += (f - o) ** 2
    t_loop = (time.perf_counter() - t0) * n / m
    print(
        f"2. error_statistics on {n:,} pairs: {t_vec:.3f} s (goal < 2 s); plain loop ~{t_loop:.2f} s "
        f"(scaled from {m:,}); ratio {t_loop / t_vec:.0f}x; {len(st)} groups"
    )


def bench_table() -> None:
    leads = [6, 12, 24, 36, 48, 72]
    b = pd.DataFrame(0.1, index=range(1, 7), columns=leads)
    s = pd.DataFrame(0.6, index=range(1, 7), columns=leads)
    t0 = time.perf_counter()
    alpha_from_error_stats(b, s)
    print(f"3. alpha table (20 cells) from error statistics: {time.perf_counter() - t0:.3f} s")


if __name__ == "__main__":
    h = _nora10()
    bench_decide(h)
    bench_stats(h)
    bench_table()
