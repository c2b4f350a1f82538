"""The decision kernel: every start of a compiled plan decided on forecasts (docs/methods.md 13).

Per plan step the truth side is precomputed once over the record (realisation
independent, :class:`StepTruth`): the step's true window (for lost opportunity),
the first step at which a true value reaches ``OP_LIM`` if the step starts at
``s`` (the exceedance), the missing steps. Per realisation the forecast side is
one GO mask and one no-forecast mask over the candidate steps
(:func:`decision_masks`): the latest issue at or before ``s - decision_lead`` is a
``searchsorted``, the window test a difference of cumulative sums of the
forecast's bad steps along the lead. The kernel (:func:`run_decided`) then
finds the next GO with the next-event arrays of :mod:`wxops.weather.kernels`
and looks the exceedance up on the truth, over all starts at once; aborted
attempts are rounds over the starts still going (each round moves every one of
them forward at least one step), never a loop over steps or starts.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from wxops.activities.calendar import Calendar
from wxops.activities.decide.forecasts import ForecastSet
from wxops.activities.masks import Condition, StepMasks, sentinel, workable
from wxops.activities.plan import PlanStep
from wxops.activities.plan_run import _advance, _GroupMasks
from wxops.weather.choices import GONOGO_RULES, ON_EXCEED, check_choice
from wxops.weather.errors import ConfigError, InputError
from wxops.weather.kernels import next_index

__all__ = [
    "DecisionRule",
    "StepTruth",
    "StepDecision",
    "DecidedRun",
    "step_truths",
    "decision_masks",
    "run_decided",
    "decided_steps",
]


@dataclass(frozen=True)
class DecisionRule:
    """How a crew decides on a forecast (docs/methods.md 7, 11, 13).

    Attributes
    ----------
    rule : ``alpha`` (every forecast value in the window below ``alpha * OP_LIM``; the
        ensemble mean for an ensemble), ``ensemble`` (``p_exceed <= p_accept``) or ``both``.
    p_accept : acceptable probability of exceeding ``OP_LIM`` in the window [-].
    on_exceed : ``abort`` (stop at the first true value at ``OP_LIM``, ready again
        ``abort_delay_h`` later) or ``continue`` (complete, the exceedance counted).
    abort_delay_h : hours from an abort to the next ready time [h]; an attempt that
        fails at its first step is ready again one step later at the earliest.
    decision_lead_h : the forecast used at ``s`` is the latest issued at or before
        ``s - decision_lead_h`` [h].
    """

    rule: str = "alpha"
    p_accept: float = 0.0
    on_exceed: str = "abort"
    abort_delay_h: float = 0.0
    decision_lead_h: float = 0.0

    def __post_init__(self) -> None:
        check_choice("--rule", self.rule, GONOGO_RULES)
        check_choice("--on-exceed", self.on_exceed, ON_EXCEED)
        if not 0.0 <= self.p_accept <= 1.0:
            raise InputError(f"--p-accept {self.p_accept:g}: a probability in [0, 1]")
        if self.abort_delay_h < 0 or self.decision_lead_h < 0:
            raise InputError("--abort-delay-h and --decision-lead-h must be >= 0 h")

    def describe(self) -> str:
        r = {"alpha": "alpha rule", "ensemble": f"p_exceed <= {self.p_accept:g}"}.get(
            self.rule, f"alpha rule and p_exceed <= {self.p_accept:g}"
        )
        return f"{r}, decision lead {self.decision_lead_h:g} h, on exceedance {self.on_exceed}" + (
            f" (+{self.abort_delay_h:g} h)" if self.on_exceed == "abort" else ""
        )


def decided_steps(plan: list[PlanStep]) -> list[PlanStep]:
    """The plan steps a forecast decides (weather limits; a group with a weather member).

    Raises
    ------
    ConfigError : a maximum wait with ``on_timeout = restart:...`` (not supported with
        decisions on forecasts yet; a wait without it censors ``restarts`` as in 8).
    """
    out = []
    for st in plan:
        mem = st.members or (st,)
        if st.restart is not None:
            raise ConfigError(
                f"activity {st.name!r}: on_timeout restarts are not supported with decisions "
                "on forecasts (--decide-on) yet; remove on_timeout or simulate without "
                "--decide-on"
            )
        if any(m.criterion is not None and m.criterion.weather for m in mem):
            out.append(st)
    return out


@dataclass
class StepTruth:
    """The truth side of one decided plan step over a record of ``N`` steps.

    ``members``: ``(name, offset, n_pop, n_r, go condition, plain condition, calendar)``
    (one entry for a single activity). Arrays are indexed by the candidate step ``s``
    and hold ``N + 2`` entries (``N`` and the sentinel ``N + 1`` read as "none").
    """

    st: PlanStep
    kind: str  # "window" (continuous, group) | "interruptible"
    members: list[tuple[str, int, int, int, Condition | None, Condition | None, Calendar | None]]
    span: int
    n: int
    cand: StepMasks  # candidate-step unknowns (any_unknown)
    perm_win: np.ndarray  # the calendar permits the step's windows from s (s + span <= N)
    truth_win: np.ndarray  # the true window is workable at s (lost opportunity)
    exc: np.ndarray  # first true step at OP_LIM after a GO at s (sentinel: none)
    run_unknown: np.ndarray  # a missing true step in the run after a GO at s
    w: np.ndarray | None = None  # interruptible: usable truth per step
    perm: np.ndarray | None = None  # interruptible: permitted per step


def _pad(a: np.ndarray, fill: object, n_out: int) -> np.ndarray:
    out = np.full(n_out, fill, dtype=a.dtype)
    out[: a.size] = a[:n_out]
    return out


def _shift(a: np.ndarray, o: int, fill: object) -> np.ndarray:
    """``a[s + o]`` for every ``s`` (``fill`` past the end)."""
    out = np.full(a.size, fill, dtype=a.dtype)
    if o < a.size:
        out[: a.size - o] = a[o:]
    return out


def _begins(flag: np.ndarray, n_r: int) -> np.ndarray:
    """Bool per step: ``flag[s .. s + n_r - 1]`` all True and inside the record."""
    n = flag.size
    out = np.zeros(n, dtype=bool)
    if n_r <= 0:
        out[:] = True
        return out
    if n_r > n:
        return out
    c = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(flag, out=c[1:])
    out[: n - n_r + 1] = c[n_r:] - c[: n + 1 - n_r] == n_r
    return out


def step_truths(
    go_plan: list[PlanStep],
    plain_plan: list[PlanStep],
    masks: Callable[[tuple], StepMasks],
    n: int,
) -> dict[str, StepTruth]:
    """:class:`StepTruth` of every decided step of ``go_plan`` (``plain_plan``: the same
    plan without alpha, whose conditions are ``OP_LIM``)."""
    plain = {m.name: m for st in plain_plan for m in (st.members or (st,))}
    sent = sentinel(n)
    out: dict[str, StepTruth] = {}
    for st in decided_steps(go_plan):
        mem = st.members or (st,)
        offs = np.cumsum([0] + [m.n_pop for m in mem[:-1]])
        members = []
        for m, o in zip(mem, offs):
            pm = plain[m.name]
            members.append((m.name, int(o), m.n_pop, m.n_r, m.criterion, pm.criterion, m.calendar))
        if st.kind == "interruptible":
            mt = masks((plain[st.name].criterion, st.calendar))
            perm = masks((None, st.calendar)).w if st.calendar is not None else np.ones(n, bool)
            z = np.zeros(n + 2, dtype=bool)
            out[st.name] = StepTruth(
                st, "interruptible", members, 1, n, mt, perm, z, z, z, w=mt.w, perm=perm
            )
            continue
        span = int(max(o + m.n_r for m, o in zip(mem, offs)))
        perm_win = np.ones(n, dtype=bool)
        gm_parts: list[tuple[StepMasks | None, int, int]] = []
        exc = np.full(n, sent, dtype=np.int64)
        run_unknown = np.zeros(n, dtype=bool)
        pos = np.arange(n, dtype=np.int64)
        for (_name, o, n_pop, n_r, _go, cp, cal), m in zip(members, mem):
            if m.kind == "independent":
                gm_parts.append((None, n_r, o))
                continue
            if cal is not None:
                perm_win &= _shift(_begins(masks((None, cal)).w, n_r), o, False)
            mt = masks((cp, cal))
            gm_parts.append((mt, n_r, o))
            if cp is None or not cp.weather:
                continue
            nb = next_index(~mt.w).astype(np.int64)  # first bad (or missing) true step from t
            e = _shift(nb, o, n)
            exc = np.minimum(exc, np.where(e < pos + o + n_pop, e, sent))
            run_unknown |= mt.any_unknown(pos + o, pos + o + n_pop)
        inside = np.zeros(n, dtype=bool)
        inside[: max(n - span + 1, 0)] = True
        perm_win &= inside
        if len(mem) == 1:
            cand = gm_parts[0][0]
            assert cand is not None
            truth_win = _begins(cand.w, st.n_r)
        else:
            cand = _GroupMasks(gm_parts, n).m
            truth_win = cand.w.copy()
        out[st.name] = StepTruth(
            st,
            "window",
            members,
            span,
            n,
            cand,
            perm_win,
            _pad(truth_win & inside, False, n + 2),
            _pad(exc, sent, n + 2),
            _pad(run_unknown, False, n + 2),
        )
    return out


@dataclass
class StepDecision:
    """One realisation's decision at every candidate step ``s`` of a decided plan step.

    ``go``: GO at ``s``; ``no_forecast``: no forecast covers the window at ``s``
    (inside the record). Both ``N`` long. ``p_exceed``: the ensemble's, when used.
    """

    go: np.ndarray
    no_forecast: np.ndarray
    p_exceed: np.ndarray | None = None


class _Issues:
    """The latest issue at or before ``s - lead`` for every candidate ``s`` (a searchsorted)
    and the cumulative bad-step counts of each condition along the lead (memoised)."""

    def __init__(self, fset: ForecastSet, n: int, lead_steps: int):
        s = np.arange(n, dtype=np.int64)
        j = np.searchsorted(fset.issues, s - lead_steps, side="right") - 1
        self.has = j >= 0
        self.j = np.maximum(j, 0)
        self.lead = np.where(self.has, s - fset.issues[self.j], 0)
        self.cover = fset.cover[self.j]
        self.fset = fset
        self.h = fset.horizon
        self._cb: dict[tuple, np.ndarray] = {}

    def bad_cum(self, cond: Condition, which: str) -> np.ndarray:
        key = (cond, which)
        cb = self._cb.get(key)
        if cb is None:
            fs = self.fset
            shape = fs.shape if which == "det" else fs.shape[-2:]
            w = workable(cond, fs.frame(which)).reshape(shape)
            cb = np.zeros((*shape[:-1], shape[-1] + 1), dtype=np.int32)
            np.cumsum(~w, axis=-1, out=cb[..., 1:])
            self._cb[key] = cb
        return cb

    def window(self, cb: np.ndarray, o: int, n_r: int) -> tuple[np.ndarray, np.ndarray]:
        """(bad in the window ``[s + o, s + o + n_r)`` of the issue used at ``s``, covered)."""
        lo = self.lead + o
        hi = lo + n_r
        cov = self.has & (hi <= self.cover)
        bad = cb[..., self.j, np.minimum(hi, self.h)] - cb[..., self.j, np.minimum(lo, self.h)] > 0
        return bad, cov


def decision_masks(
    truths: dict[str, StepTruth], fset: ForecastSet, rule: DecisionRule, step_h: float, n: int
) -> dict[str, StepDecision]:
    """One realisation's :class:`StepDecision` per decided step (docs/methods.md 13 Decision).

    Raises
    ------
    ConfigError : a rule that needs members (``ensemble``, ``both``) on a forecast without.
    """
    from wxops.activities.plan import n_steps

    if rule.rule != "alpha" and not fset.members:
        raise ConfigError(
            f"rule {rule.rule!r} needs ensemble members; forecast {fset.name!r} has none "
            "(use the alpha rule, or an ensemble: --members M)"
        )
    lead_steps = n_steps(rule.decision_lead_h, step_h)
    iss = _Issues(fset, n, lead_steps)
    alpha_on = "mean" if fset.members else "det"
    out: dict[str, StepDecision] = {}
    for name, tr in truths.items():
        go = np.ones(n, dtype=bool)
        cov = np.ones(n, dtype=bool)
        any_bad_m: np.ndarray | None = None
        for _nm, o, _n_pop, n_r, cg, cp, _cal in tr.members:
            if cp is None or not cp.weather:
                continue
            n_win = 1 if tr.kind == "interruptible" else n_r
            if rule.rule in ("alpha", "both"):
                assert cg is not None
                bad, c = iss.window(iss.bad_cum(cg, alpha_on), o, n_win)
                go &= ~bad
                cov &= c
            if rule.rule in ("ensemble", "both"):
                bad, c = iss.window(iss.bad_cum(cp, "det"), o, n_win)
                any_bad_m = bad if any_bad_m is None else any_bad_m | bad
                cov &= c
        p_ex = None
        if any_bad_m is not None:
            p_ex = any_bad_m.mean(axis=0)
            go &= p_ex <= rule.p_accept
        inside = np.zeros(n, dtype=bool)
        inside[: max(n - tr.span + 1, 0)] = True  # the window lies inside the record
        if tr.kind == "window":
            go &= tr.perm_win  # the calendar permits every member's window
        else:
            assert tr.perm is not None
            go &= tr.perm
        go &= cov & inside
        out[name] = StepDecision(go=go, no_forecast=~cov & inside, p_exceed=p_ex)
    return out


@dataclass
class DecidedRun:
    """What :func:`run_decided` returns, one entry per start.

    ``completion`` (``N + 1`` when censored), ``gap``, ``restarts`` (a maximum wait
    timed out), ``no_forecast`` (a candidate without a covering forecast),
    ``n_exceed``, ``n_abort``, ``lost_steps`` (NO-GO steps on a truly workable window),
    ``activities``: per activity ``(start, end)`` of its last attempt.
    """

    completion: np.ndarray
    gap: np.ndarray
    restarts: np.ndarray
    no_forecast: np.ndarray
    n_exceed: np.ndarray
    n_abort: np.ndarray
    lost_steps: np.ndarray
    activities: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)


def _nxt(flag: np.ndarray) -> np.ndarray:
    """``N + 2`` entries: the first ``j >= t`` with ``flag[j]``, else the sentinel ``N + 1``."""
    n = flag.size
    ni = next_index(flag).astype(np.int64)
    ni[ni == n] = n + 1
    return np.append(ni, [n + 1, n + 1])


def _cum(flag: np.ndarray) -> np.ndarray:
    """``N + 2`` entries: ``c[t]`` = flagged steps in ``0 .. t - 1`` (``c[N + 1] = c[N]``)."""
    c = np.zeros(flag.size + 2, dtype=np.int64)
    np.cumsum(flag, out=c[1 : flag.size + 1])
    c[-1] = c[-2]
    return c


class _Acc:
    def __init__(self, n_s: int):
        self.gap = np.zeros(n_s, dtype=bool)
        self.dead = np.zeros(n_s, dtype=bool)
        self.nf = np.zeros(n_s, dtype=bool)
        self.n_exc = np.zeros(n_s, dtype=np.int64)
        self.n_abort = np.zeros(n_s, dtype=np.int64)
        self.lost = np.zeros(n_s, dtype=np.int64)


def _window_step(
    tr: StepTruth,
    dec: StepDecision,
    ready: np.ndarray,
    rule: DecisionRule,
    n_delay: int,
    acc: _Acc,
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """A continuous activity or group decided at its candidate steps, aborts as rounds."""
    n, sent = tr.n, sentinel(tr.n)
    st = tr.st
    nxt_go = _nxt(dec.go)
    nxt_nf = _nxt(dec.no_forecast)
    c_lost = _cum(tr.truth_win[:n] & ~dec.go)
    n_wait = st.n_wait
    s_fin = np.full(ready.size, sent, dtype=np.int64)
    r = np.minimum(ready.astype(np.int64), sent)
    idx = np.flatnonzero(r < sent)
    abort = rule.on_exceed == "abort"
    while idx.size:
        rr = r[idx]
        s = nxt_go[rr]
        if n_wait is not None:
            late = s > rr + n_wait
            decided = rr + n_wait + tr.span <= n
            timed = late & decided
            s = np.where(late & ~decided, sent, s)
            last = np.where(timed, rr + n_wait + 1, s)
            examined = np.where(late, rr + n_wait + 1, s)  # candidates looked at, in order
        else:
            timed = np.zeros(idx.size, dtype=bool)
            last = examined = s
        f = nxt_nf[rr]
        nf = f < np.minimum(examined, n)
        last = np.where(nf, f + 1, last)  # a candidate without a forecast ends the search
        acc.lost[idx] += c_lost[np.minimum(last, n)] - c_lost[rr]
        acc.gap[idx] |= tr.cand.any_unknown(rr, last)
        acc.dead[idx[timed & ~nf]] = True
        acc.nf[idx[nf]] = True
        ok = ~timed & ~nf & (s < sent)
        e = np.where(ok, tr.exc[np.minimum(s, sent)], sent)
        acc.gap[idx] |= ok & tr.run_unknown[np.minimum(s, sent)]
        hit = ok & (e < sent)
        acc.n_exc[idx] += hit
        if abort:
            acc.n_abort[idx] += hit
            done = ok & ~hit
            s_fin[idx[done]] = s[done]
            nr = np.maximum(e[hit] + n_delay, s[hit] + 1)
            r[idx[hit]] = np.minimum(nr, sent)
            idx = idx[hit]
        else:
            s_fin[idx[ok]] = s[ok]
            idx = idx[:0]
    ok = s_fin < sent
    out = {}
    for name, o, n_pop, *_ in tr.members:
        sv = np.where(ok, s_fin + o, sent)
        out[name] = (sv, np.where(ok, sv + n_pop, sent))
    return out


def _interruptible_step(
    tr: StepTruth,
    dec: StepDecision,
    ready: np.ndarray,
    rule: DecisionRule,
    n_delay: int,
    acc: _Acc,
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """An interruptible activity: works at the steps its forecast says GO; an exceedance
    (GO on a truly bad step) aborts (progress kept) or, with ``continue``, counts."""
    n, sent = tr.n, sentinel(tr.n)
    st = tr.st
    assert tr.w is not None
    go = dec.go
    w = tr.w
    abort = rule.on_exceed == "abort"
    prog = go & w if abort else go
    c_p = _cum(prog)
    c_e = _cum(go & ~w)
    nxt_e = _nxt(go & ~w)
    nxt_nf = _nxt(dec.no_forecast)
    c_lost = _cum(~go & w)
    first = _nxt(go)[np.minimum(ready, sent)]
    r = np.minimum(ready.astype(np.int64), sent)
    rem = np.full(ready.size, st.n_pop, dtype=np.int64)
    e_fin = np.full(ready.size, sent, dtype=np.int64)
    idx = np.flatnonzero(r < sent)
    while idx.size:
        rr = r[idx]
        end = np.searchsorted(c_p[: n + 1], c_p[rr] + rem[idx], side="left")
        end = np.minimum(end, sent)  # n + 1: too few steps left in the record
        if abort:
            xe = nxt_e[rr]
            hit = xe < end
            stop = np.where(hit, xe + 1, end)
        else:
            hit = np.zeros(idx.size, dtype=bool)
            stop = end
            acc.n_exc[idx] += c_e[np.minimum(end, n)] - c_e[rr]
        f = nxt_nf[rr]
        nf = f < np.minimum(stop, n)
        stop = np.where(nf, f + 1, stop)  # a step without a forecast ends the work
        acc.nf[idx[nf]] = True
        acc.lost[idx] += c_lost[np.minimum(stop, n)] - c_lost[rr]
        acc.gap[idx] |= tr.cand.any_unknown(rr, stop)
        hit &= ~nf
        done = ~hit & ~nf & (end < sent)
        e_fin[idx[done]] = end[done]
        if abort and hit.any():
            acc.n_exc[idx[hit]] += 1
            acc.n_abort[idx[hit]] += 1
            hx = xe[hit]
            rem[idx[hit]] -= c_p[hx] - c_p[rr[hit]]
            r[idx[hit]] = np.minimum(np.maximum(hx + n_delay, hx + 1), sent)
        idx = idx[hit]
    ok = e_fin < sent
    return {st.name: (np.where(ok, first, sent), e_fin)}


def run_decided(
    plan: list[PlanStep],
    truths: dict[str, StepTruth],
    decisions: dict[str, StepDecision],
    masks: Callable[[tuple], StepMasks],
    start_idx: np.ndarray,
    n_record: int,
    rule: DecisionRule,
    step_h: float,
) -> DecidedRun:
    """Every start of ``plan`` with its weather-limited steps decided on forecasts.

    Steps without a decision (weather independent, calendar only) run as in the
    perfect-foresight kernel (:mod:`wxops.activities.plan_run`). Gaps (docs/methods.md
    6): a decided step censors ``gap`` when a missing true step lies among the
    candidates it examined or in a run it started.
    """
    from wxops.activities.plan import n_steps

    n_delay = n_steps(rule.abort_delay_h, step_h)
    sent = sentinel(n_record)
    start_idx = np.asarray(start_idx, dtype=np.int64)
    n_s = start_idx.size
    acc = _Acc(n_s)
    ends: dict[str, np.ndarray] = {}
    acts: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    group_cache: dict[tuple, _GroupMasks] = {}
    for st in plan:
        if st.preds:
            ready = functools.reduce(np.maximum, (ends[p] for p in st.preds))
        else:
            ready = start_idx
        if st.name in truths:
            tr = truths[st.name]
            fn = _interruptible_step if tr.kind == "interruptible" else _window_step
            out = fn(tr, decisions[st.name], ready, rule, n_delay, acc)
        else:
            out, timed, met_gap = _advance(
                st, ready, masks, False, st.n_wait, group_cache, n_record
            )
            if met_gap is not None:  # the first missing step met, -1 where none
                acc.gap |= met_gap >= 0
            if timed.any():
                acc.dead |= timed
                out = {
                    k: (np.where(timed, sent, s), np.where(timed, sent, e))
                    for k, (s, e) in out.items()
                }
        for nm, (sv, ev) in out.items():
            ends[nm] = ev
            acts[nm] = (sv, ev)
    sinks = set(ends) - {p for st in plan for p in st.preds}
    completion = functools.reduce(np.maximum, (ends[nm] for nm in sorted(sinks)))
    completion = np.where(acc.dead | acc.nf, sent, completion)
    return DecidedRun(completion, acc.gap, acc.dead, acc.nf, acc.n_exc, acc.n_abort, acc.lost, acts)
