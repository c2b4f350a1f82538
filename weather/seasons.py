"""Calendar periods for statistics: the whole record, months, seasons, years (docs/methods.md 3, 8.5.4).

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

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from wxops.weather.choices import BY_CHOICES  # defined once, light for the CLI
from wxops.weather.errors import InputError

__all__ = [
    "MONTHS",
    "DEFAULT_SEASONS",
    "Period",
    "Calendar",
    "parse_season",
    "periods_for",
    "BY_CHOICES",
    "spread",
]

MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")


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
        # a lookup table by month number: one gather, ~5x faster than np.isin on a long record
        inside = np.zeros(13, dtype=bool)
        inside[list(self.months)] = True
        return inside[month]

    def steps(self, cal: Calendar):
        """The calendar's step indices (or a slice) inside the period."""
        return cal.steps_of(self.months, self.year)

    def cell_mask(self, cal: Calendar) -> np.ndarray:
        """Boolean mask of the calendar's cells inside the period."""
        return self.mask(cal.cell_month, cal.cell_year)

    def period_year(self, month: np.ndarray, year: np.ndarray) -> np.ndarray:
        """Year each step counts to (wrapping seasons count to the year they end in)."""
        wraps = len(self.months) < 12 and self.months[-1] < self.months[0]
        if wraps:
            return year + (month >= self.start_month)
        return year


@dataclass(frozen=True)
class Calendar:
    """Calendar of a time axis, for fast per-period aggregation.

    Every step gets a *cell*: its (calendar year, month), numbered
    ``(year - year0) * 12 + month - 1``, increasing with time. Per-period sums
    are ``np.bincount`` over cells, then a sum over the cells of the period.
    """

    month: np.ndarray  # per step, 1..12
    year: np.ndarray  # per step
    cell: np.ndarray  # per step
    cell_month: np.ndarray  # per cell
    cell_year: np.ndarray  # per cell

    @classmethod
    def from_index(cls, index: pd.DatetimeIndex) -> Calendar:
        # months since 1970 straight from the UTC datetime64 values (no per-field pandas calls)
        m = (
            pd.DatetimeIndex(index)
            .tz_convert("UTC")
            .tz_localize(None)
            .values.astype("datetime64[M]")
            .astype(np.int64)
            if index.tz is not None
            else (pd.DatetimeIndex(index).values.astype("datetime64[M]").astype(np.int64))
        )
        m0 = int(m[0]) if m.size else 0
        cell = (m - m0).astype(np.int64)
        n_cells = int(cell[-1]) + 1 if m.size else 0
        cm = np.arange(n_cells) + m0
        return cls(
            month=(m % 12 + 1).astype(np.int64),
            year=(m // 12 + 1970).astype(np.int64),
            cell=cell,
            cell_month=cm % 12 + 1,
            cell_year=cm // 12 + 1970,
        )

    @property
    def cell32(self) -> np.ndarray:
        """``cell`` as int32 (cached), for fast per-step arithmetic."""
        cache = self.__dict__.setdefault("_cache", {})
        if "cell32" not in cache:
            cache["cell32"] = self.cell.astype(np.int32)
        return cache["cell32"]

    @property
    def month32(self) -> np.ndarray:
        """``month`` as int32 (cached)."""
        cache = self.__dict__.setdefault("_cache", {})
        if "month32" not in cache:
            cache["month32"] = self.month.astype(np.int32)
        return cache["month32"]

    @property
    def n_cells(self) -> int:
        return self.cell_month.size

    def steps_of(self, months: tuple[int, ...] | None = None, year: int | None = None):
        """Indices (or a slice) of the steps in the given months, or in one calendar year."""
        if year is not None:
            a, b = np.searchsorted(self.year, [year, year + 1])  # years increase with time
            return slice(int(a), int(b))
        if months is None or len(months) == 12:
            return slice(None)
        order, bounds = self._month_order()
        return np.concatenate([order[bounds[m - 1] : bounds[m]] for m in months])

    def _month_order(self):
        cache = self.__dict__.setdefault("_cache", {})
        if "order" not in cache:
            order = np.argsort(self.month, kind="stable")
            cache["order"] = order
            cache["bounds"] = np.searchsorted(self.month[order], np.arange(1, 14))
        return cache["order"], cache["bounds"]

    def sum_by_cell(self, mask: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
        """``sum(weights)`` (or the count) of the steps in ``mask``, per cell."""
        starts = self._cell_starts()
        if starts is None:  # a cell without steps (step > 28 days): general path
            w = None if weights is None else weights[mask]
            return np.bincount(self.cell[mask], weights=w, minlength=self.n_cells)
        if not mask.size:
            return np.zeros(self.n_cells)
        # cells are contiguous runs of steps: one reduceat instead of select + bincount
        if weights is None:
            return np.add.reduceat(mask.view(np.uint8), starts, dtype=np.int32)  # int32: 3x faster
        return np.add.reduceat(np.where(mask, weights, 0.0), starts)

    def _cell_starts(self):
        cache = self.__dict__.setdefault("_cache", {})
        if "starts" not in cache:
            starts = np.searchsorted(self.cell, np.arange(self.n_cells))
            ok = starts.size == 0 or np.all(np.diff(np.append(starts, self.cell.size)) > 0)
            cache["starts"] = starts if ok else None
        return cache["starts"]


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
    _season("DJF", 12, 2),
    _season("MAM", 3, 5),
    _season("JJA", 6, 8),
    _season("SON", 9, 11),
)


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


def periods_for(
    by: str,
    index: pd.DatetimeIndex | None,
    seasons: Sequence[Period | str] | None = None,
    *,
    years: Iterable[int] | None = None,
) -> list[Period]:
    """The periods of a breakdown ``by`` (all | month | season | year) over ``index``.

    ``seasons`` (Period objects or ``NAME=Mon-Mon`` strings) replace the
    default DJF/MAM/JJA/SON when ``by="season"``; given with another ``by``
    they are an error (so a typo cannot silently ignore them). For ``by="year"``
    the years come from ``years`` if given, else from ``index``.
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
    if years is None:
        years = np.unique(index.year) if index is not None and len(index) else []
    return [Period(str(int(y)), year=int(y)) for y in sorted({int(y) for y in years})]


def spread(values: pd.Series | np.ndarray, qs: Iterable[float] = (10, 50, 90)) -> list[float]:
    """P10/P50/P90 (numpy linear percentiles) of per-year values, ignoring NaN; NaN if none."""
    v = np.asarray(values, dtype=float)
    v = np.sort(v[~np.isnan(v)])
    if v.size == 0:
        return [float("nan") for _ in qs]
    # numpy's default "linear" method, written out: np.percentile's overhead dominates
    # for the few dozen per-year values this is called on, hundreds of times per table
    out = []
    for q in qs:
        h = (v.size - 1) * q / 100.0
        lo = int(np.floor(h))
        hi = min(lo + 1, v.size - 1)
        out.append(float(v[lo] + (h - lo) * (v[hi] - v[lo])))
    return out
