"""Network simulation (docs/methods.md 6): hand-built cases, gaps, step rounding, alpha.

Limit tables and wind at height: test_simulate_limits.py; starts, statistics and perturbation:
test_simulate_starts.py; repeat blocks, restarts and groups: test_simulate_networks.py.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from simulate_strategies import frame_of, hourly

from wxops.activities.network import parse_network
from wxops.activities.simulate import simulate
from wxops.weather.errors import DataError


def test_continuous_hand_case():
    # hs: 0 1 2 3 4 5 6 7 8 9 -> workable (hs < 2): . . x . . . . x . .   (x = not)
    hs = [1, 1, 3, 1, 1, 1, 1, 3, 1, 1]
    net = parse_network(
        {
            "name": "n",
            "activity": [
                {"name": "lift", "duration_h": 2, "contingency_h": 1, "limits": {"hs_max": 2}}
            ],
        }
    )
    res = simulate(hourly(hs), net, starts=hourly(hs).index)
    # T_R = 3 steps: windows begin at 3 and 4 only; ends at s + 2.
    want = [5, 4, 3, 2, 2, np.nan, np.nan, np.nan, np.nan, np.nan]
    np.testing.assert_array_equal(res.duration_h, np.array(want, dtype=float))
    np.testing.assert_array_equal(res.wow_h[:5], np.array([3, 2, 1, 0, 0], dtype=float))


def test_interruptible_hand_case():
    hs = [3, 1, 3, 3, 1, 1, 3, 1]
    net = parse_network(
        {
            "name": "n",
            "activity": [
                {"name": "dig", "duration_h": 3, "mode": "interruptible", "limits": {"hs_max": 2}}
            ],
        }
    )
    res = simulate(hourly(hs), net, starts=hourly(hs).index, per_activity=True)
    # workable: 1, 4, 5, 7. From 0 or 1: steps 1, 4, 5 -> ends 6; from 2..4: 4, 5, 7 -> ends 8;
    # from 5 on: too few workable steps left -> censored.
    np.testing.assert_array_equal(res.duration_h[:5], [6, 5, 6, 5, 4])
    assert np.isnan(res.duration_h[5:]).all()
    pa = res.per_activity()
    assert pa["activity_start"].iloc[0] == hourly(hs).index[1]  # first workable step


def test_short_gap_filled_long_gap_not_workable():
    nan = np.nan
    # one missing hour between 1.0 and 1.0 -> 1.0, workable; a 7 h gap is not filled.
    hs = [1, nan, 1, 1] + [nan] * 7 + [1, 1, 1]
    net = parse_network(
        {"name": "n", "activity": [{"name": "a", "duration_h": 4, "limits": {"hs_max": 2}}]}
    )
    res = simulate(hourly(hs), net, starts=hourly(hs).index[:2], gaps="unworkable")
    assert res.duration_h[0] == 4.0
    assert np.isnan(res.duration_h[1])  # needs 4 steps; 1..3 then a long gap, then only 3
    assert list(res.reason) == ["", "end"]
    assert any("missing data counted as bad weather" in n for n in res.notes)
    with pytest.raises(DataError, match=r"all 1 starts are censored \(end 1;"):
        simulate(hourly(hs), net, starts=hourly(hs).index[1:2], gaps="unworkable")
    # docs/methods.md 6 Gaps (default): the window search from 1 runs into the 7 h gap: censored gap.
    res = simulate(hourly(hs), net, starts=hourly(hs).index[:2])
    assert list(res.reason) == ["", "gap"] and res.n_censored_by("gap") == 1


def test_gap_rule_hand_cases():
    nan = np.nan
    # hs (hourly):   0   1   2   3   4   5   6   7   8   9  10  11
    hs = [1, 3, 1, 1, nan, nan, nan, nan, nan, nan, nan, 1, 1, 1, 1, 1]
    cont = parse_network(
        {"name": "c", "activity": [{"name": "a", "duration_h": 2, "limits": {"hs_max": 2}}]}
    )
    df = hourly(hs)
    res = simulate(df, cont, starts=df.index[[0, 1, 2, 3, 11]])
    # 0: window at 2 (steps 2,3), before any gap -> 4 h; 1: window at 2 -> 3 h;
    # 2: 2 h; 3: steps 3,4 not a window (4 missing), candidates 3..10 include the gap -> gap;
    # 11: 2 h. Perfect weather would be 2 h, so wow = duration - 2.
    assert list(res.reason) == ["", "", "", "gap", ""]
    np.testing.assert_array_equal(res.duration_h, [4, 3, 2, nan, 2])
    inter = parse_network(
        {
            "name": "i",
            "activity": [
                {"name": "a", "duration_h": 3, "mode": "interruptible", "limits": {"hs_max": 2}}
            ],
        }
    )
    res = simulate(df, inter, starts=df.index[[0, 2, 11]])
    # 0: workable 0, 2, 3 -> ends 4 before the gap; 2: 2, 3 then the gap -> gap; 11: ends 14.
    assert list(res.reason) == ["", "gap", ""]
    np.testing.assert_array_equal(res.duration_h, [4, nan, 3])
    # A weather-independent activity goes on through a gap.
    free = parse_network({"name": "f", "activity": [{"name": "a", "duration_h": 9}]})
    assert list(simulate(df, free, starts=df.index[[2]]).reason) == [""]


def test_parallel_branches_and_weather_independent():
    hs = [1] * 20
    net = parse_network(
        {
            "name": "n",
            "activity": [
                {"name": "a", "duration_h": 2},
                {"name": "b", "duration_h": 5, "after": ["a"], "limits": {"hs_max": 2}},
                {"name": "c", "duration_h": 3, "after": ["a"]},
                {"name": "d", "duration_h": 1, "after": ["b", "c"]},
            ],
        }
    )
    res = simulate(hourly(hs), net, starts=hourly(hs).index[:3])
    np.testing.assert_array_equal(res.duration_h, [8, 8, 8])
    assert res.base_h == 8 and (res.wow_h == 0).all()


def test_three_hourly_rounding_up():
    # dt = 3 h: T_POP 4 h -> 2 steps = 6 h; T_R 7 h -> 3 steps.
    df = frame_of({"hs": np.array([1, 1, 3, 1, 1, 1, 1], dtype=float)}, 3.0)
    net = parse_network(
        {
            "name": "n",
            "activity": [
                {"name": "a", "duration_h": 4, "contingency_h": 3, "limits": {"hs_max": 2}}
            ],
        }
    )
    res = simulate(df, net, starts=df.index[:1])
    assert res.duration_h[0] == (3 + 2) * 3.0 and res.wow_h[0] == 3 * 3.0


def test_alpha_number_reduces_start_limit_only():
    hs = [1.8, 1.8, 1.8, 1.2, 1.2, 1.2, 1.8, 1.8]
    df = hourly(hs)
    spec = {
        "name": "n",
        "activity": [
            {"name": "lift", "duration_h": 2, "limits": {"hs_max": 2}},
            {"name": "dig", "duration_h": 2, "mode": "interruptible", "limits": {"hs_max": 2}},
        ],
    }
    net = parse_network(spec)
    plain = simulate(df, net, starts=df.index[:1])
    red = simulate(df, net, starts=df.index[:1], alpha=0.8)  # OP_WF = 1.6 m for the lift only
    assert plain.duration_h[0] == 4.0
    # lift waits for hs < 1.6: starts 3, ends 5; dig (interruptible, truth 2 m) 5, 6 -> ends 7.
    assert red.duration_h[0] == 7.0
    assert any("alpha 0.8" in n for n in red.notes)


def test_alpha_table_lookup():
    from wxops.weather.alpha import load_alpha_table

    table = load_alpha_table("os-h101-4-1")
    # ALPHA.md example: T_POP 12 h, OP_LIM 3.5 m -> alpha 0.7825, OP_WF 2.739 m.
    hs = [2.8] * 3 + [2.7] * 14
    df = hourly(hs)
    net = parse_network(
        {"name": "n", "activity": [{"name": "lift", "duration_h": 12, "limits": {"hs_max": 3.5}}]}
    )
    res = simulate(df, net, starts=df.index[:1], alpha=table)
    assert res.duration_h[0] == 15.0
    assert any("2.739" in n for n in res.notes)


def test_missing_variable_is_named():
    net = parse_network(
        {
            "name": "n",
            "activity": [{"name": "a", "duration_h": 1, "limits": {"wind_speed_max": 10}}],
        }
    )
    df = hourly([1, 1, 1])
    df.attrs["site"] = "buoy"
    with pytest.raises(DataError, match=r"needs wind_speed, which site 'buoy' lacks; it has hs"):
        simulate(df, net)


def test_start_off_grid_rejected():
    df = hourly([1] * 5)
    net = parse_network({"name": "n", "activity": [{"name": "a", "duration_h": 1}]})
    with pytest.raises(DataError, match="not a step of the record"):
        simulate(df, net, starts=pd.DatetimeIndex(["2001-03-01 00:30"], tz="UTC"))


def test_irregular_series_rejected():
    df = hourly([1.0] * 6).drop(index=hourly([1.0] * 6).index[2])
    net = parse_network({"name": "n", "activity": [{"name": "a", "duration_h": 1}]})
    with pytest.raises(DataError, match="not on a regular 1 h grid"):
        simulate(df, net)
