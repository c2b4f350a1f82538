"""Start dates of a simulation: daily at 00:00 UTC, every step, or a list; filtered by months.

Requested times map to record steps: daily starts begin at the first 00:00 UTC
at or after the record's first step; a daily start is the first step at or
after 00:00 UTC of that day (so 3-hourly data starting at 00:00 start at
midnight); a listed date or time must lie within the record and maps to the
first step at or after it.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from wxops.weather.errors import DataError, InputError

__all__ = [
    "select_starts",
    "parse_months",
    "parse_schedule_day",
    "schedule_starts",
    "schedule_header",
    "start_time_of_day",
    "start_indices",
    "MONTHS",
]

MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")
_MONTH_NO = {m.lower(): i + 1 for i, m in enumerate(MONTHS)}


def _month(tok: str, spec: str) -> int:
    t = tok.strip().lower()
    if t.isdigit() and 1 <= int(t) <= 12:
        return int(t)
    if len(t) >= 3 and t[:3] in _MONTH_NO and _full(t[:3]).startswith(t):
        return _MONTH_NO[t[:3]]
    raise InputError(
        f"--start-months {spec!r}: {tok.strip()!r} is not a month "
        "(use Jan..Dec or 1..12, ranges like Apr-Sep, lists like May,Jun)"
    )


def _full(abbr: str) -> str:
    return pd.Timestamp(2000, _MONTH_NO[abbr], 1).strftime("%B").lower()


def parse_months(spec: str) -> list[int]:
    """Months from ``"Apr-Sep"``, ``"Nov-Feb"`` (wraps), ``"May,Jun"``, ``"5-9"`` -> month numbers."""
    out: list[int] = []
    for part in spec.split(","):
        if not part.strip():
            continue
        if "-" in part:
            a, _, b = part.partition("-")
            m0, m1 = _month(a, spec), _month(b, spec)
            k = m0
            while True:
                out.append(k)
                if k == m1:
                    break
                k = k % 12 + 1
        else:
            out.append(_month(part, spec))
    if not out:
        raise InputError(f"--start-months {spec!r}: no month given")
    return sorted(set(out))


def select_starts(
    index: pd.DatetimeIndex, spec: str = "daily", months: str | list[int] | None = None
) -> pd.DatetimeIndex:
    """Start times on the record's grid.

    Parameters
    ----------
    index : the record's regular UTC time index.
    spec : ``daily`` (00:00 UTC each day, default), ``hourly`` (every step of
        the record; the name is the usual one, the step is the record's), or a
        comma list of dates/times (``2000-05-01,2001-05-01T06``).
    months : only starts in these months (``"Apr-Sep"`` or month numbers).

    Raises
    ------
    InputError : a date that cannot be read. DataError : a listed start
        outside the record, or no start left.
    """
    if len(index) == 0:
        raise DataError("the series is empty: no start to simulate")
    idx = pd.DatetimeIndex(index)
    key = spec.strip().lower()
    if key in ("hourly", "step", "every-step"):
        out = idx
    elif key == "daily":
        # The first 00:00 UTC at or after the record's first step (issue #16): a record that
        # begins at 13:00 does not get a start at 13:00 labelled as that day's.
        days = pd.date_range(idx[0].ceil("D"), idx[-1].floor("D"), freq="D", tz=idx.tz)
        pos = idx.searchsorted(days, side="left")
        pos = pos[pos < len(idx)]
        out = idx[np.unique(pos)]
        if len(out) == 0:
            raise DataError(
                f"--starts daily: the record ({idx[0]:%Y-%m-%d %H:%M} to "
                f"{idx[-1]:%Y-%m-%d %H:%M} UTC) holds no 00:00 UTC; use --starts hourly "
                "or list the start times"
            )
    else:
        times = []
        for tok in spec.split(","):
            tok = tok.strip()
            if not tok:
                continue
            try:
                t = pd.Timestamp(tok)
            except (ValueError, TypeError) as exc:
                raise InputError(
                    f"--starts: {tok!r} is not a date (use daily, hourly or YYYY-MM-DD[THH],...)"
                ) from exc
            t = t.tz_localize("UTC") if t.tzinfo is None else t.tz_convert("UTC")
            if t < idx[0] or t > idx[-1]:
                raise DataError(
                    f"--starts: {tok} is outside the record "
                    f"({idx[0]:%Y-%m-%d %H:%M} to {idx[-1]:%Y-%m-%d %H:%M} UTC)"
                )
            times.append(t)
        if not times:
            raise InputError("--starts: no date given")
        out = idx[idx.searchsorted(pd.DatetimeIndex(times), side="left")]
    if months is not None:
        ms = parse_months(months) if isinstance(months, str) else sorted(set(months))
        out = out[np.isin(out.month, ms)]
        if len(out) == 0:
            raise DataError(
                f"no start in months {', '.join(MONTHS[m - 1] for m in ms)} "
                f"within the record ({idx[0]:%Y-%m-%d} to {idx[-1]:%Y-%m-%d})"
            )
    return out


def parse_schedule_day(day: str) -> tuple[int, int, int | None]:
    """``--schedule``'s day: ``MM-DD`` (dates for the next such day) or ``YYYY-MM-DD`` (that day).

    Returns ``(month, day, year or None)``. The year only says which calendar day the schedule's
    dates are given for (a planned start on 2027-06-01); the starts are the record years' ``MM-DD``
    either way, so a pinned year gives the same hours and dates that never depend on today.

    Raises
    ------
    InputError : neither form, not a day of the year, or ``02-29`` (it is not in every year).
    """
    import re

    m = re.fullmatch(r"(?:(\d{4})-)?(\d{2})-(\d{2})", day.strip()) if isinstance(day, str) else None
    if m is None or (m.group(2), m.group(3)) == ("02", "29"):
        raise InputError(
            f"--schedule {day!r}: give a day of the year as MM-DD (e.g. 05-01; not 02-29), or a "
            "planned start day as YYYY-MM-DD (e.g. 2027-05-01)"
        )
    year = int(m.group(1)) if m.group(1) else None
    month, dd = int(m.group(2)), int(m.group(3))
    try:
        pd.Timestamp(year or 2001, month, dd)
    except ValueError:
        raise InputError(f"--schedule {day!r}: not a day of the year") from None
    return month, dd, year


def schedule_starts(index: pd.DatetimeIndex, day: str) -> pd.DatetimeIndex:
    """``--schedule MM-DD`` (or ``YYYY-MM-DD``): one start per record year on that day, at the
    first step at or after 00:00 UTC, as daily starts are (docs/methods.md 8).

    A buoy that reports at :50 starts at 00:50; a 3-hourly record at 00:00. Years whose
    ``MM-DD`` holds no step of the record (the record begins or ends that day, or its step
    is longer than a day) are left out.

    Raises
    ------
    InputError : not ``MM-DD`` or ``YYYY-MM-DD`` (:func:`parse_schedule_day`).
    DataError : no year of the record holds that day.
    """
    month, dd, _ = parse_schedule_day(day)
    idx = pd.DatetimeIndex(index)
    if len(idx) == 0:
        raise DataError("the series is empty: no start to schedule")
    want = pd.DatetimeIndex(
        [pd.Timestamp(y, month, dd, tz="UTC") for y in range(idx[0].year, idx[-1].year + 1)]
    )
    # the same rule as daily starts (select_starts): the first step at or after 00:00, on the day
    pos = idx.searchsorted(want, side="left")
    ok = pos < len(idx)
    ok[ok] = idx[pos[ok]] < want[ok] + pd.Timedelta(days=1)
    out = idx[pos[ok]]
    if len(out) == 0:
        raise DataError(
            f"--schedule {day}: no year of the record ({idx[0]:%Y-%m-%d} to "
            f"{idx[-1]:%Y-%m-%d}) has a step on {month:02d}-{dd:02d}"
        )
    return out


def start_time_of_day(starts: pd.DatetimeIndex) -> pd.Timedelta:
    """The starts' common time after 00:00 UTC (00:50 for a buoy reporting at :50).

    Schedule dates are the planned day plus this offset plus the hours from the start, so they
    fall on the record's step (docs/methods.md 8 Schedule dates).
    """
    st = pd.DatetimeIndex(starts)
    if len(st) == 0:
        return pd.Timedelta(0)
    return pd.Timedelta(st[0] - st[0].normalize())


def schedule_header(day: str, n_years: int, censored: str, at: pd.Timedelta | None = None) -> str:
    """The schedule's first line: the record years' day, the time of its starts (``at`` after
    00:00 UTC, :func:`start_time_of_day`) and the day its dates are given for ("for 2027-06-01",
    or "for the next 06-01")."""
    month, dd, year = parse_schedule_day(day)
    when = f"{year:04d}-{month:02d}-{dd:02d}" if year else f"the next {month:02d}-{dd:02d}"
    minutes = 0 if at is None else int(at.total_seconds() // 60)
    clock = f"{minutes // 60:02d}:{minutes % 60:02d}"
    first = "" if minutes == 0 else ", the record's first step after 00:00"
    return (
        f"schedule for a start on {month:02d}-{dd:02d} {clock} UTC{first} ({n_years} record "
        f"years, {censored}); dates for {when}:"
    )


def start_indices(index: pd.DatetimeIndex, starts: pd.DatetimeIndex, step_h: float) -> np.ndarray:
    """Step index of every start in a regular record of step ``dt`` [h].

    Raises
    ------
    DataError : a start is not a step of the record (off the grid, or outside it).
    """
    t0 = index[0]
    rel = np.asarray((pd.DatetimeIndex(starts) - t0) / pd.Timedelta(hours=step_h), dtype=float)
    k = np.rint(rel).astype(np.int64)
    bad = (np.abs(rel - k) > 1e-9) | (k < 0) | (k >= len(index))
    if bad.any():
        first = pd.DatetimeIndex(starts)[np.flatnonzero(bad)[0]]
        raise DataError(
            f"start {first} is not a step of the record "
            f"({index[0]} to {index[-1]}, step {step_h:g} h)"
        )
    return k
