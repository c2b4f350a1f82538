"""The vectorised kernel: every start of a compiled plan at once, restarts as bounded rounds.

:func:`run_plan` takes the :class:`~wxops.activities.plan.PlanStep` s of a network and the
masks of their conditions (:class:`~wxops.activities.masks.StepMasks`) and returns the
completion step of every start (docs/methods.md 6), the gap flags (docs/methods.md 6 Gaps)
and the starts that ran out of restarts (docs/methods.md 8). :func:`_advance` moves one plan
step forward for the starts whose predecessors are done; :func:`run_plan` holds the rounds
and the restart bookkeeping. No Python loop runs over time steps or starts.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from wxops.activities.masks import StepMasks, sentinel
from wxops.activities.plan import PlanStep

__all__ = ["PlanRun", "run_plan"]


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
    gap_step, gap_activity : per gap-censored start, the earliest missing step met and the
        plan step (activity, or a group's first member) that met it (``-1`` / ``""`` else).
    """

    completion: np.ndarray
    gap: np.ndarray
    activities: dict[str, tuple[np.ndarray, np.ndarray]]
    restarts: np.ndarray
    attempts: dict[str, list[tuple[np.ndarray, int, np.ndarray, np.ndarray]]] = field(
        default_factory=dict
    )
    gap_step: np.ndarray | None = None
    gap_activity: np.ndarray | None = None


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


def _advance(
    st: PlanStep,
    ready: np.ndarray,
    masks: Callable[[tuple], StepMasks],
    perfect: bool,
    n_wait: int | None,
    group_cache: dict[tuple, _GroupMasks],
    n_record: int,
) -> tuple[dict[str, tuple[np.ndarray, np.ndarray]], np.ndarray, np.ndarray | None]:
    """One plan step for the starts ready at ``ready`` (docs/methods.md 6 and 8).

    Returns ``{activity: (start, end)}`` step indices (the group's members each), the
    starts whose wait timed out, and per start the first missing step met (the gap rule of
    :func:`run_plan`; ``-1`` where none; None for a weather-independent step, which meets
    none).
    """
    sent = sentinel(n_record)
    timed = np.zeros(ready.size, dtype=bool)
    out: dict[str, tuple[np.ndarray, np.ndarray]]
    if st.kind == "independent":
        sv = ready
        ev = np.where(ready + st.n_pop > n_record, sent, ready + st.n_pop)
        out = {st.name: (sv, ev)}
        met_gap = None  # it goes on through missing weather
    elif st.kind == "interruptible":
        m = masks(st.key(perfect))
        sv, ev = m.interruptible(ready, st.n_pop)
        met_gap = m.first_unknown(ready, ev)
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
        met_gap = m.first_unknown(ready, last)
        ok = s0 != sent
        mem = st.members if st.kind == "group" else (st,)
        out = {}
        for mb, o in zip(mem, offs):
            sv = np.where(ok, s0 + o, sent)
            out[mb.name] = (sv, np.where(ok, sv + mb.n_pop, sent))
    return out, timed, met_gap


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
    gap_step = np.full(n_s, -1, dtype=np.int64)
    gap_act = np.full(n_s, "", dtype=object)
    dead = np.zeros(n_s, dtype=bool)  # censored `restarts`
    group_cache: dict[tuple, _GroupMasks] = {}
    restarts = [st.restart for st in plan if st.restart is not None and not perfect]
    max_rounds = 1 + sum(r[2] + 1 for r in restarts)  # r[2]: that step's max_restarts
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
            n_wait = None if perfect else st.n_wait
            out, timed, met_gap = _advance(st, ready, masks, perfect, n_wait, group_cache, n_record)
            if met_gap is not None and (met_gap >= 0).any():
                _note_gap(met_gap, idx, st.name, gap, gap_step, gap_act)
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
                assert not isinstance(idx, slice)  # made an index array above when timed.any()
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
                # a target ready past the record's end is censored `end` (the sentinel), not an index
                ov[again] = np.minimum(abandon[~over] + n_delay, sent)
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
    return PlanRun(
        completion, gap, acts, dead, attempts if keep_activities else {}, gap_step, gap_act
    )


def _note_gap(
    met: np.ndarray,
    idx: slice | np.ndarray,
    name: str,
    gap: np.ndarray,
    gap_step: np.ndarray,
    gap_act: np.ndarray,
) -> None:
    """Flag the starts ``idx`` whose step ``name`` met a missing step ``met`` (>= 0); keep the
    earliest such step and the activity that met it (docs/methods.md 6 Gaps)."""
    pos = np.arange(gap.size)[idx]
    hit = met >= 0
    p, m = pos[hit], met[hit]
    earlier = (gap_step[p] < 0) | (m < gap_step[p])
    gap[p] = True
    gap_step[p[earlier]] = m[earlier]
    gap_act[p[earlier]] = name
