"""Network simulation (docs/methods.md 6) against the plain hour-by-hour reference of tests/simulate_reference.py.

The reference reads the network from the raw TOML mapping (its own default
predecessors), fills gaps with its own loop and scans step by step; the fast
path must give EXACTLY the same completion, duration and wow for every start.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from simulate_reference import ref_base_steps, ref_fill_h, reference
from simulate_strategies import frame_of, networks, series, sites

from wxops.activities.masks import StepMasks
from wxops.activities.network import parse_network
from wxops.activities.simulate import simulate
from wxops.weather.errors import ConfigError, DataError
from wxops.weather.gaps import fill_frame_gaps

_HOURLY = (
    networks(),
    series(),
    st.sampled_from([None, None, 0.8, 0.65]),
    st.sampled_from(["censor", "censor", "unworkable"]),
)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(*_HOURLY)
def test_matches_hour_by_hour_reference(spec, ser, alpha, gaps):
    _hour_by_hour(spec, ser, alpha, gaps)


@pytest.mark.slow
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(*_HOURLY)
def test_matches_hour_by_hour_reference_many(spec, ser, alpha, gaps):
    _hour_by_hour(spec, ser, alpha, gaps)


def _hour_by_hour(spec, ser, alpha, gaps):
    step_h, cols = ser
    df = frame_of(cols, step_h)
    net = parse_network(spec)
    trace: list[dict[str, int | None]] = []
    reasons: list[str] = []
    met: list = []
    ref = reference(
        spec,
        {k: list(v) for k, v in cols.items()},
        step_h,
        list(range(len(df))),
        trace=trace,
        alpha=alpha,
        gaps=gaps,
        reasons=reasons,
        met_gap=met,
    )
    base = ref_base_steps(spec, step_h)
    if all(r is None for r in ref):
        with pytest.raises(DataError, match="no start can complete"):
            simulate(df, net, starts=df.index, alpha=alpha, gaps=gaps)
        return
    res = simulate(df, net, starts=df.index, per_activity=True, alpha=alpha, gaps=gaps)
    assert list(res.reason) == reasons  # censoring reason, start by start
    _check_gap_detail(res, reasons, met)
    pa = res.per_activity()
    t0 = df.index[0]
    want_act = [
        pd.NaT if e is None else t0 + pd.Timedelta(hours=e * step_h)
        for end in trace
        for e in end.values()
    ]
    assert list(pa["activity_end"]) == want_act  # per-activity ends, start by start
    want_d = np.array([np.nan if r is None else (r - t) * step_h for t, r in enumerate(ref)])
    np.testing.assert_array_equal(res.duration_h, want_d)
    np.testing.assert_array_equal(res.wow_h, want_d - base * step_h)
    assert res.n_censored == sum(r is None for r in ref)
    want_end = [pd.NaT if r is None else df.index[0] + pd.Timedelta(hours=r * step_h) for r in ref]
    assert list(res.end) == want_end
    # A sparse subset of starts takes the searchsorted path of the window lookup.
    sub = np.arange(0, len(df), 9)
    if not np.isnan(want_d[sub]).all():
        part = simulate(df, net, starts=df.index[sub], alpha=alpha, gaps=gaps)
        np.testing.assert_array_equal(part.duration_h, want_d[sub])


def _check_gap_detail(res, reasons, met):
    """A gap-censored start names the earliest missing step it met and an activity that met it
    (the reference's scan), in ``censor_detail`` as in the arrays (docs/methods.md 6 Gaps)."""
    detail = res.censor_detail()
    pa = res.per_activity()
    flagged = pa[pa["met_gap"]]
    assert set(flagged["start"]) == set(res.start[np.asarray(reasons) == "gap"])
    assert (
        pa["censored"].to_numpy()
        == np.asarray(reasons, dtype=object)[res.start.get_indexer(pa["start"])]
    ).all()
    for i, r in enumerate(reasons):
        if r != "gap":
            assert res.gap_step[i] == -1 and detail[i] == r
            continue
        u0, names = met[i]
        assert res.gap_step[i] == u0 and res.gap_activity[i] in names, (i, met[i])
        t = res.record_start + pd.Timedelta(hours=u0 * res.step_h)
        assert (
            detail[i] == f"gap: {res.gap_activity[i]!r} met a missing step at {t:%Y-%m-%d %H:%M}Z"
        )


def _calendar_case(spec, ser, site, gaps):
    """docs/methods.md 8: criteria with <=, daylight (astral), hours and closures in a time zone, gaps,
    back-to-back groups, maximum waits and restarts: per start and per activity (every
    attempt), duration, wow and calendar_h exactly as the step-by-step scan."""
    step_h, cols = ser
    t_first, lat, lon = site
    df = frame_of(cols, step_h, t_first, lat, lon)
    try:
        net = parse_network(spec)
    except ConfigError as exc:
        assert "can never hold" in str(exc)  # contradictory random limits: refused, tested apart
        return
    trace: list[dict[str, int | None]] = []
    reasons: list[str] = []
    details: list[dict] = []
    tried: list[list] = []
    met: list = []
    ref = reference(
        spec,
        {k: list(v) for k, v in cols.items()},
        step_h,
        list(range(len(df))),
        trace=trace,
        gaps=gaps,
        reasons=reasons,
        t_first=t_first,
        lat=lat,
        lon=lon,
        details=details,
        attempts=tried,
        met_gap=met,
    )
    if all(r is None for r in ref):
        with pytest.raises(DataError, match="no start can complete"):
            simulate(df, net, starts=df.index, gaps=gaps)
        return
    res = simulate(df, net, starts=df.index, per_activity=True, gaps=gaps)
    assert list(res.reason) == reasons
    _check_gap_detail(res, reasons, met)
    t0 = df.index[0]
    n = len(df)
    got_end = [
        None if e > n else int(e)
        for i in range(n)
        for e in (res.activity_steps[nm][1][i] for nm in trace[i])
    ]
    assert got_end == [e for end in trace for e in end.values()]  # last attempts' ends
    want_d = np.array([np.nan if r is None else (r - t) * step_h for t, r in enumerate(ref)])
    np.testing.assert_array_equal(res.duration_h, want_d)
    nan = np.nan
    np.testing.assert_array_equal(
        res.wow_h, [nan if d["wow"] is None else d["wow"] * step_h for d in details]
    )
    np.testing.assert_array_equal(
        res.calendar_h, [nan if d["calendar"] is None else d["calendar"] * step_h for d in details]
    )
    assert np.all(res.wow_h[~res.censored] >= 0) and np.all(res.calendar_h[~res.censored] >= 0)
    # every attempt of every activity, start by start (abandoned attempts have no start or end)
    att = res.per_activity()
    got = [(r.activity, r.attempt, r.activity_start, r.activity_end) for r in att.itertuples()]
    ts = lambda k: pd.NaT if k is None else t0 + pd.Timedelta(hours=k * step_h)
    pos = {a.name: i for i, a in enumerate(net.activities)}
    want = [
        (nm, no, ts(sv), ts(ev))
        for i, rows in enumerate(tried)
        for nm, no, sv, ev in sorted(rows, key=lambda r: (pos[r[0]], r[1]))
    ]
    starts = [df.index[i] for i, rows in enumerate(tried) for _ in rows]
    assert list(att["start"]) == starts
    assert [g[:2] for g in got] == [w[:2] for w in want]
    assert [(g[2], g[3]) for g in got] == [(w[2], w[3]) for w in want]


_CAL = (
    networks(calendars=True, restarts=True),
    series(),
    sites(),
    st.sampled_from(["censor", "censor", "unworkable"]),
)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(*_CAL)
def test_calendars_and_criteria_match_reference(spec, ser, site, gaps):
    _calendar_case(spec, ser, site, gaps)


@pytest.mark.slow
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(*_CAL)
def test_calendars_and_criteria_match_reference_many(spec, ser, site, gaps):
    _calendar_case(spec, ser, site, gaps)


@settings(max_examples=40, deadline=None)
@given(series(), st.sampled_from([0.0, 3.0, 6.0, 9.0]))
def test_gap_filling_matches_reference(ser, max_gap_h):
    step_h, cols = ser
    df = frame_of(cols, step_h)
    got = fill_frame_gaps(df, ["hs"], step_h, max_gap_h)["hs"].to_numpy()
    want = np.array(ref_fill_h(list(cols["hs"]), step_h, max_gap_h))
    np.testing.assert_array_equal(got, want)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.booleans(), min_size=1, max_size=80), st.integers(1, 8))
def test_next_window_and_run_lengths(w, n):
    m = StepMasks(np.array(w))
    N = len(w)
    for t in range(N):
        rl = 0
        while t + rl < N and w[t + rl]:
            rl += 1
        assert m.rl[t] == rl
        s = next((s for s in range(t, N - n + 1) if all(w[s : s + n])), N + 1)
        assert m.next_window(n)[t] == s
    assert m.next_window(n)[N] == N + 1 and m.next_window(n)[N + 1] == N + 1
    assert list(m.cw) == [sum(w[:k]) for k in range(N + 1)]


# ---------------------------------------------------------------- hand-worked cases


_RST = (networks(restarts=True), series(), sites(), st.sampled_from(["censor", "unworkable"]))


def _restart_past_the_end(hs_at_end: float):
    """A timeout whose restart delay puts the restart target past the record's end."""
    hs = np.zeros(113)
    hs[[8, 25, 39]] = 3.0
    hs[[10, 31, 40, 48, 58]] = 2.75
    hs[-1] = hs_at_end
    tp = np.zeros(113)
    tp[-2] = 9.0
    spec = {
        "name": "random",
        "activity": [
            {"name": "a0", "duration_h": 1, "contingency_h": 0, "limits": {"tp_min": 4.0},
             "mode": "interruptible"},
            {"name": "a1", "duration_h": 1, "limits": {"hs_max": 0.5}, "mode": "continuous",
             "max_wait_h": 0, "on_timeout": "restart:a0", "restart_delay_h": 3,
             "max_restarts": 10},
        ],
    }  # fmt: skip
    return spec, (1.0, {"hs": hs, "wind_speed": np.zeros(113), "tp": tp})


def test_a_restart_target_past_the_record_end_is_censored_end():
    # hypothesis found it: the target's ready step (abandon + delay) lay beyond the sentinel and
    # indexed past the next-window array (IndexError); it is censored `end`, as the reference says
    for hs_at_end in (0.75, 0.25):
        spec, ser = _restart_past_the_end(hs_at_end)
        _calendar_case(spec, ser, ("2001-03-01", 0.0, 0.0), "censor")


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(*_RST)
def test_groups_waits_and_restarts_match_reference(spec, ser, site, gaps):
    _calendar_case(spec, ser, site, gaps)


@pytest.mark.slow
@settings(
    max_examples=400, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(*_RST)
def test_groups_waits_and_restarts_match_reference_many(spec, ser, site, gaps):
    _calendar_case(spec, ser, site, gaps)
