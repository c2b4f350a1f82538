"""What an extreme-value group is: periods, direction sectors, block maxima (docs/methods.md 10).

A group (:class:`_Group`) is a season, a month, a direction sector or the year: its steps, its
share of the year (the POT threshold quantile, :func:`auto_quantile`) and whether its rates are
per year of record (sectors) or per period-year; :func:`_groups` builds an analysis' groups
(those the year is made of, those shown). :func:`block_maxima` gives the GEV's blocks
(calendar years or season-years with at least 90 % of their steps). Used by
:mod:`wxops.weather.extremes.analysis`.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from wxops.weather.errors import DataError
from wxops.weather.seasons import DEFAULT_SEASONS, Period, periods_for

__all__ = ["auto_quantile", "block_maxima", "sector_names"]

MIN_BLOCK_COVERAGE = (
    0.90  # a block (year, season-year) needs 90 % of its steps (docs/methods.md 10)
)


_DAYS_IN_MONTH = np.array([31, 28.2425, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31])


@dataclass(frozen=True)
class _Group:
    name: str
    period: Period  # months (for blocks and the period-year)
    mask: np.ndarray  # steps of the group (months and direction sector)
    frac: float  # share of the year's time (threshold quantile, POT)
    per_record_year: bool  # rates per year of the whole record (sectors), else per period-year
    # POT: the threshold is the whole record's quantile (populations: storms of every type
    # above one level, so that their rates add up to the year's), else the group's own
    record_threshold: bool = False


_MONTH_YEAR: dict[int, tuple[weakref.ref, np.ndarray, np.ndarray]] = {}


def month_year(idx: pd.DatetimeIndex) -> tuple[np.ndarray, np.ndarray]:
    """The UTC calendar month (1-12) and year of each step, from the integer time axis.

    The same as ``idx.month``, ``idx.year`` of a UTC (or naive) index, by integer arithmetic on
    the days since 1970 (the proleptic Gregorian calendar, H. Hinnant's ``civil_from_days``)
    instead of pandas' field accessors; remembered for the index object (an analysis asks for
    them once per group), read only.
    """
    hit = _MONTH_YEAR.get(id(idx))
    if hit is not None and hit[0]() is idx:
        return hit[1], hit[2]
    ns = idx.as_unit("ns").asi8 if idx.tz is None else idx.tz_convert("UTC").as_unit("ns").asi8
    z = ns // 86_400_000_000_000 + 719_468
    era = z // 146_097
    doe = z - era * 146_097
    yoe = (doe - doe // 1460 + doe // 36_524 - doe // 146_096) // 365
    doy = doe - (365 * yoe + yoe // 4 - yoe // 100)
    mp = (5 * doy + 2) // 153
    month = np.where(mp < 10, mp + 3, mp - 9)
    year = yoe + era * 400 + (month <= 2)
    month.flags.writeable = False
    year.flags.writeable = False
    if len(_MONTH_YEAR) > 8:  # a few analyses' indexes at most
        _MONTH_YEAR.clear()
    _MONTH_YEAR[id(idx)] = (weakref.ref(idx), month, year)
    return month, year


def sector_names(n: int) -> list[str]:
    """Sector names: compass points for 4, 8 and 16 sectors, else the centre in degrees."""
    names = {
        4: "N E S W",
        8: "N NE E SE S SW W NW",
        16: "N NNE NE ENE E ESE SE SSE S SSW SW WSW W WNW NW NNW",
    }
    if n in names:
        return names[n].split()
    return [f"{k * 360 / n:05.1f}" for k in range(n)]


def _groups(
    df: pd.DataFrame,
    variable: str,
    by: str,
    seasons: Sequence[Period | str] | None,
    sectors: int | None,
    direction: str | None,
    idx: pd.DatetimeIndex,
    valid: np.ndarray,
    populations: pd.DataFrame | None = None,
) -> tuple[list[_Group], list[_Group], str]:
    """The groups the year is made of, the groups shown, and the text of what the year is from.

    Parameters
    ----------
    df : the series (regular UTC index); its direction column for ``sectors``.
    variable : the analysed column (its default direction column: ``wave_dir`` for ``hs``,
        ``wind_dir`` for ``wind_speed``).
    by, seasons, sectors, direction : as :func:`wxops.weather.extremes.analysis.fit_extremes`.
    populations : an event list (:func:`wxops.weather.extremes.populations.read_event_list`):
        the groups are its populations and ``other``.
    idx : the series' time steps (``df.index``, checked regular).
    valid : steps where ``variable`` is present (bool, one per step).

    Returns
    -------
    parts : the groups whose ``Lambda`` sum to the year's: the sectors (``sectors``), the
        months (``by="month"``), the seasons when they cover each month once, else the
        default seasons DJF, MAM, JJA, SON.
    shown : the groups with their own rows (the sectors, months or seasons asked for).
    year_from : e.g. ``DJF, MAM, JJA, SON`` or ``8 direction sectors (wave_dir)``.
    """
    month, year = month_year(idx)
    if populations is not None:  # the user's populations (an event list), like sectors
        from wxops.weather.extremes.populations import population_masks

        pops: list[_Group] = []
        for name, mk in population_masks(idx, populations).items():
            frac = float((mk & valid).sum() / max(valid.sum(), 1))
            pops.append(_Group(name, Period("all"), mk, max(frac, 1e-9), True, True))
        names = ", ".join(g.name for g in pops)
        return pops, pops, f"populations {names} (event list)"
    if sectors is not None:
        dcol = direction or {"hs": "wave_dir", "wind_speed": "wind_dir"}.get(variable)
        if dcol is None or dcol not in df.columns:
            raise DataError(
                f"--sectors needs a direction column ({dcol or 'direction'!s}) "
                f"in the series; available: {', '.join(map(str, df.columns))}"
            )
        d = df[dcol].to_numpy(dtype=float)
        width = 360.0 / sectors
        sec = np.floor(((d + width / 2) % 360.0) / width)
        parts: list[_Group] = []
        for k, name in enumerate(sector_names(sectors)):
            mk = sec == k
            # the sector's share of the valid steps (its POT threshold quantile); never 0
            frac = float((mk & valid).sum() / max(valid.sum(), 1))
            parts.append(_Group(name, Period("all"), mk, max(frac, 1e-9), True))
        return parts, parts, f"{sectors} direction sectors ({dcol})"
    # no index: the extremes refuse by="year", the one breakdown whose periods need it
    plist = periods_for(by, None, seasons if by == "season" else None)
    shown = [_Group(p.name, p, p.mask(month, year), _year_fraction(p), False) for p in plist]
    if by == "month" or (by == "season" and _is_partition(plist)):
        parts = shown
    else:
        parts = [
            _Group(p.name, p, p.mask(month, year), _year_fraction(p), False)
            for p in DEFAULT_SEASONS
        ]
    return parts, shown, ", ".join(p.name for p in parts)


def _is_partition(periods: Sequence[Period]) -> bool:
    months = sorted(m for p in periods for m in p.months)
    return months == list(range(1, 13))


def _year_fraction(p: Period) -> float:
    if len(p.months) == 12:
        return 1.0
    return float(_DAYS_IN_MONTH[np.asarray(p.months) - 1].sum() / 365.2425)


def auto_quantile(p: Period | float, annual: float = 0.99) -> float:
    """Threshold quantile of a group holding fraction ``f`` of the time: ``1 - (1 - q)/f``."""
    f = p if isinstance(p, float) else _year_fraction(p)
    return max(0.5, 1.0 - (1.0 - annual) / f)


def block_maxima(
    x: np.ndarray,
    cover: np.ndarray,
    idx: pd.DatetimeIndex,
    dt_h: float,
    period: Period,
    value_mask: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Maxima of the blocks (calendar years, or a season's months per season-year).

    A block counts when the steps covered by data (``cover``) make up at least
    90 % of its calendar hours (docs/methods.md 10). ``value_mask`` restricts the values
    (a direction sector) but not the coverage. Returns ``(maxima, block years,
    number of blocks left out)``.
    """
    ms = np.asarray(period.months)
    consecutive = (
        bool(((ms - ms[0]) % 12 == np.arange(ms.size)).all() and ms[0] == period.start_month)
        or len(ms) == 12
    )
    if value_mask is None and consecutive and idx.is_monotonic_increasing and len(idx):
        return _block_maxima_spans(x, cover, idx, dt_h, period)
    month, year = month_year(idx)
    inp = period.mask(month, year)
    py = period.period_year(month, year)
    pin = py[inp]
    if pin.size == 0:
        return np.array([]), np.array([], dtype=int), 0
    # the blocks present: a count per year (no sort of every step, as np.unique would)
    k0 = int(pin.min())
    nb = int(pin.max()) - k0 + 1
    present = np.bincount(pin - k0, minlength=nb) > 0
    pos = py - k0
    covered = np.bincount(pos[inp & cover], minlength=nb) * dt_h
    vm = inp & ~np.isnan(x) if value_mask is None else inp & ~np.isnan(x) & value_mask
    mx = np.full(nb, -np.inf)
    pv, xv = pos[vm], x[vm]
    if pv.size and (np.diff(pv) >= 0).all():  # blocks in time order: one reduceat
        starts = np.flatnonzero(np.concatenate(([True], pv[1:] != pv[:-1])))
        mx[pv[starts]] = np.maximum.reduceat(xv, starts)
    else:
        np.maximum.at(mx, pv, xv)
    hours = _block_hours(period, np.arange(nb) + k0)
    use = (covered >= MIN_BLOCK_COVERAGE * hours) & np.isfinite(mx)
    return mx[use], (np.arange(nb) + k0)[use], int((present & ~use).sum())


def _block_first_month(period: Period, keys: np.ndarray) -> np.ndarray:
    """The months since 1970 of each block's months (blocks ``keys``: period-years), (B, M):
    a wrapping season's months from its start month on are those of the year before."""
    ms = np.asarray(period.months)
    wraps = len(ms) < 12 and ms[-1] < ms[0]
    yy = keys[:, None] - ((ms >= period.start_month) & wraps)[None, :]
    return (yy - 1970) * 12 + ms[None, :] - 1


def _block_hours(period: Period, keys: np.ndarray) -> np.ndarray:
    """Each block's calendar hours: the days of its months, all blocks at once."""
    first = _block_first_month(period, keys).astype("datetime64[M]")
    days = (first + 1).astype("datetime64[D]") - first.astype("datetime64[D]")
    return days.astype(np.int64).sum(axis=1) * 24.0


def _block_maxima_spans(
    x: np.ndarray, cover: np.ndarray, idx: pd.DatetimeIndex, dt_h: float, period: Period
) -> tuple[np.ndarray, np.ndarray, int]:
    """:func:`block_maxima` of consecutive months on a time-ordered axis: each block is one
    span of steps (from its first month's start to its last month's end), found by binary
    search; its coverage from a running count, its maximum over the span (the same blocks,
    maxima and counts as the step-by-step grouping, at a fraction of its cost)."""
    # the steps' times in the index's own unit (UTC for an aware index, as month_year reads
    # them): the block bounds converted to it, not every step to ns
    unit = f"datetime64[{idx.unit}]"
    tt = idx.asi8
    t0, t1 = np.array([tt[0], tt[-1]]).astype(unit).astype("datetime64[Y]").astype(np.int64)
    keys = np.arange(int(t0) + 1970 - 1, int(t1) + 1970 + 2)
    fm = _block_first_month(period, keys)
    start = fm[:, 0].astype("datetime64[M]").astype(unit).astype(np.int64)
    end = (fm[:, -1] + 1).astype("datetime64[M]").astype(unit).astype(np.int64)
    i0 = np.searchsorted(tt, start, side="left")
    i1 = np.searchsorted(tt, end, side="left")
    present = i1 > i0
    if not present.any():
        return np.array([]), np.array([], dtype=int), 0
    cs = np.concatenate(([0], np.cumsum(cover, dtype=np.int64)))
    covered = (cs[i1] - cs[i0]) * dt_h
    mx = np.full(keys.size, -np.inf)
    for b in np.flatnonzero(present):  # blocks (years), not time steps
        m = np.fmax.reduce(x[i0[b] : i1[b]])  # NaN only when every step is missing
        if m == m:
            mx[b] = m
    use = present & (covered >= MIN_BLOCK_COVERAGE * _block_hours(period, keys)) & np.isfinite(mx)
    return mx[use], keys[use], int((present & ~use).sum())
