"""Known disagreements of the fleet kernel with its hour-by-hour reference (issue 22).

Hypothesis found these four cases of ``test_fleets_with_calendars_match_reference`` on
2026-12-25 (the code of the session's start disagrees the same way): feeders with a
continuous transit or a mobilisation delay under daylight and working hours, where the kernel
censors a start the reference completes, or names another item as the one that met a gap.
They are pinned, strict: the day the kernel and the reference agree, the mark must go.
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


@pytest.mark.xfail(strict=True, reason="the fleet kernel and its reference disagree (issue 22)")
@pytest.mark.parametrize("case", CASES, ids=[f"case{i}" for i in range(len(CASES))])
def test_known_disagreement(case):
    _compare(case["spec"], case["hs"], case["step_h"], case["site"])
