"""Event detection: hand-built series with known events, gap filling at the limit, steps, modes,
and a plain-loop reference on random series with gaps (hypothesis)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from helpers import ref_fill, series
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.weather.errors import DataError, InputError
from wxops.weather.events import detect_events, prepare
from wxops.weather.kernels import runs


def events_of(df, crit="hs < 2", **kw):
    prep = prepare(df, crit, **kw)
    return prep, detect_events(prep)


# ------------------------------------------------------------------ plain-loop reference
def ref_events(x: list[float], thr: float, dt: float, max_gap_h: float):
    """Step by step: fill gaps, evaluate, walk the series building events."""
    x = list(x)
    n = len(x)
    y = ref_fill(x, math.floor(max_gap_h / dt + 1e-9))
    state = []
    for v in y:
        state.append(None if math.isnan(v) else (v < thr))
    out = []  # (start, length, calm, censored_start, censored_end)
    i = 0
    while i < n:
        if state[i] is None:
            i += 1
            continue
        j = i
        while j < n and state[j] == state[i]:
            j += 1
        cs = i == 0 or state[i - 1] is None
        ce = j == n or state[j] is None
        out.append((i, j - i, state[i], cs, ce))
        i = j
    return out


# ------------------------------------------------------------------ building blocks
def test_runs():
    s, ln, v = runs(np.array([1, 1, 0, 0, 0, 1]))
    assert s.tolist() == [0, 2, 5] and ln.tolist() == [2, 3, 1] and v.tolist() == [1, 0, 1]
    s, ln, v = runs(np.array([]))
    assert s.size == 0


# ------------------------------------------------------------------ hand-built series
def test_hand_series_events_and_censoring():
    #        calm      storm          calm         storm  calm
    hs = [1, 1, 3, 3, 3, 1, 1, 1, 3, 1]
    prep, ev = events_of(series(hs))
    assert ev.start.tolist() == [0, 2, 5, 8, 9]
    assert ev.length.tolist() == [2, 3, 3, 1, 1]
    assert ev.calm.tolist() == [True, False, True, False, True]
    assert ev.censored.tolist() == [True, False, False, False, True]
    assert ev.censored_start.tolist() == [True, False, False, False, False]
    assert ev.duration_h.tolist() == [2, 3, 3, 1, 1]
    assert prep.basis["n_segments"] == 1 and prep.basis["missing_pct"] == 0


def test_threshold_is_strict():
    _, ev = events_of(series([1, 2, 1, 2, 1]))  # Hs = Hs' is storm (8.2.2: calm is Hs < Hs')
    assert ev.calm.tolist() == [True, False, True, False, True]


@pytest.mark.parametrize("step_h, k_ok", [(1.0, 6), (3.0, 2), (1 / 6, 36)])
def test_gap_filled_at_exactly_max_gap_and_split_just_above(step_h, k_ok):
    pre = [1.0] * 5 + [3.0] * 5
    post = [3.0] * 5 + [1.0] * 5
    for k, filled in ((k_ok, True), (k_ok + 1, False)):
        hs = pre + [np.nan] * k + post
        prep, ev = events_of(series(hs, step_h=step_h), max_gap_h=6.0)
        if filled:
            # storm 5 + k (interpolated 3..3) + 5 steps, complete; no split
            assert prep.basis["n_segments"] == 1
            assert ev.calm.tolist() == [True, False, True]
            assert ev.censored.tolist() == [True, False, True]
            assert ev.duration_h[1] == pytest.approx((10 + k) * step_h)
        else:
            assert prep.basis["n_segments"] == 2
            # both storm halves touch the gap: censored, never complete
            assert ev.censored.tolist() == [True, True, True, True]
            assert ev.length.tolist() == [5, 5, 5, 5]


def test_gap_interpolation_can_create_crossing():
    # the variable is interpolated, then the criterion evaluated: 1 -> (2.0, 3.0) -> 4
    hs = [1.0, 1.0, np.nan, np.nan, 4.0, 4.0]
    prep, ev = events_of(series(hs))
    assert prep.holds.tolist() == [True, True, False, False, False, False]
    assert ev.length.tolist() == [2, 4]


def test_ten_minute_durations_in_hours():
    hs = [3] * 3 + [1] * 12 + [3] * 3
    _, ev = events_of(series(hs, step_h=1 / 6))
    assert ev.duration_h[1] == pytest.approx(2.0)
    assert not ev.censored[1]


def test_interpolate_mode_hand_crossings():
    # threshold 2: crossings at 0 + 1/3, 2 + 1/1.5, 4 + 1/1.5 hours
    hs = [1.0, 4.0, 3.0, 1.5, 1.0, 2.5]
    _, ev = events_of(series(hs), mode="interpolate")
    assert ev.calm.tolist() == [True, False, True, False]
    c1, c2, c3 = 1 / 3, 2 + 1 / 1.5, 4 + 1 / 1.5
    assert ev.duration_h[1] == pytest.approx(c2 - c1)  # storm, complete
    assert ev.duration_h[2] == pytest.approx(c3 - c2)  # calm, complete
    # censored first calm: from half a step before sample 0 to the crossing
    assert ev.duration_h[0] == pytest.approx(c1 + 0.5)
    _, ev_s = events_of(series(hs))
    assert ev_s.duration_h.tolist() == [1, 2, 2, 1]


def test_interpolate_mode_3h_and_multi_parameter_margin():
    hs = [1.0, 3.0, 3.0, 1.0]
    _, ev = events_of(series(hs, step_h=3.0), mode="interpolate")
    assert ev.duration_h[1] == pytest.approx(6.0)  # crossings at 1.5 h and 7.5 h
    # two limits: margin = min of normalised distances, its own linear zero
    df = series([1.0, 1.0, 1.0, 1.0], wind_speed=[5.0, 15.0, 15.0, 5.0])
    _, ev = events_of(df, "hs < 2 and wind_speed < 10", mode="interpolate")
    m0, m1 = min(0.5, 0.5), min(0.5, -0.5)
    f = m0 / (m0 - m1)
    assert ev.duration_h[1] == pytest.approx((2 + f) - (0 + f))


def test_errors():
    with pytest.raises(InputError, match="mode"):
        prepare(series([1, 2]), "hs < 2", mode="fast")
    with pytest.raises(InputError, match="max gap"):
        prepare(series([1, 2]), "hs < 2", max_gap_h=-1)
    df = series([1, 2, 3])
    df2 = df.iloc[[0, 2]].copy()
    df2.attrs["step_h"] = 1.0
    with pytest.raises(DataError, match="regular"):
        prepare(df2, "hs < 2")
    with pytest.raises(DataError, match="available variables: hs"):
        prepare(df, "tp < 2")


# ------------------------------------------------------------------ property test
values = st.one_of(
    st.just(float("nan")), st.sampled_from([0.5, 1.0, 1.5, 2.0, 2.5, 3.0]), st.floats(0, 4)
)


@settings(max_examples=150, deadline=None)
@given(
    st.lists(values, min_size=2, max_size=80),
    st.sampled_from([1.0, 3.0]),
    st.sampled_from([0.0, 3.0, 6.0]),
)
def test_events_match_plain_loop(x, dt, gap):
    df = series(x, step_h=dt)
    if np.isnan(df["hs"]).all():
        return
    _, ev = events_of(df, "hs < 2", max_gap_h=gap)
    ref = ref_events(x, 2.0, dt, gap)
    got = list(
        zip(
            ev.start.tolist(),
            ev.length.tolist(),
            ev.calm.tolist(),
            ev.censored_start.tolist(),
            ev.censored_end.tolist(),
        )
    )
    assert got == ref
    assert ev.duration_h.tolist() == pytest.approx([r[1] * dt for r in ref])


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(0.1, 4.0), min_size=3, max_size=60), st.sampled_from([1.0, 3.0]))
def test_interpolate_durations_match_loop(x, dt):
    """Complete events' durations = differences of linearly interpolated level crossings."""
    _, ev = events_of(series(x, step_h=dt), "hs < 2", mode="interpolate")
    crossings = {}
    for i in range(1, len(x)):
        if (x[i - 1] < 2) != (x[i] < 2):  # level 2 crossed between samples i-1 and i
            crossings[i] = (i - 1 + (2 - x[i - 1]) / (x[i] - x[i - 1])) * dt
    for s, ln, cens, dur in zip(ev.start, ev.length, ev.censored, ev.duration_h):
        if not cens:
            assert dur == pytest.approx(crossings[s + ln] - crossings[s], abs=1e-9)


def test_gappy_ndbc44007_against_plain_loop(real_data):
    """NDBC 44007 (omae2020/A.txt, 10 years hourly, 614 gaps up to 110 days) end to end."""
    from wxops.weather.persistence import persistence_table
    from wxops.weather.windows import window_table

    d = pd.read_csv(
        real_data / "omae2020" / "A.txt",
        sep=";",
        skiprows=1,
        header=None,
        names=["time", "hs", "tz"],
    )
    t = pd.to_datetime(d["time"].str.strip(), format="%Y-%m-%d-%H").dt.tz_localize("UTC")
    raw = pd.Series(d["hs"].to_numpy(float), index=pd.DatetimeIndex(t, name="time"))
    grid = pd.date_range(raw.index[0], raw.index[-1], freq="h", name="time")
    df = pd.DataFrame({"hs": raw.reindex(grid)})
    df.attrs["step_h"] = 1.0
    x = df["hs"].to_numpy()
    ev = ref_events(list(x), 1.5, 1.0, 6.0)
    months = grid.month.to_numpy()
    tab = persistence_table(df, "hs < 1.5", by=("all", "month")).set_index("period")
    nan = np.isnan(x)
    edges = np.flatnonzero(np.diff(nan.astype(int)))
    gap_len = edges[1::2] - edges[::2]  # the record starts and ends with data
    assert not nan[0] and not nan[-1]
    assert tab.loc["all", "n_segments"] == 1 + (gap_len > 6).sum() > 10  # gaps > 6 h split it
    for period in ["all", "Jan", "Jul"]:
        inp = [(period == "all" or MONTHS_ABBR[months[s] - 1] == period) for s, *_ in ev]
        sel = [e for e, ok in zip(ev, inp) if ok]
        comp = [e for e in sel if not (e[3] or e[4])]
        r = tab.loc[period]
        assert r["Nc"] == sum(1 for e in comp if e[2])
        assert r["Ns"] == sum(1 for e in comp if not e[2])
        assert r["Tc_h"] == sum(e[1] for e in comp if e[2])
        assert r["Ts_h"] == sum(e[1] for e in comp if not e[2])
        assert r["censored_calm"] == sum(1 for e in sel if e[2] and (e[3] or e[4]))
        assert r["censored_storm"] == sum(1 for e in sel if not e[2] and (e[3] or e[4]))
    # windows of 24 h over the whole record: backward pass for the next window start
    prep = prepare(df, "hs < 1.5")
    calm, known = prep.holds, prep.known
    n, k = len(calm), 24
    run_left, nxt, seg_end = [0] * (n + 1), [None] * (n + 1), [n] * (n + 1)
    for i in range(n - 1, -1, -1):
        run_left[i] = run_left[i + 1] + 1 if calm[i] else 0
        seg_end[i] = seg_end[i + 1] if known[i] else i
        nxt[i] = i if run_left[i] >= k else (nxt[i + 1] if known[i] else None)
    waits = [
        nxt[i] - i for i in range(n) if known[i] and nxt[i] is not None and nxt[i] < seg_end[i]
    ]
    elig = [i for i in range(n) if known[i] and i + k <= seg_end[i]]
    w = window_table(df, "hs < 1.5", [24]).iloc[0]
    assert w["p_window"] == pytest.approx(sum(run_left[i] >= k for i in elig) / len(elig))
    assert w["wait_mean_h"] == pytest.approx(np.mean(waits))
    assert w["wait_p90_h"] == pytest.approx(np.percentile(waits, 90))
    assert w["censored"] == int(known.sum()) - len(waits)


MONTHS_ABBR = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")
