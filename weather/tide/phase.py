"""Spring-neap (lunar) phase of a date, and the record's periods of the same phase (RP-H103 8.6.2.1).

RP-H103 8.6.2.1 asks that tidal variations be judged from "a period with the same lunar phase
as for the planned operation". The spring-neap cycle is the beat of the principal lunar and
solar semidiurnal constituents M2 and S2: their contributions ``f A cos(2 pi (V + u) - g)`` are
in phase at spring tide (the range largest) and in opposition at neap tide, once per
``1 / (1/12 - 1/12.4206) h`` = :data:`SPRING_NEAP_D` = 14.77 days. The phase of a date is the
angle by which S2 leads M2, as a fraction of the cycle: 0 at spring tide, 0.5 at neap tide.
It uses the site's fitted Greenwich phases, so the age of the tide (springs a day or two after
new and full moon) is the site's own.

Ranges (METHODS 15): the mean spring range ``2 (A_M2 + A_S2)`` and the mean neap range
``2 (A_M2 - A_S2)`` [m], with the intervals of the sums.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from wxops.weather.errors import InputError
from wxops.weather.kernels import runs
from wxops.weather.tide.harmonics import TideFit
from wxops.weather.tide.predict import constituent_angles, predict_tide

__all__ = [
    "SPRING_NEAP_D",
    "spring_neap_phase",
    "phase_of",
    "same_phase_periods",
    "spring_neap_ranges",
]

#: the M2-S2 beat period [d]
SPRING_NEAP_D = 1.0 / (1.0 / 12.0 - 1.0 / 12.4206012) / 24.0


def spring_neap_phase(fit: TideFit, times: pd.DatetimeIndex) -> np.ndarray:
    """Fraction of the spring-neap cycle at ``times``: 0 = spring (M2, S2 in phase), 0.5 = neap."""
    phase, _ = constituent_angles(fit, times, ["M2", "S2"])
    lead = np.mod(phase[:, 1] - phase[:, 0], 2 * np.pi)  # S2 runs ahead of M2 by this
    return lead / (2 * np.pi)


def _utc(t: Any) -> pd.Timestamp:
    ts = pd.Timestamp(t)
    return ts.tz_localize("UTC") if ts.tz is None else ts.tz_convert("UTC")


def phase_of(fit: TideFit, date: Any) -> dict[str, Any]:
    """The spring-neap phase of a date (UTC; a day means its noon) and its neighbouring springs/neaps.

    Returns
    -------
    dict with ``time``, ``phase`` (cycle fraction, 0 spring, 0.5 neap), ``days_since_spring``,
    ``days_to_spring``, ``days_to_neap`` [d], ``state`` (``spring``, ``neap``, ``springs to
    neaps`` or ``neaps to springs``; spring/neap within 1.5 days) and ``range_m`` (the predicted
    range over the lunar day of 24.84 h centred on the time [m]).
    """
    t = _utc(date)
    if t == t.normalize() and len(str(date).strip()) <= 10:
        t = t + pd.Timedelta(hours=12)
    p = float(spring_neap_phase(fit, pd.DatetimeIndex([t]))[0])
    since = p * SPRING_NEAP_D
    to_spring = (1.0 - p) * SPRING_NEAP_D if p > 0 else 0.0
    to_neap = ((0.5 - p) % 1.0) * SPRING_NEAP_D
    if min(since, to_spring) <= 1.5:
        state = "spring"
    elif abs(since - SPRING_NEAP_D / 2) <= 1.5:
        state = "neap"
    else:
        state = "springs to neaps" if p < 0.5 else "neaps to springs"
    day = pd.date_range(t - pd.Timedelta(hours=12.42), t + pd.Timedelta(hours=12.42), freq="10min")
    h = predict_tide(fit, day)
    return {
        "time": t,
        "phase": p,
        "days_since_spring": since,
        "days_to_spring": to_spring,
        "days_to_neap": to_neap,
        "state": state,
        "range_m": float(h.max() - h.min()),
        "cycle_d": SPRING_NEAP_D,
    }


def same_phase_periods(
    fit: TideFit,
    date: Any,
    *,
    start: Any = None,
    end: Any = None,
    window_d: float = 1.0,
) -> pd.DataFrame:
    """The periods of a record whose spring-neap phase is within ``window_d`` days of the date's.

    Parameters
    ----------
    fit : the site's constituents.
    date : the planned date.
    start, end : the record to search (default the fitted record's span).
    window_d : half-width of "the same phase" [d] (default 1 day either side).

    Returns
    -------
    DataFrame ``start``, ``end``, ``centre`` (UTC), ``duration_d`` [d], ``phase_offset_d`` (the
    centre's phase minus the date's, in days of the cycle, in (-7.4, 7.4]); one row per cycle.
    """
    if not (np.isfinite(window_d) and 0 < window_d <= SPRING_NEAP_D / 2):
        raise InputError(
            f"--window-d {window_d!r}: give a half-width in (0, {SPRING_NEAP_D / 2:.2f}] days"
        )
    p0 = float(spring_neap_phase(fit, pd.DatetimeIndex([_utc(date)]))[0])
    lo = _utc(start) if start is not None else fit.start
    hi = _utc(end) if end is not None else fit.end
    if lo is None or hi is None or hi < lo:
        raise InputError("the record to search is empty: give --start before --end")
    times = pd.date_range(lo, hi, freq="1h")
    p = spring_neap_phase(fit, times)
    off = (np.mod(p - p0 + 0.5, 1.0) - 0.5) * SPRING_NEAP_D  # days of cycle, in [-7.4, 7.4)
    inside = np.abs(off) <= window_d
    s, n, v = runs(inside)
    s, n = s[v], n[v]
    e = s + n - 1
    centre = times[(s + e) // 2]
    return pd.DataFrame(
        {
            "start": times[s],
            "end": times[e],
            "centre": centre,
            "duration_d": (times[e] - times[s]) / pd.Timedelta(days=1),
            "phase_offset_d": off[(s + e) // 2],
        }
    )


def spring_neap_ranges(fit: TideFit) -> dict[str, float]:
    """Mean spring range ``2 (A_M2 + A_S2)`` and mean neap range ``2 (A_M2 - A_S2)`` [m], with 95 % intervals."""
    c = fit.constituents.set_index("name")
    for k in ("M2", "S2"):
        if k not in c.index:
            raise InputError(f"the fit has no {k}: the spring-neap ranges need M2 and S2")
    a2, s2 = c.loc["M2", "amplitude_m"], c.loc["S2", "amplitude_m"]
    ci = 2 * (c.loc["M2", "amplitude_ci_m"] + c.loc["S2", "amplitude_ci_m"])
    return {
        "spring_range_m": float(2 * (a2 + s2)),
        "neap_range_m": float(2 * (a2 - s2)),
        "range_ci_m": float(ci),
    }
