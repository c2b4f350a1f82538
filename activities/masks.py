"""Workable masks and the window indices the simulation gathers from (METHODS 1.3, 1.4, 6).

Per distinct criterion the simulation precomputes once, over the whole record
of ``N`` steps:

* ``w[t]``: the step is workable (every limit holds, every limited value present);
* ``rl[t]``: remaining-run length, the number of consecutive workable steps
  from ``t`` on (``w[t] .. w[t + rl[t] - 1]`` true, ``w[t + rl[t]]`` false);
* ``next_window(n)[t]``: the first step ``s >= t`` at which ``n`` consecutive
  workable steps begin (``rl[s] >= n``), or the sentinel ``N + 1``;
* ``cw[t]``: number of workable steps in ``0 .. t-1`` (``cw[0] = 0``).

Step indices run ``0 .. N``; ``N`` is the instant just after the last step (an
activity may end there) and ``N + 1`` (:func:`sentinel`) marks "past the end
of the record": a censored start.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from activities.network import Limit
from weather.errors import ConfigError

__all__ = ["Criterion", "CriterionMasks", "fill_short_gaps", "workable", "load_table",
           "sentinel", "DIRECTIONS"]

DIRECTIONS = frozenset({"wave_dir", "wind_dir", "current_dir"})

#: ``(table, frame, heading_deg) -> bool mask``: the one hook limit tables go through.
TableHook = Callable[[Any, pd.DataFrame, "float | None"], np.ndarray]


def sentinel(n_steps: int) -> int:
    """The index meaning "past the end of a record of ``n_steps`` steps": ``N + 1``."""
    return n_steps + 1


@functools.lru_cache(maxsize=64)
def _load_table_cached(path: str) -> tuple[Any, frozenset[str]]:
    try:
        from operability import limits as op_limits
    except ImportError as exc:  # the operability package ships limit tables
        raise ConfigError(f"{path}: limit tables need operability.limits, which is not "
                          "available in this installation") from exc
    table = op_limits.load_limit_table(path)
    return table, frozenset(op_limits.limit_variables(table))


def load_table(path: str | Path) -> tuple[Any, frozenset[str]]:
    """Load a limiting-Hs table once (cached): ``(table, variables it needs)``."""
    return _load_table_cached(str(Path(path).resolve()))


def _table_workable(table: Any, frame: pd.DataFrame, heading_deg: float | None) -> np.ndarray:
    from operability import limits as op_limits

    return np.asarray(op_limits.table_workable(table, frame, heading_deg=heading_deg), dtype=bool)


@dataclass(frozen=True)
class Criterion:
    """A conjunction of limits at one step (METHODS 1.4), optionally with a limiting-Hs table.

    ``table_alpha`` scales the table's limit for a start decision: a step passes
    when ``hs < alpha * Hs_max(period, direction)``, evaluated as the table's
    own check on ``hs / alpha`` (RP-H103 8.5.3.6, ``OP_WF = alpha * OP_LIM``).
    """

    limits: tuple[Limit, ...] = ()
    table: Path | None = None
    heading_deg: float | None = None
    table_alpha: float = 1.0

    @property
    def variables(self) -> set[str]:
        out = {lim.variable for lim in self.limits}
        if self.table is not None:
            out |= set(load_table(self.table)[1])
        return out


def workable(criterion: Criterion, frame: pd.DataFrame, *,
             table_hook: TableHook = _table_workable) -> np.ndarray:
    """Workable mask of ``criterion`` at every row of ``frame`` (METHODS 6, discrete rules).

    A step is workable when every limit holds (``x < max``, ``x >= min``) and
    every limited value is present: NaN compares false, so a missing value is
    never workable. ``frame`` should already have its short gaps filled.
    """
    w = np.ones(len(frame), dtype=bool)
    for lim in criterion.limits:
        x = frame[lim.variable].to_numpy(dtype=float)
        with np.errstate(invalid="ignore"):
            w &= (x < lim.value) if lim.bound == "max" else (x >= lim.value)
    if criterion.table is not None:
        table, variables = load_table(criterion.table)
        sub = frame
        if criterion.table_alpha != 1.0:
            sub = frame.copy()
            sub["hs"] = sub["hs"] / criterion.table_alpha
        tw = np.asarray(table_hook(table, sub, criterion.heading_deg), dtype=bool)
        present = np.ones(len(frame), dtype=bool)
        for v in variables:
            if v in frame.columns:
                present &= ~np.isnan(frame[v].to_numpy(dtype=float))
        w &= tw & present
    return w


def fill_short_gaps(frame: pd.DataFrame, columns: list[str] | set[str], step_h: float,
                    max_gap_h: float = 6.0) -> pd.DataFrame:
    """Fill interior runs of ``k`` missing steps with ``k * dt <= max_gap_h`` (METHODS 1.3).

    Linear interpolation in time between the valid samples on either side,
    ``y = y0 + (y1 - y0) * (i - i0) / (i1 - i0)``; directions [deg] interpolate
    along the shorter arc. Runs at the ends of the record and longer runs stay
    missing. Returns a copy of ``frame`` with ``columns`` filled.
    """
    out = frame.copy()
    n = len(frame)
    pos = np.arange(n)
    for col in columns:
        v = frame[col].to_numpy(dtype=float, copy=True)
        nan = np.isnan(v)
        if not nan.any() or nan.all():
            out[col] = v
            continue
        prev = np.maximum.accumulate(np.where(nan, -1, pos))
        nxt = np.minimum.accumulate(np.where(nan, n, pos)[::-1])[::-1]
        fill = nan & (prev >= 0) & (nxt < n) & ((nxt - prev - 1) * step_h <= max_gap_h)
        if fill.any():
            i, i0, i1 = pos[fill], prev[fill], nxt[fill]
            y0, y1 = v[i0], v[i1]
            if col in DIRECTIONS:
                d = (y1 - y0 + 180.0) % 360.0 - 180.0
                v[fill] = (y0 + d * (i - i0) / (i1 - i0)) % 360.0
            else:
                v[fill] = y0 + (y1 - y0) * (i - i0) / (i1 - i0)
        out[col] = v
    return out


class CriterionMasks:
    """Precomputed indices of one criterion over a record (see the module docstring).

    Parameters
    ----------
    w : workable mask, one bool per step (length ``N``).
    """

    def __init__(self, w: np.ndarray):
        w = np.asarray(w, dtype=bool)
        self.w = w
        self.n = n = w.size
        self.sent = sentinel(n)
        pos = np.arange(n, dtype=np.int64)
        # Next non-workable step at or after t (n if none): reverse running minimum.
        nxt_false = np.minimum.accumulate(np.where(w, n, pos)[::-1])[::-1] if n else pos
        self.rl = nxt_false - pos
        self.cw = np.concatenate(([0], np.cumsum(w, dtype=np.int64)))
        # cw at the sentinel equals cw[N]: a censored ready finds nothing after it.
        self._cw_pad = np.concatenate((self.cw, self.cw[-1:]))
        self._next: dict[int, np.ndarray] = {}

    def next_window(self, n_steps: int) -> np.ndarray:
        """``nw[t]`` for ``t = 0 .. N+1``: first ``s >= t`` with ``rl[s] >= n_steps``, else ``N+1``."""
        nw = self._next.get(n_steps)
        if nw is None:
            cand = np.where(self.rl >= n_steps, np.arange(self.n, dtype=np.int64), self.sent)
            nw = np.minimum.accumulate(cand[::-1])[::-1] if self.n else cand
            nw = np.concatenate((nw, [self.sent, self.sent]))
            self._next[n_steps] = nw
        return nw

    def continuous(self, ready: np.ndarray, n_pop: int, n_r: int) -> tuple[np.ndarray, np.ndarray]:
        """Start and end of a continuous activity (METHODS 6): window of ``n_r`` steps, runs ``n_pop``."""
        s = self.next_window(n_r)[ready]
        e = np.where(s == self.sent, self.sent, s + n_pop)
        return s, e

    def interruptible(self, ready: np.ndarray, n_pop: int) -> tuple[np.ndarray, np.ndarray]:
        """Interruptible activity (METHODS 6): ends one step after the ``n_pop``-th workable step
        at or after ``ready``; starts at its first workable step."""
        s = self.next_window(1)[ready]
        # searchsorted in cw: the first j with cw[j] >= cw[ready] + n_pop is the end;
        # j = N + 1 (= the sentinel) when the record holds too few workable steps.
        e = np.searchsorted(self.cw, self._cw_pad[ready] + n_pop, side="left")
        e = np.where(ready >= self.sent, self.sent, e)
        return s, e
