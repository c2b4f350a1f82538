"""Fleet campaigns (docs/methods.md 9): hand cases, cost, dispatch, gaps, summaries, validation."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from simulate_strategies import frame_of

from wxops.activities.fleet.io import load_fleet, parse_fleet
from wxops.activities.fleet.simulate import nominal, simulate_fleet
from wxops.activities.fleet.summaries import compare_fleets, fleet_summary, rank_fleet
from wxops.bundled import examples_dir
from wxops.weather.errors import ConfigError


def _spec(**over):
    spec = {
        "name": "f",
        "port": {"distance_nm": 10},
        "vessel": [
            {
                "name": "a",
                "speed_kn": 10,
                "capacity": 2,
                "rates": {"working": 240, "waiting": 24, "transit": 48, "port": 0},
                "fuel_t_per_day": {"working": 24, "waiting": 0, "transit": 48, "port": 0},
                "mobilisation": 1000,
            }
        ],
        "items": {
            "count": 3,
            "load": {"duration_h": 2},
            "activity": [{"name": "lift", "duration_h": 3, "limits": {"hs_max": 2}}],
        },
    }
    spec.update(over)
    return spec


def test_one_vessel_hand_case_states_and_cost():
    # Trip 1: load 2, out 1, two lifts 3 + 3, back 1 = 10 h; trip 2: 2 + 1 + 3 + 1 = 7 h.
    nom = nominal(parse_fleet(_spec()))
    assert nom["duration_h"] == 17
    assert nom["trips"] == {"a": 2}
    assert nom["state_h"]["a"] == {"port": 4, "transit": 4, "working": 9, "waiting": 0}
    # cost = 9 h x 10/h + 4 h x 2/h + 1000; fuel 9 x 1 + 4 x 2 = 17 t; CO2 x 3.206
    assert nom["cost"] == pytest.approx(9 * 10 + 4 * 2 + 1000)
    assert nom["fuel_t"] == pytest.approx(17)
    assert nom["co2_t"] == pytest.approx(17 * 3.206)


def test_weather_wait_counts_as_waiting_and_costs_its_rate():
    # hs >= 2 at steps 3..5: the first lift (ready at 3) waits 3 h.
    hs = np.full(60, 1.0)
    hs[3:6] = 3.0
    df = frame_of({"hs": hs}, 1.0)
    res = simulate_fleet(df, parse_fleet(_spec()), starts=df.index[:1])
    assert res.duration_h[0] == 20 and res.wow_h[0] == 3
    row = res.per_start().iloc[0]
    assert row["a_waiting_h"] == 3 and row["a_working_h"] == 9
    assert row["cost"] == pytest.approx(9 * 10 + 4 * 2 + 3 * 1 + 1000)
    assert row["co2_t"] == pytest.approx(row["fuel_t"] * 3.206)


def test_two_vessels_first_free_takes_the_next_trip_ties_in_file_order():
    spec = _spec(
        vessel=[
            dict(_spec()["vessel"][0], name="a", capacity=1),
            dict(_spec()["vessel"][0], name="b", capacity=1, mobilisation_h=2),
        ]
    )
    spec["items"]["count"] = 3
    nom = nominal(parse_fleet(spec))
    # a is free at 0: trip 1 (2+1+3+1 = 7, back at 7); b free at 2: trip 2 (back at 9);
    # a takes trip 3 at 7 (back at 14). Both free at the same time: file order (see below).
    assert nom["trips"] == {"a": 2, "b": 1}
    assert nom["duration_h"] == 14
    spec["vessel"][1]["mobilisation_h"] = 0
    assert nominal(parse_fleet(spec))["trips"] == {"a": 2, "b": 1}


def test_gap_censors_apart_from_end_and_unworkable_reads_it_as_weather():
    hs = np.full(80, 1.0)
    hs[4:20] = np.nan  # 16 h: longer than the 6 h that are filled; lift ready at 3 waits to 20
    df = frame_of({"hs": hs}, 1.0)
    fleet = parse_fleet(_spec())
    res = simulate_fleet(df, fleet, starts=df.index[[0, 30, 70]])
    assert list(res.reason) == ["gap", "", "end"]
    assert res.n_censored_gap == 1 and res.n_censored_end == 1
    alt = simulate_fleet(df, fleet, starts=df.index[[0]], gaps="unworkable")
    assert alt.reason[0] == "" and alt.wow_h[0] == 17 and any("bad weather" in n for n in alt.notes)


def test_feeder_example_nominal_by_hand():
    fleet = load_fleet(examples_dir() / "campaign_fleet.toml")
    nom = nominal(fleet)
    # jack-up: out 6 h, 60 x (6 + 4 + 14 + 4) h working, waits 2 h for the first feeder
    # (load 6 + transit ceil(7.5) = 14 h vs 6 + 6 h), back 6 h.
    assert nom["state_h"]["jack-up"] == {"port": 0, "transit": 12, "working": 1680, "waiting": 2}
    assert nom["trips"] == {"jack-up": 0, "feeder": 15}
    fs = nom["state_h"]["feeder"]
    assert fs["port"] == 90 and fs["transit"] == 240 and fs["working"] == 240
    assert nom["duration_h"] == 1694


def test_summary_rank_and_compare_columns():
    rng = np.random.default_rng(3)
    hs = np.clip(1.4 + 0.6 * rng.standard_normal(24 * 120), 0, None)
    df = frame_of({"hs": hs}, 1.0)
    one = parse_fleet(_spec())
    two = parse_fleet(_spec(vessel=[_spec()["vessel"][0], dict(_spec()["vessel"][0], name="b")]))
    ra = simulate_fleet(df, one, starts=df.index[::24][:60])
    rb = simulate_fleet(df, two, starts=df.index[::24][:60])
    s = fleet_summary(ra, by="month")
    for c in (
        "cost_p10",
        "cost_p50",
        "cost_p90",
        "cost_mean",
        "co2_p50_t",
        "a_utilisation",
        "n_censored_gap",
        "n_censored_end",
    ):
        assert c in s.columns
    ok = ~ra.censored
    assert s["cost_p50"].iloc[0] == pytest.approx(
        np.percentile(ra.cost[ok & (ra.start.month == 3)], 50)
    )
    r = rank_fleet(ra, rank_by="cost_p90")
    assert list(r["cost_p90"]) == sorted(r["cost_p90"])
    cmp = compare_fleets(ra, rb)
    assert cmp["p_a_cheaper_years"].between(0, 1).all()
    assert "d_p50_h" not in cmp.columns  # never a difference of marginal percentiles


def test_comparison_is_paired_by_hand():
    """docs/methods.md 9: only starts uncensored in both; percentiles of the per-start
    differences; shares of paired starts where A is cheaper / faster. By hand on six starts
    where B's marginal P50 over its own uncensored starts says the opposite."""
    from types import SimpleNamespace

    start = pd.date_range("2001-06-01", periods=6, freq="D", tz="UTC")
    a = SimpleNamespace(
        start=start,
        duration_h=np.array([10.0, 20, 30, 40, np.nan, 60]),
        reason=np.array(["", "", "", "", "gap", ""], dtype=object),
        cost=np.array([100.0, 210, 290, 420, np.nan, 500]),
        co2_t=np.array([1.0, 2, 3, 4, np.nan, 6]),
    )
    b = SimpleNamespace(
        start=start,
        duration_h=np.array([12.0, 18, 33, np.nan, 5, 61]),
        reason=np.array(["", "", "", "end", "", ""], dtype=object),
        cost=np.array([110.0, 200, 300, np.nan, 50, 520]),
        co2_t=np.array([1.5, 2, 2.5, np.nan, 1, 6]),
    )
    row = compare_fleets(a, b, by="all").iloc[0]
    # paired starts: 0, 1, 2, 5; differences A - B
    dd, dc, dco2 = [-2, 2, -3, -1], [-10, 10, -10, -20], [-0.5, 0, 0.5, 0]
    assert row["n_paired"] == 4 and row["n_censored_a"] == 1 and row["n_censored_b"] == 1
    assert row["d_duration_p50_h"] == pytest.approx(np.median(dd))  # -1.5
    assert row["d_duration_p10_h"] == pytest.approx(np.percentile(dd, 10))
    assert row["d_cost_p90"] == pytest.approx(np.percentile(dc, 90))
    assert row["d_co2_p50_t"] == pytest.approx(np.median(dco2))  # 0
    assert row["p_a_faster"] == 0.75 and row["p_a_cheaper"] == 0.75
    assert row["p_a_dearer"] == 0.25
    # The marginal P50s over each option's own starts would say B is cheaper by 90:
    marg = np.median([100, 210, 290, 420, 500]) - np.median([110, 200, 300, 50, 520])
    assert marg == 90 and row["d_cost_p50"] == -10


def test_comparison_needs_the_same_starts():
    from types import SimpleNamespace

    from wxops.weather.errors import DataError

    st = pd.date_range("2001-06-01", periods=2, freq="D", tz="UTC")
    a = SimpleNamespace(start=st, duration_h=np.ones(2), reason=np.array(["", ""]))
    b = SimpleNamespace(start=st + pd.Timedelta(days=1), duration_h=np.ones(2), reason=a.reason)
    with pytest.raises(DataError, match="different start dates"):
        compare_fleets(a, b)


def test_every_problem_at_once_with_file_and_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("""
name = "bad"
[port]
name = "x"
[[vessel]]
name = "a"
capacity = 0
rates = { working = -5 }
[items]
count = 4
[[items.activity]]
name = "lift"
duration_h = 2
with = "ghost"
""")
    with pytest.raises(ConfigError) as e:
        load_fleet(bad)
    text = str(e.value)
    assert text.splitlines()[0].startswith(f"5 problems in fleet file {bad}")
    for field in (
        "port.distance_nm: missing",
        "vessel[0].speed_kn: missing",
        "vessel[0].capacity",
        "vessel[0].rates.working",
        "items.activity[1].with: no vessel named",
    ):
        assert field in text, field


def test_item_network_problems_come_from_the_network_parser():
    spec = _spec()
    spec["items"]["activity"] = [{"name": "lift", "duration_h": -1, "limits": {"hs_mx": 2}}]
    with pytest.raises(ConfigError) as e:
        parse_fleet(spec)
    assert "items.activity[1].duration_h" in str(e.value)
    assert "items.activity[1].limits.hs_mx" in str(e.value)
    spec = _spec()
    spec["items"]["load"] = {"duration_h": 0, "limits": {"hs_mx": 2}}
    spec["vessel"][0]["transit_limits"] = {"hs_mx": 3}
    with pytest.raises(ConfigError) as e:
        parse_fleet(spec)
    text = str(e.value)
    assert "items.load.duration_h: must be > 0 (got 0)" in text
    assert "items.load.limits.hs_mx: unknown limit" in text
    assert "vessel[0].transit_limits.hs_mx: unknown limit" in text


def test_item_network_must_be_a_chain():
    spec = _spec()
    spec["items"]["activity"] = [
        {"name": "a", "duration_h": 1},
        {"name": "b", "duration_h": 1, "after": []},
    ]
    with pytest.raises(ConfigError, match="chain"):
        parse_fleet(spec)


def test_a_vessel_field_is_declared_once():
    """Issue 24: the validated [[vessel]] table is turned into a Vessel by name, so the schema's
    fields and the dataclass's must match (but the transit_* fields, which build the transit)."""
    import dataclasses

    from wxops.activities.fleet.io import TRANSIT_FIELDS
    from wxops.activities.fleet.model import Vessel, _Vessel

    schema = set(_Vessel.model_fields) - set(TRANSIT_FIELDS)
    assert schema == {f.name for f in dataclasses.fields(Vessel)} - {"transit"}
