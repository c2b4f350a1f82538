"""Benchmark: persistence and window statistics on 40 years of hourly data (issue 3 targets).

Targets: persistence for 50 thresholds x (year + 12 months) < 1 s of compute;
windows for 10 durations x 12 months < 1 s; >= 50x faster than a plain-loop
reference. The reference (Python loops over time steps, written as simply as
possible) runs in the same process on 1 threshold / 1 duration over the full
record and its result is checked against the vectorised one before the
timings are compared; the ratio is per threshold (per duration).

Times are CPU time of this process (``time.process_time``): "compute", and
fair on a machine shared with other jobs; each is the best of 3 runs (2 for
the slow loop references). Run: ``python benchmarks/persistence.py``
"""

from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd
from scipy.signal import lfilter

from wxops.weather.persistence import persistence_table
from wxops.weather.seasons import MONTHS
from wxops.weather.windows import window_table


def synthetic_hs(years: int = 40, seed: int = 0) -> pd.DataFrame:
    """Hourly Hs: AR(1) in log space (lag-1 corr 0.995, ~8 days memory), seasonal mean, gaps."""
    n = int(round(years * 365.25 * 24 / 24) * 24)
    idx = pd.date_range("1980-01-01", periods=n, freq="h", tz="UTC", name="time")
    rng = np.random.default_rng(seed)
    phi = 0.995
    z = lfilter([math.sqrt(1 - phi**2)], [1, -phi], rng.normal(0, 1, n))
    season = 0.35 * np.cos(2 * np.pi * (idx.day_of_year.to_numpy() - 15) / 365.25)
    hs = np.exp(0.55 + season + 0.5 * z)
    # gaps: 200 short (1-6 h, filled) and 20 long (2-30 days, split the record)
    for length in list(rng.integers(1, 7, 200)) + list(rng.integers(48, 720, 20)):
        s = int(rng.integers(0, n - length))
        hs[s : s + length] = np.nan
    df = pd.DataFrame({"hs": hs}, index=idx)
    df.attrs["step_h"] = 1.0
    return df


# ---------------------------------------------------------------- plain-loop reference
def loop_fill(hs, max_steps):
    """Fill interior gaps of <= max_steps by linear interpolation, step by step."""
    n = len(hs)
    x = [float(v) for v in hs]
    i = 0
    while i < n:
        if x[i] != x[i]:
            j = i
            while j < n and x[j] != x[j]:
                j += 1
            if i > 0 and j < n and j - i <= max_steps:
                for k in range(i, j):
                    x[k] = x[i - 1] + (x[j] - x[i - 1]) * (k - i + 1) / (j - i + 1)
            i = j
        else:
            i += 1
    return x


def loop_weibull(ts):
    """Weibull MLE (loc 0) by bisection on the profile equation, plain Python sums."""
    n = len(ts)
    m = max(ts)
    lx = [math.log(t / m) for t in ts]
    mean_lx = sum(lx) / n

    def g(b):
        s0 = s1 = 0.0
        for v in lx:
            w = math.exp(b * v)
            s0 += w
            s1 += w * v
        return 1 / b + mean_lx - s1 / s0

    lo, hi = 1e-3, 50.0
    for _ in range(60):
        mid = (lo + hi) / 2
        if g(mid) > 0:
            lo = mid
        else:
            hi = mid
    b = (lo + hi) / 2
    scale = (sum(math.exp(b * v) for v in lx) / n) ** (1 / b) * m
    srt = sorted(ts)
    ks = 0.0
    for i, t in enumerate(srt):
        F = 1 - math.exp(-((t / scale) ** b))
        ks = max(ks, (i + 1) / n - F, F - i / n)
    return scale, b, ks


def loop_percentile(vals, q):
    v = sorted(vals)
    h = (len(v) - 1) * q / 100
    lo = int(math.floor(h))
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (h - lo) * (v[hi] - v[lo])


MEAN_DAYS = [31, 28.2425, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31]


def loop_persistence(hs, months, years, thr, max_steps):
    """The persistence table of one threshold (year + 12 months), with plain loops."""
    n = len(hs)
    x = loop_fill(hs, max_steps)
    events = []  # (start, length, calm, censored)
    i = 0
    while i < n:
        if x[i] != x[i]:
            i += 1
            continue
        calm = x[i] < thr
        j = i
        while j < n and x[j] == x[j] and (x[j] < thr) == calm:
            j += 1
        censored = i == 0 or x[i - 1] != x[i - 1] or j == n or x[j] != x[j]
        events.append((i, j - i, calm, censored))
        i = j
    known_n, calm_n = {}, {}
    for t in range(n):
        if x[t] == x[t]:
            key = (int(months[t]), int(years[t]))
            known_n[key] = known_n.get(key, 0) + 1
            if x[t] < thr:
                calm_n[key] = calm_n.get(key, 0) + 1
    out = {}
    for period in ["all"] + list(range(1, 13)):
        inp = (lambda m: True) if period == "all" else (lambda m, p=period: m == p)
        calms = [ln for s, ln, c, ce in events if c and not ce and inp(months[s])]
        storms = [ln for s, ln, c, ce in events if not c and not ce and inp(months[s])]
        kn = sum(v for (m, y), v in known_n.items() if inp(m))
        cn = sum(v for (m, y), v in calm_n.items() if inp(m))
        per_year = {}
        for s, ln, c, ce in events:
            if c and not ce and inp(months[s]):
                y = int(years[s])
                a, b = per_year.get(y, (0, 0))
                per_year[y] = (a + 1, b + ln)
        # only period-years with data for at least half their time (mean month lengths)
        full_h = 24 * sum(MEAN_DAYS[m - 1] for m in (range(1, 13) if period == "all" else [period]))
        kn_y = {}
        for (m, y), v in known_n.items():
            if inp(m):
                kn_y[y] = kn_y.get(y, 0) + v
        taus = [b / a for y, (a, b) in per_year.items() if kn_y.get(y, 0) >= 0.5 * full_h]
        out[period] = dict(
            Nc=len(calms),
            Ns=len(storms),
            Tc_h=float(sum(calms)),
            Ts_h=float(sum(storms)),
            p_calm=cn / kn,
            weibull_calm=loop_weibull([float(v) for v in calms]),
            weibull_storm=loop_weibull([float(v) for v in storms]),
            tau_c_h_p50=loop_percentile(taus, 50) if taus else float("nan"),
        )
    return out


def loop_windows(hs_filled, months, years, thr, n_steps):
    """Window statistics per month for one duration, with plain loops (hourly: dt = 1 h)."""
    n = len(hs_filled)
    known = [v == v for v in hs_filled]
    calm = [known[i] and hs_filled[i] < thr for i in range(n)]
    begins = [False] * n
    for t in range(n):  # a window begins at t: n_steps calm steps from t
        if t + n_steps <= n:
            ok = True
            for k in range(t, t + n_steps):
                if not calm[k]:
                    ok = False
                    break
            begins[t] = ok
    seg_end = [n] * (n + 1)
    for t in range(n - 1, -1, -1):
        seg_end[t] = seg_end[t + 1] if known[t] else t
    waits = {m: [] for m in range(1, 13)}
    cens = dict.fromkeys(range(1, 13), 0)
    nxt = None
    for t in range(n - 1, -1, -1):
        if not known[t]:
            nxt = None
            continue
        if begins[t]:
            nxt = t
        if nxt is None:
            cens[int(months[t])] += 1
        else:
            waits[int(months[t])].append(nxt - t)
    elig = dict.fromkeys(range(1, 13), 0)
    nb = dict.fromkeys(range(1, 13), 0)
    yb = {}
    for t in range(n):
        if known[t]:
            key = (int(months[t]), int(years[t]))
            yb.setdefault(key, 0)  # a year with data in the month
            if t + n_steps <= seg_end[t]:
                elig[key[0]] += 1
                if begins[t]:
                    nb[key[0]] += 1
                    yb[key] += 1
    nwin = dict.fromkeys(range(1, 13), 0)
    t = 0
    while t < n:
        if calm[t]:
            j = t
            while j < n and calm[j]:
                j += 1
            if j - t >= n_steps:
                nwin[int(months[t])] += 1
            t = j
        else:
            t += 1
    out = {}
    for m in range(1, 13):
        w = waits[m]
        ys = [v > 0 for (mm, y), v in yb.items() if mm == m]
        out[m] = dict(
            p_window=nb[m] / elig[m],
            wait_mean_h=sum(w) / len(w),
            wait_p50_h=loop_percentile(w, 50),
            wait_p90_h=loop_percentile(w, 90),
            n_windows=nwin[m],
            censored=cens[m],
            p_year_with_window=sum(ys) / len(ys),
        )
    return out


def best(fn, repeat: int):
    """``(min CPU seconds over repeats, result)``: the usual guard against a busy machine."""
    times, res = [], None
    for _ in range(repeat):
        t0 = time.process_time()
        res = fn()
        times.append(time.process_time() - t0)
    return min(times), res


def main() -> None:
    df = synthetic_hs()
    n = len(df)
    print(
        f"series: {n:,} hourly steps ({n / 8766:.1f} years), "
        f"{df.hs.isna().mean() * 100:.2f} % missing"
    )
    thresholds = np.round(np.linspace(0.5, 5.4, 50), 2)
    crits = [f"hs < {t:g}" for t in thresholds]
    durations = [6, 12, 18, 24, 36, 48, 72, 96, 120, 168]

    persistence_table(df.iloc[:5000], crits[:2], by="month")  # warm-up (imports, caches)
    t_pers, tab = best(lambda: persistence_table(df, crits, by=("all", "month")), 3)
    print(
        f"persistence: 50 thresholds x (year + 12 months) = {len(tab)} rows in "
        f"{t_pers:.3f} s  (target < 1 s)  [{t_pers / 50 * 1e3:.1f} ms per threshold]"
    )

    t_win, tw = best(lambda: window_table(df, "hs < 2", durations, by="month"), 3)
    print(
        f"windows: 10 durations x 12 months = {len(tw)} rows in {t_win:.3f} s "
        f"(target < 1 s)  [{t_win / 10 * 1e3:.1f} ms per duration]"
    )

    # --- plain-loop reference, 1 threshold / 1 duration, same outputs, full record
    hs = df.hs.to_numpy()
    months = df.index.month.to_numpy()
    years = df.index.year.to_numpy()
    t_ref_p, ref = best(lambda: loop_persistence(hs, months, years, 2.0, 6), 2)
    t_vec_p, v = best(lambda: persistence_table(df, "hs < 2", by=("all", "month")), 3)
    for period, r in ref.items():
        name = "all" if period == "all" else MONTHS[period - 1]
        row = v[v.period == name].iloc[0]
        for key in ("Nc", "Ns", "Tc_h", "Ts_h", "p_calm", "tau_c_h_p50"):
            assert abs(row[key] - r[key]) <= 1e-9 * max(1.0, abs(r[key])), (name, key)
        for kind in ("weibull_calm", "weibull_storm"):
            sc, sh, ks = r[kind]
            w = row[kind]
            assert abs(w["shape"] / sh - 1) < 1e-6 and abs(w["scale_h"] / sc - 1) < 1e-6
            assert abs(w["ks"] - ks) < 1e-6
    print(
        f"  plain-loop reference, 1 threshold x (year + 12 months), same statistics: "
        f"{t_ref_p:.2f} s"
    )
    print(
        f"    vs one vectorised call for that threshold ({t_vec_p * 1e3:.0f} ms incl. fixed "
        f"overhead): {t_ref_p / t_vec_p:.0f}x; vs the per-threshold cost of the 50-threshold "
        f"run ({t_pers / 50 * 1e3:.1f} ms): {t_ref_p / (t_pers / 50):.0f}x  (target >= 50x)"
    )

    from wxops.weather.gaps import fill_short_gaps

    filled, _ = fill_short_gaps(hs, 6)
    t_ref_w, refw = best(lambda: loop_windows(filled, months, years, 2.0, 24), 2)
    t_vec_w, vw = best(lambda: window_table(df, "hs < 2", [24], by="month"), 3)
    for m, r in refw.items():
        row = vw[vw.period == MONTHS[m - 1]].iloc[0]
        for key, val in r.items():
            assert abs(row[key] - val) <= 1e-9 * max(1.0, abs(val)), (m, key, row[key], val)
    print(f"  plain-loop reference, 1 duration x 12 months, same statistics: {t_ref_w:.2f} s")
    print(
        f"    vs one vectorised call ({t_vec_w * 1e3:.0f} ms incl. fixed overhead): "
        f"{t_ref_w / t_vec_w:.0f}x; vs the per-duration cost of the 10-duration run "
        f"({t_win / 10 * 1e3:.1f} ms): {t_ref_w / (t_win / 10):.0f}x  (target >= 50x)"
    )
    print("the loop references' results equal the vectorised ones (asserted above)")


if __name__ == "__main__":
    main()
