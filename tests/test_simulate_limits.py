"""Network simulation (docs/methods.md 6): limit tables (the operability hook) and the wind at
the activity's height."""

from __future__ import annotations

import numpy as np
import pytest
from simulate_strategies import frame_of, hourly

from wxops.activities.network import parse_network
from wxops.activities.simulate import simulate


def _table(tmp_path, rows: str, name: str = "t.csv"):
    p = tmp_path / name
    p.write_text(rows, encoding="utf-8")
    return p


def test_constant_limit_table_equals_hs_limit(tmp_path):
    # A table with Hs_max = 2.0 m at every Tz in [2, 20] s is the limit hs < 2.0 (for tz in range).
    _table(tmp_path, "tz,hs_max\n2,2.0\n20,2.0\n")
    rng = np.random.default_rng(3)
    n = 400
    cols = {"hs": np.round(rng.uniform(0, 3, n), 1), "tz": rng.uniform(3, 12, n)}
    cols["hs"][rng.integers(0, n, 30)] = np.nan
    df = frame_of(cols, 1.0)
    spec = lambda lim: {
        "name": "n",
        "activity": [
            {"name": "a", "duration_h": 3, "contingency_h": 2, **lim},
            {"name": "b", "duration_h": 5, "mode": "interruptible", **lim},
        ],
    }
    from wxops.activities.network import parse_network as parse

    by_table = parse(spec({"limit_table": "t.csv"}), source=tmp_path / "net.toml")
    by_limit = parse(spec({"limits": {"hs_max": 2.0}}))
    a = simulate(df, by_table, starts=df.index)
    b = simulate(df, by_limit, starts=df.index)
    np.testing.assert_array_equal(a.duration_h, b.duration_h)
    # alpha 0.8 on the table's limit = alpha on the plain limit (start decision of 'a' only)
    a = simulate(df, by_table, starts=df.index, alpha=0.8)
    b = simulate(df, by_limit, starts=df.index, alpha=0.8)
    np.testing.assert_array_equal(a.duration_h, b.duration_h)


def test_limit_table_outside_period_range_not_workable(tmp_path):
    _table(tmp_path, "tz,hs_max\n5,2.5\n9,2.5\n")
    df = frame_of({"hs": np.full(6, 1.0), "tz": np.array([4.0, 6, 6, 6, 10, 6])}, 1.0)
    net = parse_network(
        {"name": "n", "activity": [{"name": "a", "duration_h": 2, "limit_table": "t.csv"}]},
        source=tmp_path / "n.toml",
    )
    res = simulate(df, net, starts=df.index[:5])
    # steps 0 and 4 are outside 5..9 s: from 0 the window is 1..2; from 3 there is none (4 breaks it).
    np.testing.assert_array_equal(res.duration_h, [3, 2, 2, np.nan, np.nan])


def test_alpha_table_with_limit_table(tmp_path):
    from wxops.weather.alpha import load_alpha_table

    # Hs_max 3.5 m everywhere; T_POP 12 h -> alpha 0.7825 (ALPHA.md example): OP_WF 2.739 m.
    _table(tmp_path, "tz,hs_max\n2,3.5\n20,3.5\n")
    hs = [2.8] * 3 + [2.7] * 14
    df = frame_of({"hs": np.array(hs), "tz": np.full(len(hs), 6.0)}, 1.0)
    net = parse_network(
        {"name": "n", "activity": [{"name": "lift", "duration_h": 12, "limit_table": "t.csv"}]},
        source=tmp_path / "n.toml",
    )
    res = simulate(df, net, starts=df.index[:1], alpha=load_alpha_table("os-h101-4-1"))
    assert res.duration_h[0] == 15.0
    assert simulate(df, net, starts=df.index[:1]).duration_h[0] == 12.0


def test_unrestricted_activity_gets_no_alpha_from_a_table():
    from wxops.weather.alpha import load_alpha_table

    # T_POP 80 h > 72 h: weather-unrestricted under OS-H101 (2011): no alpha applies.
    df = hourly([1.9] * 100)
    net = parse_network(
        {"name": "n", "activity": [{"name": "long", "duration_h": 80, "limits": {"hs_max": 2.0}}]}
    )
    res = simulate(df, net, starts=df.index[:1], alpha=load_alpha_table("os-h101-4-1"))
    assert res.duration_h[0] == 80.0 and "no alpha" in res.notes[0]


def test_wind_at_height_profile_or_dataset_column():
    ws = np.array([8, 8, 9, 9.5, 10, 8, 8, 8], dtype=float)
    df = frame_of({"hs": np.ones(8), "wind_speed": ws}, 1.0)
    net = parse_network(
        {
            "name": "w",
            "activity": [
                {
                    "name": "lift",
                    "duration_h": 2,
                    "limits": {"wind_speed_max": 11},
                    "wind_height_m": 100,
                }
            ],
        }
    )
    # Power law, exponent 0.11: U100 = 10^0.11 U10 = 1.288 U10 < 11 <=> U10 < 8.54: steps 0, 1, 5-7.
    res = simulate(df, net, starts=df.index[:3])
    np.testing.assert_array_equal(res.duration_h, [2, 6, 5])
    assert res.notes == [
        "wind at 100 m: power law from the 10 m wind, exponent 0.11 (U100 = 1.288 U10)"
    ]
    # The dataset's own 100 m wind wins (1.2 U10 < 11 <=> U10 < 9.17: steps 0-2, 5-7).
    own = df.assign(wind_speed_100m=ws * 1.2)
    res = simulate(own, net, starts=df.index[:3])
    np.testing.assert_array_equal(res.duration_h, [2, 2, 5])
    want_a = np.log(1.2) / np.log(10.0)
    assert f"implies a power-law exponent {want_a:.3f}" in res.notes[0]
    # Log law with z0 = 0.0002 m: U100 = ln(100/z0)/ln(10/z0) U10 = 1.213 U10 (criterion key).
    log = parse_network(
        {
            "name": "w",
            "wind_profile": {"law": "log", "z0_m": 0.0002},
            "activity": [
                {
                    "name": "lift",
                    "duration_h": 2,
                    "criterion": "wind_speed < 11",
                    "wind_height_m": 100,
                }
            ],
        }
    )
    f = np.log(100 / 0.0002) / np.log(10 / 0.0002)
    res = simulate(df, log, starts=df.index[:3])
    assert f"U100 = {f:.4g} U10" in res.notes[0]
    assert list(ws * f < 11) == [True, True, True, False, False, True, True, True]
    np.testing.assert_array_equal(res.duration_h, [2, 2, 5])
    from wxops.weather.errors import ConfigError

    with pytest.raises(ConfigError, match="no wind_speed limit to apply it to"):
        parse_network(
            {
                "name": "w",
                "activity": [
                    {"name": "a", "duration_h": 1, "wind_height_m": 50, "limits": {"hs_max": 2}}
                ],
            }
        )
    with pytest.raises(ConfigError, match=r"wind_profile.z0_m: missing"):
        parse_network(
            {
                "name": "w",
                "wind_profile": {"law": "log"},
                "activity": [{"name": "a", "duration_h": 1}],
            }
        )
