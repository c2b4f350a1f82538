"""Invariants of decisions on forecasts (docs/methods.md 13) on the bundled NORA10 and under hypothesis.

* Zero error (s0 = s1 = bias = 0), alpha = 1 and p_accept = 0: the decided run IS the
  perfect-foresight simulation start by start (durations, waits, censoring), with no
  exceedance and no lost opportunity: on NORA10 (a network with a limiting-Hs table,
  interruptible and weather-independent activities) and on random networks (groups,
  maximum waits, calendars) and series with gaps.
* Monotonicity on real data: lowering alpha lowers the probability of an exceedance per
  start and raises the P50 duration (mean over realisations, NORA10, January and July).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from simulate_strategies import frame_of, networks, series, sites

from wxops.activities.decide import DecisionRule, ErrorModel, SyntheticForecasts, decide
from wxops.activities.decide.run import parse_sweep, sweep
from wxops.activities.network import load_network, parse_network
from wxops.activities.starts import select_starts
from wxops.weather.errors import ConfigError, DataError, InputError

ZERO = ErrorModel()


def _same_as_perfect(res):
    p = res.perfect
    for k in range(res.realisations):
        assert list(res.reason[k]) == list(p.reason)
        np.testing.assert_array_equal(res.duration_h[k], p.duration_h)
        np.testing.assert_array_equal(res.wow_h[k], p.wow_h)
    assert res.n_exceed.sum() == 0 and res.n_abort.sum() == 0
    assert res.lost_h.sum() == 0


@pytest.fixture(scope="module")
def nora(series):
    net = load_network("data/examples/network_module_lift.toml")
    return series, net


@pytest.mark.parametrize(
    "rule,members",
    [("alpha", 0), ("alpha", 4), ("ensemble", 4), ("both", 4)],
)
def test_zero_error_is_perfect_foresight_on_nora10(nora, rule, members):
    s, net = nora
    fc = SyntheticForecasts(ZERO, members=members, seed=3)
    res = decide(s, net, fc, alpha=1.0, rule=DecisionRule(rule=rule, p_accept=0.0), realisations=2)
    _same_as_perfect(res)
    assert res.perfect.n_censored < res.n_starts  # a real comparison, not all censored


def _strip(spec):
    for a in spec["activity"]:
        for k in ("on_timeout", "restart_delay_h", "max_restarts"):
            a.pop(k, None)
    return spec


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    networks(calendars=True, restarts=True).map(_strip),
    series(),
    sites(),
    st.sampled_from(["alpha", "ensemble", "both"]),
    st.sampled_from(["censor", "censor", "unworkable"]),
    st.sampled_from([0.0, 0.0, 2.0]),
)
def test_zero_error_is_perfect_foresight_under_hypothesis(spec, ser, site, rule, gaps, lead_h):
    step_h, cols = ser
    t_first, lat, lon = site
    df = frame_of(cols, step_h, t_first, lat, lon)
    try:
        net = parse_network(spec)
    except ConfigError:
        return
    members = 0 if rule == "alpha" else 3
    fc = SyntheticForecasts(ZERO, members=members, issue_every_h=6.0 if step_h != 3.0 else 3.0)
    r = DecisionRule(rule=rule, p_accept=0.0, decision_lead_h=lead_h)
    try:
        res = decide(df, net, fc, starts=df.index, alpha=1.0, rule=r, gaps=gaps)
    except DataError as exc:
        assert "no start can complete" in str(exc)
        return
    _same_as_perfect(res)


def test_monotone_in_alpha_on_nora10(nora):
    """Lower alpha: fewer exceedances, longer campaigns (expected over 8 realisations)."""
    s, net = nora
    st_ = select_starts(s.index, "daily", "Jan,Jul")[::3]
    fc = SyntheticForecasts(ErrorModel(0.15, 0.05, 0.8, 0.0))
    table, _ = sweep(s, net, fc, "alpha", [0.7, 0.85, 1.0], by="all", starts=st_, realisations=8)
    t = table[table["period"] == "all"].sort_values("value")
    p_ex = t["p_exceed_start"].to_numpy()
    p50 = t["p50_h"].to_numpy()
    assert np.all(np.diff(p_ex) > 0), p_ex  # higher alpha: more exceedances
    assert np.all(np.diff(p50) <= 0), p50  # higher alpha: shorter or equal P50
    assert p50[0] > p50[-1]
    # the paired cost of forecast error is never a saving at the median with alpha 0.7
    assert t["d_p50_h"].iloc[0] >= 0


def test_parse_sweep():
    assert parse_sweep("alpha=0.6:1.0:0.1") == ("alpha", [0.6, 0.7, 0.8, 0.9, 1.0])
    assert parse_sweep("p_accept=0,0.1") == ("p_accept", [0.0, 0.1])
    for bad in ("beta=1", "alpha=0:1:0.5", "alpha=1:0.5:0.1", "alpha=0.5:1:0"):
        with pytest.raises(InputError, match="--sweep"):
            parse_sweep(bad)


def test_ensemble_rule_needs_members(nora):
    s, net = nora
    with pytest.raises(ConfigError, match="needs ensemble members"):
        decide(
            s,
            net,
            SyntheticForecasts(ZERO),
            rule=DecisionRule(rule="ensemble"),
            starts=s.index[:1],
        )
