"""Workable masks and the window indices the simulation gathers from (docs/methods.md 1.3, 1.4, 6).

Per distinct criterion the simulation precomputes once, over the whole record
of ``N`` steps:

* ``w[t]``: the step is workable (every limit holds, every limited value present);
* ``cw[t]``: number of workable steps in ``0 .. t-1`` (``cw[0] = 0``), one cumsum;
* per window length ``n``: the sorted steps ``s`` at which a window begins,
  i.e. ``s .. s+n-1`` all workable, found without a scan as
  ``cw[s + n] - cw[s] == n`` (equivalently the remaining-run length
  ``rl[s] >= n``);
* ``next_window(n)[t]``: the first step ``s >= t`` beginning a window, or the
  sentinel ``N + 1`` (a reverse running minimum; or a ``searchsorted`` in the
  begins when only a few ready steps are asked for).

Step indices run ``0 .. N``; ``N`` is the instant just after the last step (an
activity may end there) and ``N + 1`` (:func:`sentinel`) marks "past the end
of the record": a censored start.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from wxops.weather.criteria import Limit, Node
from wxops.weather.errors import ConfigError
from wxops.weather.gaps import DIRECTIONS
from wxops.weather.kernels import next_index, run_remaining, window_begins

__all__ = [
    "Condition",
    "StepMasks",
    "workable",
    "known",
    "usable_masks",
    "load_table",
    "sentinel",
    "DIRECTIONS",
]


#: ``(table, frame, heading_deg) -> bool mask``: the one hook limit tables go through.
TableHook = Callable[[Any, pd.DataFrame, "float | None"], np.ndarray]


def sentinel(n_steps: int) -> int:
    """The index meaning "past the end of a record of ``n_steps`` steps": ``N + 1``."""
    return n_steps + 1


@functools.lru_cache(maxsize=64)
def _load_table_cached(path: str) -> tuple[Any, frozenset[str]]:
    try:
        from wxops.operability import limits as op_limits
    except ImportError as exc:  # the operability package ships limit tables
        raise ConfigError(
            f"{path}: limit tables need wxops.operability.limits, which is not "
            "available in this installation"
        ) from exc
    table = op_limits.load_limit_table(path)
    return table, frozenset(op_limits.limit_variables(table))


def load_table(path: str | Path) -> tuple[Any, frozenset[str]]:
    """Load a limiting-Hs table once (cached): ``(table, variables it needs)``."""
    return _load_table_cached(str(Path(path).resolve()))


def _table_workable(table: Any, frame: pd.DataFrame, heading_deg: float | None) -> np.ndarray:
    from wxops.operability import limits as op_limits

    return np.asarray(op_limits.table_workable(table, frame, heading_deg=heading_deg), dtype=bool)


@dataclass(frozen=True)
class Condition:
    """What makes a step workable for an activity: limits (``x < max``, ``x >= min``), a
    criterion expression (docs/methods.md 1.4, 8; ``node`` of :class:`wxops.weather.criteria.Criterion`)
    and optionally a limiting-Hs table, all ANDed.

    For a start decision under forecast uncertainty the table's limit is
    reduced: a step passes when ``hs < alpha * Hs_max(period, direction)``
    (RP-H103 8.5.3.6, ``OP_WF = alpha * OP_LIM``), with ``alpha`` either the
    number ``table_alpha`` or, per step, ``alpha_table.alpha(t_pop_h, Hs_max)``.
    ``alpha_key`` names the alpha table (it, not the object, enters the hash).
    """

    limits: tuple[Limit, ...] = ()
    node: Node | None = None
    table: Path | None = None
    heading_deg: float | None = None
    table_alpha: float = 1.0
    alpha_key: str | None = None
    t_pop_h: float | None = None
    alpha_table: Any = field(default=None, compare=False, hash=False, repr=False)

    @property
    def weather(self) -> bool:
        """False for a condition without any weather limit (a calendar only)."""
        return bool(self.limits) or self.node is not None or self.table is not None

    @property
    def variables(self) -> set[str]:
        out = {lim.variable for lim in self.limits}
        if self.node is not None:
            out |= _node_variables(self.node)
        if self.table is not None:
            out |= set(load_table(self.table)[1])
        return out


def _node_variables(node: Node) -> set[str]:
    if isinstance(node, Limit):
        return {node.variable}
    return set().union(*(_node_variables(p) for p in node.parts))


def _table_limit(table: Any, frame: pd.DataFrame, heading_deg: float | None) -> np.ndarray:
    """``Hs_max`` of a limiting-Hs table at every step [m] (NaN: outside the table or missing)."""
    from wxops.operability import limits as op_limits

    period, _ = op_limits.period_source(table, frame)
    direction = None
    if table.directional:
        direction = op_limits.relative_direction(
            frame["wave_dir"].to_numpy(dtype=float), heading_deg
        )
    return np.asarray(table.hs_max(period, direction), dtype=float)


def workable(
    criterion: Condition, frame: pd.DataFrame, *, table_hook: TableHook = _table_workable
) -> np.ndarray:
    """Workable mask of ``criterion`` at every row of ``frame`` (docs/methods.md 6, discrete rules).

    A step is workable when every limit holds (``x < max``, ``x >= min``) and
    every limited value is present: NaN compares false, so a missing value is
    never workable. ``frame`` should already have its short gaps filled.
    """
    w = np.ones(len(frame), dtype=bool)
    data = {v: frame[v].to_numpy(dtype=float) for v in criterion.variables - _table_only(criterion)}
    with np.errstate(invalid="ignore"):
        for lim in criterion.limits:
            w &= lim.holds(data)  # NaN compares false: a missing value is never workable
        if criterion.node is not None:
            w &= np.asarray(criterion.node.holds(data), dtype=bool)
    if criterion.table is not None:
        table, _ = load_table(criterion.table)
        if criterion.table_alpha == 1.0 and criterion.alpha_table is None:
            tw = np.asarray(table_hook(table, frame, criterion.heading_deg), dtype=bool)
        else:
            limit = _table_limit(table, frame, criterion.heading_deg)
            if criterion.alpha_table is not None:
                a = np.asarray(criterion.alpha_table.alpha(criterion.t_pop_h, limit), dtype=float)
            else:
                a = np.asarray(criterion.table_alpha, dtype=float)
            with np.errstate(invalid="ignore"):
                tw = frame["hs"].to_numpy(dtype=float) < a * limit
        w &= tw
    return w


def _table_only(criterion: Condition) -> set[str]:
    """Variables only the limit table reads (the table module fetches them itself)."""
    if criterion.table is None:
        return set()
    own = {lim.variable for lim in criterion.limits}
    if criterion.node is not None:
        own |= _node_variables(criterion.node)
    return set(load_table(criterion.table)[1]) - own


def known(criterion: Condition, frame: pd.DataFrame) -> np.ndarray:
    """True where every value ``criterion`` limits is present (docs/methods.md 6 Gaps: unknown weather).

    For a limiting-Hs table: ``hs``, the period it is evaluated at (converted
    when the record lacks it) and, for a directional table, ``wave_dir``.
    ``frame`` should already have its short gaps filled.
    """
    k = np.ones(len(frame), dtype=bool)
    for v in sorted(criterion.variables - _table_only(criterion)):
        k &= ~np.isnan(frame[v].to_numpy(dtype=float))
    if criterion.table is not None:
        from wxops.operability import limits as op_limits

        table, _ = load_table(criterion.table)
        k &= ~np.isnan(frame["hs"].to_numpy(dtype=float))
        period, _ = op_limits.period_source(table, frame)
        k &= ~np.isnan(np.asarray(period, dtype=float))
        if table.directional:
            k &= ~np.isnan(frame["wave_dir"].to_numpy(dtype=float))
    return k


class StepMasks:
    """Precomputed indices of one criterion over a record (see the module docstring).

    Only the cumulative workable count ``cw`` is computed up front (one
    ``cumsum``); window begins for a length ``n`` follow from it without a
    scan, ``s`` begins a window iff ``cw[s + n] - cw[s] == n``. Lookups at a
    set of ready steps are a ``searchsorted`` in the sorted begins when the set
    is small, and a gather from the full next-window array (a reverse running
    minimum) when it covers a good part of the record.

    Parameters
    ----------
    w : workable mask, one bool per step (length ``N``).
    """

    def __init__(self, w: np.ndarray, known: np.ndarray | None = None):
        w = np.asarray(w, dtype=bool)
        self.w = w
        self.n = n = w.size
        self.sent = sentinel(n)
        self.cw = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(w, out=self.cw[1:])
        # cu[t]: unknown (missing) steps in 0 .. t-1; None when every step is known.
        self.cu: np.ndarray | None = None
        self.known = None if known is None else np.asarray(known, dtype=bool)
        if known is not None and not np.all(known):
            self.cu = np.zeros(n + 1, dtype=np.int64)
            np.cumsum(~np.asarray(known, dtype=bool), out=self.cu[1:])
        self._begins: dict[int, np.ndarray] = {}
        self._begins_sent: dict[int, np.ndarray] = {}
        self._next: dict[int, np.ndarray] = {}

    @property
    def rl(self) -> np.ndarray:
        """Remaining-run length ``rl[t]`` (consecutive workable steps from ``t`` on)."""
        return run_remaining(self.w).astype(np.int64, copy=False)

    def begins(self, n_steps: int) -> np.ndarray:
        """Sorted steps ``s`` at which ``n_steps`` consecutive workable steps begin."""
        b = self._begins.get(n_steps)
        if b is None:
            b = window_begins(self.w, n_steps, cumsum=self.cw)
            self._begins_sent[n_steps] = np.append(b, self.sent)
            b = self._begins_sent[n_steps][:-1]
            self._begins[n_steps] = b
        return b

    def next_window(self, n_steps: int) -> np.ndarray:
        """``nw[t]`` for ``t = 0 .. N+1``: first ``s >= t`` beginning a window, else ``N+1``."""
        nw = self._next.get(n_steps)
        if nw is None:
            flag = np.zeros(self.n + 1, dtype=bool)
            flag[self.begins(n_steps)] = True
            # next_index gives len(flag) = N + 1 (the sentinel) where no window begins
            nw = np.append(next_index(flag), self.sent).astype(np.int64, copy=False)
            self._next[n_steps] = nw
        return nw

    def next_window_at(self, ready: np.ndarray, n_steps: int) -> np.ndarray:
        """``next_window(n_steps)[ready]``, by the cheaper of searchsorted and gather."""
        if n_steps in self._next or ready.size * 8 > self.n:
            return self.next_window(n_steps)[ready]
        b = self.begins(n_steps)
        k = np.searchsorted(b, ready, side="left")
        # One past the last begin means none: the sentinel (the end slot of the cached array).
        return self._begins_sent[n_steps][k]

    def any_unknown(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """True where ``[lo, hi)`` holds a missing step (indices clipped to ``0 .. N``; docs/methods.md 6 Gaps)."""
        lo = np.asarray(lo, dtype=np.int64)
        if self.cu is None:
            return np.zeros(lo.shape, dtype=bool)
        lo = np.minimum(lo, self.n)
        hi = np.minimum(np.asarray(hi, dtype=np.int64), self.n)
        return (hi > lo) & (self.cu[hi] - self.cu[np.minimum(lo, hi)] > 0)

    def first_unknown(
        self, lo: np.ndarray, hi: np.ndarray, need: np.ndarray | None = None
    ) -> np.ndarray:
        """The first missing step in ``[lo, hi)``, ``-1`` where none (docs/methods.md 6 Gaps).

        ``any_unknown(lo, hi)`` is ``first_unknown(lo, hi) >= 0``; the step names where a
        start met the gap that censors it. ``need`` (optional): the starts whose step is
        wanted; elsewhere a range with a missing step gives ``lo`` (a step of the range, so
        the caller can skip the search where an earlier step is already known).
        """
        lo = np.asarray(lo, dtype=np.int64)
        if self.cu is None:
            return np.full(lo.shape, -1, dtype=np.int64)
        lo = np.minimum(lo, self.n)
        hi = np.minimum(np.asarray(hi, dtype=np.int64), self.n)
        c0 = self.cu[np.minimum(lo, hi)]
        hit = (hi > lo) & (self.cu[hi] - c0 > 0)
        out = np.full(lo.shape, -1, dtype=np.int64)
        if need is not None:
            out[hit & ~need] = lo[hit & ~need]
            hit &= need
        if hit.any():  # cu[j + 1] - c0 >= 1 first at j = (first index with cu >= c0 + 1) - 1
            out[hit] = np.searchsorted(self.cu, c0[hit] + 1, side="left") - 1
        return out

    def continuous(self, ready: np.ndarray, n_pop: int, n_r: int) -> tuple[np.ndarray, np.ndarray]:
        """Start and end of a continuous activity (docs/methods.md 6): window of ``n_r`` steps, runs ``n_pop``."""
        s = self.next_window_at(ready, n_r)
        e = np.where(s == self.sent, self.sent, s + n_pop)
        return s, e

    def interruptible(self, ready: np.ndarray, n_pop: int) -> tuple[np.ndarray, np.ndarray]:
        """Interruptible activity (docs/methods.md 6): ends one step after the ``n_pop``-th workable step
        at or after ``ready``; starts at its first workable step."""
        s = self.next_window_at(ready, 1)
        # searchsorted in cw: the first j with cw[j] >= cw[ready] + n_pop is the end;
        # j = N + 1 (= the sentinel) when the record holds too few workable steps.
        # A censored ready (the sentinel) reads cw[N]: it finds nothing after it.
        e = np.searchsorted(self.cw, self.cw[np.minimum(ready, self.n)] + n_pop, side="left")
        e = np.where(ready >= self.sent, self.sent, e)
        return s, e


def usable_masks(
    cond: Condition | None,
    frame: pd.DataFrame | None,
    n: int,
    *,
    permitted: np.ndarray | None = None,
    gaps: str = "censor",
) -> StepMasks:
    """The :class:`StepMasks` of one (condition, calendar): usable = workable & permitted.

    ``cond`` None (or no ``frame``: a perfect-weather run) is every step workable;
    ``permitted`` is the calendar's mask (docs/methods.md 8), None without a calendar.
    Missing steps are tracked (docs/methods.md 6 Gaps) only for ``gaps = "censor"``.
    The network simulation and the fleet campaign both build their masks here, so an
    item network and the same network simulated alone agree step for step.
    """
    w = workable(cond, frame) if cond is not None and frame is not None else np.ones(n, dtype=bool)
    if permitted is not None:
        w = w & permitted
    k = known(cond, frame) if cond is not None and frame is not None and gaps == "censor" else None
    return StepMasks(w, k)
