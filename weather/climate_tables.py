"""Planner tables: hours below thresholds, and when in the year windows start (docs/methods.md 2.5, 3).

- :func:`hours_below`: hours (and share of the hours with data) with the
  variable strictly below each threshold, per calendar year or per year and
  month; :func:`hours_below_summary` gives min / mean / max and P10 / P50 / P90
  across the years (metocean-stats' ``table_nb_hours_below_threshold`` gives
  min / mean / max of the per-year hours). Only steps with data count; a
  missing step is neither below nor above (the share says how much is known).
- :func:`window_start_probability`: for each day (or 7-day week) of the
  year, the fraction of the years in which a weather window of the given
  duration begins on that day (docs/methods.md 2.5's "begins": the criterion holds
  at ``t .. t+n-1``, all in one segment after filling gaps up to
  ``max_gap_h``). A year counts for a day when a window starting that day
  could be judged (at least one eligible step). On a gap-free record this is
  the "day" curve of metocean-stats' ``plot_weather_window_probability``.

Vectorised with ``np.bincount`` over (year, month) or (year, day) cells.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
import pandas as pd

from wxops.weather.choices import CALENDAR_BY, EXCEEDANCE_BY, check_choice
from wxops.weather.criteria import Criterion
from wxops.weather.errors import DataError, InputError
from wxops.weather.events import _check_frame, prepare
from wxops.weather.seasons import MONTHS
from wxops.weather.windows import window_arrays

__all__ = ["hours_below", "hours_below_summary", "window_start_probability"]


def _thresholds(thresholds: Iterable[float]) -> list[float]:
    out = []
    for t in thresholds:
        try:
            v = float(t)
        except (TypeError, ValueError):
            raise InputError(f"threshold {t!r} is not a number") from None
        if not math.isfinite(v):
            raise InputError(f"threshold {t!r} must be finite")
        out.append(v)
    if not out:
        raise InputError("give at least one threshold, e.g. 1,1.5,2")
    return out


def hours_below(
    df: pd.DataFrame,
    variable: str = "hs",
    thresholds: Iterable[float] = (1, 2, 3),
    *,
    by: str = "month",
) -> pd.DataFrame:
    """Hours with ``variable < threshold`` per year (``by="year"``) or year and month.

    Returns
    -------
    DataFrame with ``threshold, year`` (and ``month``, 1-12), ``hours_below_h``,
    ``hours_data_h`` (hours with data), ``share_below`` = below / data (NaN without data).
    """
    check_choice("--by", by, EXCEEDANCE_BY)
    if variable not in df.columns:
        raise DataError(
            f"variable {variable!r} is not in the series; available variables: "
            f"{', '.join(map(str, df.columns))}"
        )
    thr = _thresholds(thresholds)
    idx, dt_h = _check_frame(df)
    x = df[variable].to_numpy(float)
    ok = ~np.isnan(x)
    year = idx.year.to_numpy()
    y0 = int(year[0])
    if by == "year":
        cell = year - y0
        ncell = int(cell[-1]) + 1
        keys = pd.DataFrame({"year": np.arange(ncell) + y0})
    else:
        cell = (year - y0) * 12 + idx.month.to_numpy() - 1
        ncell = int(cell[-1]) + 1
        c = np.arange(ncell)
        keys = pd.DataFrame({"year": c // 12 + y0, "month": c % 12 + 1})
    data_h = np.bincount(cell[ok], minlength=ncell) * dt_h
    parts = []
    for t in thr:  # thresholds, a handful
        below = np.bincount(cell[ok & (x < t)], minlength=ncell) * dt_h
        with np.errstate(invalid="ignore", divide="ignore"):
            share = np.where(data_h > 0, below / data_h, np.nan)
        parts.append(
            keys.assign(threshold=t, hours_below_h=below, hours_data_h=data_h, share_below=share)
        )
    out = pd.concat(parts, ignore_index=True)
    out = out[out["hours_data_h"] > 0].reset_index(drop=True)
    first = ["threshold", "year"] + (["month"] if by == "month" else [])
    out = out[first + ["hours_below_h", "hours_data_h", "share_below"]]
    out.attrs["variable"] = variable
    return out


def hours_below_summary(table: pd.DataFrame, *, min_share_of_data: float = 0.9) -> pd.DataFrame:
    """Spread across years of :func:`hours_below`: per threshold (and month).

    Only years (or year-months) whose hours with data reach ``min_share_of_data``
    of the calendar hours count, so a half-covered year does not look calm.
    Columns: ``n_years``, ``hours_min_h``, ``hours_mean_h``, ``hours_max_h``,
    ``hours_p10_h``, ``hours_p50_h``, ``hours_p90_h``, ``share_mean``.
    """
    t = table.copy()
    if "month" in t.columns:
        cal_h = [
            pd.Timestamp(int(y), int(m), 1).days_in_month * 24.0
            for y, m in zip(t["year"], t["month"])
        ]
        keys = ["threshold", "month"]
    else:
        cal_h = [
            (366.0 if pd.Timestamp(int(y), 1, 1).is_leap_year else 365.0) * 24 for y in t["year"]
        ]
        keys = ["threshold"]
    t = t[t["hours_data_h"] >= min_share_of_data * np.asarray(cal_h)]
    if t.empty:
        raise DataError(f"no year has data for {min_share_of_data:.0%} of its hours")
    g = t.groupby(keys)["hours_below_h"]
    out = pd.DataFrame(
        {
            "n_years": g.size(),
            "hours_min_h": g.min(),
            "hours_mean_h": g.mean(),
            "hours_max_h": g.max(),
            "hours_p10_h": g.quantile(0.1),
            "hours_p50_h": g.quantile(0.5),
            "hours_p90_h": g.quantile(0.9),
            "share_mean": t.groupby(keys)["share_below"].mean(),
        }
    ).reset_index()
    if "month" in out.columns:
        out.insert(2, "month_name", [MONTHS[m - 1] for m in out["month"]])
    return out


def window_start_probability(
    df: pd.DataFrame,
    criterion: str | Criterion,
    duration_h: float,
    *,
    by: str = "day",
    max_gap_h: float = 6.0,
) -> pd.DataFrame:
    """Probability that a window of ``duration_h`` begins on each day / week of the year.

    Parameters
    ----------
    criterion : e.g. ``"hs < 2"`` or ``"hs < 2 and wind_speed < 12"``.
    duration_h : window length [h]; ``n = ceil(d/dt)`` steps (docs/methods.md 2.5).
    by : ``day`` (day of year 1-366) or ``week`` (7-day blocks of the year, 1-53).
    max_gap_h : gaps filled up to this [h] (docs/methods.md 1.3).

    Returns
    -------
    DataFrame: ``day`` or ``week``, ``label`` (``Jan-01`` / ``Jan-01..Jan-07``),
    ``n_years`` (years in which the day could be judged), ``n_years_with_start``,
    ``p_start`` (their ratio).
    """
    check_choice("--by", by, CALENDAR_BY)
    try:
        d = float(duration_h)
    except (TypeError, ValueError):
        raise InputError(f"duration {duration_h!r} is not a number of hours") from None
    if not math.isfinite(d) or d <= 0:
        raise InputError(f"duration {duration_h!r} h must be positive")
    prep = prepare(df, criterion, max_gap_h=max_gap_h)
    n = max(1, math.ceil(d / prep.dt_h - 1e-9))
    arrs = window_arrays(prep, n)
    idx = prep.index
    doy = idx.day_of_year.to_numpy()
    key = doy if by == "day" else (doy - 1) // 7 + 1
    nk = 367 if by == "day" else 54
    year = idx.year.to_numpy()
    cell = (year - int(year[0])) * nk + key
    ncell = int(cell.max()) + 1
    judged = np.bincount(cell[arrs["eligible"]], minlength=ncell) > 0
    started = np.bincount(cell[arrs["begins"] & arrs["eligible"]], minlength=ncell) > 0
    ck = np.arange(ncell) % nk
    n_years = np.bincount(ck[judged], minlength=nk)
    n_start = np.bincount(ck[judged & started], minlength=nk)
    k = np.arange(1, nk)
    with np.errstate(invalid="ignore", divide="ignore"):
        p = np.where(n_years[1:] > 0, n_start[1:] / np.maximum(n_years[1:], 1), np.nan)
    base = pd.Timestamp(2000, 1, 1)  # a leap year: day 366 = Dec-31
    if by == "day":
        label = [(base + pd.Timedelta(days=int(i) - 1)).strftime("%b-%d") for i in k]
    else:
        label = [
            f"{(base + pd.Timedelta(days=7 * (int(i) - 1))).strftime('%b-%d')}.."
            f"{(base + pd.Timedelta(days=min(7 * int(i), 366) - 1)).strftime('%b-%d')}"
            for i in k
        ]
    out = pd.DataFrame(
        {
            by: k,
            "label": label,
            "n_years": n_years[1:],
            "n_years_with_start": n_start[1:],
            "p_start": p,
        }
    )
    out = out[out["n_years"] > 0].reset_index(drop=True)
    out.attrs.update(criterion=str(prep.criterion), duration_h=d, n_steps=n)
    return out
