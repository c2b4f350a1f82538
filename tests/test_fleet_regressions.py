"""Fleets the kernel and its hour-by-hour reference once disagreed on, kept as regressions (issue 22).

Hypothesis found the first four in ``test_fleets_with_calendars_match_reference`` on 2026-12-25.
In each the reference was the side that broke docs/methods.md 8 (daylight), not the kernel: at a
site near lon -103 deg in early January the sunset of local solar date D falls a few seconds
after 00:00 UTC of D + 1 (2002-01-03: 2002-01-04 00:00:04.6 UTC at 32 N 103 W), so astral's
``sunset(observer, D)`` on the *UTC* date raises "Unable to find a sunset time on the date
specified". tests/calendar_reference.py took that error for a polar day and, the sun being
above -0.833 deg at local solar noon, permitted the whole UTC date, nights included (06:00 UTC
is 23:08 local solar time). By docs/methods.md 8 the sun rises and sets on every local solar
date there, so only steps wholly inside sunrise..sunset are daylight: the kernel's masks. The
reference now falls back to the noon elevation only on astral's polar errors ("Sun is always
...", "Sun never reaches ..."). What each case looked like:

* case0 (feeders, continuous transit, mobilisation; step 3 h): for start 11 (step 33,
  2002-01-04 15:00 UTC) the reference permitted a0 on 2002-01-05 00:00-15:00 UTC, did items 1
  and 2 at steps 36 and 37, and named item 3 as the one that met the missing step 48; the
  kernel's a0 waits for the 14:00 UTC sunrise (item 1 at step 41, 15:00-18:00 UTC) and item 2
  meets step 48, which is right;
* case1 (closure, daylight, hours, step 1 h): the reference permitted a0 on 2002-01-03
  06:00-10:00 UTC and completed start 18 (step 54) at step 70; no daylight step follows inside
  the record, so the kernel's ``end`` is right;
* case2 (Europe/Oslo hours) and case3 (UTC hours, step 3 h): the reference permitted a0 on
  2002-01-03 06:00-15:00 UTC (so a0 at step 24, 12:00-15:00 UTC, before the 13:53 UTC
  sunrise); the kernel starts it at step 25 (case3) or finds no daylight-and-hours step at
  all (case2, whose 06:00-18:00 Oslo ends at 17:00 UTC), both right.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_fleet_reference import _compare

nan = np.nan

# fmt: off
CASES = [
    {
        "spec": {'items': {'activity': [{'daylight': True,
                                 'duration_h': 1,
                                 'limits': {'hs_max': 1.0},
                                 'name': 'a0',
                                 'with': 'feeder'}],
                   'count': 3,
                   'load': {'duration_h': 1,
                            'hours': '06:00-18:00',
                            'limits': {'hs_max': 2.5}}},
         'name': 'f',
         'port': {'distance_nm': 5},
         'tz': 'America/New_York',
         'vessel': [{'fuel_t_per_day': {'port': 0, 'transit': 0, 'waiting': 0, 'working': 0},
                     'name': 'v0',
                     'rates': {'port': 0, 'transit': 0, 'waiting': 0, 'working': 0},
                     'speed_kn': 5},
                    {'capacity': 1,
                     'fuel_t_per_day': {'port': 0, 'transit': 0, 'waiting': 0, 'working': 0},
                     'mobilisation_h': 1,
                     'name': 'v1',
                     'rates': {'port': 0, 'transit': 0, 'waiting': 0, 'working': 0},
                     'role': 'feeder',
                     'speed_kn': 5,
                     'transit_limits': {'hs_max': 2.0},
                     'transit_mode': 'continuous'},
                    {'capacity': 1,
                     'fuel_t_per_day': {'port': 0, 'transit': 0, 'waiting': 0, 'working': 0},
                     'name': 'v2',
                     'rates': {'port': 0, 'transit': 0, 'waiting': 0, 'working': 0},
                     'role': 'feeder',
                     'speed_kn': 5}]},
        "hs": np.array([0.5, 0.5, 0.5, 0.5, 0.5, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 2.2, 3.5, 0.5, 0.5, 0.5, 0.5, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan, 0.5, 0.5, 0.5, 0.5, 2.7, 0.5, 0.5, 3.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 1.2, 2.2, 0.5, 0.5, 0.5, 0.5, 0.5, 1.2, 2.2, 2.2, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 2.7, 3.5]),
        "step_h": 3.0,
        "site": ('2001-12-31 12:00', 33.754303080448125, -103.64630669917783),
    },
    {
        "spec": {'items': {'activity': [{'closed': ['03-02..03-03'],
                                 'daylight': True,
                                 'duration_h': 1,
                                 'hours': '06:00-18:00',
                                 'name': 'a0'}],
                   'count': 1,
                   'load': {'duration_h': 1,
                            'hours': '06:00-18:00',
                            'limits': {'hs_max': 2.5}}},
         'name': 'f',
         'port': {'distance_nm': 5},
         'tz': 'UTC',
         'vessel': [{'capacity': 1,
                     'fuel_t_per_day': {'port': 0, 'transit': 0, 'waiting': 0, 'working': 0},
                     'name': 'v0',
                     'rates': {'port': 0, 'transit': 0, 'waiting': 0, 'working': 0},
                     'speed_kn': 5}]},
        "hs": np.array([0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]),
        "step_h": 1.0,
        "site": ('2001-12-31 12:00', 32.0, -103.0),
    },
    {
        "spec": {'items': {'activity': [{'daylight': True,
                                 'duration_h': 1,
                                 'hours': '06:00-18:00',
                                 'name': 'a0'}],
                   'count': 1,
                   'load': {'duration_h': 1,
                            'hours': '06:00-18:00',
                            'limits': {'hs_max': 2.5}}},
         'name': 'f',
         'port': {'distance_nm': 5},
         'tz': 'Europe/Oslo',
         'vessel': [{'capacity': 1,
                     'fuel_t_per_day': {'port': 0, 'transit': 0, 'waiting': 0, 'working': 0},
                     'name': 'v0',
                     'rates': {'port': 0, 'transit': 0, 'waiting': 0, 'working': 0},
                     'speed_kn': 5}]},
        "hs": np.array([0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]),
        "step_h": 3.0,
        "site": ('2001-12-31 12:00', 32.0, -103.0),
    },
    {
        "spec": {'items': {'activity': [{'daylight': True,
                                 'duration_h': 1,
                                 'hours': '06:00-18:00',
                                 'name': 'a0'}],
                   'count': 1,
                   'load': {'duration_h': 1,
                            'hours': '06:00-18:00',
                            'limits': {'hs_max': 2.5}}},
         'name': 'f',
         'port': {'distance_nm': 5},
         'tz': 'UTC',
         'vessel': [{'capacity': 1,
                     'fuel_t_per_day': {'port': 0, 'transit': 0, 'waiting': 0, 'working': 0},
                     'name': 'v0',
                     'rates': {'port': 0, 'transit': 0, 'waiting': 0, 'working': 0},
                     'speed_kn': 5}]},
        "hs": np.array([0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]),
        "step_h": 3.0,
        "site": ('2001-12-31 12:00', 32.0, -103.0),
    },
]
# fmt: on


@pytest.mark.parametrize("case", CASES, ids=[f"case{i}" for i in range(len(CASES))])
def test_fleet_equals_reference(case):
    _compare(case["spec"], case["hs"], case["step_h"], case["site"])


@pytest.mark.parametrize(
    ("lon", "daylight", "kind", "missing"),
    [(-103.0, True, "sunrise", "2002-01-03"), (-96.0, "civil", "civil", "2002-01-04")],
)
def test_calendar_reference_across_a_utc_date_without_sunset(lon, daylight, kind, missing):
    """The oracle behind the four cases: at 32 N the sunset (civil: dusk) moves past 00:00 UTC
    in early January, so one UTC date has none and astral raises on it; the reference's
    daylight still equals the kernel's mask hour by hour, and the night after it is dark."""
    import datetime as dt

    import pandas as pd
    from astral import Observer
    from astral.sun import dusk, sunset
    from calendar_reference import ref_permitted

    from wxops.activities.calendar import Calendar, permitted

    day = dt.date.fromisoformat(missing)
    with pytest.raises(ValueError, match="Unable to find"):  # the case this test is about
        (sunset if kind == "sunrise" else dusk)(Observer(32.0, lon, 0.0), day)
    idx = pd.date_range("2002-01-01", "2002-01-07", freq="1h", tz="UTC", inclusive="left")
    got = permitted(Calendar(daylight=kind, lat=32.0, lon=lon), idx, 1.0)
    ref = np.array([ref_permitted({"daylight": daylight}, t, 1.0, "UTC", 32.0, lon) for t in idx])
    assert (got == ref).all(), idx[got != ref]
    night = pd.Timestamp(f"{missing} 06:00", tz="UTC")  # about 23:00 local solar time
    assert not ref[idx.get_loc(night)]
    assert 9 * 6 <= ref.sum() <= 12 * 6  # about 10-11 h of daylight a day, six days


#: a disagreement the randomized runs found after the four above were explained (2026-12-25,
#: not yet decided): a one-feeder fleet whose record ends in three missing steps; start 26 is
#: censored ``gap`` by the kernel and ``end`` by the reference, whose last weather-dependent
#: step (v0's transit out, 78-80) lies before the gap and whose feeder returns through it
#: without limits. Which side is right is issue 22's open question; pinned strict.
OPEN_CASE = {
    "spec": {
        "name": "f",
        "port": {"distance_nm": 10},
        "vessel": [
            {
                "name": "v0",
                "speed_kn": 5,
                "transit_limits": {"hs_max": 2.0},
                "rates": {"port": 0, "transit": 0, "working": 0, "waiting": 0},
                "fuel_t_per_day": {"port": 0, "transit": 0, "working": 0, "waiting": 0},
            },
            {
                "name": "v1",
                "speed_kn": 5,
                "capacity": 1,
                "rates": {"port": 0, "transit": 0, "working": 0, "waiting": 0},
                "fuel_t_per_day": {"port": 0, "transit": 0, "working": 0, "waiting": 0},
                "role": "feeder",
            },
        ],
        "items": {
            "count": 2,
            "load": {"duration_h": 1, "limits": {"hs_max": 2.5}},
            "activity": [{"name": "a0", "duration_h": 1, "with": "feeder"}],
        },
    },
    "hs": np.array([0.5] * 80 + [nan] * 3),
    "step_h": 1.0,
}


@pytest.mark.xfail(strict=True, reason="kernel `gap`, reference `end` at start 26 (issue 22, open)")
def test_feeder_returning_through_the_final_gap():
    _compare(OPEN_CASE["spec"], OPEN_CASE["hs"], OPEN_CASE["step_h"])
