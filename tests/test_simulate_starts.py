"""Network simulation (docs/methods.md 6): start selection, the statistics of the durations
(aggregation) and the perturbed record."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from simulate_strategies import frame_of, hourly

from wxops.activities.network import parse_network
from wxops.activities.simulate import simulate
from wxops.weather.errors import DataError


def test_select_starts_daily_hourly_list_months():
    from wxops.activities.starts import parse_months, select_starts
    from wxops.weather.errors import InputError

    idx = pd.date_range("2001-01-30 01:00", "2001-03-02 22:00", freq="3h", tz="UTC")
    daily = select_starts(idx, "daily")
    # Issue #16: the first 00:00 UTC at or after the record's first step (01-31, not 01-30 01:00),
    # each day's start the first step at or after its midnight.
    assert daily[0] == pd.Timestamp("2001-01-31 01:00", tz="UTC")
    assert daily[1] == pd.Timestamp("2001-02-01 01:00", tz="UTC") and len(daily) == 31
    late = pd.date_range("2001-01-30 11:00", "2001-02-03 23:00", freq="h", tz="UTC")
    assert list(select_starts(late, "daily")) == list(
        pd.date_range("2001-01-31", "2001-02-03", freq="D", tz="UTC")
    )
    on = pd.date_range("2001-01-30 00:00", "2001-02-01 05:00", freq="h", tz="UTC")
    assert select_starts(on, "daily")[0] == on[0]  # a record starting at midnight starts there
    with pytest.raises(DataError, match="holds no 00:00 UTC"):
        select_starts(pd.date_range("2001-01-01 05:00", periods=10, freq="h", tz="UTC"), "daily")
    assert len(select_starts(idx, "hourly")) == len(idx)
    assert list(select_starts(idx, "2001-02-01,2001-02-03T05")) == [
        pd.Timestamp("2001-02-01 01:00", tz="UTC"),
        pd.Timestamp("2001-02-03 07:00", tz="UTC"),
    ]
    assert set(select_starts(idx, "daily", "Feb").month) == {2}
    assert parse_months("Nov-Feb") == [1, 2, 11, 12] and parse_months("May,jun,9") == [5, 6, 9]
    assert parse_months("apr-sept") == [4, 5, 6, 7, 8, 9]
    with pytest.raises(DataError, match="outside the record"):
        select_starts(idx, "2002-01-01")
    with pytest.raises(DataError, match="no start in months Jun"):
        select_starts(idx, "daily", "Jun")
    with pytest.raises(InputError, match="not a date"):
        select_starts(idx, "tomorrow")


def test_summarise_hand_values():
    from wxops.activities.aggregate import exceedance, rank_campaign, summarise

    # 5 hourly starts of one day with known durations; one censored.
    hs = [1, 1, 3, 1, 1, 1, 3, 1, 1, 3]
    df = hourly(hs)
    net = parse_network(
        {"name": "n", "activity": [{"name": "a", "duration_h": 2, "limits": {"hs_max": 2}}]}
    )
    res = simulate(df, net, starts=df.index)
    # windows of 2 begin at 0, 3, 4, 7: durations from 0..8 = 2, 4, 3, 2, 2, 4, 3, 2, nan, nan
    np.testing.assert_array_equal(res.duration_h, [2, 4, 3, 2, 2, 4, 3, 2, np.nan, np.nan])
    s = summarise(res, by="all", deadline_h=2.0).iloc[0]
    d = np.array([2, 4, 3, 2, 2, 4, 3, 2], dtype=float)
    assert (s["n_starts"], s["n"], s["n_censored"]) == (10, 8, 2)
    assert s["mean_h"] == d.mean() and s["p90_h"] == np.percentile(d, 90)
    assert s["p10_h"] == 2.0 and s["p50_h"] == 2.5 and s["wow_p50_h"] == 0.5
    assert s["p_deadline"] == 0.5
    ex = exceedance(res, by="all")
    assert ex["p_exceed"].iloc[0] == 0.5 and ex["duration_h"].iloc[-1] == 4.0
    assert ex["p_exceed"].iloc[-1] == 0.0
    r = rank_campaign(res, by="month")
    assert list(r["rank"]) == [1] and r["period"].iloc[0] == "Mar"


def test_perturb_without_error_reproduces_record_and_bias_shifts():
    from wxops.activities.aggregate import summarise
    from wxops.activities.perturb import PerturbSpec, parse_perturb, perturbed_spread

    assert parse_perturb("sd=0.3,bias=-0.1,n=7,seed=2") == PerturbSpec(0.3, -0.1, 7, 2)
    rng = np.random.default_rng(5)
    df = frame_of({"hs": np.round(rng.uniform(0, 3, 600), 2)}, 1.0)
    net = parse_network(
        {
            "name": "n",
            "activity": [
                {"name": "a", "duration_h": 4, "limits": {"hs_max": 2}},
                {"name": "b", "duration_h": 3, "mode": "interruptible", "limits": {"hs_max": 1.5}},
            ],
        }
    )
    starts = df.index[:400:5]
    rec = summarise(simulate(df, net, starts=starts), by="all").iloc[0]
    out = perturbed_spread(df, net, PerturbSpec(0.0, 0.0, 3, 1), starts=starts, by="all").iloc[0]
    assert out["p50_h_p10"] == out["p50_h_p90"] == rec["p50_h"]
    shifted = df.copy()
    shifted["hs"] = df["hs"] + 0.25
    want = summarise(simulate(shifted, net, starts=starts), by="all").iloc[0]
    out = perturbed_spread(df, net, PerturbSpec(0.0, 0.25, 2, 1), starts=starts, by="all").iloc[0]
    assert out["p90_h_p50"] == want["p90_h"]


def test_a_buoy_reporting_at_50_minutes_gets_its_schedule():
    """A measured buoy steps at :50 (NDBC): ``--schedule`` starts as daily starts do, at the first
    step at or after 00:00 UTC of the day (00:50), and the dates keep that offset, on the record's
    step (docs/methods.md 8 Schedule dates).

    Oracle: the starts by hand (one 00:50 per year on 06-01), and each date = the planned day +
    00:50 + a duration some start reached (inverted_cdf), a whole number of steps.
    """
    from wxops.activities.aggregate import schedule
    from wxops.activities.starts import schedule_header, schedule_starts, start_time_of_day

    rng = np.random.default_rng(5)
    n = 24 * 365 * 4
    df = frame_of({"hs": rng.gamma(2.0, 0.6, n)}, 1.0, t_first="2001-01-01 00:50")
    st = schedule_starts(df.index, "06-01")
    assert list(st) == [pd.Timestamp(f"{y}-06-01 00:50", tz="UTC") for y in range(2001, 2005)]
    assert start_time_of_day(st) == pd.Timedelta(minutes=50)
    net = parse_network(
        {"name": "n", "activity": [{"name": "a", "duration_h": 6, "limits": {"hs_max": 1.2}}]}
    )
    res = simulate(df, net, starts=st, per_activity=True)
    (item,) = schedule(res, "2027-06-01")
    reached = set(res.duration_h[~res.censored])
    end = pd.Timestamp(item["end_p50_date"])
    hours = (end - pd.Timestamp("2027-06-01 00:50", tz="UTC")) / pd.Timedelta(hours=1)
    assert end.minute == 50 and hours in reached
    head = schedule_header("06-01", 4, "0 censored", start_time_of_day(st))
    assert head.startswith("schedule for a start on 06-01 00:50 UTC, the record's first step")
    # a 3-hourly record from 01:00 starts at 01:00; a record without that day says so
    three = frame_of({"hs": np.ones(8 * 400)}, 3.0, t_first="2001-01-01 01:00")
    assert schedule_starts(three.index, "06-01")[0] == pd.Timestamp("2001-06-01 01:00", tz="UTC")
    with pytest.raises(DataError, match="has a step on 06-01"):
        schedule_starts(hourly([1.0] * 48).index, "06-01")
