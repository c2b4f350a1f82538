"""The one validation layer: every problem at once, dotted paths, no file content echoed."""

import pytest
from pydantic import Field

from wxops.weather.errors import ConfigError
from wxops.weather.validation import (
    FiniteFloat,
    PositiveFloat,
    Problems,
    Schema,
    dotted,
    show,
    validate,
)


class Lim(Schema):
    hs_max: FiniteFloat | None = None


class Act(Schema):
    name: str
    duration_h: PositiveFloat
    limits: Lim | None = None


class Net(Schema):
    name: str
    activity: list[Act] = Field(default_factory=list)


def test_every_problem_at_once_with_dotted_paths():
    data = {
        "activity": [
            {"name": "a", "duration_h": -2.0},
            {"name": "b", "duration_h": "x", "limits": {"hs_mx": 1.0}},
            {"name": "c", "duration_h": float("nan")},
        ]
    }
    with pytest.raises(ConfigError) as e:
        validate(Net, data, what="network", where="plan.toml")
    lines = str(e.value).splitlines()
    assert lines[0] == "5 problems in network plan.toml:"
    assert "  name: missing" in lines
    assert "  activity[0].duration_h: must be > 0 (got -2)" in lines
    assert "  activity[1].limits.hs_mx: unknown field (known: hs_max)" in lines
    assert "  activity[2].duration_h: must be a finite number (got nan)" in lines
    assert any(
        s.startswith("  activity[1].duration_h: input should be a valid number") for s in lines
    )


def test_integers_are_numbers_but_booleans_are_not():
    assert validate(Act, {"name": "a", "duration_h": 2}, what="t", where="f").duration_h == 2.0
    with pytest.raises(ConfigError, match="duration_h"):
        validate(Act, {"name": "a", "duration_h": True}, what="t", where="f")


def test_cross_field_problems_join_the_same_list():
    probs = Problems("network", "plan.toml")
    assert validate(Net, {"name": 3}, what="network", where="plan.toml", problems=probs) is None
    probs.add("activity[0].after", "unknown predecessor 'x'")
    with pytest.raises(ConfigError, match=r"^2 problems in network plan.toml:"):
        probs.raise_if_any()


def test_show_is_short_and_printable():
    assert show("a" * 500).endswith("...") and len(show("a" * 500)) == 40
    assert "\x1b" not in show("\x1b[31mred")
    assert dotted(("activity", 2, "limits", "hs_max")) == "activity[2].limits.hs_max"
    assert dotted(()) == "(top level)"
