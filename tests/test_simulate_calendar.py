"""Calendars (docs/methods.md 8): the vectorised sun against astral, polar days, hours across DST, closures."""

from __future__ import annotations

import datetime as dt

import numpy as np
import pandas as pd
import pytest
from astral import Observer
from astral.sun import SunDirection, time_of_transit
from simulate_strategies import frame_of

from wxops.activities.calendar import (
    DAYLIGHT,
    Calendar,
    months_without_window,
    parse_closed,
    parse_hours,
    permitted,
    sun_transits,
)
from wxops.activities.network import parse_network
from wxops.activities.simulate import simulate


def test_sun_transits_equal_astral_to_the_microsecond():
    rng = np.random.default_rng(4)
    for k in range(200):
        lat, lon = rng.uniform(-65, 65), rng.uniform(-180, 180)
        day = int(rng.integers(0, 25_000))
        kind = ("sunrise", "civil")[k % 2]
        rising = bool(k % 3)
        got = sun_transits(lat, lon, np.array([day]), DAYLIGHT[kind][0], rising)[0]
        try:
            t = time_of_transit(
                Observer(lat, lon, 0.0),
                dt.date(1970, 1, 1) + dt.timedelta(days=day),
                90.0 + DAYLIGHT[kind][0],
                SunDirection.RISING if rising else SunDirection.SETTING,
            )
        except ValueError:
            assert np.isnan(got)
            continue
        want = (t - dt.datetime(1970, 1, 1, tzinfo=dt.UTC)) // dt.timedelta(microseconds=1)
        assert abs(got / 1000 - want) <= 1


def test_polar_day_and_night_at_svalbard():
    cal = Calendar(daylight="sunrise", lat=78.2, lon=15.6)
    winter = pd.date_range("2001-01-01", periods=72, freq="h", tz="UTC")
    summer = pd.date_range("2001-06-20", periods=72, freq="h", tz="UTC")
    assert not permitted(cal, winter, 1.0).any()  # polar night: elevation at solar noon < -0.833
    assert permitted(cal, summer, 1.0).all()  # midnight sun


def test_hours_across_dst_and_wrapping_and_closures():
    # Europe/Oslo moves from UTC+1 to UTC+2 on 2001-03-25 at 01:00 UTC.
    idx = pd.date_range("2001-03-24", periods=72, freq="h", tz="UTC")
    cal = Calendar(hours=parse_hours("06:00-18:00"), tz="Europe/Oslo")
    ok = permitted(cal, idx, 1.0)
    hours = lambda day: [t.hour for t, v in zip(idx, ok) if v and t.day == day]
    assert hours(24) == list(range(5, 17)) and hours(25) == list(range(4, 16))
    night = permitted(Calendar(hours=parse_hours("18:00-06:00")), idx, 1.0)
    assert [t.hour for t, v in zip(idx[:24], night[:24]) if v] == [0, 1, 2, 3, 4, 5] + list(
        range(18, 24)
    )
    assert permitted(Calendar(hours=parse_hours("00:00-24:00")), idx, 1.0).all()
    shut = Calendar(closed=parse_closed(["03-25..03-25"]), tz="Europe/Oslo")
    ok = permitted(shut, idx, 1.0)
    # local 03-25 = 2001-03-24 23:00 UTC .. 2001-03-25 22:00 UTC (23 h: the DST day)
    assert (~ok).sum() == 23 and not ok[23] and ok[22] and ok[46] and not ok[45]
    with pytest.raises(ValueError, match="02-29 does not exist every year"):
        parse_closed(["02-29..03-01"])
    # a 3 h step overlapping a closed day by one hour is not permitted
    idx3 = pd.date_range("2001-03-24 21:00", periods=3, freq="3h", tz="UTC")
    assert list(permitted(Calendar(closed=parse_closed(["03-25..03-25"])), idx3, 3.0)) == [
        True,
        False,
        False,
    ]


def test_calendar_only_activity_waits_and_wow_excludes_calendar_time():
    # Hourly from 00:00 UTC, hours 06:00-18:00 UTC, a 4 h continuous job without weather limits,
    # then a 4 h continuous lift (hs < 2) inside the same hours.
    hs = np.ones(48)
    hs[8:12] = 3.0  # bad weather 08-12 on day one
    df = frame_of({"hs": hs}, 1.0)
    net = parse_network(
        {
            "name": "c",
            "activity": [
                {"name": "prep", "duration_h": 4, "hours": "06:00-18:00"},
                {"name": "lift", "duration_h": 4, "hours": "06:00-18:00", "limits": {"hs_max": 2}},
            ],
        }
    )
    res = simulate(df, net, starts=df.index[[0, 20]], per_activity=True)
    # start 00:00: prep 06-10; lift: 10-11 bad, 12-16 -> completes 16:00 = 16 h.
    # perfect weather with the calendar: prep 06-10, lift 10-14 -> 14 h: wow 2 h, calendar 6 h.
    # start 20:00: prep 06-10 next day, lift 10-14 -> 18 h, all of it calendar or work.
    np.testing.assert_array_equal(res.duration_h, [16, 18])
    np.testing.assert_array_equal(res.wow_h, [2, 0])
    np.testing.assert_array_equal(res.calendar_h, [6, 10])
    assert res.base_h == 8


def test_months_without_window_at_60n():
    # 16 h of daylight at 60 N only around midsummer; a 16 h window fits May-Jul only.
    cal = Calendar(daylight="sunrise", lat=60.0, lon=0.0)
    bad = months_without_window(cal, 16)
    assert 6 not in bad and 12 in bad and 1 in bad and 3 in bad and 9 in bad


def test_group_member_calendar_counts_as_calendar_time():
    # sail 2 h (no limits) then lift 2 h in hours 06:00-18:00 UTC, back to back: from 00:00 the
    # group starts at 04:00 (lift 06-08). Perfect weather with the calendar: the same, so wow 0
    # and calendar_h = 8 - 4 = 4 h.
    df = frame_of({"hs": np.ones(30)}, 1.0)
    net = parse_network(
        {
            "name": "g",
            "activity": [
                {"name": "sail", "duration_h": 2, "group": "go"},
                {
                    "name": "lift",
                    "duration_h": 2,
                    "hours": "06:00-18:00",
                    "limits": {"hs_max": 2},
                    "group": "go",
                },
            ],
        }
    )
    res = simulate(df, net, starts=df.index[:1])
    assert res.duration_h[0] == 8 and res.wow_h[0] == 0 and res.calendar_h[0] == 4
    assert res.has_calendar
