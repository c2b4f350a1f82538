"""Time axis helpers: infer a series' native step, put it on a regular grid, split into segments."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from wxops.weather.errors import InputError

__all__ = ["infer_step", "regularize", "step_hours", "as_utc", "utc_naive", "iso_utc"]


def as_utc(t: Any) -> pd.Timestamp:
    """A time (string, datetime, Timestamp) as a tz-aware UTC Timestamp; naive input is taken as UTC.

    Raises :class:`~wxops.weather.errors.InputError` for text that is not a time (``--start garbage``).
    """
    try:
        ts = pd.Timestamp(t)
    except (ValueError, TypeError, OverflowError):
        shown = str(t) if len(str(t)) <= 40 else str(t)[:37] + "..."
        raise InputError(
            f"{shown!r} is not a time (ISO 8601, e.g. 2020-01-31 or 2020-01-31T12:00Z)"
        ) from None

    return ts.tz_localize("UTC") if ts.tzinfo is None else ts.tz_convert("UTC")


def utc_naive(t: Any) -> pd.Timestamp | None:
    """A time as a naive UTC Timestamp, as the store keeps it; ``None`` for None/NaT/NaN."""
    if t is None or (not isinstance(t, str) and pd.isna(t)):
        return None
    return as_utc(t).tz_localize(None)


def iso_utc(t: Any) -> str | None:
    """ISO 8601 UTC text ``YYYY-MM-DDTHH:MM:SSZ``; ``None`` for None/NaT/NaN."""
    if t is None or (not isinstance(t, str) and pd.isna(t)):
        return None
    return as_utc(t).strftime("%Y-%m-%dT%H:%M:%SZ")


def infer_step(index: pd.Index) -> pd.Timedelta:
    """Native sampling step of a time index: the most common positive difference.

    ``index`` is a DatetimeIndex or any index of times ``pd.DatetimeIndex`` reads (a frame's
    ``.index``, which pandas types as a plain ``Index``): it is converted here.
    The mode, not the minimum, so that a few duplicated or odd stamps do not
    shrink the grid. Raises ``ValueError`` for fewer than two distinct times.
    """
    idx = pd.DatetimeIndex(index).as_unit("ns")
    t = np.unique(idx.asi8)
    if t.size < 2:
        raise ValueError("cannot infer a time step from fewer than two distinct times")
    vals, counts = np.unique(np.diff(t), return_counts=True)
    step_ns = int(vals[np.argmax(counts)])
    return pd.Timedelta(step_ns, unit="ns")


def step_hours(step: pd.Timedelta) -> float:
    """A step in hours (float)."""
    return step / pd.Timedelta(hours=1)


def regularize(df: pd.DataFrame, step: pd.Timedelta | None = None) -> pd.DataFrame:
    """Reindex ``df`` onto the regular grid ``start, start+step, ..., end`` (missing steps NaN).

    Samples off the grid (not a whole number of steps from the first sample)
    are dropped; the grid starts at the first sample.
    """
    if df.empty:
        return df
    step = step or infer_step(df.index)
    grid = pd.date_range(df.index[0], df.index[-1], freq=step, name=df.index.name or "time")
    out = df.reindex(grid)
    out.attrs = dict(df.attrs)
    return out
