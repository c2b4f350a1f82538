"""Criterion parser: grammar, evaluation, margin, and refusal of anything but comparisons."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from wxops.weather.criteria import And, Limit, Or, hs_criteria, parse_criterion
from wxops.weather.errors import DataError, InputError

COLS = ["hs", "tp", "wind_speed"]


def frame(**cols) -> pd.DataFrame:
    return pd.DataFrame({k: np.asarray(v, dtype=float) for k, v in cols.items()})


def test_simple_and_chained():
    c = parse_criterion("hs < 2.5 and wind_speed < 15 and 6 <= tp <= 12", COLS)
    assert c.node == And(
        (
            Limit("hs", "<", 2.5),
            Limit("wind_speed", "<", 15.0),
            Limit("tp", ">=", 6.0),
            Limit("tp", "<=", 12.0),
        )
    )
    assert c.variables == ("hs", "wind_speed", "tp")


def test_number_first_is_flipped():
    assert parse_criterion("2 > hs", COLS).node == Limit("hs", "<", 2.0)
    assert parse_criterion("6 <= tp", COLS).node == Limit("tp", ">=", 6.0)


def test_evaluate_values_and_unknown():
    df = frame(hs=[1, 2.5, 2.4, np.nan, 1], tp=[7, 7, 13, 7, 5.9], wind_speed=[1, 1, 1, 1, 1])
    c = parse_criterion("hs < 2.5 and 6 <= tp <= 12", COLS)
    holds, known = c.evaluate(df)
    # 2.5 is not < 2.5 (strict, 8.2.2); tp 13 > 12; hs NaN unknown; tp 5.9 < 6
    assert holds.tolist() == [True, False, False, False, False]
    assert known.tolist() == [True, True, True, False, True]


def test_or_and_precedence_and_parentheses():
    c = parse_criterion("hs < 1 or hs < 3 and tp > 10", COLS)
    assert isinstance(c.node, Or) and isinstance(c.node.parts[1], And)
    df = frame(hs=[0.5, 2, 2, 4], tp=[5, 11, 5, 11], wind_speed=[0] * 4)
    assert c.evaluate(df)[0].tolist() == [True, True, False, False]
    c2 = parse_criterion("(hs < 1 or hs < 3) and tp > 10", COLS)
    assert c2.evaluate(df)[0].tolist() == [False, True, False, False]


def test_negative_numbers():
    assert parse_criterion("tp > -1.5", COLS).node == Limit("tp", ">", -1.5)
    assert parse_criterion("-2 < hs", COLS).node == Limit("hs", ">", -2.0)
    with pytest.raises(InputError, match="unexpected character '-'"):
        parse_criterion("hs < - 2", COLS)


def test_keywords_case_insensitive():
    c = parse_criterion("hs < 2 AND tp > 5", COLS)
    assert c.node == And((Limit("hs", "<", 2.0), Limit("tp", ">", 5.0)))


def test_margin_single_threshold_is_level_distance():
    c = parse_criterion("hs < 2", COLS)
    m = c.margin(frame(hs=[1.0, 3.0]))
    # linear zero between samples 1 m and 3 m: at fraction 0.5, exactly where hs = 2
    assert m.tolist() == pytest.approx([0.5, -0.5])
    f = m[0] / (m[0] - m[1])
    assert 1.0 + f * (3.0 - 1.0) == pytest.approx(2.0)


def test_margin_and_is_min_or_is_max():
    df = frame(hs=[1.0], tp=[8.0], wind_speed=[5.0])
    c = parse_criterion("hs < 2 and wind_speed < 10", COLS)
    assert c.margin(df)[0] == pytest.approx(min((2 - 1) / 2, (10 - 5) / 10))
    c = parse_criterion("hs < 2 or wind_speed < 10", COLS)
    assert c.margin(df)[0] == pytest.approx(max(0.5, 0.5))
    c = parse_criterion("tp >= 6", COLS)
    assert c.margin(df)[0] == pytest.approx((8 - 6) / 6)


def test_unknown_variable_lists_available():
    with pytest.raises(DataError, match=r"unknown variable 'hz'.*available variables: hs, tp"):
        parse_criterion("hz < 2", COLS)


def test_default_registry_and_missing_column():
    c = parse_criterion("current_speed < 1")  # canonical name, no column list
    with pytest.raises(DataError, match="needs current_speed.*available variables: hs"):
        c.evaluate(frame(hs=[1.0]))


@pytest.mark.parametrize(
    "text, pos",
    [
        ("__import__('os').system('ls')", 0),
        ("hs < 2; import os", 6),
        ("hs.real < 2", 2),
        ("open('x') < 2", 0),
        ("hs < 2 and exec(1)", 11),
        ("hs == 2", 3),
        ("hs < 2 & tp > 1", 7),
    ],
)
def test_smuggling_is_refused_with_position(text, pos):
    with pytest.raises(InputError, match=f"position {pos}"):
        parse_criterion(text, COLS)


@pytest.mark.parametrize(
    "text, msg",
    [
        ("", "empty"),
        ("hs <", "expected a variable or a number"),
        ("hs < 2 and", "expected a variable or a number"),
        ("hs", "expected a comparison operator"),
        ("hs < tp", "one variable and one number"),
        ("2 < 3", "one variable and one number"),
        ("(hs < 2", "expected '\\)'"),
        ("hs < 2)", "unexpected"),
        ("hs < 1e400", "not finite"),
        ("hs < 2x", "malformed number"),
        ("hs < 2 tp > 1", "unexpected 'tp'"),
    ],
)
def test_parse_errors(text, msg):
    with pytest.raises(InputError, match=msg):
        parse_criterion(text, COLS)


def test_hs_criteria():
    cs = hs_criteria("1,1.5,2")
    assert [c.text for c in cs] == ["hs < 1", "hs < 1.5", "hs < 2"]
    assert cs[1].node == Limit("hs", "<", 1.5)


@pytest.mark.parametrize("spec", ["-1", "0", "abc", "1,,2", "nan", "inf", ""])
def test_hs_criteria_bad(spec):
    with pytest.raises(InputError):
        hs_criteria(spec)


def test_deep_nesting_is_an_input_error_not_a_crash():
    from wxops.weather.criteria import MAX_DEPTH

    ok = "(" * MAX_DEPTH + "hs < 2" + ")" * MAX_DEPTH
    assert parse_criterion(ok, COLS).node == parse_criterion("hs < 2", COLS).node
    for n in (MAX_DEPTH + 1, 100_000):
        with pytest.raises(InputError, match="nested deeper"):
            parse_criterion("(" * n + "hs < 2" + ")" * n, COLS)
