"""The vectorised fleet simulation equals the hour-by-hour reference of docs/methods.md 9, exactly."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from fleet_reference import STATES, fleets, reference
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from simulate_strategies import frame_of, sites

from wxops.activities.fleet.io import parse_fleet
from wxops.activities.fleet.simulate import simulate_fleet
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


def _compare(spec, hs, step_h, site=("2001-03-01", None, None)):
    t_first, lat, lon = site
    df = frame_of({"hs": hs}, step_h, t_first, lat, lon)
    fleet = parse_fleet(spec)
    starts = list(range(0, len(hs), 3))
    ref = reference(spec, {"hs": list(hs)}, step_h, starts, t_first=t_first, lat=lat, lon=lon)
    try:
        res = simulate_fleet(df, fleet, starts=df.index[starts], per_activity=True)
    except DataError as exc:  # every start censored: so must the reference say
        assert "no start can complete" in str(exc), exc
        assert all(r["reason"] for r in ref)
        return
    pa = res.per_activity()
    pos = {t: j for j, t in enumerate(res.start)}
    n = len(hs)
    got_acts: dict[int, list] = {j: [] for j in range(len(starts))}
    for r in pa.itertuples(index=False):
        s_, e_ = (
            (t - df.index[0]) / pd.Timedelta(hours=step_h)
            for t in (r.activity_start, r.activity_end)
        )
        if pd.notna(e_) and e_ <= n:
            got_acts[pos[r.start]].append((r.vessel, r.activity, int(r.item), int(s_), int(e_)))
    for j, r in enumerate(ref):
        assert res.reason[j] == r["reason"], (j, r, res.reason[j])
        if r["reason"] == "gap":  # the earliest missing step met, and what met it
            u0, who = r["met_gap"]
            assert res.gap_step[j] == u0, (j, r["met_gap"], res.gap_step[j])
            assert (res.gap_activity[j], int(res.gap_item[j])) in who, (j, who)
            flagged = pa[(pa["start"] == res.start[j]) & pa["met_gap"]]
            assert len(flagged) == 1 and (flagged["censored"] == "gap").all()
        if r["reason"]:
            continue
        assert sorted(got_acts[j]) == r["activities"], j  # every activity's start and end
        assert res.duration_h[j] == (r["completion"] - starts[j]) * step_h
        for i, v in enumerate(res.vessels):
            got = {s: res.state_h[i, k, j] / step_h for k, s in enumerate(STATES)}
            assert got == r["state"][v], (j, v, got, r["state"][v])
            assert res.trips[i, j] == r["trips"][v]


# the same examples every run (derandomized): the four disagreements of issue 22 were the calendar
# reference's (tests/test_fleet_regressions.py), but a random run found another one, open and
# pinned there (test_feeder_returning_through_the_final_gap); a CI run must not depend on
# whether its random draw meets such a case. Search more with a seed: --hypothesis-seed=N and
# derandomize off, then add what it finds to tests/test_fleet_regressions.py
_FAST = settings(
    max_examples=15,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
_SLOW = settings(
    max_examples=400,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)


@_FAST
@given(spec=fleets(feeder=False), hs=records(), step_h=st.sampled_from([1.0, 0.5, 3.0]))
def test_carriers_match_reference(spec, hs, step_h):
    _compare(spec, hs, step_h)


@_FAST
@given(spec=fleets(feeder=True), hs=records(), step_h=st.sampled_from([1.0, 0.5]))
def test_feeders_match_reference(spec, hs, step_h):
    _compare(spec, hs, step_h)


@_FAST
@given(
    spec=fleets(calendars=True),
    hs=records(),
    step_h=st.sampled_from([1.0, 0.5, 3.0]),
    site=sites(),
)
def test_fleets_with_calendars_match_reference(spec, hs, step_h, site):
    """docs/methods.md 9 on 8: daylight, hours and closures on the load and item activities
    of a fleet, in the file's zone, on the site's coordinates."""
    _compare(spec, hs, step_h, site)


@pytest.mark.slow
@_SLOW
@given(
    spec=fleets(calendars=True),
    hs=records(),
    step_h=st.sampled_from([1.0, 0.5, 3.0]),
    site=sites(),
)
def test_fleets_with_calendars_match_reference_many(spec, hs, step_h, site):
    _compare(spec, hs, step_h, site)


@pytest.mark.slow
@_SLOW
@given(spec=fleets(), hs=records(), step_h=st.sampled_from([1.0, 0.5, 3.0]))
def test_fleets_match_reference_many(spec, hs, step_h):
    _compare(spec, hs, step_h)
