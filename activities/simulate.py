"""Simulate an activity network against a weather record for every start at once (RP-H103 8.5.3).

Discrete rules (docs/methods.md 6, series of regular step ``dt``, all times on steps):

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
  present after filling gaps up to ``max_gap_h`` (docs/methods.md 1.3): a longer gap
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
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np
import pandas as pd

from wxops.activities.calendar import Calendar, permitted
from wxops.activities.masks import Condition, StepMasks, known, sentinel, workable
from wxops.activities.network import Activity, Network
from wxops.activities.record import conversion_notes, record_frame, step_h_of
from wxops.weather.criteria import Limit, map_limits
from wxops.weather.errors import DataError, InputError

__all__ = [
    "SimulationResult",
    "simulate",
    "n_steps",
    "compile_plan",
    "run_plan",
    "PlanStep",
    "PlanRun",
    "AlphaSource",
    "record_frame",
    "GAPS",
    "REASONS",
]

#: how a missing step (after filling short gaps) counts (docs/methods.md 6 Gaps)
GAPS = ("censor", "unworkable")
#: censoring reasons, in increasing precedence (docs/methods.md 8 "Several reasons")
REASONS = ("end", "restarts", "gap")


class AlphaSource(Protocol):
    """What an alpha table offers: ``alpha(t_pop_h, op_lim)`` (``wxops.weather.alpha``)."""

    def alpha(self, t_pop_h: float, op_lim: float) -> float: ...


def wind_column(z_m: float) -> str:
    """Canonical name of the wind speed at ``z`` m: ``wind_speed_100m`` (``wind_speed`` is 10 m)."""
    return f"wind_speed_{z_m:g}m".replace(".", "p")


def add_wind_heights(
    frame: pd.DataFrame, series: pd.DataFrame, network: Network, notes: list[str]
) -> pd.DataFrame:
    """Columns ``wind_speed_<z>m`` for every ``wind_height_m`` of the network (docs/methods.md 8).

    The dataset's own wind at that height where it holds one; otherwise the
    10 m wind extrapolated with the network's profile: power law
    ``U(z) = U10 (z/10)^a`` or log law ``U(z) = U10 ln(z/z0) / ln(10/z0)``.
    Each choice is stated in ``notes``; where the dataset holds both heights,
    the exponent they imply (median of ``ln(Uz/U10)/ln(z/10)``) is stated too.
    """
    heights = sorted({a.wind_height_m for a in network.activities if a.wind_height_m is not None})
    if not heights:
        return frame
    out = frame.copy()
    out.attrs = dict(frame.attrs)
    law, par = network.wind_profile
    for z in heights:
        col = wind_column(z)
        if col in out.columns:
            continue
        if col in series.columns and series[col].notna().any():
            from wxops.weather.gaps import fill_frame_gaps

            max_gap_h = float(frame.attrs.get("max_gap_h", 6.0))
            out[col] = fill_frame_gaps(series[[col]], [col], step_h_of(series), max_gap_h)[
                col
            ].to_numpy()
            msg = f"wind at {z:g} m: the dataset's own {col}"
            if "wind_speed" in series.columns:
                u10 = series["wind_speed"].to_numpy(dtype=float)
                uz = series[col].to_numpy(dtype=float)
                with np.errstate(divide="ignore", invalid="ignore"):
                    a = np.log(uz / u10) / np.log(z / 10.0)
                a = a[np.isfinite(a)]
                if a.size and z != 10:
                    msg += (
                        f" (with the 10 m wind it implies a power-law exponent {np.median(a):.3f})"
                    )
            notes.append(msg)
            continue
        u10 = out["wind_speed"].to_numpy(dtype=float)
        if law == "power":
            f = (z / 10.0) ** par
            notes.append(
                f"wind at {z:g} m: power law from the 10 m wind, exponent {par:g} "
                f"(U{z:g} = {f:.4g} U10)"
            )
        else:
            f = math.log(z / par) / math.log(10.0 / par)
            notes.append(
                f"wind at {z:g} m: log law from the 10 m wind, z0 {par:g} m (U{z:g} = {f:.4g} U10)"
            )
        out[col] = u10 * f
    return out


def n_steps(hours: float, step_h: float) -> int:
    """``ceil(hours / dt)``, immune to float noise such as ``0.3 / 0.1 = 2.9999999999999996``."""
    return int(math.ceil(round(hours / step_h, 9)))


@dataclass(frozen=True)
class PlanStep:
    """One activity (or back-to-back group) compiled for a step ``dt``.

    ``preds`` are activity names. A ``group`` step holds its members (each a
    continuous or independent PlanStep); ``n_wait`` is ``ceil(max_wait_h/dt)``;
    ``restart`` is ``(target, n_delay, max_restarts, rerun names)`` (docs/methods.md 8).
    """

    name: str
    kind: str  # "continuous" | "interruptible" | "independent" | "group"
    n_pop: int
    n_r: int
    preds: tuple[str, ...]
    criterion: Condition | None  # what decides the start (alpha-reduced for continuous)
    calendar: Calendar | None = None  # docs/methods.md 8: usable = workable & permitted
    members: tuple[PlanStep, ...] = ()
    n_wait: int | None = None
    restart: tuple[str, int, int, frozenset[str]] | None = None
    max_restarts: int = 10

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.members) if self.members else (self.name,)

    def key(self, perfect: bool = False) -> tuple:
        """The mask-cache key: weather condition (None in a perfect-weather run) and calendar."""
        return (None if perfect else self.criterion, self.calendar)


def _alpha_name(alpha: float | AlphaSource) -> str:
    if isinstance(alpha, (int, float)):
        return f"{float(alpha):g}"
    return str(getattr(alpha, "name", "table"))


def _start_criterion(
    a: Activity, alpha: float | AlphaSource | None, notes: list[str], standard: str | None = None
) -> Condition:
    """The condition that decides the start of ``a``: alpha-reduced for continuous activities.

    Alpha scales upper limits (``<``, ``<=``) of both the ``limits`` keys and
    the ``criterion`` expression; lower limits stay (RP-H103 8.5.3.6).
    """
    heading = a.heading_deg if a.limit_table is not None else None  # only tables use it
    node = a.criterion.node if a.criterion is not None else None
    lims0 = a.limits
    if a.wind_height_m is not None:  # docs/methods.md 8: the wind limit holds at the stated height
        col = wind_column(a.wind_height_m)

        def at_height(lim):
            return Limit(col, lim.op, lim.value) if lim.variable == "wind_speed" else lim

        lims0 = tuple(at_height(lim) for lim in lims0)
        node = None if node is None else map_limits(node, at_height)
    a = replace(a, limits=lims0)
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
        return Condition(
            limits=lims,
            node=nd,
            table=a.limit_table,
            heading_deg=heading,
            table_alpha=al if a.limit_table is not None else 1.0,
        )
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
        notes.append(
            f"{a.name}: {param} {lim.op} {lim.value:g} -> OP_WF {al * lim.value:.4g} "
            f"(alpha {al:.4g}, T_POP {a.duration_h:g} h, table {_alpha_name(alpha)})"
        )
        return lim.scaled(al)

    lims, nd = scaled(one)
    if a.limit_table is not None and param == "hs":
        notes.append(
            f"{a.name}: limiting-Hs table scaled per step by alpha(T_POP {a.duration_h:g} h, "
            f"Hs_max), table {_alpha_name(alpha)}"
        )
        return Condition(
            limits=lims,
            node=nd,
            table=a.limit_table,
            heading_deg=heading,
            alpha_key=_alpha_name(alpha),
            t_pop_h=a.duration_h,
            alpha_table=alpha,
        )
    return Condition(limits=lims, node=nd, table=a.limit_table, heading_deg=heading)


def compile_plan(
    network: Network,
    step_h: float,
    alpha: float | AlphaSource | None = None,
    notes: list[str] | None = None,
    standard: str | None = None,
) -> list[PlanStep]:
    """Turn a network (topological order) into :class:`PlanStep` s for a record of step ``dt`` [h].

    ``notes`` (if given) receives one line per alpha decision. ``standard``
    (``wxops.weather.alpha.STANDARDS``, default OS-H101 2011) decides which
    activities an alpha TABLE applies to (weather-restricted ones only).
    """
    notes = notes if notes is not None else []
    single: dict[str, PlanStep] = {}
    for a in network.activities:
        cal = a.calendar if a.calendar.active else None
        # A calendar without weather limits still waits: for permitted steps (docs/methods.md 8).
        kind = a.mode if (a.weather_dependent or cal is not None) else "independent"
        restart = None
        if a.on_timeout is not None:
            restart = (
                a.on_timeout,
                n_steps(a.restart_delay_h, step_h),
                a.max_restarts,
                frozenset(network.rerun(a.name)),
            )
        single[a.name] = PlanStep(
            name=a.name,
            kind=kind,
            n_pop=n_steps(a.duration_h, step_h),
            n_r=n_steps(a.reference_h, step_h),
            preds=tuple(a.after),
            criterion=_start_criterion(a, alpha, notes, standard) if a.weather_dependent else None,
            calendar=cal,
            n_wait=None if a.max_wait_h is None else n_steps(a.max_wait_h, step_h),
            restart=restart,
            max_restarts=a.max_restarts,
        )
    first_of = {g[0]: g for g in network.groups()}
    in_group = {n for g in first_of.values() for n in g}
    plan = []
    for a in network.activities:
        if a.name in first_of:
            mem = tuple(single[n] for n in first_of[a.name])
            head = mem[0]
            plan.append(
                PlanStep(
                    name=head.name,
                    kind="group",
                    n_pop=sum(m.n_pop for m in mem),
                    n_r=0,
                    preds=head.preds,
                    criterion=None,
                    members=mem,
                    n_wait=head.n_wait,
                    restart=head.restart,
                    max_restarts=head.max_restarts,
                )
            )
        elif a.name not in in_group:
            plan.append(single[a.name])
    return plan


@dataclass
class PlanRun:
    """What :func:`run_plan` returns, one entry per start.

    Attributes
    ----------
    completion : completion step index (``N + 1`` when past the record).
    gap : a weather-dependent activity met a missing step (docs/methods.md 6 Gaps).
    restarts : the start ran out of restarts, or timed out without ``on_timeout`` (docs/methods.md 8).
    activities : per activity ``(start, end)`` step indices of its last attempt (when kept).
    attempts : per activity, the attempts as ``(start positions, attempt no., start, end)``.
    """

    completion: np.ndarray
    gap: np.ndarray
    activities: dict[str, tuple[np.ndarray, np.ndarray]]
    restarts: np.ndarray | None = None
    attempts: dict[str, list[tuple[np.ndarray, int, np.ndarray, np.ndarray]]] = field(
        default_factory=dict
    )


class _GroupMasks:
    """Joint window of a back-to-back group (docs/methods.md 8): ``s`` begins it when every member ``i``
    has its own ``n_r,i`` usable steps from ``s + o_i``; one mask, so the same next-window lookup."""

    def __init__(self, members: list[tuple[StepMasks | None, int, int]], n: int):
        g = np.ones(n, dtype=bool)
        k = np.ones(n, dtype=bool)
        for m, n_r, o in members:  # a loop over members, not steps
            if m is None:  # weather independent: any n_r steps inside the record
                b = np.zeros(n, dtype=bool)
                b[: max(n - n_r + 1, 0)] = True
            else:
                b = np.zeros(n, dtype=bool)
                b[m.begins(n_r)] = True
                if m.known is not None:
                    k &= m.known  # docs/methods.md 8 Gaps in groups: at the candidate start steps
            sh = np.zeros(n, dtype=bool)
            if o < n:
                sh[: n - o] = b[o:]
            g &= sh
        self.m = StepMasks(g, None if k.all() else k)


def _timeouts(
    s: np.ndarray, ready: np.ndarray, n_wait: int, span: int, n: int
) -> tuple[np.ndarray, np.ndarray]:
    """(timed out, undecidable): no window among candidates ``ready .. ready + n_w``.

    The wait is decided only when every candidate's window lies inside the
    record (``ready + n_w + span <= N``); otherwise it is censored ``end``.
    """
    late = s > ready + n_wait
    decided = ready + n_wait + span <= n
    return late & decided, late & ~decided


def run_plan(
    plan: list[PlanStep],
    masks: Callable[[tuple], StepMasks],
    start_idx: np.ndarray,
    n_record: int,
    *,
    keep_activities: bool = False,
    perfect: bool = False,
) -> PlanRun:
    """The vectorised kernel: completion step index of every start (sentinel ``N+1`` if censored).

    Parameters
    ----------
    plan : compiled activities (and groups) in topological order.
    masks : :meth:`PlanStep.key` -> its :class:`StepMasks` (memoised by the caller).
    start_idx : start step indices, ``0 <= i < N``.
    n_record : ``N``, the number of steps of the record.
    keep_activities : also return each activity's ``(start, end)`` step indices and attempts.
    perfect : every step workable, the calendar kept and no maximum wait (the reference run
        of ``wow``, docs/methods.md 8).

    Gaps (docs/methods.md 6): an interruptible activity meets a missing step when one
    lies in ``[ready, end)``; a continuous one (or group) when one lies in
    ``[ready, s)`` (``[ready, N)`` when no window is found; ``[ready, ready + n_w]``
    for a wait that times out).

    Restarts (docs/methods.md 8) are a bounded fixed-point iteration: a round computes,
    over all starts at once, every step whose predecessors are final for that
    start; a timeout makes the activities on the paths from its target to it
    non-final again, the target ready at the abandon time plus the delay. Each
    round is vectorised over the starts; rounds are bounded by the restart counts.
    """
    sent = sentinel(n_record)
    start_idx = np.asarray(start_idx, dtype=np.int64)
    n_s = start_idx.size
    ends: dict[str, np.ndarray] = {}
    begins: dict[str, np.ndarray] = {}
    final: dict[str, np.ndarray] = {st.name: np.zeros(n_s, dtype=bool) for st in plan}
    step_of = {nm: st.name for st in plan for nm in st.names}
    for st in plan:
        for nm in st.names:
            ends[nm] = np.full(n_s, sent, dtype=np.int64)
            begins[nm] = np.full(n_s, sent, dtype=np.int64)
    override: dict[str, np.ndarray] = {}
    counts: dict[str, np.ndarray] = {}
    attempt_no: dict[str, np.ndarray] = {st.name: np.zeros(n_s, dtype=np.int64) for st in plan}
    attempts: dict[str, list] = {nm: [] for st in plan for nm in st.names}
    gap = np.zeros(n_s, dtype=bool)
    dead = np.zeros(n_s, dtype=bool)  # censored `restarts`
    group_cache: dict[tuple, _GroupMasks] = {}
    restart_steps = [st for st in plan if st.restart is not None and not perfect]
    max_rounds = 1 + sum(st.restart[2] + 1 for st in restart_steps)
    for _round in range(max_rounds + 1):
        progressed = False
        for st in plan:
            act = ~final[st.name] & ~dead
            for p in st.preds:
                act &= final[step_of[p]]
            if not act.any():
                continue
            progressed = True
            # every start at once (the first round, mostly): slices, not gathers
            idx = slice(None) if act.all() else np.flatnonzero(act)
            if st.preds:
                ready = functools.reduce(np.maximum, (ends[p][idx] for p in st.preds))
            else:
                ready = start_idx[idx]
            if st.name in override:
                ov = override[st.name][idx]
                ready = np.where(ov >= 0, ov, ready)
            timed = np.zeros(ready.size, dtype=bool)
            n_wait = None if perfect else st.n_wait
            if st.kind == "independent":
                sv = ready
                ev = np.where(ready + st.n_pop > n_record, sent, ready + st.n_pop)
                out = {st.name: (sv, ev)}
            elif st.kind == "interruptible":
                m = masks(st.key(perfect))
                sv, ev = m.interruptible(ready, st.n_pop)
                gap[idx] |= m.any_unknown(ready, ev)
                out = {st.name: (sv, ev)}
            else:
                if st.kind == "group":
                    gkey = tuple(
                        (mb.key(perfect) if mb.kind != "independent" else None, mb.n_r, mb.n_pop)
                        for mb in st.members
                    )  # n_pop sets the offsets
                    gm = group_cache.get(gkey)
                    if gm is None:
                        offs = np.cumsum([0] + [mb.n_pop for mb in st.members[:-1]])
                        gm = group_cache[gkey] = _GroupMasks(
                            [
                                (
                                    masks(mb.key(perfect)) if mb.kind != "independent" else None,
                                    mb.n_r,
                                    int(o),
                                )
                                for mb, o in zip(st.members, offs)
                            ],
                            n_record,
                        )
                    m = gm.m
                    s0 = m.next_window_at(ready, 1)
                    offs = np.cumsum([0] + [mb.n_pop for mb in st.members[:-1]])
                    span = int(max(o + mb.n_r for o, mb in zip(offs, st.members)))
                else:
                    m = masks(st.key(perfect))
                    s0 = m.next_window_at(ready, st.n_r)
                    offs, span = np.array([0]), st.n_r
                if n_wait is not None:
                    timed, undecided = _timeouts(s0, ready, n_wait, span, n_record)
                    s0 = np.where(undecided, sent, s0)
                    last = np.where(timed, ready + n_wait + 1, s0)
                else:
                    last = s0
                gap[idx] |= m.any_unknown(ready, last)
                ok = s0 != sent
                mem = st.members if st.kind == "group" else (st,)
                out = {}
                for mb, o in zip(mem, offs):
                    sv = np.where(ok, s0 + o, sent)
                    out[mb.name] = (sv, np.where(ok, sv + mb.n_pop, sent))
            attempt_no[st.name][idx] += 1
            for nm, (sv, ev) in out.items():
                begins[nm][idx] = sv
                ends[nm][idx] = np.where(timed, sent, ev) if timed.any() else ev
                if keep_activities:  # an abandoned attempt never started: no start, no end
                    pos = np.arange(n_s) if isinstance(idx, slice) else idx
                    attempts[nm].append(
                        (
                            pos,
                            attempt_no[st.name][idx].copy(),
                            np.where(timed, sent, sv),
                            np.where(timed, sent, ev),
                        )
                    )
            if isinstance(idx, slice):
                idx = np.arange(n_s) if timed.any() else idx
            if isinstance(idx, slice):
                final[st.name][:] = True
            else:
                final[st.name][idx[~timed]] = True
            if timed.any():
                tidx = idx[timed]
                abandon = ready[timed] + n_wait
                if st.restart is None:
                    dead[tidx] = True  # the first timeout without on_timeout censors (restarts)
                    continue
                target, n_delay, max_r, rerun = st.restart
                c = counts.setdefault(st.name, np.zeros(n_s, dtype=np.int64))
                c[tidx] += 1
                over = c[tidx] > max_r
                dead[tidx[over]] = True
                again = tidx[~over]
                for nm in rerun:  # the paths from the target to this step run again
                    final[step_of[nm]][again] = False
                ov = override.setdefault(step_of[target], np.full(n_s, -1, dtype=np.int64))
                ov[again] = abandon[~over] + n_delay
        if not progressed:
            break
    sinks = set(step_of) - {p for st in plan for p in st.preds}
    completion = functools.reduce(np.maximum, (ends[nm] for nm in sorted(sinks)))
    completion = np.where(dead, sent, completion)
    acts = (
        {nm: (np.where(dead, sent, begins[nm]), np.where(dead, sent, ends[nm])) for nm in step_of}
        if keep_activities
        else {}
    )
    return PlanRun(completion, gap, acts, dead, attempts if keep_activities else {})


def base_steps(plan: list[PlanStep]) -> int:
    """Network duration in steps with every step workable: the longest path of ``n_pop``."""
    ef: dict[str, int] = {}
    for step in plan:
        t = max((ef[p] for p in step.preds), default=0)
        for mb in step.members or (step,):
            t += mb.n_pop
            ef[mb.name] = t
    return max(ef.values(), default=0)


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
        every step workable and the calendar kept (docs/methods.md 8).
    calendar_h : the calendar's own share [h]: that perfect-weather duration minus ``base_h``.
    reason : per start, why it is censored: ``""`` (completed), ``"end"`` (the
        network cannot finish inside the record), ``"gap"`` (it met a missing
        step, docs/methods.md 6) or ``"restarts"`` (docs/methods.md 8); ``gap`` wins over
        ``restarts``, which wins over ``end``.
    gaps : ``censor`` (default, docs/methods.md 6) or ``unworkable`` (missing = bad weather).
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
    activity_attempts: dict[str, list] = field(default_factory=dict)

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
        return pd.DataFrame(
            {
                "start": self.start,
                "end": self.end,
                "duration_h": self.duration_h,
                "wow_h": self.wow_h,
                "calendar_h": self.calendar_h,
                "censored": self.reason,
            }
        )

    def per_activity(self) -> pd.DataFrame:
        """Long table, one row per attempt: ``start``, ``activity``, ``attempt`` (1, 2, ... after
        restarts, docs/methods.md 8), ``activity_start``, ``activity_end`` (NaT past the record, and for
        an abandoned attempt, which never started). Ordered by start, activity, attempt."""
        if not self.activity_steps:
            raise ValueError("simulate(..., per_activity=True) keeps the per-activity times")
        frames = []
        order = {name: k for k, name in enumerate(self.activity_steps)}
        for name, parts in self.activity_attempts.items():
            for idx, no, s, e in parts:
                frames.append(
                    pd.DataFrame(
                        {
                            "pos": idx,
                            "act": order[name],
                            "activity": name,
                            "attempt": no,
                            "activity_start": self._times(s),
                            "activity_end": self._times(e),
                        }
                    )
                )
        out = pd.concat(frames, ignore_index=True)
        out = out.sort_values(["pos", "act", "attempt"], kind="stable").reset_index(drop=True)
        out.insert(0, "start", self.start[out["pos"].to_numpy()])
        return out.drop(columns=["pos", "act"])


def simulate(
    series: pd.DataFrame,
    network: Network,
    *,
    starts: pd.DatetimeIndex | None = None,
    alpha: float | AlphaSource | None = None,
    max_gap_h: float = 6.0,
    per_activity: bool = False,
    frame: pd.DataFrame | None = None,
    mask_cache: dict[Condition, StepMasks] | None = None,
    method: str | None = None,
    standard: str | None = None,
    gaps: str = "censor",
) -> SimulationResult:
    """Simulate ``network`` on ``series`` from every start (docs/methods.md 6; RP-H103 8.5.3).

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
        a missing step (after filling) is censored ``gap`` (docs/methods.md 6 Gaps);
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
    network = network.with_site(
        series.attrs.get("lat"), series.attrs.get("lon"), series.attrs.get("site")
    )
    if frame is None:
        frame = record_frame(series, network, max_gap_h=max_gap_h)
    n = len(frame)
    idx = series.index
    if n > 1 and (idx[-1] - idx[0]) != (n - 1) * pd.Timedelta(hours=step_h):
        raise DataError(
            f"the series is not on a regular {step_h:g} h grid ({n} rows from {idx[0]} "
            f"to {idx[-1]}): give it regular (wxops.weather.timeaxis.regularize)"
        )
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

    def permitted_steps(cal: Calendar) -> np.ndarray:
        # kept in the mask cache too, so perturbation runs reuse the calendar masks
        p = cache.get(("permitted", cal))
        if p is None:
            p = cache[("permitted", cal)] = permitted(cal, idx, step_h)
        return p

    notes: list[str] = conversion_notes(network, frame)
    frame = add_wind_heights(frame, series, network, notes)
    plan = compile_plan(network, step_h, alpha, notes, standard)
    if gaps == "unworkable":
        notes.append(
            "missing data counted as bad weather (--gaps unworkable): a start that waits "
            "through a gap is not censored"
        )
    run = run_plan(plan, masks, start_idx, n, keep_activities=per_activity)
    completion = run.completion
    base = base_steps(plan)
    # wow excludes calendar time: the reference is the run with every step workable and the
    # calendar kept (no maximum wait); calendar_h is that run's excess over the plain base.
    # calendars of every activity, group members included
    calendars = [
        mb.calendar for step in plan for mb in (step.members or (step,)) if mb.calendar is not None
    ]
    if calendars:
        perfect = run_plan(plan, masks, start_idx, n, perfect=True).completion
        cal_steps = np.where(perfect > n, np.nan, (perfect - start_idx).astype(float))
        for cal in dict.fromkeys(calendars):
            notes.append(
                f"calendar: {cal.describe()} (wow excludes calendar time; calendar_h "
                "reported apart)"
            )
    else:
        perfect = np.full(start_idx.shape, 0, dtype=np.int64)
        cal_steps = np.full(start_idx.shape, float(base))
    reason = np.where(
        run.gap,
        "gap",
        np.where(run.restarts, "restarts", np.where((completion > n) | (perfect > n), "end", "")),
    )
    cens = reason != ""
    dur_steps = (completion - start_idx).astype(float)
    dur_steps[cens] = np.nan
    res = SimulationResult(
        network=network.name,
        method=method
        or (
            "record"
            if alpha is None
            else f"alpha {_alpha_name(alpha)} on the start decision of continuous activities"
        ),
        step_h=step_h,
        start=pd.DatetimeIndex(starts),
        end=pd.DatetimeIndex([]),
        duration_h=dur_steps * step_h,
        wow_h=(dur_steps - cal_steps) * step_h,
        base_h=base * step_h,
        record_start=idx[0],
        record_end=idx[-1],
        n_record=n,
        activity_steps=run.activities,
        notes=notes,
        reason=reason,
        gaps=gaps,
        calendar_h=np.where(cens, np.nan, cal_steps - base) * step_h,
        has_calendar=bool(calendars),
        activity_attempts=run.attempts,
    )
    res.end = res._times(np.where(cens, sentinel(n), completion))
    if cens.all():
        span = f"{idx[0]:%Y-%m-%d %H:%M} to {idx[-1]:%Y-%m-%d %H:%M} ({n} steps of {step_h:g} h)"
        why = ", ".join(
            f"{k} {v}" for k, v in res.censored_counts().items() if k != "n_censored" and v
        )
        raise DataError(
            f"no start can complete network {network.name!r} inside the record "
            f"{span}: all {len(start_idx)} starts are censored ({why.replace('n_censored_', '')}; "
            f"the network needs at least {base * step_h:g} h plus its weather windows): "
            "the series is too short or its gaps too long for this network"
        )
    return res


def _start_indices(index: pd.DatetimeIndex, starts: pd.DatetimeIndex, step_h: float) -> np.ndarray:
    t0 = index[0]
    rel = (pd.DatetimeIndex(starts) - t0) / pd.Timedelta(hours=step_h)
    rel = np.asarray(rel, dtype=float)
    k = np.rint(rel).astype(np.int64)
    bad = (np.abs(rel - k) > 1e-9) | (k < 0) | (k >= len(index))
    if bad.any():
        first = pd.DatetimeIndex(starts)[np.flatnonzero(bad)[0]]
        raise DataError(
            f"start {first} is not a step of the record "
            f"({index[0]} to {index[-1]}, step {step_h:g} h)"
        )
    return k
