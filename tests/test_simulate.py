"""Network simulation (docs/methods.md 6): hand-built cases, alpha, limit tables, starts, statistics."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from simulate_reference import reference
from simulate_strategies import frame_of

from wxops.activities.network import parse_network
from wxops.activities.simulate import simulate
from wxops.weather.errors import DataError


def _hourly(hs: list[float]) -> pd.DataFrame:
    return frame_of({"hs": np.array(hs, dtype=float)}, 1.0)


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
    res = simulate(_hourly(hs), net, starts=_hourly(hs).index)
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
    res = simulate(_hourly(hs), net, starts=_hourly(hs).index, per_activity=True)
    # workable: 1, 4, 5, 7. From 0 or 1: steps 1, 4, 5 -> ends 6; from 2..4: 4, 5, 7 -> ends 8;
    # from 5 on: too few workable steps left -> censored.
    np.testing.assert_array_equal(res.duration_h[:5], [6, 5, 6, 5, 4])
    assert np.isnan(res.duration_h[5:]).all()
    pa = res.per_activity()
    assert pa["activity_start"].iloc[0] == _hourly(hs).index[1]  # first workable step


def test_short_gap_filled_long_gap_not_workable():
    nan = np.nan
    # one missing hour between 1.0 and 1.0 -> 1.0, workable; a 7 h gap is not filled.
    hs = [1, nan, 1, 1] + [nan] * 7 + [1, 1, 1]
    net = parse_network(
        {"name": "n", "activity": [{"name": "a", "duration_h": 4, "limits": {"hs_max": 2}}]}
    )
    res = simulate(_hourly(hs), net, starts=_hourly(hs).index[:2], gaps="unworkable")
    assert res.duration_h[0] == 4.0
    assert np.isnan(res.duration_h[1])  # needs 4 steps; 1..3 then a long gap, then only 3
    assert list(res.reason) == ["", "end"]
    assert any("missing data counted as bad weather" in n for n in res.notes)
    with pytest.raises(DataError, match=r"all 1 starts are censored \(end 1;"):
        simulate(_hourly(hs), net, starts=_hourly(hs).index[1:2], gaps="unworkable")
    # docs/methods.md 6 Gaps (default): the window search from 1 runs into the 7 h gap: censored gap.
    res = simulate(_hourly(hs), net, starts=_hourly(hs).index[:2])
    assert list(res.reason) == ["", "gap"] and res.n_censored_by("gap") == 1


def test_gap_rule_hand_cases():
    nan = np.nan
    # hs (hourly):   0   1   2   3   4   5   6   7   8   9  10  11
    hs = [1, 3, 1, 1, nan, nan, nan, nan, nan, nan, nan, 1, 1, 1, 1, 1]
    cont = parse_network(
        {"name": "c", "activity": [{"name": "a", "duration_h": 2, "limits": {"hs_max": 2}}]}
    )
    df = _hourly(hs)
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
    res = simulate(_hourly(hs), net, starts=_hourly(hs).index[:3])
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
    df = _hourly(hs)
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
    df = _hourly(hs)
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
    df = _hourly([1, 1, 1])
    df.attrs["site"] = "buoy"
    with pytest.raises(DataError, match=r"needs wind_speed, which site 'buoy' lacks; it has hs"):
        simulate(df, net)


def test_start_off_grid_rejected():
    df = _hourly([1] * 5)
    net = parse_network({"name": "n", "activity": [{"name": "a", "duration_h": 1}]})
    with pytest.raises(DataError, match="not a step of the record"):
        simulate(df, net, starts=pd.DatetimeIndex(["2001-03-01 00:30"], tz="UTC"))


# ---------------------------------------------------------------- limit tables (operability hook)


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
    df = _hourly([1.9] * 100)
    net = parse_network(
        {"name": "n", "activity": [{"name": "long", "duration_h": 80, "limits": {"hs_max": 2.0}}]}
    )
    res = simulate(df, net, starts=df.index[:1], alpha=load_alpha_table("os-h101-4-1"))
    assert res.duration_h[0] == 80.0 and "no alpha" in res.notes[0]


# ---------------------------------------------------------------- starts, aggregation, perturbation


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
    df = _hourly(hs)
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


def test_kernel_smoke_benchmark_network():
    """The benchmark's 20-activity network on one synthetic year equals the reference."""
    import importlib.util
    from pathlib import Path

    spec_b = importlib.util.spec_from_file_location(
        "bench_sim", Path(__file__).resolve().parents[1] / "benchmarks" / "simulate.py"
    )
    bench = importlib.util.module_from_spec(spec_b)
    spec_b.loader.exec_module(bench)
    df = bench.synthetic(years=1, seed=3)
    spec = bench.network_20()
    starts = list(range(0, len(df) - 24 * 40, 241))
    cols = {c: df[c].to_list() for c in ("hs", "tp", "wind_speed")}
    # One year of this series is mostly gap (2,000 short gaps merge): every start meets one.
    reasons: list[str] = []
    reference(spec, cols, 1.0, starts, reasons=reasons)
    assert set(reasons) == {"gap"}
    with pytest.raises(DataError, match=r"all 33 starts are censored \(gap 33;"):
        simulate(df, parse_network(spec), starts=df.index[starts])
    res = simulate(df, parse_network(spec), starts=df.index[starts], gaps="unworkable")
    ref = reference(spec, cols, 1.0, starts, gaps="unworkable")
    want = np.array([np.nan if r is None else r - s for r, s in zip(ref, starts)], dtype=float)
    np.testing.assert_array_equal(res.duration_h, want)


def test_repeat_block_equals_written_out_network():
    rng = np.random.default_rng(11)
    df = frame_of(
        {
            "hs": np.round(rng.uniform(0, 3, 800), 1),
            "wind_speed": np.round(rng.uniform(0, 15, 800), 0),
        },
        1.0,
    )
    steps = [
        {"name": "go", "duration_h": 2, "mode": "interruptible", "limits": {"hs_max": 2.5}},
        {
            "name": "fix",
            "duration_h": 3,
            "contingency_h": 1,
            "limits": {"hs_max": 1.8, "wind_speed_max": 11},
        },
    ]
    rep = parse_network(
        {
            "name": "r",
            "activity": [
                {"name": "mob", "duration_h": 5},
                {"name": "c", "repeat": 4, "steps": steps},
                {"name": "demob", "duration_h": 3},
            ],
        }
    )
    flat = [{"name": "mob", "duration_h": 5}]
    for i in range(1, 5):
        flat += [dict(s, name=f"c[{i}].{s['name']}") for s in steps]
    flat.append(
        {
            "name": "demob",
            "duration_h": 3,
            "after": [f"c[{i}].{s['name']}" for i in range(1, 5) for s in steps],
        }
    )
    written = parse_network({"name": "w", "activity": flat})
    a = simulate(df, rep, starts=df.index[:500])
    b = simulate(df, written, starts=df.index[:500])
    np.testing.assert_array_equal(a.duration_h, b.duration_h)
    ref = reference({"activity": flat}, {k: list(df[k]) for k in df.columns}, 1.0, list(range(500)))
    want = np.array([np.nan if r is None else r - t for t, r in enumerate(ref)], dtype=float)
    np.testing.assert_array_equal(a.duration_h, want)


def test_irregular_series_rejected():
    df = _hourly([1.0] * 6).drop(index=_hourly([1.0] * 6).index[2])
    net = parse_network({"name": "n", "activity": [{"name": "a", "duration_h": 1}]})
    with pytest.raises(DataError, match="not on a regular 1 h grid"):
        simulate(df, net)


def test_restart_and_group_hand_cases():
    # hs: 2 m for 10 h, 0.5 m for 3 h, 2 m for 3 h, then 0.5 m.
    hs = np.array([2] * 10 + [0.5] * 3 + [2] * 3 + [0.5] * 10, dtype=float)
    df = _hourly(list(hs))
    net = parse_network(
        {
            "name": "r",
            "activity": [
                {"name": "mob", "duration_h": 1},
                {"name": "transit", "duration_h": 2},
                {
                    "name": "lift",
                    "duration_h": 2,
                    "limits": {"hs_max": 1},
                    "max_wait_h": 2,
                    "on_timeout": "restart:transit",
                    "restart_delay_h": 1,
                },
            ],
        }
    )
    res = simulate(df, net, starts=df.index[:1], per_activity=True)
    # mob 0-1, transit 1-3; lift waits 3..5 (no window), abandoned at 5, back 1 h: transit 6-8;
    # lift ready 8, window at 10 (wait 2 h, allowed) -> 12.
    assert res.duration_h[0] == 12 and res.wow_h[0] == 7
    pa = res.per_activity()
    assert list(zip(pa["activity"], pa["attempt"])) == [
        ("mob", 1),
        ("transit", 1),
        ("transit", 2),
        ("lift", 1),
        ("lift", 2),
    ]
    assert pd.isna(pa["activity_start"].iloc[3])  # the abandoned attempt never started
    # No on_timeout: the first timeout censors the start ("restarts").
    with pytest.raises(DataError, match=r"all 1 starts are censored \(restarts 1;"):
        simulate(
            df,
            parse_network(
                {
                    "name": "r",
                    "activity": [
                        {"name": "lift", "duration_h": 2, "limits": {"hs_max": 1}, "max_wait_h": 2}
                    ],
                }
            ),
            starts=df.index[:1],
        )
    # A group: sail 2 h (hs < 3) then lift 2 h (hs < 1) without a pause. From 0: lift alone
    # could start at 10, but sail must end exactly then: sail 8-10 (hs 2 < 3), lift 10-12.
    grp = parse_network(
        {
            "name": "g",
            "activity": [
                {"name": "sail", "duration_h": 2, "limits": {"hs_max": 3}, "group": "go"},
                {"name": "lift", "duration_h": 2, "limits": {"hs_max": 1}, "group": "go"},
            ],
        }
    )
    res = simulate(df, grp, starts=df.index[:1], per_activity=True)
    pa = res.per_activity()
    assert list(pa["activity_start"].dt.hour) == [8, 10] and res.duration_h[0] == 12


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


def test_two_groups_with_equal_windows_but_other_offsets_do_not_share_masks():
    # Same conditions and T_R, other T_POP (so other member offsets): each group its own window.
    # group a (offsets 0, 1) fits at 1; group b (offsets 0, 3) meets the bad step 4, fits at 5.
    hs = np.array(
        [2, 0.5, 0.5, 0.5, 2, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5], float
    )
    df = _hourly(list(hs))
    acts = []
    for g, pop in (("a", 1), ("b", 3)):
        acts += [
            {
                "name": f"{g}1",
                "duration_h": pop,
                "contingency_h": 3 - pop,
                "limits": {"hs_max": 1},
                "group": g,
                "after": [],
            },
            {"name": f"{g}2", "duration_h": 2, "limits": {"hs_max": 1}, "group": g},
        ]
    res = simulate(
        df, parse_network({"name": "g", "activity": acts}), starts=df.index[:1], per_activity=True
    )
    one = {}
    for g, pop in (("a", 1), ("b", 3)):
        single = simulate(
            df,
            parse_network(
                {
                    "name": g,
                    "activity": [
                        dict(a, after=a["after"]) if "after" in a else a
                        for a in acts
                        if a["group"] == g
                    ],
                }
            ),
            starts=df.index[:1],
            per_activity=True,
        )
        one.update({r.activity: r.activity_end for r in single.per_activity().itertuples()})
    assert {r.activity: r.activity_end for r in res.per_activity().itertuples()} == one
    assert one["b2"] == df.index[0] + pd.Timedelta(hours=10) and one["a2"] == df.index[
        0
    ] + pd.Timedelta(hours=4)


def test_repeat_cycles_with_groups_and_local_restart_targets_equal_the_reference():
    spec_rep = {
        "name": "c",
        "activity": [
            {"name": "mob", "duration_h": 2},
            {
                "name": "cyc",
                "repeat": 3,
                "steps": [
                    {"name": "port", "duration_h": 1},
                    {
                        "name": "sail",
                        "duration_h": 2,
                        "limits": {"hs_max": 2},
                        "group": "g",
                        "max_wait_h": 3,
                        "on_timeout": "restart:port",
                        "restart_delay_h": 1,
                    },
                    {"name": "lift", "duration_h": 2, "limits": {"hs_max": 1}, "group": "g"},
                ],
            },
        ],
    }
    net = parse_network(spec_rep)
    assert net.activity("cyc[2].sail").on_timeout == "cyc[2].port"  # the same cycle's step
    assert net.groups() == [[f"cyc[{i}].sail", f"cyc[{i}].lift"] for i in (1, 2, 3)]
    hs = np.round(np.random.default_rng(3).uniform(0, 2.2, 400), 1)
    df = frame_of({"hs": hs}, 1.0)
    res = simulate(df, net, starts=df.index[:120], per_activity=True)
    flat, prev = [{"name": "mob", "duration_h": 2}], "mob"
    for i in range(1, 4):  # written out: one group per cycle
        flat += [
            {"name": f"cyc[{i}].port", "duration_h": 1, "after": [prev]},
            {
                "name": f"cyc[{i}].sail",
                "duration_h": 2,
                "limits": {"hs_max": 2},
                "group": f"g{i}",
                "max_wait_h": 3,
                "on_timeout": f"restart:cyc[{i}].port",
                "restart_delay_h": 1,
            },
            {"name": f"cyc[{i}].lift", "duration_h": 2, "limits": {"hs_max": 1}, "group": f"g{i}"},
        ]
        prev = f"cyc[{i}].lift"
    reasons: list[str] = []
    ref = reference(
        {"name": "w", "activity": flat}, {"hs": list(hs)}, 1.0, list(range(120)), reasons=reasons
    )
    want = np.array([np.nan if r is None else r - t for t, r in enumerate(ref)], dtype=float)
    np.testing.assert_array_equal(res.duration_h, want)
    assert list(res.reason) == reasons
    assert (res.per_activity()["attempt"] > 1).any()  # restarts happened
