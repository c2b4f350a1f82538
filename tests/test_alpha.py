"""Alpha tables (ALPHA.md lookup rule, OS-H101 Tables 4-1 .. 4-6) and standards' thresholds."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.weather.alpha import (
    STANDARDS,
    alpha_lookup,
    get_standard,
    load_alpha_table,
    parse_alpha_table,
    shipped_tables,
)
from wxops.weather.errors import ConfigError, InputError

# ALPHA.md Table 4-1, typed here independently of the shipped CSV (the oracle).
T41 = {
    12: (0.65, 0.76, 0.79, 0.80),
    24: (0.63, 0.73, 0.76, 0.78),
    36: (0.62, 0.71, 0.73, 0.76),
    48: (0.60, 0.68, 0.71, 0.74),
    72: (0.55, 0.63, 0.68, 0.72),
}
COLS = (1.0, 2.0, 4.0, 6.0)


def test_alpha_md_worked_example():
    # ALPHA.md: T_POP = 12 h, OP_LIM = 3.5 m, Table 4-1: 0.76 + 0.75 (0.79 - 0.76) = 0.7825
    r = alpha_lookup(12, 3.5)
    assert r["table"] == "os-h101-4-1"
    assert r["alpha"] == pytest.approx(0.7825, abs=1e-12)
    assert r["op_wf"] == pytest.approx(2.739, abs=5e-4)


def test_row_steps_not_interpolated():
    t = load_alpha_table("os-h101-4-1")
    assert t.alpha(12, 2.0) == pytest.approx(0.76)  # exactly 12 h: the 12 h row
    assert t.alpha(12.1, 2.0) == pytest.approx(0.73)  # just above: the 24 h row
    assert t.alpha(0.5, 2.0) == pytest.approx(0.76)  # anything up to 12 h
    assert t.alpha(72, 6.0) == pytest.approx(0.72)
    with pytest.raises(InputError, match="beyond the table's last row"):
        t.alpha(72.01, 2.0)


def test_columns_interpolated_and_ends():
    t = load_alpha_table()
    assert t.alpha(24, 3.0) == pytest.approx(0.745)
    assert t.alpha(24, 6.0) == pytest.approx(0.78)
    assert t.alpha(24, 9.5) == pytest.approx(0.78)  # >= 6 m uses 6 m
    assert t.alpha(24, 1.0) == pytest.approx(0.63)
    with pytest.raises(InputError, match="case by case"):
        t.alpha(24, 0.99)
    assert t.alpha(24, 0.5, below_min=0.5) == pytest.approx(0.5)


@settings(max_examples=150, deadline=None)
@given(st.floats(0.01, 72.0), st.floats(1.0, 10.0))
def test_table_41_against_plain_loop(t_pop, op_lim):
    rows = sorted(T41)
    row = next(r for r in rows if t_pop <= r)  # first tabulated T_POP >= x
    vals = T41[row]
    x = min(op_lim, 6.0)
    for j in range(3):
        if COLS[j] <= x <= COLS[j + 1]:
            ref = vals[j] + (x - COLS[j]) / (COLS[j + 1] - COLS[j]) * (vals[j + 1] - vals[j])
            break
    assert load_alpha_table().alpha(t_pop, op_lim) == pytest.approx(ref, abs=1e-12)


def test_vector_op_lim():
    t = load_alpha_table()
    got = t.alpha(36, np.array([1.0, 1.5, 3.0, 5.0, 7.0]))
    np.testing.assert_allclose(got, [0.62, 0.665, 0.72, 0.745, 0.76], atol=1e-12)


def test_shipped_tables_match_alpha_md():
    df = shipped_tables()
    assert list(df["name"]) == [f"os-h101-4-{i}" for i in range(1, 7)]
    assert (df["confidence"] != "").all() and (df["arrangement"] != "").all()
    np.testing.assert_allclose(
        load_alpha_table("os-h101-4-1").values, np.array([T41[r] for r in sorted(T41)])
    )
    t2 = load_alpha_table("os-h101-4-2")
    assert t2.alpha(48, 4.0) == pytest.approx(0.75) and t2.alpha(72, 1.0) == pytest.approx(0.58)
    t3 = load_alpha_table("os-h101-4-3")
    assert t3.alpha(36, 6.0) == pytest.approx(0.84)
    t4 = load_alpha_table("os-h101-4-4")
    assert t4.alpha(4, 4.0) == pytest.approx(1.0) and t4.alpha(5, 2.0) == pytest.approx(0.84)
    with pytest.raises(InputError):
        t4.alpha(25, 2.0)  # beyond 24 h: Table 4-1 or 4-2
    t5 = load_alpha_table("os-h101-4-5")
    assert t5.alpha(24, 6.0) == pytest.approx(0.90)


def test_wind_table_46():
    w = load_alpha_table("os-h101-4-6")
    assert w.parameter == "wind_speed" and w.columns_kind == "category"
    assert w.alpha(24, column="lt_0.5_10yr") == pytest.approx(0.80)
    assert w.alpha(24.5, column="gt_0.5_10yr") == pytest.approx(0.80)
    assert w.alpha(72, column="gt_0.5_10yr") == pytest.approx(0.75)
    assert alpha_lookup(10, 15.0, table="os-h101-4-6", column="gt_0.5_10yr")[
        "op_wf"
    ] == pytest.approx(12.75)
    with pytest.raises(InputError, match="alpha_column"):
        w.alpha(24)


def test_user_table_and_lead_time_table(tmp_path):
    p = tmp_path / "mine.csv"
    p.write_text(
        "# name: my-edition\n# source: test\nlead_h,1,2,4,6\n6,0.9,0.92,0.95,0.96\n"
        "24,0.7,0.8,0.85,0.9\n72,0.6,0.7,0.75,0.8\n"
    )
    t = load_alpha_table(p)
    assert t.name == "my-edition" and t.index == "lead_h"
    # alpha per step by lead time, capped at T_POP = 20 h: leads 0, 6, 7, 20, 30 -> rows 6, 6, 24, 24, 24
    got = t.alpha_at_lead(np.array([0, 6, 7, 20, 30.0]), 3.0, t_pop_h=20)
    np.testing.assert_allclose(got, [0.935, 0.935, 0.825, 0.825, 0.825])
    # relative path against a base folder
    assert load_alpha_table("mine.csv", base_dir=tmp_path).name == "my-edition"
    # round trip through the file format
    again = parse_alpha_table(t.to_csv())
    np.testing.assert_array_equal(again.values, t.values)
    assert again.index == "lead_h"


def test_bad_user_table_lists_every_problem(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("t_pop_h,1,2\n12,0.7,1.2\n6,0.6,x\n")
    with pytest.raises(ConfigError) as e:
        load_alpha_table(p)
    msg = str(e.value)
    assert "bad.csv" in msg and "line 2" in msg and "line 3" in msg and "increase strictly" in msg
    with pytest.raises(ConfigError, match="neither a shipped table"):
        load_alpha_table("no-such-table")


def test_standards_thresholds():
    rp, os_, st_ = (get_standard(n) for n in ("rp-h103", "os-h101-2011", "st-n001"))
    assert set(STANDARDS) == {"rp-h103-2010", "os-h101-2011", "st-n001"}
    assert rp.is_weather_restricted(40, 71.9) and not rp.is_weather_restricted(36, 72)
    assert os_.is_weather_restricted(71, 95) and not os_.is_weather_restricted(72, 80)
    assert not os_.is_weather_restricted(50, 96)
    assert st_.is_weather_restricted(71.9, 200) and not st_.is_weather_restricted(72, 100)
    with pytest.raises(ConfigError):
        get_standard("iso-19901")
