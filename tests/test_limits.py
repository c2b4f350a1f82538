"""Limiting-Hs tables: loading, validation, interpolation, directions, combination, evaluation."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.operability.limits import (
    LimitTable,
    combine,
    limit_variables,
    load_limit_table,
    relative_direction,
    table_workable,
    workable_with_note,
)
from wxops.operability.limits_io import format_csv
from wxops.weather.errors import ConfigError, DataError


def _write(tmp_path, text, name="t.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.fixture
def simple():
    return LimitTable("s", "tz", np.array([4.0, 6.0, 10.0]), np.array([1.0, 2.0, 1.5]))


def test_interpolation_and_outside_range(simple):
    got = simple.hs_max(np.array([3.99, 4.0, 5.0, 8.0, 10.0, 10.01, np.nan]))
    # hand: linear between (4,1) (6,2): 5 -> 1.5; between (6,2) (10,1.5): 8 -> 1.75
    np.testing.assert_allclose(got, [np.nan, 1.0, 1.5, 1.75, 1.5, np.nan, np.nan], equal_nan=True)
    ext = LimitTable("e", "tz", simple.periods_s, simple.hs_max_m, extrapolate=True)
    np.testing.assert_allclose(
        ext.hs_max(np.array([1.0, 20.0, np.nan])), [1.0, 1.5, np.nan], equal_nan=True
    )


def test_strict_less_than(simple):
    frame = pd.DataFrame({"hs": [1.5, 1.4999, 2.0], "tz": [5.0, 5.0, 3.0]})
    assert table_workable(simple, frame).tolist() == [False, True, False]


def test_csv_roundtrip_and_metadata(tmp_path):
    p = _write(tmp_path, "# name: crane\n# extrapolate: true\ntz,hs_max\n4,1\n6,2\n")
    t = load_limit_table(p)
    assert t.name == "crane" and t.extrapolate and t.period_variable == "tz"
    np.testing.assert_allclose(t.hs_max(np.array([5.0, 9.0])), [1.5, 2.0])
    back = load_limit_table(_write(tmp_path, format_csv(t), "back.csv"))
    np.testing.assert_allclose(back.hs_max_m, t.hs_max_m)
    assert back.extrapolate and back.name == "crane"


def test_directional_long_and_wide_forms_agree(tmp_path):
    long = _write(
        tmp_path,
        "direction_deg,tp,hs_max\n0,5,3\n0,10,3\n90,5,1\n90,10,2\n180,5,2\n180,10,2\n",
        "long.csv",
    )
    wide = _write(tmp_path, "tp,0,90,180\n5,3,1,2\n10,3,2,2\n", "wide.csv")
    a, b = load_limit_table(long), load_limit_table(wide)
    np.testing.assert_allclose(a.hs_max_m, b.hs_max_m)
    np.testing.assert_allclose(a.directions_deg, [0, 90, 180])
    assert limit_variables(a) == {"hs", "tp", "wave_dir"}


def test_nearest_sector_and_boundary_is_conservative():
    t = LimitTable(
        "d",
        "tz",
        np.array([5.0, 10.0]),
        np.array([[3.0, 3.0], [1.0, 1.0], [2.0, 2.0]]),
        directions_deg=np.array([0.0, 90.0, 180.0]),
    )
    dirs = np.array([0.0, 44.0, 45.0, 46.0, 134.0, 136.0, 200.0, 300.0, 359.0, np.nan])
    got = t.hs_max(np.full(dirs.shape, 7.0), dirs)
    # sectors: 0 -> [-90,45) via circular midpoints with 180 at 270; 90 -> (45,135); 180 -> (135,270)
    # 45 is on the 0/90 boundary -> min(3,1) = 1 (conservative); 300 is nearest 0 (60 deg away vs 120).
    np.testing.assert_allclose(got, [3, 3, 1, 1, 1, 2, 2, 3, 3, np.nan], equal_nan=True)


def test_interpolate_in_direction_and_symmetry():
    t = LimitTable(
        "d",
        "tz",
        np.array([5.0, 10.0]),
        np.array([[3.0, 3.0], [1.0, 1.0], [2.0, 2.0]]),
        directions_deg=np.array([0.0, 90.0, 180.0]),
        direction_method="interpolate",
    )
    got = t.hs_max(np.full(4, 7.0), np.array([45.0, 135.0, 270.0, 315.0]))
    # 45: (3+1)/2; 135: (1+2)/2; 270: between 180 (2) and 360=0 (3) halfway -> 2.5; 315 -> 2.75
    np.testing.assert_allclose(got, [2.0, 1.5, 2.5, 2.75])
    s = LimitTable(
        "d",
        "tz",
        t.periods_s,
        t.hs_max_m,
        directions_deg=t.directions_deg,
        direction_method="interpolate",
        symmetric=True,
    )
    # folded: 270 -> 90 (1.0), 315 -> 45 (2.0)
    np.testing.assert_allclose(s.hs_max(np.full(2, 7.0), np.array([270.0, 315.0])), [1.0, 2.0])


def test_heading_convention():
    # waves from 100 deg, bow to 10 deg -> waves 90 deg relative: starboard beam
    assert relative_direction(np.array([100.0]), 10.0)[0] == pytest.approx(90.0)
    assert relative_direction(np.array([5.0]), 10.0)[0] == pytest.approx(355.0)
    t = LimitTable(
        "d",
        "tz",
        np.array([5.0, 10.0]),
        np.array([[3.0, 3.0], [1.0, 1.0]]),
        directions_deg=np.array([0.0, 90.0]),
        symmetric=True,
    )
    frame = pd.DataFrame({"hs": [2.0, 2.0], "tz": [7.0, 7.0], "wave_dir": [10.0, 100.0]})
    assert table_workable(t, frame, heading_deg=10.0).tolist() == [True, False]
    frame2 = frame.drop(columns="wave_dir")
    with pytest.raises(DataError, match="directional"):
        table_workable(t, frame2)


def test_period_conversion_pm_default_and_gamma(simple):
    frame = pd.DataFrame({"hs": [1.49], "tp": [5.0 * 1.4049]})
    mask, notes = workable_with_note(simple, frame)
    assert mask.tolist() == [True]  # tz = 5.0 -> hs_max 1.5
    assert "1.4049" in notes[0] and "Pierson-Moskowitz" in notes[0]
    frame = pd.DataFrame({"hs": [1.49], "tp": [5.0 * 1.2859]})
    mask, notes = workable_with_note(simple, frame, gamma=3.3)
    assert mask.tolist() == [True] and "1.2859" in notes[0]
    tp_table = LimitTable("p", "tp", np.array([5.0, 10.0]), np.array([1.0, 2.0]))
    frame = pd.DataFrame({"hs": [1.0], "tz": [5.0]})
    _, notes = workable_with_note(tp_table, frame)
    assert "Tp = 1.4049 Tz" in notes[0]
    with pytest.raises(DataError, match="needs 'tz'"):
        table_workable(simple, pd.DataFrame({"hs": [1.0]}))


def test_combine_is_pointwise_minimum_with_crossings():
    a = LimitTable("a", "tz", np.array([4.0, 8.0]), np.array([1.0, 3.0]))
    b = LimitTable("b", "tz", np.array([5.0, 10.0]), np.array([2.5, 1.5]))
    c = combine([a, b])
    x = np.linspace(3, 11, 801)
    expect = np.minimum(a.hs_max(x), b.hs_max(x))  # NaN outside either range propagates
    np.testing.assert_allclose(c.hs_max(x), expect, equal_nan=True, atol=1e-12)
    frame = pd.DataFrame({"hs": np.linspace(0, 3, 801), "tz": x})
    assert (table_workable(c, frame) == table_workable([a, b], frame)).all()


def _loop_workable(hs, tz, periods, hsmax):
    out = []
    for h, p in zip(hs, tz):
        if h != h or p != p or p < periods[0] or p > periods[-1]:
            out.append(False)
            continue
        for i in range(len(periods) - 1):
            if periods[i] <= p <= periods[i + 1]:
                w = (p - periods[i]) / (periods[i + 1] - periods[i])
                out.append(h < hsmax[i] + w * (hsmax[i + 1] - hsmax[i]))
                break
        else:
            out.append(h < hsmax[0])
    return out


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.floats(0, 6), st.floats(2, 16)), min_size=1, max_size=60),
    st.lists(st.floats(0.1, 5), min_size=2, max_size=8),
)
def test_workable_matches_plain_loop(samples, hsmax):
    periods = np.arange(len(hsmax), dtype=float) + 4.0
    t = LimitTable("h", "tz", periods, np.array(hsmax))
    hs = np.array([s[0] for s in samples])
    tz = np.array([s[1] for s in samples])
    hs[::7] = np.nan
    frame = pd.DataFrame({"hs": hs, "tz": tz})
    assert table_workable(t, frame).tolist() == _loop_workable(hs, tz, periods, hsmax)


@pytest.mark.parametrize(
    "text,match",
    [
        ("tz,hs_max\n4,1\n4,2\n", r"line 3, tz: 4 does not increase"),
        ("tz,hs_max\n4,1\n5,-1\n", r"line 3, hs_max: -1 is negative"),
        ("tz,hs_max\n4,1\n5,\n", r"line 3, hs_max: missing"),
        ("period,hs_max\n4,1\n", r"unknown period column 'period'"),
        ("tz,limit\n4,1\n", r"no 'hs_max' column"),
        ("tz,tp,hs_max\n4,5,1\n", r"several period columns"),
    ],
)
def test_csv_errors_name_file_and_line(tmp_path, text, match):
    p = _write(tmp_path, text)
    with pytest.raises(ConfigError, match=match) as exc:
        load_limit_table(p)
    assert str(p) in str(exc.value)


def test_csv_reports_every_problem_at_once(tmp_path):
    p = _write(tmp_path, "tz,hs_max\n4,1\n3,2\n5,-2\n6,x\n")
    with pytest.raises(ConfigError) as exc:
        load_limit_table(p)
    msg = str(exc.value)
    assert "line 3" in msg and "line 4" in msg and "line 5" in msg


def test_toml_inline_and_file(tmp_path):
    t = LimitTable.from_toml(
        {"name": "w", "period": "tp", "periods_s": [5, 10], "hs_max_m": [1, 2]}
    )
    np.testing.assert_allclose(t.hs_max(np.array([7.5])), [1.5])
    t2 = LimitTable.from_toml({"tz": [4, 6], "hs_max": [1, 2]})
    assert t2.period_variable == "tz"
    csv = _write(tmp_path, "tz,hs_max\n4,1\n6,3\n")
    toml = _write(tmp_path, 'file = "t.csv"\nname = "via file"\n', "lim.toml")
    t3 = load_limit_table(toml)
    assert t3.name == "via file"
    np.testing.assert_allclose(t3.hs_max(np.array([5.0])), [2.0])
    assert csv.exists()
    toml2 = _write(
        tmp_path,
        'period = "tz"\nperiods_s = [4, 6]\nhs_max_m = [[1, 2], [3, 4]]\n'
        "directions_deg = [0, 180]\n",
        "dir.toml",
    )
    t4 = load_limit_table(toml2)
    np.testing.assert_allclose(t4.hs_max(np.array([5.0, 5.0]), np.array([10.0, 170.0])), [1.5, 3.5])


def test_toml_errors_dotted(tmp_path):
    with pytest.raises(ConfigError) as exc:
        LimitTable.from_toml({"period": "t1", "bogus": 1}, where="network.activity.limit")
    msg = str(exc.value)
    for part in (
        "network.activity.limit.period: unknown period 't1'",
        "network.activity.limit.periods_s: missing",
        "network.activity.limit.hs_max_m: missing",
        "network.activity.limit.bogus: unknown field",
    ):
        assert part in msg
    with pytest.raises(ConfigError, match="strictly increasing"):
        LimitTable.from_toml({"period": "tz", "periods_s": [5, 4], "hs_max_m": [1, 2]})
    # a structural problem does not hide the value problems: all are listed at once
    with pytest.raises(ConfigError) as exc:
        LimitTable.from_toml(
            {"period": "tq", "periods_s": [5, 4], "hs_max_m": [1, -2]}, where="t.toml"
        )
    msg = str(exc.value)
    for part in (
        "t.toml.period: unknown period 'tq'",
        "t.toml.periods_s: periods must be strictly increasing",
        "t.toml.hs_max_m[1]: values must be numbers >= 0 m",
    ):
        assert part in msg
    with pytest.raises(ConfigError, match="not found"):
        load_limit_table(tmp_path / "nope.csv")


def test_example_tables_load(repo_root):
    files = sorted((repo_root / "data" / "examples").glob("limit_*.csv"))
    assert files
    for f in files:
        t = load_limit_table(f)
        assert np.all(np.isfinite(t.hs_max_m)) and np.all(t.hs_max_m >= 0)


# ------------------------------------------------- the one validation layer (issue 11)


def test_csv_every_problem_in_common_form(tmp_path):
    p = _write(tmp_path, "# extrapolate: maybe\ntz,hs_max\n4,1\n3,2\n5,inf\n6,x\n7\n")
    with pytest.raises(ConfigError) as exc:
        load_limit_table(p)
    lines = str(exc.value).splitlines()
    assert lines[0] == f"5 problems in limit table {p}:"
    assert set(lines[1:]) == {
        "  line 4, tz: 3 does not increase (previous 4); periods must be strictly increasing",
        "  line 5, hs_max: must be a finite number (got inf)",
        "  line 6, hs_max: missing or not a number (got a value of 1 character)",
        "  line 7: 1 fields, header has 2",
        "  # extrapolate: expected true/false (got 'maybe')",
    }


def test_toml_every_problem_dotted_and_inf_refused(tmp_path):
    p = _write(
        tmp_path,
        '[limit]\nperiod = "tz"\ntz = [4, 5, inf]\nhs_max_m = [[1, inf], [2, -1]]\n'
        'directions_deg = [0, 90]\nextrapolate = "perhaps"\ndirection_method = "near"\n'
        "hs_mx = 1\n",
        "bad.toml",
    )
    with pytest.raises(ConfigError) as exc:
        load_limit_table(p)
    lines = str(exc.value).splitlines()
    assert lines[0] == f"6 problems in limit table {p}:"
    body = "\n".join(lines[1:])
    for part in (
        "limit.tz[2]: must be a finite number (got inf)",
        "limit.hs_max_m[0][1]: must be a finite number (got inf)",
        "limit.hs_max_m[1][1]: values must be numbers >= 0 m (got -1)",
        "limit.extrapolate: expected true/false (got 'perhaps')",
        "limit.direction_method: Input should be 'nearest' or 'interpolate'",
        "limit.hs_mx: unknown field (known: ",
    ):
        assert part in body


@pytest.mark.parametrize("kind", ["toml", "csv"])
def test_hs_max_inf_refused_everywhere(tmp_path, kind):
    if kind == "toml":
        p = _write(tmp_path, 'period = "tz"\nperiods_s = [4, 5]\nhs_max = [1, inf]\n', "t.toml")
        where = "hs_max[1]: must be a finite number (got inf)"
    else:
        p = _write(tmp_path, "tz,hs_max\n4,1\n5,inf\n")
        where = "line 3, hs_max: must be a finite number (got inf)"
    with pytest.raises(ConfigError) as exc:
        load_limit_table(p)
    assert where in str(exc.value)
    with pytest.raises(
        ConfigError, match=r"1 problem in limit table 'x':\n  hs_max_m: must be finite"
    ):
        LimitTable("x", "tz", np.array([4.0, 5.0]), np.array([1.0, np.inf]))


@pytest.mark.parametrize("suffix", ["csv", "toml"])
@pytest.mark.parametrize("encoding,why", [("latin-1", "byte 0xea at offset"), ("utf-16", "UTF-16")])
def test_non_utf8_limit_table_one_clear_error(tmp_path, suffix, encoding, why):
    text = (
        "# name: crête\ntz,hs_max\n4,1\n5,2\n"
        if suffix == "csv"
        else 'name = "crête"\nperiod = "tz"\nperiods_s = [4, 5]\nhs_max_m = [1, 2]\n'
    )
    p = tmp_path / f"t.{suffix}"
    p.write_bytes(text.encode(encoding))
    with pytest.raises(ConfigError) as exc:
        load_limit_table(p)
    msg = str(exc.value)
    assert len(msg.splitlines()) == 1 and msg.startswith(f"{p}: cannot read the limit table")
    assert why in msg and "save the file as UTF-8" in msg and "cr" not in msg.split(":", 1)[1]
