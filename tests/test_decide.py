"""Campaigns decided on forecasts (docs/methods.md 13) against the plain loop of tests/decide_reference.py.

The reference scans starts, activities, candidate steps and issues one by one; the
vectorised kernel must give exactly its censoring reason, completion, exceedances,
aborts and lost-opportunity steps for every start, on random networks (back-to-back
groups, maximum waits, calendars), series with gaps and arbitrary forecasts (issues
with partial cover, deterministic or members).
"""

from __future__ import annotations

import numpy as np
import pytest
from decide_reference import reference_decide
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from simulate_strategies import frame_of, networks, series, sites

from wxops.activities.decide import DecisionRule, ForecastSet, decide
from wxops.activities.network import parse_network
from wxops.weather.errors import ConfigError, DataError


class FixedForecasts:
    """One given :class:`ForecastSet`, whatever the realisation."""

    name = "fixed"

    def __init__(self, fset: ForecastSet):
        self.fset = fset

    def describe(self) -> str:
        return "fixed test forecasts"

    def realise(self, frame, step_h, k, horizon, lead_steps):
        return self.fset


def _forecast(cols, n, seed, members, k, first, horizon):
    rng = np.random.default_rng(seed)
    issues = np.arange(first, n, k, dtype=np.int64)
    cover = np.full(issues.size, horizon, dtype=np.int64)
    if seed % 4 == 0:  # now and then issues that cover less (a candidate without a forecast)
        part = rng.random(issues.size) < 0.1
        cover[part] = rng.integers(0, horizon + 1, int(part.sum()))
    t = issues[:, None] + np.arange(horizon)[None, :]
    inside = (t >= 0) & (t < n)
    values = {}
    shape = (members, *t.shape) if members else t.shape
    for var, x in cols.items():
        truth = np.where(inside, x[np.clip(t, 0, n - 1)], np.nan)
        f = rng.choice([0.6, 0.9, 1.0, 1.0, 1.1, 1.5], size=shape)
        values[var] = truth * f
    return ForecastSet("fixed", issues, horizon, cover.astype(np.int64), values, members)


def _strip_restarts(spec):
    for a in spec["activity"]:
        a.pop("on_timeout", None)
        a.pop("restart_delay_h", None)
        a.pop("max_restarts", None)
    return spec


def _check(spec, ser, fc, rule, alpha, site=None, gaps="censor"):
    step_h, cols = ser
    t_first, lat, lon = site if site is not None else ("2001-03-01", None, None)
    df = frame_of(cols, step_h, t_first, lat, lon)
    n = len(df)
    try:
        net = parse_network(spec)
    except ConfigError as exc:
        assert "can never hold" in str(exc)
        return
    seed, members, k, first, horizon = fc
    fset = _forecast(cols, n, seed, members, k, first, horizon)
    ref = reference_decide(
        spec,
        {c: list(v) for c, v in cols.items()},
        step_h,
        list(range(n)),
        list(fset.issues),
        list(fset.cover),
        {v: a.tolist() for v, a in fset.values.items()},
        members=members,
        alpha=alpha,
        rule=rule.rule,
        p_accept=rule.p_accept,
        on_exceed=rule.on_exceed,
        abort_delay_h=rule.abort_delay_h,
        decision_lead_h=rule.decision_lead_h,
        gaps=gaps,
        t_first=t_first,
        lat=lat,
        lon=lon,
    )
    try:
        res = decide(
            df, net, FixedForecasts(fset), starts=df.index, rule=rule, alpha=alpha, gaps=gaps
        )
    except DataError as exc:
        # the perfect-foresight reference has no completed start, or no decided start completes
        assert "no start can complete" in str(exc)
        assert all(r["reason"] for r in ref) or "with decisions" not in str(exc)
        return
    assert list(res.reason[0]) == [r["reason"] for r in ref]
    want = np.array(
        [
            np.nan if r["completion"] is None else (r["completion"] - t) * step_h
            for t, r in enumerate(ref)
        ]
    )
    np.testing.assert_array_equal(res.duration_h[0], want)
    ok = res.reason[0] == ""
    assert list(res.n_exceed[0][ok]) == [r["n_exceed"] for r in ref if not r["reason"]]
    assert list(res.n_abort[0][ok]) == [r["n_abort"] for r in ref if not r["reason"]]
    np.testing.assert_array_equal(
        res.lost_h[0][ok], [r["lost"] * step_h for r in ref if not r["reason"]]
    )


_rules = st.builds(
    DecisionRule,
    rule=st.just("alpha"),
    on_exceed=st.sampled_from(["abort", "abort", "continue"]),
    abort_delay_h=st.sampled_from([0.0, 1.0, 3.0]),
    decision_lead_h=st.sampled_from([0.0, 0.0, 1.0, 3.0]),
)
_fc = st.tuples(
    st.integers(0, 2**32 - 1),
    st.just(0),
    st.integers(1, 4),
    st.sampled_from([-8, -4, -4, -4, 0, 2]),
    st.sampled_from([8, 40, 80, 80]),
)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    networks(restarts=True).map(_strip_restarts),
    series(),
    _fc,
    _rules,
    st.sampled_from([1.0, 0.8]),
    st.sampled_from(["censor", "censor", "unworkable"]),
)
def test_deterministic_matches_reference(spec, ser, fc, rule, alpha, gaps):
    _check(spec, ser, fc, rule, alpha, gaps=gaps)


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    networks(restarts=True).map(_strip_restarts),
    series(),
    _fc.map(lambda t: (t[0], 3, *t[2:])),
    st.builds(
        DecisionRule,
        rule=st.sampled_from(["ensemble", "both", "alpha"]),
        p_accept=st.sampled_from([0.0, 0.34, 0.67]),
        on_exceed=st.sampled_from(["abort", "continue"]),
        abort_delay_h=st.sampled_from([0.0, 2.0]),
    ),
    st.sampled_from([1.0, 0.8]),
)
def test_ensemble_matches_reference(spec, ser, fc, rule, alpha):
    _check(spec, ser, fc, rule, alpha)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    networks(calendars=True, restarts=True).map(_strip_restarts),
    series(),
    sites(),
    _fc,
    _rules,
)
def test_calendars_match_reference(spec, ser, site, fc, rule):
    _check(spec, ser, fc, rule, 0.8, site=site)


def test_restart_networks_are_refused():
    spec = {
        "name": "r",
        "activity": [
            {"name": "a", "duration_h": 2},
            {
                "name": "b",
                "duration_h": 2,
                "limits": {"hs_max": 1.0},
                "max_wait_h": 2,
                "on_timeout": "restart:a",
            },
        ],
    }
    df = frame_of({"hs": np.full(50, 0.5)}, 1.0)
    fset = _forecast({"hs": np.full(50, 0.5)}, 50, 1, 0, 2, 0, 10)
    with pytest.raises(ConfigError, match="on_timeout restarts are not supported"):
        decide(df, parse_network(spec), FixedForecasts(fset), starts=df.index, alpha=1.0)


def test_archive_on_the_record_grid():
    """Issues count from the first step at or after their issue time; values are interpolated
    linearly between the forecast's own valid times, never extrapolated; members kept."""
    import pandas as pd

    from wxops.activities.decide.archive import archive_set

    idx = pd.date_range("2000-01-01", periods=24, freq="h", tz="UTC")
    t = pd.Timestamp("2000-01-01 01:30", tz="UTC")
    rows = []
    for m in (0, 1):
        for k, hours in enumerate((1.5, 4.5, 7.5)):  # valid times 01:30, 04:30, 07:30
            rows.append({"issued": t, "member": m, "time": t + pd.Timedelta(hours=hours - 1.5),
                         "hs": 1.0 + k + 10 * m})  # fmt: skip
    fs = archive_set(pd.DataFrame(rows), idx, 1.0, ["hs"])
    assert list(fs.issues) == [2]  # 01:30 -> the step at 02:00
    assert fs.members == 2 and fs.cover[0] == fs.horizon == 6  # leads 02:00 .. 07:00
    # step 02:00 lies 1/6 of the way from 01:30 (1.0) to 04:30 (2.0)
    np.testing.assert_allclose(
        fs.values["hs"][0, 0, :], [1 + 1 / 6, 1.5, 1 + 5 / 6, 2 + 1 / 6, 2.5, 2 + 5 / 6]
    )
    np.testing.assert_allclose(fs.values["hs"][1, 0, 0], 11 + 1 / 6)
