"""Simulate an activity network against a weather record for every start at once (RP-H103 8.5.3).

Discrete rules (METHODS 6, series of regular step ``dt``, all times on steps):

* ``n_pop = ceil(T_POP / dt)``, ``n_r = ceil((T_POP + T_C) / dt)``;
* an activity is ready at the latest end of its predecessors (the start date
  for one without);
* continuous: starts at the first ``s >= ready`` with ``s .. s + n_r - 1`` all
  workable, ends at ``s + n_pop``;
* interruptible: ends one step after the ``n_pop``-th workable step at or
  after ready; starts at its first workable step;
* weather independent (no limits): starts at ready, ends at ``ready + n_pop``;
* completion = latest end; ``duration = completion - start``;
  ``wow = duration - (duration with every step workable)``;
* a start whose network needs a window or workable steps past the last step
  (or ends past it) is censored: counted, never in the statistics;
* a step is workable when every limit holds and every limited value is
  present after filling gaps up to ``max_gap_h`` (METHODS 1.3): a longer gap
  is simply not workable (weather-independent activities go on through it).

Forecast uncertainty by alpha factor (RP-H103 8.5.3.6, OS-H101 B701):
``alpha`` applies to the START DECISION of continuous, weather-dependent
activities only: their window over ``T_R`` is checked against the reduced
upper limits ``OP_WF = alpha * OP_LIM`` (alpha by the activity's ``T_POP`` and
each limit's value, from a table, or one number). The record stands for the
truth and for a perfect forecast; interruptible activities, lower limits
(``*_min``) and weather-independent activities are unchanged.

Implementation: per distinct criterion the masks of :mod:`wxops.activities.masks`
are computed once; then each activity, in topological order, is one gather
(continuous, independent) or one ``searchsorted`` (interruptible) over all
starts. There is no Python loop over time steps or starts.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import pandas as pd

from wxops.activities.calendar import Calendar, permitted
from wxops.activities.masks import Condition, StepMasks, known, sentinel, workable
from wxops.activities.network import Activity, Network
from wxops.activities.record import conversion_notes, record_frame, step_h_of
from wxops.weather.criteria import map_limits
from wxops.weather.errors import DataError, InputError

__all__ = ["SimulationResult", "simulate", "n_steps", "compile_plan", "run_plan", "PlanStep",
           "PlanRun", "AlphaSource", "record_frame", "GAPS", "REASONS"]

#: how a missing step (after filling short gaps) counts (METHODS 6 Gaps)
GAPS = ("censor", "unworkable")
#: censoring reasons, in increasing precedence (METHODS 8 "Several reasons")
REASONS = ("end", "restarts", "gap")


class AlphaSource(Protocol):
    """What an alpha table offers: ``alpha(t_pop_h, op_lim)`` (``wxops.weather.alpha``)."""

    def alpha(self, t_pop_h: float, op_lim: float) -> float: ...


def n_steps(hours: float, step_h: float) -> int:
    """``ceil(hours / dt)``, immune to float noise such as ``0.3 / 0.1 = 2.9999999999999996``."""
    return int(math.ceil(round(hours / step_h, 9)))


@dataclass(frozen=True)
class PlanStep:
    """One activity compiled for a step ``dt``: kind, step counts, predecessors (plan indices)."""

    name: str
    kind: str  # "continuous" | "interruptible" | "independent"
    n_pop: int
    n_r: int
    preds: tuple[int, ...]
    criterion: Condition | None  # what decides the start (alpha-reduced for continuous)
    calendar: Calendar | None = None  # METHODS 8: usable = workable & permitted

    def key(self, perfect: bool = False) -> tuple:
        """The mask-cache key: weather condition (None in a perfect-weather run) and calendar."""
        return (None if perfect else self.criterion, self.calendar)


def _alpha_name(alpha: float | AlphaSource) -> str:
    if isinstance(alpha, (int, float)):
        return f"{float(alpha):g}"
    return str(getattr(alpha, "name", "table"))


def _start_criterion(a: Activity, alpha: float | AlphaSource | None,
                     notes: list[str], standard: str | None = None) -> Condition:
    """The condition that decides the start of ``a``: alpha-reduced for continuous activities.

    Alpha scales upper limits (``<``, ``<=``) of both the ``limits`` keys and
    the ``criterion`` expression; lower limits stay (RP-H103 8.5.3.6).
    """
    heading = a.heading_deg if a.limit_table is not None else None  # only tables use it
    node = a.criterion.node if a.criterion is not None else None
    plain = Condition(limits=a.limits, node=node, table=a.limit_table, heading_deg=heading)
    if alpha is None or a.mode != "continuous":
        return plain

    def scaled(fn) -> tuple:
        return tuple(fn(lim) for lim in a.limits), (None if node is None else map_limits(node, fn))

    if isinstance(alpha, (int, float)):
        # One number: every upper limit, and a limiting-Hs table's Hs limit.
        al = float(alpha)
        notes.append(f"{a.name}: start decision with alpha {al:g} on its upper limits")
        lims, nd = scaled(lambda lim: lim.scaled(al))
        return Condition(limits=lims, node=nd, table=a.limit_table, heading_deg=heading,
                         table_alpha=al if a.limit_table is not None else 1.0)
    from wxops.weather.alpha import get_standard

    std = get_standard(standard)
    if not std.is_weather_restricted(a.duration_h, a.reference_h):
        notes.append(f"{a.name}: no alpha (weather-unrestricted, {std.describe()})")
        return plain
    param = getattr(alpha, "parameter", "hs")

    def one(lim):
        if lim.variable != param or lim.bound != "max":
            return lim
        al = float(alpha.alpha(a.duration_h, lim.value))
        notes.append(f"{a.name}: {param} {lim.op} {lim.value:g} -> OP_WF {al * lim.value:.4g} "
                     f"(alpha {al:.4g}, T_POP {a.duration_h:g} h, table {_alpha_name(alpha)})")
        return lim.scaled(al)

    lims, nd = scaled(one)
    if a.limit_table is not None and param == "hs":
        notes.append(f"{a.name}: limiting-Hs table scaled per step by alpha(T_POP {a.duration_h:g} h, "
                     f"Hs_max), table {_alpha_name(alpha)}")
        return Condition(limits=lims, node=nd, table=a.limit_table, heading_deg=heading,
                         alpha_key=_alpha_name(alpha), t_pop_h=a.duration_h, alpha_table=alpha)
    return Condition(limits=lims, node=nd, table=a.limit_table, heading_deg=heading)


def compile_plan(network: Network, step_h: float, alpha: float | AlphaSource | None = None,
                 notes: list[str] | None = None, standard: str | None = None) -> list[PlanStep]:
    """Turn a network (topological order) into :class:`PlanStep` s for a record of step ``dt`` [h].

    ``notes`` (if given) receives one line per alpha decision. ``standard``
    (``wxops.weather.alpha.STANDARDS``, default OS-H101 2011) decides which
    activities an alpha TABLE applies to (weather-restricted ones only).
    """
    notes = notes if notes is not None else []
    pos = {a.name: i for i, a in enumerate(network.activities)}
    plan = []
    for a in network.activities:
        cal = a.calendar if a.calendar.active else None
        # A calendar without weather limits still waits: for permitted steps (METHODS 8).
        kind = a.mode if (a.weather_dependent or cal is not None) else "independent"
        plan.append(PlanStep(
            name=a.name, kind=kind, n_pop=n_steps(a.duration_h, step_h),
            n_r=n_steps(a.reference_h, step_h), preds=tuple(pos[p] for p in a.after),
            criterion=_start_criterion(a, alpha, notes, standard) if a.weather_dependent else None,
            calendar=cal,
        ))
    return plan


@dataclass
class PlanRun:
    """What :func:`run_plan` returns, one entry per start.

    Attributes
    ----------
    completion : completion step index (``N + 1`` when past the record).
    gap : a weather-dependent activity met a missing step (METHODS 6 Gaps).
    activities : per activity ``(start, end)`` step indices (when kept).
    """

    completion: np.ndarray
    gap: np.ndarray
    activities: dict[str, tuple[np.ndarray, np.ndarray]]


def run_plan(plan: list[PlanStep], masks: Callable[[tuple], StepMasks],
             start_idx: np.ndarray, n_record: int, *,
             keep_activities: bool = False, perfect: bool = False) -> PlanRun:
    """The vectorised kernel: completion step index of every start (sentinel ``N+1`` if censored).

    Parameters
    ----------
    plan : compiled activities in topological order.
    masks : :meth:`PlanStep.key` -> its :class:`StepMasks` (memoised by the caller).
    start_idx : start step indices, ``0 <= i < N``.
    n_record : ``N``, the number of steps of the record.
    keep_activities : also return each activity's ``(start, end)`` step indices.
    perfect : every step workable, the calendar kept (the reference run of ``wow``, METHODS 8).

    Gaps (METHODS 6): an interruptible activity meets a missing step when one
    lies in ``[ready, end)``; a continuous one when one lies in ``[ready, s)``
    (``[ready, N)`` when no window is found). The masks' ``known`` decides.
    """
    sent = sentinel(n_record)
    start_idx = np.asarray(start_idx, dtype=np.int64)
    ends: list[np.ndarray] = []
    acts: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    gap = np.zeros(start_idx.shape, dtype=bool)
    has_succ = np.zeros(len(plan), dtype=bool)
    for step in plan:
        if step.preds:
            has_succ[list(step.preds)] = True
            ready = functools.reduce(np.maximum, (ends[p] for p in step.preds))
        else:
            ready = start_idx
        if step.kind == "independent":
            s = ready
            e = ready + step.n_pop
            e = np.where(e > n_record, sent, e)
        elif step.kind == "continuous":
            m = masks(step.key(perfect))
            s, e = m.continuous(ready, step.n_pop, step.n_r)
            gap |= m.any_unknown(ready, s)
        else:
            m = masks(step.key(perfect))
            s, e = m.interruptible(ready, step.n_pop)
            gap |= m.any_unknown(ready, e)
        ends.append(e)
        if keep_activities:
            acts[step.name] = (s, e)
    sinks = [end for end, succ in zip(ends, has_succ) if not succ]
    completion = functools.reduce(np.maximum, sinks)
    return PlanRun(completion, gap, acts)


def base_steps(plan: list[PlanStep]) -> int:
    """Network duration in steps with every step workable: the longest path of ``n_pop``."""
    ef: list[int] = []
    for step in plan:
        ef.append(max((ef[p] for p in step.preds), default=0) + step.n_pop)
    return max(ef, default=0)


@dataclass
class SimulationResult:
    """Per-start outcome of a network simulation.

    Attributes
    ----------
    network : network name.
    method : how forecast uncertainty was treated (``record``, ``alpha ...``, ``perturbed ...``).
    step_h : record step ``dt`` [h].
    start : start times (UTC).
    end : completion times (UTC; NaT when censored).
    duration_h : ``completion - start`` [h] (NaN when censored).
    wow_h : waiting on weather [h] (NaN when censored): duration minus the duration with
        every step workable and the calendar kept (METHODS 8).
    calendar_h : the calendar's own share [h]: that perfect-weather duration minus ``base_h``.
    reason : per start, why it is censored: ``""`` (completed), ``"end"`` (the
        network cannot finish inside the record), ``"gap"`` (it met a missing
        step, METHODS 6) or ``"restarts"`` (METHODS 8); ``gap`` wins over
        ``restarts``, which wins over ``end``.
    gaps : ``censor`` (default, METHODS 6) or ``unworkable`` (missing = bad weather).
    base_h : network duration with every step workable [h].
    record_start, record_end : first and last step of the record.
    activity_steps : per activity ``(start, end)`` step indices, when asked for.
    """

    network: str
    method: str
    step_h: float
    start: pd.DatetimeIndex
    end: pd.DatetimeIndex
    duration_h: np.ndarray
    wow_h: np.ndarray
    base_h: float
    record_start: pd.Timestamp
    record_end: pd.Timestamp
    n_record: int
    activity_steps: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    reason: np.ndarray | None = None
    gaps: str = "censor"
    calendar_h: np.ndarray | None = None
    has_calendar: bool = False

    def __post_init__(self) -> None:
        if self.reason is None:
            self.reason = np.where(np.isnan(self.duration_h), "end", "")
        if self.calendar_h is None:
            self.calendar_h = np.where(np.isnan(self.duration_h), np.nan, 0.0)

    @property
    def censored(self) -> np.ndarray:
        return self.reason != ""

    def n_censored_by(self, reason: str) -> int:
        """Number of starts censored for ``reason`` (one of :data:`REASONS`)."""
        return int((self.reason == reason).sum())

    def censored_counts(self) -> dict[str, int]:
        """``n_censored`` and ``n_censored_end|gap|restarts`` (the JSON keys)."""
        out = {"n_censored": self.n_censored}
        out.update({f"n_censored_{r}": self.n_censored_by(r) for r in ("end", "gap", "restarts")})
        return out

    @property
    def n_starts(self) -> int:
        return len(self.start)

    @property
    def n_censored(self) -> int:
        return int(self.censored.sum())

    def _times(self, idx: np.ndarray) -> pd.DatetimeIndex:
        t0 = self.record_start.as_unit("ns").value
        step_ns = int(round(self.step_h * 3.6e12))
        ns = np.where(idx > self.n_record, np.iinfo(np.int64).min, t0 + idx * step_ns)
        return pd.DatetimeIndex(ns.astype("datetime64[ns]")).tz_localize("UTC")

    def per_start(self) -> pd.DataFrame:
        """One row per start: ``start``, ``end`` (NaT censored), ``duration_h``, ``wow_h``,
        ``censored`` (the reason, ``end``/``gap``/``restarts``, empty when the start completed)."""
        return pd.DataFrame({"start": self.start, "end": self.end, "duration_h": self.duration_h,
                             "wow_h": self.wow_h, "calendar_h": self.calendar_h,
                             "censored": self.reason})

    def per_activity(self) -> pd.DataFrame:
        """Long table: ``start``, ``activity``, ``activity_start``, ``activity_end`` (NaT past the record)."""
        if not self.activity_steps:
            raise ValueError("simulate(..., per_activity=True) keeps the per-activity times")
        frames = []
        for name, (s, e) in self.activity_steps.items():
            frames.append(pd.DataFrame({"start": self.start, "activity": name,
                                        "activity_start": self._times(s),
                                        "activity_end": self._times(e)}))
        out = pd.concat(frames, ignore_index=True)
        order = np.argsort(np.tile(np.arange(len(self.start)), len(frames)), kind="stable")
        return out.iloc[order].reset_index(drop=True)


def simulate(series: pd.DataFrame, network: Network, *, starts: pd.DatetimeIndex | None = None,
             alpha: float | AlphaSource | None = None, max_gap_h: float = 6.0,
             per_activity: bool = False, frame: pd.DataFrame | None = None,
             mask_cache: dict[Condition, StepMasks] | None = None,
             method: str | None = None, standard: str | None = None,
             gaps: str = "censor") -> SimulationResult:
    """Simulate ``network`` on ``series`` from every start (METHODS 6; RP-H103 8.5.3).

    Parameters
    ----------
    series : regular UTC-indexed record with canonical columns, NaN missing,
        ``attrs["step_h"]`` (as ``weather.Store.series`` returns).
    network : a validated :class:`~wxops.activities.network.Network`.
    starts : start times on the record's grid (default: every day at 00:00 UTC,
        see :func:`wxops.activities.starts.select_starts`).
    alpha : None, one number, or an alpha table (``alpha(t_pop_h, op_lim)``):
        reduces the start-decision limits of continuous activities.
    standard : which standard's weather-restricted rule (``T_R``/``T_POP``
        thresholds, ``wxops.weather.alpha.STANDARDS``) decides whether an alpha
        table applies to an activity; default OS-H101 2011. A plain number
        applies to every continuous weather-dependent activity.
    max_gap_h : gaps up to this length [h] are filled by interpolation.
    gaps : ``censor`` (default): a start whose weather-dependent activity meets
        a missing step (after filling) is censored ``gap`` (METHODS 6 Gaps);
        ``unworkable``: a missing step counts as bad weather (the old reading).
    per_activity : keep each activity's start and end.
    frame, mask_cache : a prepared :func:`record_frame` and a criterion -> masks
        cache, to reuse across calls (perturbation runs).

    Raises
    ------
    DataError : a needed variable is absent, a start is off the record, or no
        start can complete inside the record.
    """
    if len(series) == 0:
        raise DataError("the series is empty")
    if gaps not in GAPS:
        raise InputError(f"--gaps {gaps!r}: use one of {', '.join(GAPS)}")
    step_h = step_h_of(series)
    network = network.with_site(series.attrs.get("lat"), series.attrs.get("lon"),
                                series.attrs.get("site"))
    if frame is None:
        frame = record_frame(series, network, max_gap_h=max_gap_h)
    n = len(frame)
    idx = series.index
    if n > 1 and (idx[-1] - idx[0]) != (n - 1) * pd.Timedelta(hours=step_h):
        raise DataError(f"the series is not on a regular {step_h:g} h grid ({n} rows from {idx[0]} "
                        f"to {idx[-1]}): give it regular (wxops.weather.timeaxis.regularize)")
    if starts is None:
        from wxops.activities.starts import select_starts

        starts = select_starts(idx)
    start_idx = _start_indices(idx, starts, step_h)
    cache = mask_cache if mask_cache is not None else {}

    def masks(key: tuple) -> StepMasks:
        m = cache.get(key)
        if m is None:
            cond, cal = key
            w = workable(cond, frame) if cond is not None else np.ones(n, dtype=bool)
            if cal is not None:
                w = w & permitted_steps(cal)
            k = known(cond, frame) if cond is not None and gaps == "censor" else None
            m = cache[key] = StepMasks(w, k)
        return m

    perm_cache: dict[Calendar, np.ndarray] = {}

    def permitted_steps(cal: Calendar) -> np.ndarray:
        p = perm_cache.get(cal)
        if p is None:
            p = perm_cache[cal] = permitted(cal, idx, step_h)
        return p

    notes: list[str] = conversion_notes(network, frame)
    plan = compile_plan(network, step_h, alpha, notes, standard)
    if gaps == "unworkable":
        notes.append("missing data counted as bad weather (--gaps unworkable): a start that waits "
                     "through a gap is not censored")
    run = run_plan(plan, masks, start_idx, n, keep_activities=per_activity)
    completion = run.completion
    base = base_steps(plan)
    # wow excludes calendar time: the reference is the run with every step workable and the
    # calendar kept (no maximum wait); calendar_h is that run's excess over the plain base.
    if any(step.calendar is not None for step in plan):
        perfect = run_plan(plan, masks, start_idx, n, perfect=True).completion
        cal_steps = np.where(perfect > n, np.nan, (perfect - start_idx).astype(float))
        for cal in {step.calendar for step in plan if step.calendar is not None}:
            notes.append(f"calendar: {cal.describe()} (wow excludes calendar time; calendar_h "
                         "reported apart)")
    else:
        perfect = np.full(start_idx.shape, 0, dtype=np.int64)
        cal_steps = np.full(start_idx.shape, float(base))
    reason = np.where(run.gap, "gap", np.where((completion > n) | (perfect > n), "end", ""))
    cens = reason != ""
    dur_steps = (completion - start_idx).astype(float)
    dur_steps[cens] = np.nan
    res = SimulationResult(
        network=network.name,
        method=method or ("record" if alpha is None else
                          f"alpha {_alpha_name(alpha)} on the start decision of continuous activities"),
        step_h=step_h, start=pd.DatetimeIndex(starts), end=pd.DatetimeIndex([]),
        duration_h=dur_steps * step_h, wow_h=(dur_steps - cal_steps) * step_h, base_h=base * step_h,
        record_start=idx[0], record_end=idx[-1], n_record=n, activity_steps=run.activities,
        notes=notes, reason=reason, gaps=gaps,
        calendar_h=np.where(cens, np.nan, cal_steps - base) * step_h,
        has_calendar=any(step.calendar is not None for step in plan),
    )
    res.end = res._times(np.where(cens, sentinel(n), completion))
    if cens.all():
        span = f"{idx[0]:%Y-%m-%d %H:%M} to {idx[-1]:%Y-%m-%d %H:%M} ({n} steps of {step_h:g} h)"
        why = ", ".join(f"{k} {v}" for k, v in res.censored_counts().items()
                        if k != "n_censored" and v)
        raise DataError(f"no start can complete network {network.name!r} inside the record "
                        f"{span}: all {len(start_idx)} starts are censored ({why.replace('n_censored_', '')}; "
                        f"the network needs at least {base * step_h:g} h plus its weather windows): "
                        "the series is too short or its gaps too long for this network")
    return res


def _start_indices(index: pd.DatetimeIndex, starts: pd.DatetimeIndex, step_h: float) -> np.ndarray:
    t0 = index[0]
    rel = (pd.DatetimeIndex(starts) - t0) / pd.Timedelta(hours=step_h)
    rel = np.asarray(rel, dtype=float)
    k = np.rint(rel).astype(np.int64)
    bad = (np.abs(rel - k) > 1e-9) | (k < 0) | (k >= len(index))
    if bad.any():
        first = pd.DatetimeIndex(starts)[np.flatnonzero(bad)[0]]
        raise DataError(f"start {first} is not a step of the record "
                        f"({index[0]} to {index[-1]}, step {step_h:g} h)")
    return k
