"""Network simulation (docs/methods.md 6): repeat blocks, restarts and groups, hand cases and
against the plain-loop reference (simulate_reference.py), and the benchmark's network."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from simulate_reference import reference
from simulate_strategies import frame_of, hourly

from wxops.activities.network import parse_network
from wxops.activities.simulate import simulate
from wxops.weather.errors import DataError


@pytest.mark.slow  # a benchmark-sized network (the kernel is checked against the reference too)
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


def test_restart_and_group_hand_cases():
    # hs: 2 m for 10 h, 0.5 m for 3 h, 2 m for 3 h, then 0.5 m.
    hs = np.array([2] * 10 + [0.5] * 3 + [2] * 3 + [0.5] * 10, dtype=float)
    df = hourly(list(hs))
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


def test_two_groups_with_equal_windows_but_other_offsets_do_not_share_masks():
    # Same conditions and T_R, other T_POP (so other member offsets): each group its own window.
    # group a (offsets 0, 1) fits at 1; group b (offsets 0, 3) meets the bad step 4, fits at 5.
    hs = np.array(
        [2, 0.5, 0.5, 0.5, 2, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5], float
    )
    df = hourly(list(hs))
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
