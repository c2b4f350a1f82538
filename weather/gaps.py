"""Filling short gaps before event detection and simulation (docs/methods.md 1.3).

A gap of ``k`` consecutive missing steps with ``k * dt <= max_gap`` (default
6 h) is filled by linear interpolation in time between the valid samples on
either side; longer gaps, and runs at the very start or end of the record,
stay missing. Directions [deg] interpolate along the shorter arc, so that a gap
between 350 and 10 degrees fills through north, not through south.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pandas as pd

__all__ = ["DIRECTIONS", "max_gap_steps", "fill_short_gaps", "fill_frame_gaps"]

#: canonical variables that are directions (circular, degrees)
DIRECTIONS = frozenset({"wave_dir", "wind_dir", "current_dir"})


def max_gap_steps(max_gap_h: float, step_h: float) -> int:
    """Largest number of missing steps that still counts as a short gap: ``floor(max_gap / dt)``.

    A series of one sample has no step (NaN): InputError, as for any analysis that needs one.
    """
    if not (np.isfinite(step_h) and step_h > 0):
        from wxops.weather.errors import InputError

        raise InputError(
            "the series has no time step (one sample, or times that do not repeat at a step): "
            "this analysis needs at least two time steps"
        )
    return int(np.floor(max_gap_h / step_h + 1e-9))


def fill_short_gaps(
    x: np.ndarray, max_steps: int, *, circular: bool = False
) -> tuple[np.ndarray, int]:
    """Fill interior runs of at most ``max_steps`` NaN by linear interpolation (docs/methods.md 1.3).

    ``y = y0 + (y1 - y0) (i - i0) / (i1 - i0)`` between the valid neighbours
    ``i0``, ``i1``; with ``circular`` the difference is taken along the shorter
    arc and the result wrapped into [0, 360). Returns the filled copy and the
    number of steps filled. Vectorised over the gaps (no loop over steps).
    """
    v = np.array(x, dtype=float, copy=True)
    nan = np.isnan(v)
    n = v.size
    if max_steps <= 0 or not nan.any() or nan.all():
        return v, 0
    # NaN runs [st, en) from the edges of the mask.
    d = np.diff(nan.view(np.int8), prepend=np.int8(0), append=np.int8(0))
    st = np.flatnonzero(d == 1)
    en = np.flatnonzero(d == -1)
    k = en - st
    ok = (st > 0) & (en < n) & (k <= max_steps)
    st, en, k = st[ok], en[ok], k[ok]
    if not st.size:
        return v, 0
    run = np.repeat(np.arange(st.size), k)
    i = np.arange(int(k.sum())) - np.repeat(np.cumsum(k) - k, k) + st[run]
    i0, i1 = st[run] - 1, en[run]
    y0, y1 = v[i0], v[i1]
    if circular:
        dd = (y1 - y0 + 180.0) % 360.0 - 180.0
        v[i] = (y0 + dd * (i - i0) / (i1 - i0)) % 360.0
    else:
        v[i] = y0 + (y1 - y0) * (i - i0) / (i1 - i0)
    return v, int(i.size)


def fill_frame_gaps(
    frame: pd.DataFrame, columns: Iterable[str], step_h: float, max_gap_h: float = 6.0
) -> pd.DataFrame:
    """:func:`fill_short_gaps` on ``columns`` of a regular frame; a new frame (same index and attrs)."""
    steps = max_gap_steps(max_gap_h, step_h)
    data = {
        c: fill_short_gaps(frame[c].to_numpy(dtype=float), steps, circular=c in DIRECTIONS)[0]
        for c in columns
    }
    out = pd.DataFrame(data, index=frame.index)
    out.attrs = dict(frame.attrs)
    return out
