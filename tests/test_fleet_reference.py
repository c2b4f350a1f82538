"""The vectorised fleet simulation equals the hour-by-hour reference of docs/methods.md 9, exactly."""

from __future__ import annotations

import numpy as np
import pytest
from fleet_reference import STATES, fleets, reference
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from simulate_strategies import frame_of

from wxops.activities.fleet import simulate_fleet
from wxops.activities.fleet_io import parse_fleet
from wxops.weather.errors import DataError


@st.composite
def records(draw):
    n = draw(st.integers(30, 140))
    base = draw(st.lists(st.sampled_from([0.5, 1.2, 1.7, 2.2, 2.7, 3.5]), min_size=n, max_size=n))
    hs = np.array(base, dtype=float)
    for _ in range(draw(st.integers(0, 3))):  # gaps: short ones are filled, long ones are not
        a = draw(st.integers(0, n - 1))
        hs[a : a + draw(st.integers(1, 12))] = np.nan
    return hs


def _compare(spec, hs, step_h):
    df = frame_of({"hs": hs}, step_h)
    fleet = parse_fleet(spec)
    starts = list(range(0, len(hs), 3))
    ref = reference(spec, {"hs": list(hs)}, step_h, starts)
    try:
        res = simulate_fleet(df, fleet, starts=df.index[starts])
    except DataError as exc:  # every start censored: so must the reference say
        assert "no start can complete" in str(exc), exc
        assert all(r["reason"] for r in ref)
        return
    for j, r in enumerate(ref):
        assert res.reason[j] == r["reason"], (j, r, res.reason[j])
        if r["reason"]:
            continue
        assert res.duration_h[j] == (r["completion"] - starts[j]) * step_h
        for i, v in enumerate(res.vessels):
            got = {s: res.state_h[i, k, j] / step_h for k, s in enumerate(STATES)}
            assert got == r["state"][v], (j, v, got, r["state"][v])
            assert res.trips[i, j] == r["trips"][v]


_FAST = settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
_SLOW = settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@_FAST
@given(spec=fleets(feeder=False), hs=records(), step_h=st.sampled_from([1.0, 0.5, 3.0]))
def test_carriers_match_reference(spec, hs, step_h):
    _compare(spec, hs, step_h)


@_FAST
@given(spec=fleets(feeder=True), hs=records(), step_h=st.sampled_from([1.0, 0.5]))
def test_feeders_match_reference(spec, hs, step_h):
    _compare(spec, hs, step_h)


@pytest.mark.slow
@_SLOW
@given(spec=fleets(), hs=records(), step_h=st.sampled_from([1.0, 0.5, 3.0]))
def test_fleets_match_reference_many(spec, hs, step_h):
    _compare(spec, hs, step_h)
