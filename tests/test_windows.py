"""Weather windows (docs/methods.md 2.5): hand cases and a plain-loop reference on random series."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from helpers import series
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.weather.errors import DataError, InputError
from wxops.weather.events import prepare
from wxops.weather.kernels import next_index
from wxops.weather.windows import window_arrays, window_table


# ------------------------------------------------------------------ plain-loop reference
def ref_windows(hs, thr, dt, d_h, months, years=None):
    """docs/methods.md 2.5 step by step (no gap filling: max_gap_h = 0), per calendar month."""
    n = len(hs)
    k = max(1, math.ceil(d_h / dt - 1e-9))
    known = [not math.isnan(v) for v in hs]
    calm = [known[i] and hs[i] < thr for i in range(n)]
    seg_end = []
    for t in range(n):
        j = t
        while j < n and known[j]:
            j += 1
        seg_end.append(j)
    begins = [t + k <= n and all(calm[t : t + k]) for t in range(n)]
    eligible = [known[t] and t + k <= seg_end[t] for t in range(n)]
    waits, censored = {}, {}
    for t in range(n):
        if not known[t]:
            continue
        w = None
        for j in range(t, seg_end[t]):
            if begins[j]:
                w = (j - t) * dt
                break
        m = months[t]
        if w is None:
            censored[m] = censored.get(m, 0) + 1
        else:
            waits.setdefault(m, []).append(w)
    n_win = {}
    t = 0
    while t < n:
        if calm[t]:
            j = t
            while j < n and calm[j]:
                j += 1
            if j - t >= k:
                n_win[months[t]] = n_win.get(months[t], 0) + 1
            t = j
        else:
            t += 1
    out = {}
    for m in sorted({months[t] for t in range(n) if known[t]}):
        el = [t for t in range(n) if months[t] == m and eligible[t]]
        nb = sum(begins[t] for t in el)
        w = waits.get(m, [])
        extra = {}
        if years is not None:  # years with data in the month, and those with a window start
            ys = {years[t] for t in range(n) if months[t] == m and known[t]}
            yw = {years[t] for t in range(n) if months[t] == m and begins[t]}
            extra["p_year_with_window"] = len(yw) / len(ys)
        out[m] = extra | dict(
            p_window=nb / len(el) if el else float("nan"),
            wait_mean_h=np.mean(w) if w else float("nan"),
            wait_p50_h=np.percentile(w, 50) if w else float("nan"),
            wait_p90_h=np.percentile(w, 90) if w else float("nan"),
            n_windows=n_win.get(m, 0),
            censored=censored.get(m, 0),
        )
    return out


def test_next_index():
    f = np.array([False, True, False, False, True, False])
    assert next_index(f).tolist() == [1, 1, 4, 4, 4, 6]


def test_hand_case():
    #     0  1  2  3  4  5  6  7  8  9
    hs = [3, 1, 1, 1, 3, 1, 1, 3, 1, 1]
    df = series(hs)
    row = window_table(df, "hs < 2", [3]).iloc[0]
    # windows of 3 steps begin only at 1 (run 1-3); eligible t = 0..7 (t+2 <= 9)
    assert row["p_window"] == pytest.approx(1 / 8)
    # waits: t0 -> 1 h, t1 -> 0; t >= 2 have no later window: censored (8 steps)
    assert row["wait_mean_h"] == pytest.approx(0.5)
    assert row["censored"] == 8
    assert row["n_windows"] == 1
    row2 = window_table(df, "hs < 2", [2]).iloc[0]
    # windows of 2 begin at 1, 2, 5, 8; eligible 0..8
    assert row2["p_window"] == pytest.approx(4 / 9)
    assert row2["n_windows"] == 3  # runs 1-3, 5-6, 8-9 (the last censored: still a window)
    # waits: 1,0,0,2,1,0,2,1,0 (t=9 censored)
    assert row2["wait_mean_h"] == pytest.approx(7 / 9)
    assert row2["wait_p50_h"] == pytest.approx(1.0)
    assert row2["wait_p90_h"] == pytest.approx(np.percentile([1, 0, 0, 2, 1, 0, 2, 1, 0], 90))
    assert row2["censored"] == 1


def test_window_does_not_cross_unfilled_gap_and_wait_is_censored():
    hs = [1, 1, np.nan, np.nan, 1, 1, 1]
    row = window_table(series(hs), "hs < 2", [3], max_gap_h=1).iloc[0]
    # segment 1 (0-1) is too short: its steps are not eligible and their waits censored
    assert row["p_window"] == pytest.approx(1 / 1)  # only t=4 eligible, and it begins one
    assert row["censored"] == 4 and row["wait_mean_h"] == pytest.approx(0.0)
    row = window_table(series(hs), "hs < 2", [3], max_gap_h=2).iloc[0]  # gap filled
    assert row["p_window"] == pytest.approx(5 / 5) and row["censored"] == 2


def test_duration_rounds_up_to_steps():
    df = series([1] * 10, step_h=3.0)
    t = window_table(df, "hs < 2", [10, 12, 13])
    assert t["n_steps"].tolist() == [4, 4, 5]


def test_p_year_with_window_and_year_spread():
    # two Junes: one with a 48 h calm, one without
    idx = pd.date_range("2001-06-01", "2002-06-30 23:00", freq="h", tz="UTC", name="time")
    hs = np.full(idx.size, 3.0)
    hs[(idx.year == 2001) & (idx.month == 6) & (idx.day >= 10) & (idx.day < 13)] = 1.0
    df = pd.DataFrame({"hs": hs}, index=idx)
    t = window_table(df, "hs < 2", [48], by="month").set_index("period")
    assert t.loc["Jun", "p_year_with_window"] == pytest.approx(0.5)
    assert t.loc["Jun", "n_years"] == 2
    assert t.loc["Jul", "p_year_with_window"] == 0.0
    # 2001: 25 begins (72 h calm, 48 h windows) among 720 eligible steps; 2002: none
    assert t.loc["Jun", "p_window_p50"] == pytest.approx(25 / 720 / 2)


def test_errors():
    with pytest.raises(
        InputError, match=r"durations_h: -1 must be a positive number in \(0, 87660\] h"
    ):
        window_table(series([1, 1, 1]), "hs < 2", [6, -1])
    with pytest.raises(InputError, match="durations_h: 'six' is not a number"):
        window_table(series([1, 1, 1]), "hs < 2", "6,six")
    with pytest.raises(DataError, match="season 'summer' has no data"):
        window_table(series([1, 1, 1]), "hs < 2", [1], by="season", seasons=["summer=Jun-Aug"])
    with pytest.raises(DataError, match="no data for 'hs < 2'"):
        window_table(series([np.nan, np.nan]), "hs < 2", [1])
    # months without data are simply not listed
    assert window_table(series([1, 1, 1]), "hs < 2", [1], by="month")["period"].tolist() == ["Jan"]


months_st = st.lists(
    st.one_of(st.just(float("nan")), st.sampled_from([1.0, 3.0]), st.floats(0, 4)),
    min_size=2,
    max_size=60,
)


@settings(max_examples=150, deadline=None)
@given(
    months_st,
    st.sampled_from([1.0, 3.0]),
    st.sampled_from([1.0, 3.0, 6.0, 7.0, 12.0]),
    st.sampled_from(["2000-01-30 18:00", "2000-02-28 12:00", "2001-01-31 06:00"]),
)
def test_windows_match_plain_loop(hs, dt, d, start):
    df = series(hs, step_h=dt, start=start)
    if np.isnan(df["hs"]).all():
        return
    months = df.index.month.tolist()
    ref = ref_windows(
        hs, 2.0, dt, d, [["Jan", "Feb", "Mar"][m - 1] for m in months], df.index.year.tolist()
    )
    got = window_table(df, "hs < 2", [d], by="month", max_gap_h=0.0).set_index("period")
    for m, r in ref.items():
        row = got.loc[m]
        for key, val in r.items():
            if isinstance(val, float) and math.isnan(val):
                assert math.isnan(row[key]), (m, key)
            else:
                assert row[key] == pytest.approx(val), (m, key)


def test_window_arrays_smoke():
    prep = prepare(series([1, 1, 3, 1, 1, 1]), "hs < 2")
    a = window_arrays(prep, 2)
    assert a["begins"].tolist() == [True, False, False, True, True, False]
    assert a["wait_steps"].tolist() == [0, 2, 1, 0, 0, -1]


def test_waits_equal_metocean_stats_on_era5(real_data):
    """docs/methods.md 2.5: on a gap-free hourly record our waits equal metocean-stats' (wait + d, days)."""
    general = pytest.importorskip("metocean_stats.stats.general")
    d = pd.read_csv(
        real_data / "era5-point" / "ERA5_lon109.94_lat15.51_20000101_20101231.csv",
        comment="#",
        index_col=0,
        parse_dates=True,
    ).loc["2003"]
    df = pd.DataFrame(
        {"hs": d["swh"].astype(float).to_numpy()},
        index=pd.DatetimeIndex(d.index, name="time").tz_localize("UTC"),
    )
    series = pd.Series(df["hs"].to_numpy(), index=d.index)
    t = window_table(df, "hs < 1.5", [12, 24], by=("all", "month"))
    for dur in (12, 24):
        for month, period in ((None, "all"), (1, "Jan"), (8, "Aug")):
            mean, _p10, p50, p90 = general.weather_window_length(series, 1.5, dur, 1.0, month=month)
            r = t[(t.period == period) & (t.duration_h == dur)].iloc[0]
            ours = (np.array([r["wait_mean_h"], r["wait_p50_h"], r["wait_p90_h"]]) + dur) / 24
            assert ours == pytest.approx([mean, p50, p90], rel=1e-12, abs=1e-12)


def test_histogram_path_equals_selection_path(monkeypatch):
    import wxops.weather.windows as W

    rng = np.random.default_rng(8)
    hs = np.exp(np.convolve(rng.normal(0, 1, 3000), np.ones(12) / 4, "same"))
    hs[rng.random(hs.size) < 0.03] = np.nan
    idx = pd.date_range("2001-01-01", periods=hs.size, freq="3h", tz="UTC", name="time")
    df = pd.DataFrame({"hs": hs}, index=idx)
    bys = ("all", "month", "season")
    a = window_table(df, "hs < 1.2", [6, 24], by=bys)  # 12 month atoms
    a2 = window_table(df, "hs < 1.2", [6, 24], by=bys + ("year",))  # cell atoms
    monkeypatch.setattr(W, "_HIST_MAX", 0)  # force the per-period selection path
    b = window_table(df, "hs < 1.2", [6, 24], by=bys + ("year",))
    pd.testing.assert_frame_equal(a2, b)
    pd.testing.assert_frame_equal(a, a2[a2.period.isin(a.period)].reset_index(drop=True))
    assert len(a) == 2 * (1 + 12 + 4)
