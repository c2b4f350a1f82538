"""One parser of comma-separated numbers (issue 24): every face takes and refuses the same lists.

:func:`wxops.weather.analysis.parse_numbers` is what the CLI's ``FloatList``, a declared
``floats`` parameter (the API), ``hs_criteria`` and ``window_table`` parse with; each names the
parameter in its own words (``--durations`` / ``durations_h``). Checked against a plain loop.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.params import Float, FloatList
from wxops.weather.analyses import WINDOWS
from wxops.weather.analysis import NumbersError, ParamError, parse_numbers
from wxops.weather.criteria import hs_criteria
from wxops.weather.errors import InputError


def _plain(items: list[float], lo: float, hi: float) -> list[float] | None:
    """The items when each is finite in (lo, hi], else None: written out as a loop."""
    out = []
    for x in items:
        if not (math.isfinite(x) and lo < x <= hi):
            return None
        out.append(x)
    return out or None


_items = st.lists(
    st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0.0, 30.0])),
    min_size=1,
    max_size=8,
)


@settings(max_examples=200, deadline=None)
@given(_items)
def test_every_face_accepts_and_refuses_what_a_plain_loop_does(items):
    text = ",".join(repr(x) for x in items)
    want = _plain(items, 0.0, 30.0)
    bounds = dict(lo=0, hi=30, lo_open=True, unit="m")
    faces = {
        "parser": lambda: parse_numbers(text, **bounds),
        "api": lambda: WINDOWS.param("hs").check(items),
        "library": lambda: [c.node.value for c in hs_criteria(text)],
        "cli": lambda: parse_numbers(
            FloatList(Float(0, 30, lo_open=True, unit="m")).convert(text, None, None)
        ),
    }
    for face, call in faces.items():
        if want is None:
            with pytest.raises((InputError, ParamError)):
                call()
        else:
            assert call() == want, face


def test_each_face_names_the_parameter_in_its_words():
    with pytest.raises(NumbersError) as exc:
        parse_numbers("6,six", name="--durations", lo=0, lo_open=True, unit="h")
    assert str(exc.value) == "--durations: 'six' is not a number: must be a positive number > 0 h"
    assert exc.value.item == "six" and exc.value.why.startswith("'six'")
    with pytest.raises(ParamError) as api:
        WINDOWS.bind({"hs": [2], "durations_h": [6, 0]}, where="Site.windows()")
    assert api.value.text(lambda n: f"{n}=", api=True) == (
        "durations_h=[6, 0]: 0 must be a positive number in (0, 87660] h"
    )
    with pytest.raises(InputError, match=r"^--durations: '0' must be a positive number in"):
        FloatList(Float(0, 87660, lo_open=True, unit="h")).convert("6,0", _Opt(), None)
    with pytest.raises(InputError, match=r"^hs: 31 must be a positive number in \(0, 30\] m"):
        hs_criteria([1, 31])


@pytest.mark.parametrize(
    ("value", "why"),
    [
        ("1,,2", "must be a comma-separated list of numbers, e.g. 6,12,24"),
        ("", "must be a comma-separated list of numbers, e.g. 6,12,24"),
        ([], "give at least one number"),
        (list(range(101)), "at most 100 values (got 101)"),
        ([True], "True is not a number: must be a number finite"),
    ],
)
def test_a_list_refused_as_a_whole_says_why(value, why):
    with pytest.raises(NumbersError) as exc:
        parse_numbers(value)
    assert exc.value.why == why


class _Opt:
    """The option a FloatList reports an error for (only its spellings are read)."""

    opts = ["--durations"]
