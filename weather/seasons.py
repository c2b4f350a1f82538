"""Calendar periods for statistics: the whole record, months, seasons, years (METHODS 3, 8.5.4).

A step (or an event, by its first step) belongs to the calendar month,
season or year of its own UTC time. Seasons default to DJF, MAM, JJA, SON;
users may define others as ``NAME=Mon-Mon`` (inclusive, may wrap the year end,
e.g. ``winter=Oct-Mar``; seasons may overlap: each is evaluated on its own).

For the spread between years (P10/P50/P90) each step also gets a *period
year*: its calendar year, except that for a season wrapping the year end
(``DJF``, ``Oct-Mar``) the months from the start month on count to the next
year, so December 2000 and January-February 2001 form the winter of 2001.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np
import pandas as pd

from weather.errors import InputError

__all__ = ["MONTHS", "DEFAULT_SEASONS", "Period", "parse_season", "periods_for", "BY_CHOICES",
           "spread"]

MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")
BY_CHOICES = ("all", "month", "season", "year")


@dataclass(frozen=True)
class Period:
    """A named calendar period: the months it covers (1-12), or one calendar year."""

    name: str
    months: tuple[int, ...] = tuple(range(1, 13))
    year: int | None = None
    start_month: int = 1  # first month, for the period-year of wrapping seasons

    def mask(self, month: np.ndarray, year: np.ndarray) -> np.ndarray:
        """Boolean mask of the steps (given their month and year) inside the period."""
        if self.year is not None:
            return year == self.year
        if len(self.months) == 12:
            return np.ones(month.shape, dtype=bool)
        return np.isin(month, self.months)

    def period_year(self, month: np.ndarray, year: np.ndarray) -> np.ndarray:
        """Year each step counts to (wrapping seasons count to the year they end in)."""
        wraps = len(self.months) < 12 and self.months[-1] < self.months[0]
        if wraps:
            return year + (month >= self.start_month)
        return year


def _month_number(s: str, spec: str) -> int:
    key = s.strip()[:3].title()
    if key in MONTHS:
        return MONTHS.index(key) + 1
    try:
        m = int(s)
    except ValueError:
        m = 0
    if 1 <= m <= 12:
        return m
    raise InputError(f"season {spec!r}: {s!r} is not a month (use Jan..Dec or 1..12)")


def _season(name: str, first: int, last: int) -> Period:
    months = [(first - 1 + k) % 12 + 1 for k in range((last - first) % 12 + 1)]
    return Period(name, tuple(months), start_month=first)


DEFAULT_SEASONS: tuple[Period, ...] = (
    _season("DJF", 12, 2), _season("MAM", 3, 5), _season("JJA", 6, 8), _season("SON", 9, 11))


def parse_season(spec: str) -> Period:
    """``"summer=Apr-Sep"`` -> Period('summer', months 4..9). Wrapping (``Oct-Mar``) is allowed."""
    if not isinstance(spec, str) or "=" not in spec:
        raise InputError(f"season {spec!r}: write NAME=Mon-Mon, e.g. summer=Apr-Sep")
    name, rng = (x.strip() for x in spec.split("=", 1))
    if not name or not name.replace("_", "").replace("-", "").isalnum():
        raise InputError(f"season {spec!r}: the name must be letters/digits, e.g. summer=Apr-Sep")
    parts = rng.split("-")
    if len(parts) == 1:
        parts = parts * 2
    if len(parts) != 2:
        raise InputError(f"season {spec!r}: write NAME=Mon-Mon, e.g. summer=Apr-Sep")
    return _season(name, _month_number(parts[0], spec), _month_number(parts[1], spec))


def periods_for(by: str, index: pd.DatetimeIndex,
                seasons: Sequence[Period | str] | None = None) -> list[Period]:
    """The periods of a breakdown ``by`` (all | month | season | year) over ``index``.

    ``seasons`` (Period objects or ``NAME=Mon-Mon`` strings) replace the
    default DJF/MAM/JJA/SON when ``by="season"``; given with another ``by``
    they are an error (so a typo cannot silently ignore them).
    """
    if by not in BY_CHOICES:
        raise InputError(f"--by {by!r}: choose one of {', '.join(BY_CHOICES)}")
    if seasons and by != "season":
        raise InputError("--season is only used with --by season")
    if by == "all":
        return [Period("all")]
    if by == "month":
        return [Period(m, (i + 1,), start_month=i + 1) for i, m in enumerate(MONTHS)]
    if by == "season":
        if not seasons:
            return list(DEFAULT_SEASONS)
        out = [s if isinstance(s, Period) else parse_season(s) for s in seasons]
        names = [p.name for p in out]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise InputError(f"season name(s) given twice: {', '.join(dup)}")
        return out
    years = np.unique(index.year) if len(index) else np.array([], dtype=int)
    return [Period(str(int(y)), year=int(y)) for y in years]


def spread(values: pd.Series | np.ndarray, qs: Iterable[float] = (10, 50, 90)) -> list[float]:
    """P10/P50/P90 (numpy linear percentiles) of per-year values, ignoring NaN; NaN if none."""
    v = np.asarray(values, dtype=float)
    v = v[~np.isnan(v)]
    if v.size == 0:
        return [float("nan") for _ in qs]
    return [float(x) for x in np.percentile(v, list(qs))]
