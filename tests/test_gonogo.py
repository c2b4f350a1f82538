"""Forecast go/no-go on hand-made forecasts where decision, reason and earliest GO are known."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.activities.gonogo.decision import GO, NO_GO, decide
from wxops.activities.gonogo.operation import load_operation, parse_operation
from wxops.weather.errors import ConfigError

ISSUED = pd.Timestamp("2026-12-14T18:00Z")
NOW = pd.Timestamp("2026-12-14T20:00Z")
START = pd.Timestamp("2026-12-15T06:00Z")


def _fc(hs, *, step_h=1.0, first=pd.Timestamp("2026-12-15T00:00Z"), wind=None, issued=ISSUED):
    t = pd.date_range(first, periods=len(hs), freq=pd.Timedelta(hours=step_h), name="time")
    df = pd.DataFrame({"hs": np.asarray(hs, float)}, index=t)
    df["wind_speed"] = 5.0 if wind is None else np.asarray(wind, float)
    df.attrs["issued"] = issued
    return df


def _op(**kw):
    d = {
        "name": "lift",
        "t_pop_h": 6,
        "t_c_h": 6,
        "limits": {
            "hs": {"op_lim": 2.0, "alpha": 0.8},
            "wind_speed": {"op_lim": 15, "alpha": 0.85},
        },
    }
    d.update(kw)
    return parse_operation(d)


def test_window_both_ends_included():
    op = _op()  # T_R = 12 h, OP_WF hs = 1.6 m
    hs = np.full(48, 1.0)
    hs[18] = 1.7  # exactly START + T_R (06:00 + 12 h = 18:00)
    r = decide(op, _fc(hs), start=START, now=NOW)
    assert r.decision == NO_GO
    assert "hs forecast 1.7 m at 2026-12-15T18:00:00Z >= OP_WF 1.6 m" in r.reason
    assert r.earliest_go == pd.Timestamp(
        "2026-12-15T19:00Z"
    )  # first start whose window excludes 18:00
    hs[18], hs[6] = 1.0, 1.6  # exactly the start, exactly OP_WF: not below -> NO-GO
    r = decide(op, _fc(hs), start=START, now=NOW)
    assert r.decision == NO_GO and "at 2026-12-15T06:00:00Z" in r.reason
    assert r.earliest_go == pd.Timestamp("2026-12-15T07:00Z")
    hs[6] = 1.5999
    r = decide(op, _fc(hs), start=START, now=NOW)
    assert r.decision == GO and r.earliest_go == START
    assert r.limits["hs"] == {
        "op_lim": 2.0,
        "alpha": 0.8,
        "op_wf": pytest.approx(1.6),
        "alpha_source": "0.8",
    }
    # GO window: starts 06:00 .. the last start whose window ends at the horizon (47:00 - 12 h)
    assert r.go_windows == [
        {
            "start": START,
            "latest_start": pd.Timestamp("2026-12-16T11:00Z"),
            "end": pd.Timestamp("2026-12-16T23:00Z"),
            "length_h": 41.0,
        }
    ]


def test_alpha_md_example_in_an_operation():
    op = parse_operation(
        {"name": "lift", "t_pop_h": 12, "limits": {"hs": {"op_lim": 3.5, "alpha": "os-h101-4-1"}}}
    )
    hs = np.full(60, 2.738)
    r = decide(op, _fc(hs), start=START, now=NOW)
    assert r.limits["hs"]["alpha"] == pytest.approx(0.7825)
    assert r.limits["hs"]["op_wf"] == pytest.approx(2.73875)
    assert r.decision == GO and r.t_r_h == 24.0  # default T_C = T_POP
    hs[20] = 2.74
    r = decide(op, _fc(hs), start=START, now=NOW)
    assert r.decision == NO_GO and "OP_WF 2.739 m (alpha 0.7825 x OP_LIM 3.5 m)" in r.reason


def test_stale_forecast_refused():
    op = _op()
    fc = _fc(np.full(48, 1.0))
    r = decide(op, fc, start=START, now=ISSUED + pd.Timedelta(hours=12.5))
    assert r.decision == NO_GO and "stale forecast" in r.reason and "12.5 h" in r.reason
    assert r.earliest_go is None and r.go_windows == []
    assert decide(op, fc, start=START, now=ISSUED + pd.Timedelta(hours=12)).decision == GO
    assert (
        decide(op, fc, start=START, now=ISSUED + pd.Timedelta(hours=20), max_age_h=24).decision
        == GO
    )


def test_horizon_must_cover_the_window():
    op = _op()
    fc = _fc(np.full(18, 1.0))  # 00:00 .. 17:00: window 06:00 .. 18:00 not covered
    r = decide(op, fc, start=START, now=NOW)
    assert r.decision == NO_GO and "does not cover the T_R window" in r.reason
    assert r.earliest_go is None
    assert decide(op, _fc(np.full(19, 1.0)), start=START, now=NOW).decision == GO  # ends at 18:00


def test_missing_parameter_and_missing_value():
    op = _op()
    fc = _fc(np.full(48, 1.0)).drop(columns="wind_speed")
    r = decide(op, fc, start=START, now=NOW)
    assert r.decision == NO_GO and "lacks limited parameter(s): wind_speed" in r.reason
    assert r.earliest_go is None
    wind = np.full(48, 5.0)
    wind[10] = np.nan
    r = decide(op, _fc(np.full(48, 1.0), wind=wind), start=START, now=NOW)
    assert r.decision == NO_GO and "wind_speed at 2026-12-15T10:00:00Z: missing value" in r.reason
    assert r.earliest_go == pd.Timestamp("2026-12-15T11:00Z")


def test_weather_unrestricted_by_standard():
    fc = _fc(np.full(200, 1.0))
    op = _op(t_pop_h=30, t_c_h=42)  # T_R = 72 h
    r = decide(op, fc, start=START, now=NOW)  # OS-H101 2011: T_R < 96 and T_POP < 72: restricted
    assert r.decision == GO
    op_rp = _op(t_pop_h=30, t_c_h=42, standard="rp-h103")  # RP-H103: T_R < 72 h only
    r = decide(op_rp, fc, start=START, now=NOW)
    assert r.decision == NO_GO and "weather-unrestricted" in r.reason and r.earliest_go is None
    op_long = _op(
        t_pop_h=80, t_c_h=10, limits={"hs": {"op_lim": 2.0}}
    )  # beyond Table 4-1: no alpha needed
    r = decide(op_long, fc, start=START, now=NOW)
    assert r.decision == NO_GO and "weather-unrestricted" in r.reason


def test_off_grid_start_includes_bracketing_values():
    op = _op()  # T_R 12 h; 3-hourly forecast
    hs = np.full(20, 1.0)
    hs[2] = 1.7  # 06:00
    fc = _fc(hs, step_h=3.0)
    r = decide(op, fc, start=pd.Timestamp("2026-12-15T07:00Z"), now=NOW)
    assert r.decision == NO_GO  # 06:00 brackets the start 07:00
    assert r.earliest_go == pd.Timestamp("2026-12-15T09:00Z")


@settings(max_examples=120, deadline=None)
@given(st.lists(st.booleans(), min_size=5, max_size=60), st.integers(1, 10), st.integers(0, 4))
def test_earliest_go_against_plain_loop(bad, t_pop, start_i):
    op = _op(t_pop_h=t_pop, t_c_h=t_pop)
    hs = np.where(bad, 1.9, 1.0)
    fc = _fc(hs)
    start = fc.index[0] + pd.Timedelta(hours=start_i)
    r = decide(op, fc, start=start, now=NOW)
    t_r = 2 * t_pop
    ref = None
    go_starts = []
    for k in range(len(hs)):  # plain loop over candidate starts on the grid
        s = fc.index[k]
        if s < start or k + t_r > len(hs) - 1:
            continue
        if not any(bad[k : k + t_r + 1]):
            go_starts.append(s)
    ref = go_starts[0] if go_starts else None
    assert r.earliest_go == ref
    assert (r.decision == GO) == (ref == start)
    assert sum(
        1 + int((w["latest_start"] - w["start"]) / pd.Timedelta(hours=1)) for w in r.go_windows
    ) == len(go_starts)


def test_nrt_underestimation_flagged():
    op = _op(nrt={"margin": {"hs": 0.3}})
    fc = _fc(np.full(48, 1.0), first=pd.Timestamp("2026-12-14T18:00Z"))
    nrt = pd.DataFrame(
        {"hs": [1.1, 1.45]},
        index=pd.DatetimeIndex(
            [pd.Timestamp("2026-12-14T18:00Z"), pd.Timestamp("2026-12-14T19:30Z")], name="time"
        ),
    )
    r = decide(op, fc, start=START, now=NOW, nrt=nrt)
    row = r.nrt[0]
    assert row["observed"] == 1.45 and row["forecast"] == pytest.approx(1.0)
    assert row["underestimated"] and row["age_h"] == pytest.approx(0.5)
    assert r.decision == GO and any("underestimates present hs" in f for f in r.flags)
    assert (
        "forecast underestimates present hs: observed 1.45 m at 2026-12-14T19:30:00Z vs forecast 1 m "
        "(margin 0.3 m)"
    ) in r.flags
    op2 = _op(nrt={"margin": {"hs": 0.3}, "action": "no-go"})
    r2 = decide(op2, fc, start=START, now=NOW, nrt=nrt)
    assert r2.decision == NO_GO and "NRT check" in r2.reason
    nrt.iloc[-1, 0] = 1.25  # within the margin
    assert not decide(op, fc, start=START, now=NOW, nrt=nrt).flags


def test_lead_time_alpha_table(tmp_path):
    (tmp_path / "lead.csv").write_text(
        "lead_h,1,2,4,6\n12,0.9,0.9,0.9,0.9\n24,0.7,0.7,0.7,0.7\n72,0.5,0.5,0.5,0.5\n"
    )
    op = parse_operation(
        {
            "name": "st-n001 op",
            "t_pop_h": 20,
            "t_c_h": 4,
            "standard": "st-n001",
            "limits": {"hs": {"op_lim": 2.0, "alpha": "lead.csv"}},
        },
        source=tmp_path / "op.toml",
    )
    hs = np.full(40, 1.0)
    # issued 18:00; start 00:00 -> leads 6..30 h, capped at T_POP 20: alpha 0.9 up to lead 12 h, 0.7 after
    hs[5] = 1.75  # 05:00, lead 11 h: OP_WF 1.8 -> fine
    hs[7] = 1.45  # 07:00, lead 13 h: OP_WF 1.4 -> exceeds
    r = decide(op, _fc(hs), start=pd.Timestamp("2026-12-15T00:00Z"), now=NOW)
    assert r.decision == NO_GO and "1.45 m at 2026-12-15T07:00:00Z >= OP_WF 1.4 m" in r.reason


def test_limiting_hs_table_operation(repo_root):
    op = load_operation(repo_root / "data" / "examples" / "operation_crane_table.toml")
    t = pd.date_range("2026-12-15T00:00Z", periods=30, freq="1h", name="time")
    fc = pd.DataFrame({"hs": 1.0, "tz": 7.5, "wind_speed": 5.0}, index=t)
    fc.attrs["issued"] = ISSUED
    # tz 7.5 s: hs_max = 2.6 m (between 2.5 and 2.7); alpha(T_POP 8, 2.6) = 0.76 + 0.3 x 0.03 = 0.769
    op_wf = (0.76 + (2.6 - 2.0) / 2.0 * (0.79 - 0.76)) * 2.6
    fc.iloc[10, 0] = op_wf + 1e-3
    r = decide(op, fc, start=pd.Timestamp("2026-12-15T02:00Z"), now=NOW)
    assert r.decision == NO_GO and f"OP_WF {op_wf:.4g} m" in r.reason
    fc.iloc[10, 0] = op_wf - 1e-3
    assert decide(op, fc, start=pd.Timestamp("2026-12-15T02:00Z"), now=NOW).decision == GO
    # tz beyond the table (13 s): no limit, not workable
    fc.iloc[12, 1] = 14.0
    r = decide(op, fc, start=pd.Timestamp("2026-12-15T02:00Z"), now=NOW)
    assert r.decision == NO_GO and "no OP_LIM/alpha here" in r.reason


def test_network_activities_in_sequence(tmp_path):
    (tmp_path / "net.toml").write_text(
        'name = "two steps"\n'
        '[[activity]]\nname = "a"\nduration_h = 4\ncontingency_h = 2\nlimits = { hs_max = 2.0 }\n'
        '[[activity]]\nname = "b"\nduration_h = 4\nlimits = { hs_max = 1.5 }\n'
    )
    (tmp_path / "op.toml").write_text('name = "seq"\nnetwork = "net.toml"\n[alpha]\nhs = 0.8\n')
    op = load_operation(tmp_path / "op.toml")
    hs = np.full(30, 1.0)
    hs[5] = 1.3  # a: OP_WF 1.6 over [0, 6] fine; b: OP_WF 1.2 over [4, 8] exceeded at 05:00
    start = pd.Timestamp("2026-12-15T00:00Z")
    r = decide(op, _fc(hs), start=start, now=NOW)
    assert r.decision == NO_GO and r.reason.startswith(
        "b: hs forecast 1.3 m at 2026-12-15T05:00:00Z"
    )
    assert r.earliest_go == pd.Timestamp("2026-12-15T02:00Z")  # b then covers [6, 10]
    assert r.limits["b:hs"]["op_wf"] == pytest.approx(1.2) and r.limits["a:hs"][
        "op_wf"
    ] == pytest.approx(1.6)
    assert r.t_r_h == 8.0


def test_operation_file_errors_listed(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text('name = "x"\ncolour = "red"\n[limits.hs]\nop_lim = 2.0\nalpha = "os-h101-4-1"\n')
    with pytest.raises(ConfigError) as e:
        load_operation(p)
    assert "t_pop_h: missing" in str(e.value) and "colour: unknown field" in str(e.value)
    p.write_text('name = "x"\nt_pop_h = 30\n[limits.hs]\nop_lim = 2.0\nalpha = "os-h101-4-4"\n')
    with pytest.raises(
        ConfigError, match="outside the alpha table's range.*beyond the table's last row"
    ):
        load_operation(p)
    p.write_text('name = "x"\nt_pop_h = 12\n[limits.hs]\nop_lim = 0.8\n')
    with pytest.raises(ConfigError, match="case by case"):
        load_operation(p)
    p.write_text('name = "x"\nt_pop_h = 12\n[limits.hs]\nop_lim = 0.8\nalpha_below_min = 0.6\n')
    assert load_operation(p).steps[0].limits[0].alpha.resolve(12, 0.8) == pytest.approx(0.6)


def test_json_floats_have_no_binary_noise():
    import json

    # alpha interpolated at OP_LIM 2.5 m, T_POP 12 h: 0.76 + 0.25 * 0.03 = 0.7675 exactly (ALPHA.md rule);
    # in binary floating point the sum is 0.7675000000000001 and 0.7675 * 2.5 is 1.9187500000000002
    op = parse_operation(
        {
            "name": "lift",
            "t_pop_h": 12,
            "t_c_h": 6,
            "limits": {"hs": {"op_lim": 2.5, "alpha": "os-h101-4-1"}},
        }
    )
    r = decide(op, _fc(np.full(48, 1.0)), start=START, now=NOW)
    text = json.dumps(r.to_dict())
    assert '"alpha": 0.7675,' in text and '"op_wf": 1.91875,' in text
    assert "0000000" not in text and "9999999" not in text
    assert r.limits["hs"]["alpha"] == pytest.approx(
        0.7675, abs=1e-15
    )  # the dataclass keeps full precision


def test_reason_gives_units_per_parameter():
    op = _op()  # wind OP_WF = 0.85 x 15 = 12.75 m/s
    wind = np.full(48, 5.0)
    wind[8] = 13.0
    r = decide(op, _fc(np.full(48, 1.0), wind=wind), start=START, now=NOW)
    assert r.decision == NO_GO
    assert r.reason == (
        "wind_speed forecast 13 m/s at 2026-12-15T08:00:00Z >= OP_WF 12.75 m/s "
        "(alpha 0.85 x OP_LIM 15 m/s); 1 value(s) of 13 in the window"
    )
