"""Tidal windows: when a predicted level meets a criterion for long enough (METHODS 15).

For a future date the tide is deterministic, so a planner prints the windows themselves: per
day, each interval in which the criterion (``water_level >= 2.5``, ``tide >= 1 and tide <= 3``)
holds for at least ``duration_h`` hours. The criterion is evaluated on the predicted series;
a window's start and end are the crossings of the limit, found by linear interpolation of the
criterion's margin between the two steps around each change (so a 10-minute series gives times
to well under a minute for a smooth tide). A window cut by the start or end of the series is
kept with the series' first/last time and ``censored`` true.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from wxops.weather.criteria import Criterion, as_criterion
from wxops.weather.errors import InputError
from wxops.weather.kernels import runs
from wxops.weather.readers.common import tzinfo_of

__all__ = ["tidal_windows", "WINDOW_COLUMNS"]

#: the columns of a tidal window table
WINDOW_COLUMNS = ("date", "start", "end", "duration_h", "peak_m", "censored")


def tidal_windows(
    frame: pd.DataFrame,
    criterion: str | Criterion,
    duration_h: float,
    *,
    tz: str = "UTC",
) -> pd.DataFrame:
    """The windows of a (predicted) series in which ``criterion`` holds for ``duration_h`` hours.

    Parameters
    ----------
    frame : regular series on a UTC DatetimeIndex with the criterion's variables
        (``tide``, ``water_level``, ``surge``) [m].
    criterion : e.g. ``"water_level >= 2.5"`` (the criteria grammar, docs/methods.md 1.4).
    duration_h : shortest window kept [h] (0 keeps every one).
    tz : the time zone the ``date``, ``start`` and ``end`` are given in (``Europe/Oslo``).

    Returns
    -------
    DataFrame with :data:`WINDOW_COLUMNS`: ``date`` (local date of the start), ``start``,
    ``end`` (tz-aware), ``duration_h`` [h], ``peak_m`` (the highest value of the criterion's
    first variable in the window [m]) and ``censored``.
    """
    if not (np.isfinite(duration_h) and duration_h >= 0):
        raise InputError(f"--duration-h {duration_h!r}: give a duration >= 0 [h]")
    zone = tzinfo_of("--tz", tz)
    crit = as_criterion(criterion, frame.columns)
    idx = pd.DatetimeIndex(frame.index).as_unit("ns")
    n = len(idx)
    if n == 0:
        return pd.DataFrame(columns=list(WINDOW_COLUMNS))
    data = {v: frame[v].to_numpy(dtype=float) for v in crit.variables}
    holds, _ = crit.evaluate_arrays(data)
    with np.errstate(invalid="ignore"):
        margin = crit.margin_arrays(data)
    t_ns = idx.asi8.astype(float)
    starts, lengths, values = runs(holds)
    s = starts[values]
    e = s + lengths[values] - 1
    # crossing times: the margin is negative before the start (after the end), >= 0 inside
    prev = np.maximum(s - 1, 0)
    m0, m1 = margin[prev], margin[s]
    with np.errstate(invalid="ignore", divide="ignore"):
        frac_s = np.where(np.isfinite(m0) & (m1 > m0), m0 / (m0 - m1), 1.0)
    t_start = np.where(s > 0, t_ns[prev] + frac_s * (t_ns[s] - t_ns[prev]), t_ns[s])
    nxt = np.minimum(e + 1, n - 1)
    m2, m3 = margin[e], margin[nxt]
    with np.errstate(invalid="ignore", divide="ignore"):
        frac_e = np.where(np.isfinite(m3) & (m2 > m3), m2 / (m2 - m3), 0.0)
    t_end = np.where(e < n - 1, t_ns[e] + frac_e * (t_ns[nxt] - t_ns[e]), t_ns[e])
    censored = (s == 0) | (e == n - 1)
    dur = (t_end - t_start) / 3.6e12
    keep = dur >= duration_h - 1e-9
    first = data[crit.variables[0]]
    peak = np.maximum.reduceat(np.where(holds, first, -np.inf), s)[keep] if len(s) else np.zeros(0)
    # reduceat runs to the next start: the steps between runs are masked out by -inf
    start = pd.DatetimeIndex(
        (np.round(t_start[keep] / 1e9) * 1e9).astype("int64"), tz="UTC"
    ).tz_convert(zone)
    end = pd.DatetimeIndex(
        (np.round(t_end[keep] / 1e9) * 1e9).astype("int64"), tz="UTC"
    ).tz_convert(zone)
    out = pd.DataFrame(
        {
            "date": start.strftime("%Y-%m-%d"),
            "start": start,
            "end": end,
            "duration_h": dur[keep],
            "peak_m": peak,
            "censored": censored[keep],
        },
        columns=list(WINDOW_COLUMNS),
    )
    out.attrs = {"criterion": str(crit), "duration_h": duration_h, "tz": tz}
    return out
