"""The shape of an operation file for forecast go/no-go: its fields, types and bounds.

:class:`OperationFile` is the one validation layer's schema (:mod:`wxops.weather.validation`)
of an operation TOML file (:mod:`wxops.activities.gonogo.operation` describes the keys):
types, unknown fields, finite numbers, hours in ``(0, MAX_PERIOD_H]``, probabilities in
``[0, 1]``, ``HH:MM`` times and IANA zones. The defaults of the file live here too, so the
parser and the decision read the same numbers.
"""

from __future__ import annotations

import datetime as _dt
import math
import re
from typing import Annotated, Any

import pandas as pd
from pydantic import AfterValidator, Field

from wxops.weather.choices import GONOGO_RULES, NRT_ACTIONS
from wxops.weather.validation import NonNegativeFloat, Schema, choice, finite

__all__ = [
    "DEFAULT_MAX_AGE_H",
    "DEFAULT_NRT_MARGIN_FRACTION",
    "DEFAULT_NRT_MAX_AGE_H",
    "MAX_PERIOD_H",
    "OperationFile",
    "NrtFile",
]

DEFAULT_MAX_AGE_H = 12.0
DEFAULT_NRT_MAX_AGE_H = 5.0  # NRT data have a time history of 1-5 h (RP-H103 8.1.2.3)
DEFAULT_NRT_MARGIN_FRACTION = 0.1  # default margin: 10 % of OP_LIM
LIMIT_KEYS = {"op_lim", "alpha", "alpha_column", "alpha_below_min", "heading_deg"}

#: longest T_POP, T_C or forecast age an operation file may state [h] (one year: a forecast
#: go/no-go is about hours or days; 1e300 h is a typo, not a plan, and would overflow times)
MAX_PERIOD_H = 8760.0


def num(v: Any) -> bool:
    """A finite int or float that is not a bool (TOML's ``true`` is no number)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _hours(x: float) -> float:
    if not 0 < x <= MAX_PERIOD_H:
        raise ValueError(f"must be a number in (0, {MAX_PERIOD_H:g}] h (got {x:g})")
    return x


def _hours0(x: float) -> float:
    if not 0 <= x <= MAX_PERIOD_H:
        raise ValueError(f"must be a number in [0, {MAX_PERIOD_H:g}] h (got {x:g})")
    return x


def _probability(x: float) -> float:
    if not 0 <= x <= 1:
        raise ValueError(f"must be a probability in [0, 1] (got {x:g})")
    return x


def _hhmm(v: str) -> str:
    m = re.fullmatch(r"([01]\d|2[0-3]):([0-5]\d)", v.strip())
    if not m:
        raise ValueError(f'must be a time of day "HH:MM" (got {v[:20]!r})')
    return v.strip()


def _zone(v: str) -> str:
    try:
        pd.Timestamp("2020-01-01", tz=v)
    except (ValueError, KeyError, TypeError, LookupError):  # pytz/zoneinfo: unknown names
        raise ValueError(f"unknown time zone {v[:40]!r} (e.g. UTC, Europe/Oslo)") from None
    return v


def _name(v: str) -> str:
    if not v.strip():
        raise ValueError("must name a forecast dataset (got an empty string)")
    return v.strip()


Hours = Annotated[float, AfterValidator(finite), AfterValidator(_hours)]
Hours0 = Annotated[float, AfterValidator(finite), AfterValidator(_hours0)]
Probability = Annotated[float, AfterValidator(finite), AfterValidator(_probability)]


class NrtFile(Schema):
    """The ``[nrt]`` table: margins per parameter, what a breach does, the data's maximum age."""

    margin: dict[str, NonNegativeFloat] = Field(default_factory=dict)
    action: choice(NRT_ACTIONS) = "flag"  # type: ignore[valid-type]
    max_age_h: Hours = DEFAULT_NRT_MAX_AGE_H


class OperationFile(Schema):
    """The shape of an operation TOML file (module docstring); meaning is checked in :func:`parse_operation`."""

    name: str | None = None
    description: str | None = None
    t_pop_h: Hours | None = None
    t_c_h: Hours0 | None = None
    planned_start: str | _dt.datetime | None = None
    start_at: Annotated[str, AfterValidator(_hhmm)] | None = None
    tz: Annotated[str, AfterValidator(_zone)] = "UTC"
    standard: str | None = None
    max_forecast_age_h: Hours = DEFAULT_MAX_AGE_H
    p_accept: Probability | None = None
    rule: choice(GONOGO_RULES) | None = None  # type: ignore[valid-type]
    limits: dict[str, Any] | None = None
    nrt: NrtFile | None = None
    network: str | None = None
    alpha: dict[str, Any] | None = None
    forecast_dataset: Annotated[str, AfterValidator(_name)] | None = None
