"""Calm and storm events of a criterion on a regular series (RP-H103 8.2.2, docs/methods.md 1).

Pipeline (all vectorised, no loop over time steps):

1. :func:`prepare` checks the series (regular UTC grid), fills short gaps of
   each variable the criterion reads by linear interpolation in time
   (docs/methods.md 1.3: a run of ``k`` missing steps with ``k*dt <= max_gap_h`` and a
   valid sample on both sides), evaluates the criterion, and splits the record
   into *segments* (maximal runs of steps where the criterion is known).
2. :func:`detect_events` run-length encodes the calm/storm state within
   segments. An event touching a segment's first or last step is *censored*
   (8.2.2.2: events going to the end of the series are not included; the same
   at the start and at every unfilled gap); censored events are kept, flagged.

Durations [h]: ``samples`` mode (default) = number of samples x ``dt``;
``interpolate`` mode = difference of the two crossing times, each found by
linear interpolation of the criterion's margin between the straddling
samples (for a single threshold: the plain level crossing of the variable,
see :mod:`wxops.weather.criteria`). A censored side has no crossing; its time is
taken half a step outside the event's last sample, as in samples mode, so a
censored duration is a lower bound either way.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from wxops.weather.choices import MODES  # defined once, light for the CLI
from wxops.weather.criteria import Criterion, as_criterion
from wxops.weather.errors import DataError, InputError
from wxops.weather.gaps import DIRECTIONS, fill_short_gaps, max_gap_steps
from wxops.weather.kernels import runs
from wxops.weather.timeaxis import infer_step

__all__ = ["Prepared", "Events", "prepare", "detect_events", "MODES", "HOURS_PER_YEAR"]

HOURS_PER_YEAR = 8765.82  # mean Gregorian year


@dataclass
class Prepared:
    """A series ready for event and window statistics.

    Attributes
    ----------
    index : the regular UTC time axis.
    dt_h : step [h].
    holds : criterion holds (calm) at the step (False where unknown).
    known : the criterion can be evaluated at the step (after gap filling).
    margin : normalised margin (interpolate mode only), else None.
    basis : the data the statistics rest on (docs/methods.md 1.3).
    qc_flagged : per variable of the criterion, values the store's QC flagged (outside the
        variable's range; stored, read as missing), so that "missing" can say why.
    """

    criterion: Criterion
    index: pd.DatetimeIndex
    dt_h: float
    holds: np.ndarray
    known: np.ndarray
    margin: np.ndarray | None
    basis: dict = field(default_factory=dict)
    qc_flagged: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return self.holds.size

    def segment_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """``(start, end)`` (end exclusive) of every segment (maximal run of known steps)."""
        s, ln, v = runs(self.known)
        return s[v], (s + ln)[v]


def _check_frame(df: pd.DataFrame) -> tuple[pd.DatetimeIndex, float]:
    if not isinstance(df, pd.DataFrame):
        raise InputError(f"expected a DataFrame of the series, got {type(df).__name__}")
    idx = df.index
    if not isinstance(idx, pd.DatetimeIndex):
        raise InputError("the series must have a DatetimeIndex (UTC times)")
    if len(idx) < 2:
        raise DataError(f"the series has {len(idx)} time step(s); at least 2 are needed")
    t = idx.as_unit("ns").asi8
    d = np.diff(t)
    step_h = df.attrs.get("step_h")
    step_ns = (
        int(round(float(step_h) * 3.6e12))
        if step_h
        else int(infer_step(idx) / pd.Timedelta(1, "ns"))
    )
    if step_ns <= 0 or np.any(d != step_ns):
        bad = int(np.flatnonzero(d != step_ns)[0]) if np.any(d != step_ns) else 0
        raise DataError(
            f"the series is not on a regular {step_ns / 3.6e12:g} h grid "
            f"(first irregular step after {idx[bad]}); regularize it first "
            "(wxops.weather.timeaxis.regularize)"
        )
    return idx, step_ns / 3.6e12


def prepare(
    df: pd.DataFrame,
    criterion: str | Criterion,
    *,
    max_gap_h: float = 6.0,
    mode: str = "samples",
    cache: dict | None = None,
) -> Prepared:
    """Fill short gaps, evaluate ``criterion`` at every step (docs/methods.md 1.3-1.4).

    Parameters
    ----------
    df : regular UTC series, canonical columns, NaN = missing or QC-flagged.
    criterion : expression text or parsed :class:`Criterion`.
    max_gap_h : longest gap [h] filled by linear interpolation (``k*dt <= max_gap_h``).
    mode : ``samples`` or ``interpolate`` (interpolate also computes the margin).
    cache : optional dict reused across calls on the same ``df`` and ``max_gap_h``
        (gap-filled variables are computed once, e.g. for a threshold sweep).
    """
    if mode not in MODES:
        raise InputError(f"mode {mode!r}: choose one of {', '.join(MODES)}")
    try:
        max_gap_h = float(max_gap_h)
    except (TypeError, ValueError):
        raise InputError(f"max gap {max_gap_h!r} is not a number of hours") from None
    if not np.isfinite(max_gap_h) or max_gap_h < 0:
        raise InputError(f"max gap {max_gap_h!r} h must be >= 0")
    if cache is not None and "_frame" in cache:
        idx, dt_h = cache["_frame"]
    else:
        idx, dt_h = _check_frame(df)
        if cache is not None:
            cache["_frame"] = (idx, dt_h)
    crit = as_criterion(criterion, [str(c) for c in df.columns])
    max_steps = max_gap_steps(max_gap_h, dt_h)
    cache = {} if cache is None else cache
    filled = {}
    for v in crit.variables:
        if v not in df.columns:
            crit.evaluate(df)  # raises the DataError listing the available variables
        if v not in cache:
            x = df[v].to_numpy(dtype=float)
            cache[v] = (fill_short_gaps(x, max_steps, circular=v in DIRECTIONS)[0], np.isnan(x))
        filled[v] = cache[v][0]
    holds, known = crit.evaluate_arrays(filled)
    margin = crit.margin_arrays(filled) if mode == "interpolate" else None
    key = ("_basis", crit.variables)
    if key not in cache:  # depends on the variables only, not on the limits
        raw_known = np.ones(len(idx), dtype=bool)
        for v in crit.variables:
            raw_known &= ~cache[v][1]
        _s, _ln, val = runs(known)
        n = len(idx)
        cache[key] = {
            "start": idx[0],
            "end": idx[-1],
            "step_h": dt_h,
            "n_samples": n,
            "missing_pct": 100.0 * (1.0 - raw_known.mean()),
            "filled_steps": int((known & ~raw_known).sum()),
            "n_segments": int(val.sum()),
            "record_years": n * dt_h / HOURS_PER_YEAR,
            # steps the statistics can use (after filling): the length that RP-H103
            # 8.3.4 judges (a 10-min grid with hourly waves is not "83 % missing" here)
            "data_years": int(known.sum()) * dt_h / HOURS_PER_YEAR,
        }
    basis = dict(cache[key], max_gap_h=max_gap_h, mode=mode)
    flagged = df.attrs.get("qc_flagged") or {}
    qc = {v: int(flagged[v]) for v in crit.variables if flagged.get(v)}
    return Prepared(crit, idx, dt_h, holds, known, margin, basis, qc)


@dataclass
class Events:
    """Calm and storm events (one entry per event, arrays of equal length).

    ``start``/``length`` are in steps; ``duration_h`` in hours (per the mode);
    ``calm`` True for calm events; ``censored`` when the event touches a
    segment's first or last step (``censored_start``/``censored_end`` say which).
    """

    start: np.ndarray
    length: np.ndarray
    calm: np.ndarray
    censored_start: np.ndarray
    censored_end: np.ndarray
    duration_h: np.ndarray

    @property
    def censored(self) -> np.ndarray:
        return self.censored_start | self.censored_end

    def __len__(self) -> int:
        return self.start.size

    def to_frame(self, index: pd.DatetimeIndex | None = None) -> pd.DataFrame:
        out = pd.DataFrame(
            {
                "start": self.start,
                "length": self.length,
                "calm": self.calm,
                "censored": self.censored,
                "censored_start": self.censored_start,
                "censored_end": self.censored_end,
                "duration_h": self.duration_h,
            }
        )
        if index is not None:
            out.insert(0, "start_time", index[self.start])
        return out


def detect_events(prep: Prepared) -> Events:
    """Run-length encode calm/storm within segments; flag censored events (docs/methods.md 1)."""
    state = np.where(prep.known, prep.holds.astype(np.int8), np.int8(-1))
    starts, lengths, vals = runs(state)
    ends = starts + lengths
    n = state.size
    before = np.where(starts > 0, state[np.maximum(starts - 1, 0)], -1)
    after = np.where(ends < n, state[np.minimum(ends, n - 1)], -1)
    ev = vals >= 0
    starts, lengths, ends = starts[ev], lengths[ev], ends[ev]
    cs, ce = before[ev] < 0, after[ev] < 0
    dt = prep.dt_h
    if prep.margin is None:
        dur = lengths * dt
    else:
        m = prep.margin
        # crossing between steps i-1 and i at (i - 1 + f) * dt, f = m0 / (m0 - m1)
        i0 = np.maximum(starts - 1, 0)
        t_start = np.where(cs, (starts - 0.5) * dt, (i0 + _frac(m[i0], m[starts])) * dt)
        j0 = ends - 1
        j1 = np.minimum(ends, n - 1)
        t_end = np.where(ce, (ends - 0.5) * dt, (j0 + _frac(m[j0], m[j1])) * dt)
        dur = t_end - t_start
    return Events(starts, lengths, vals[ev] == 1, cs, ce, dur.astype(float))


def _frac(m0: np.ndarray, m1: np.ndarray) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        f = m0 / (m0 - m1)
    f = np.where(np.isfinite(f), f, 0.5)
    return np.clip(f, 0.0, 1.0)
