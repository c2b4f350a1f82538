"""Vessels, trips and cost: a fleet campaign simulated for every start at once (docs/methods.md 9).

Rules (docs/methods.md 9, on the discrete rules of docs/methods.md 6 and the usable masks of 8):

* a **trip** of a carrier vessel: the load activity in port, the transit out
  (``ceil(distance_nm / speed_kn / dt)`` steps, interruptible under the transit limits
  unless ``transit_mode = "continuous"``), the item network (a chain) for each of its
  ``k <= capacity`` items in turn, the transit back; trips carry ``capacity`` items, the
  last one the rest;
* the next trip goes to the vessel that becomes free first (ties: file order); a vessel is
  free from its mobilisation (start + ``mobilisation_h``) and again when a trip is back;
* **feeders** (vessels named, or with the role named, by ``with`` on an item activity) carry
  the items instead; the one installation vessel transits out at its mobilisation, does the
  item network of every item in turn and transits back at the end; an activity with
  ``with`` is ready when the installation vessel is and the feeder carrying that item has
  arrived; a feeder leaves the site when the last ``with`` activity of its last item ends;
* **states**: every activity adds its ``n_pop`` steps to its state (``port`` for the load,
  ``transit``, ``working`` for item activities, and ``working`` for a feeder alongside a
  ``with`` activity) and ``end - ready - n_pop`` steps to ``waiting`` (not started yet, or
  paused when interruptible); a feeder at site waits whenever it is not working;
* **censoring**: ``gap`` when a weather-dependent activity meets a missing step between its
  ready time and its end (docs/methods.md 6), ``end`` when the record ends first; gap wins;
* cost = sum over vessels and states of hours x day rate / 24 + mobilisation; fuel the same
  way, CO2 = fuel x ``co2_per_t_fuel``; ``wow`` = duration - the same campaign's duration
  with every step workable.

Implementation: the only Python loops are over trips, the items of a trip and the
activities of the item chain (and the few vessels inside a trip); in each, every start
advances at once; the next free vessel is an ``argmin`` over vessels per start. Windows and
accumulated workable steps come from :class:`wxops.activities.masks.StepMasks`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from wxops.activities.calendar import Calendar, permitted
from wxops.activities.fleet_io import STATES, Fleet
from wxops.activities.masks import StepMasks, known, sentinel, workable
from wxops.activities.network import Network
from wxops.activities.plan import PlanStep, compile_plan, n_steps
from wxops.activities.record import conversion_notes, record_frame, step_h_of
from wxops.activities.starts import start_indices
from wxops.weather.errors import DataError

__all__ = [
    "RANK_BY",
    "FleetResult",
    "Segment",
    "compare_fleets",
    "fleet_summary",
    "median_start",
    "nominal",
    "rank_fleet",
    "simulate_fleet",
    "summary_json",
    "timeline",
]

_S = {s: i for i, s in enumerate(STATES)}


@dataclass(frozen=True)
class Segment:
    """One activity of one vessel for a traced start: waiting ``[ready, begin)``, the state
    ``[begin, end)`` (interruptible pauses are drawn before the work), step indices."""

    vessel: str
    state: str
    activity: str
    ready: int
    begin: int
    end: int


class _Masks:
    """Per (condition, calendar), once: the usable-step indices and the missing-step counts.

    The same masks the network simulation uses (:class:`~wxops.activities.masks.StepMasks`:
    usable = workable and permitted by the calendar, docs/methods.md 8; missing steps from
    :func:`~wxops.activities.masks.known`, the docs/methods.md 6 gap rule), so a fleet's item network
    and the same network simulated alone agree step for step.
    """

    def __init__(
        self,
        frame: pd.DataFrame | None,
        n: int,
        step_h: float,
        *,
        index: pd.DatetimeIndex | None = None,
        gaps: str = "censor",
    ):
        self.frame = frame
        self.n = n
        self.step_h = step_h
        self.index = index
        self.gaps = gaps
        self._m: dict[tuple, StepMasks] = {}
        self._perm: dict[Calendar, np.ndarray] = {}

    def masks(self, step: PlanStep) -> StepMasks:
        key = step.key()
        m = self._m.get(key)
        if m is None:
            cond, cal = key
            w = (
                np.ones(self.n, bool)
                if self.frame is None or cond is None
                else workable(cond, self.frame)
            )
            if cal is not None and self.index is not None:
                p = self._perm.get(cal)
                if p is None:
                    p = self._perm[cal] = permitted(cal, self.index, self.step_h)
                w = w & p
            k = (
                known(cond, self.frame)
                if self.frame is not None and cond is not None and self.gaps == "censor"
                else None
            )
            m = self._m[key] = StepMasks(w, k)
        return m

    def run(self, step: PlanStep, ready: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """End step of ``step`` ready at ``ready`` (sentinel past the record) and the gap flag."""
        n, sent = self.n, sentinel(self.n)
        if step.kind == "independent":
            e = ready + step.n_pop
            return np.where(e > n, sent, e), np.zeros(ready.shape, bool)
        m = self.masks(step)
        if step.kind == "continuous":
            s, e = m.continuous(ready, step.n_pop, step.n_r)
            gap = m.any_unknown(ready, s)  # candidate starts [ready, s), or to the end
        else:
            _, e = m.interruptible(ready, step.n_pop)
            gap = m.any_unknown(ready, e)
        return e, gap & (ready < sent)


def _one(activity: Any, step_h: float) -> PlanStep:
    return compile_plan(Network(activity.name, (activity,)), step_h)[0]


@dataclass
class _Plan:
    load: PlanStep
    transit: list[PlanStep]
    items: list[PlanStep]
    with_: list[bool]

    @classmethod
    def of(cls, fleet: Fleet, step_h: float) -> _Plan:
        items = compile_plan(fleet.items, step_h)
        return cls(
            load=_one(fleet.load, step_h),
            transit=[_one(v.transit, step_h) for v in fleet.vessels],
            items=items,
            with_=[s.name in fleet.with_ for s in items],
        )


def _kernel(
    fleet: Fleet,
    plan: _Plan,
    mk: _Masks,
    start_idx: np.ndarray,
    trace: dict[int, list[Segment]] | None = None,
) -> dict[str, np.ndarray]:
    """Vectorised docs/methods.md 9 over all starts: completion, state steps, trips, censor flags."""
    n, sent = mk.n, sentinel(mk.n)
    V, S = len(fleet.vessels), start_idx.size
    ar = np.arange(S)
    steps = np.zeros((V, len(STATES), S), dtype=np.int64)
    trips = np.zeros((V, S), dtype=np.int64)
    gap = np.zeros(S, bool)
    mob = np.array([n_steps(v.mobilisation_h, mk.step_h) for v in fleet.vessels])
    caps = np.array([v.capacity or 0 for v in fleet.vessels], dtype=np.int64)

    def add(vi: Any, state: str, x: Any, on: np.ndarray) -> None:
        steps[vi, _S[state], ar] += np.where(on, x, 0)

    def note(
        vi: Any, state: str, name: str, ready: np.ndarray, e: np.ndarray, n_pop: int, on: np.ndarray
    ) -> None:
        if trace is None:
            return
        vv = np.broadcast_to(np.asarray(vi), (S,))
        for j in trace:
            if on[j] and e[j] <= n:
                trace[j].append(
                    Segment(
                        fleet.vessels[vv[j]].name,
                        state,
                        name,
                        int(ready[j]),
                        int(e[j] - n_pop),
                        int(e[j]),
                    )
                )

    def activity(
        vi: Any,
        step: PlanStep,
        state: str,
        ready: np.ndarray,
        on: np.ndarray,
        wait_from: np.ndarray | None = None,
    ) -> np.ndarray:
        """Run one activity on vessel(s) ``vi`` for the starts ``on``; waiting from ``wait_from``."""
        e, g = mk.run(step, ready)
        gap[:] |= g & on
        add(vi, state, step.n_pop, on)
        w0 = ready if wait_from is None else wait_from
        add(vi, "waiting", e - w0 - step.n_pop, on)
        note(vi, state, step.name, w0, e, step.n_pop, on)
        return np.where(on, e, ready)

    def transit(vi: np.ndarray, ready: np.ndarray, on: np.ndarray) -> np.ndarray:
        out = ready.copy()
        for v in np.unique(vi[on]):
            sel = on & (vi == v)
            out = np.where(sel, activity(int(v), plan.transit[v], "transit", ready, sel), out)
        return out

    def start_at(v: int) -> np.ndarray:
        t = start_idx + mob[v]
        return np.where(t > n, sent, t)

    remaining = np.full(S, fleet.n_items, dtype=np.int64)
    carriers = np.array(fleet.carriers)
    free = np.stack([start_at(v) for v in carriers])  # (carriers, S)
    kmax = int(caps[carriers].max())
    feeder_mode = bool(fleet.with_)
    if feeder_mode:
        inst = fleet.installers[0]
        ones = np.ones(S, bool)
        ti = activity(inst, plan.transit[inst], "transit", start_at(inst), ones)
        with_pop = sum(s.n_pop for s, w in zip(plan.items, plan.with_) if w)
    while True:
        act = remaining > 0
        c = np.argmin(free, axis=0)  # first-free carrier; ties: file order
        t = free[c, ar]
        act &= t < sent
        if not act.any():
            break
        vi = carriers[c]
        k = np.minimum(caps[vi], remaining)
        trips[vi, ar] += act
        r = activity(vi, plan.load, "port", t, act)
        r = transit(vi, r, act)
        if feeder_mode:
            arrive = r
            last_with = arrive.copy()
            for i in range(kmax):
                on = act & (i < k)
                if not on.any():
                    break
                ri = ti
                for step, w in zip(plan.items, plan.with_):
                    rd = np.maximum(ri, arrive) if w else ri
                    e = activity(inst, step, "working", rd, on, wait_from=ri)
                    if w:
                        last_with = np.where(on, e, last_with)
                    ri = e
                ti = np.where(on, ri, ti)
            add(vi, "working", k * with_pop, act)
            add(vi, "waiting", last_with - arrive - k * with_pop, act)
            if trace is not None:
                note(vi, "working", "alongside", arrive, last_with, 0, act)
            r = last_with
        else:
            for i in range(kmax):
                on = act & (i < k)
                if not on.any():
                    break
                for step in plan.items:
                    r = activity(vi, step, "working", r, on)
        r = transit(vi, r, act)
        free[c, ar] = np.where(act, r, t)
        remaining = np.where(act, remaining - k, remaining)
    release = np.full((V, S), -1, dtype=np.int64)
    release[carriers] = free
    if feeder_mode:
        release[inst] = activity(inst, plan.transit[inst], "transit", ti, np.ones(S, bool))
    completion = release.max(axis=0)
    end = (remaining > 0) | (completion > n)
    return {
        "completion": np.where(end, sent, completion),
        "release": release,
        "steps": steps,
        "trips": trips,
        "gap": gap,
        "end": end & ~gap,
    }


@dataclass
class FleetResult:
    """Per-start outcome of a fleet campaign (docs/methods.md 9).

    Attributes
    ----------
    fleet : the campaign name; currency : of the costs.
    vessels : vessel names, in file order.
    step_h : record step [h]; start : start times (UTC).
    duration_h, wow_h : from the start to the last release, and minus the all-workable
        duration [h] (NaN when censored).
    reason : ``""`` (completed), ``"gap"`` or ``"end"`` per start.
    state_h : hours per vessel, state (:data:`STATES`), start, shape ``(V, 4, S)`` (NaN censored).
    trips : trips per vessel and start, ``(V, S)``.
    cost, fuel_t, co2_t : per start [currency], [t], [t CO2] (NaN censored).
    base_h, base_cost : the all-workable duration [h] and cost.
    segments : per traced start position, its :class:`Segment` s (``trace_starts``).
    """

    fleet: str
    currency: str
    vessels: tuple[str, ...]
    step_h: float
    start: pd.DatetimeIndex
    duration_h: np.ndarray
    wow_h: np.ndarray
    reason: np.ndarray
    state_h: np.ndarray
    trips: np.ndarray
    cost: np.ndarray
    fuel_t: np.ndarray
    co2_t: np.ndarray
    base_h: float
    base_cost: float
    record_start: pd.Timestamp
    record_end: pd.Timestamp
    n_record: int
    method: str = "record"
    notes: list[str] = field(default_factory=list)
    segments: dict[int, list[Segment]] = field(default_factory=dict)  # traced starts (timeline)
    calendar_h: np.ndarray | None = None  # the calendar's own share [h] (docs/methods.md 8)
    has_calendar: bool = False

    @property
    def censored(self) -> np.ndarray:
        return self.reason != ""

    @property
    def n_starts(self) -> int:
        return len(self.start)

    @property
    def n_censored(self) -> int:
        return int(self.censored.sum())

    @property
    def n_censored_gap(self) -> int:
        return int((self.reason == "gap").sum())

    @property
    def n_censored_end(self) -> int:
        return int((self.reason == "end").sum())

    @property
    def network(self) -> str:  # what the shared summaries call the simulated thing
        return self.fleet

    @property
    def end(self) -> pd.DatetimeIndex:
        return self.start + pd.to_timedelta(self.duration_h, unit="h")

    def per_start(self) -> pd.DataFrame:
        """One row per start: ``start, end, duration_h, wow_h, censored`` (reason or empty),
        ``cost, fuel_t, co2_t`` and ``<vessel>_<state>_h`` per vessel and state."""
        out = pd.DataFrame(
            {
                "start": self.start,
                "end": self.end,
                "duration_h": self.duration_h,
                "wow_h": self.wow_h,
                "censored": self.reason,
                "cost": self.cost,
                "fuel_t": self.fuel_t,
                "co2_t": self.co2_t,
            }
        )
        for i, v in enumerate(self.vessels):
            for j, s in enumerate(STATES):
                out[f"{v}_{s}_h"] = self.state_h[i, j]
        return out

    def utilisation(self) -> dict[str, float]:
        """Per vessel: the share of its hours (mobilisation to release) spent working, over
        the completed starts."""
        ok = ~self.censored
        out = {}
        for i, v in enumerate(self.vessels):
            tot = np.nansum(self.state_h[i][:, ok])
            out[v] = (
                float(np.nansum(self.state_h[i, _S["working"]][ok]) / tot)
                if tot > 0
                else float("nan")
            )
        return out


def _costs(fleet: Fleet, state_h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cost [currency], fuel [t] and CO2 [t] per start from hours per vessel and state."""
    rate = np.array([[v.rates[s] for s in STATES] for v in fleet.vessels]) / 24.0
    fuel = np.array([[v.fuel_t_per_day[s] for s in STATES] for v in fleet.vessels]) / 24.0
    co2 = np.array([v.co2_per_t_fuel for v in fleet.vessels])
    mob = sum(v.mobilisation for v in fleet.vessels)
    cost = np.einsum("vs,vsn->n", rate, state_h) + mob
    fuel_v = np.einsum("vs,vsn->vn", fuel, state_h)
    return cost, fuel_v.sum(axis=0), (fuel_v * co2[:, None]).sum(axis=0)


def nominal(fleet: Fleet, step_h: float = 1.0) -> dict[str, Any]:
    """The campaign without weather (every step workable): duration, cost, trips per vessel.

    Returns ``duration_h``, ``cost``, ``fuel_t``, ``co2_t``, ``trips`` (per vessel) and
    ``state_h`` (per vessel, per state) [h].
    """
    plan = _Plan.of(fleet, step_h)
    per_trip = (
        plan.load.n_pop
        + 2 * max(p.n_pop for p in plan.transit)
        + max(v.capacity or 1 for v in fleet.vessels) * sum(p.n_pop for p in plan.items)
    )
    mob = max(n_steps(v.mobilisation_h, step_h) for v in fleet.vessels)
    n = mob + (fleet.n_items + 2) * per_trip + 4 * max(p.n_pop for p in plan.transit) + 1
    mk = _Masks(None, n, step_h)
    k = _kernel(fleet, plan, mk, np.zeros(1, dtype=np.int64))
    state_h = k["steps"].astype(float) * step_h
    cost, fuel, co2 = _costs(fleet, state_h)
    return {
        "duration_h": float(k["completion"][0] * step_h),
        "cost": float(cost[0]),
        "fuel_t": float(fuel[0]),
        "co2_t": float(co2[0]),
        "trips": {v.name: int(k["trips"][i, 0]) for i, v in enumerate(fleet.vessels)},
        "state_h": {
            v.name: {s: float(state_h[i, j, 0]) for j, s in enumerate(STATES)}
            for i, v in enumerate(fleet.vessels)
        },
    }


def simulate_fleet(
    series: pd.DataFrame,
    fleet: Fleet,
    *,
    starts: pd.DatetimeIndex | None = None,
    max_gap_h: float = 6.0,
    gaps: str = "censor",
    trace_starts: list[int] | None = None,
) -> FleetResult:
    """Simulate a fleet campaign on ``series`` from every start (docs/methods.md 9 on 6 and 8).

    Parameters
    ----------
    series : regular UTC record with canonical columns (``Store.series``), ``attrs["step_h"]``.
    fleet : a validated :class:`~wxops.activities.fleet_io.Fleet`.
    starts : start times on the record's grid (default daily at 00:00 UTC).
    max_gap_h : gaps up to this length [h] are filled (docs/methods.md 1.3).
    gaps : ``censor`` (docs/methods.md 6: a start meeting a missing step is censored ``gap``) or
        ``unworkable`` (missing = not workable, the old reading; the notes say so).
    trace_starts : positions (in ``starts``) whose per-vessel segments to keep, in
        ``result.segments`` (for the timeline plot).

    Raises
    ------
    DataError : a needed variable is absent, a start off the record, or every start censored.
    """
    if len(series) == 0:
        raise DataError("the series is empty")
    if gaps not in ("censor", "unworkable"):
        raise DataError(f"gaps={gaps!r}: use censor or unworkable")
    step_h = step_h_of(series)
    net = fleet.network()
    frame = record_frame(series, net, max_gap_h=max_gap_h)
    n = len(frame)
    if starts is None:
        from wxops.activities.starts import select_starts

        starts = select_starts(series.index)
    start_idx = start_indices(series.index, starts, step_h)
    mk = _Masks(frame, n, step_h, index=series.index, gaps=gaps)
    notes = conversion_notes(net, frame)
    if gaps == "unworkable":
        notes.append("missing data counted as bad weather (--gaps unworkable)")
    plan = _Plan.of(fleet, step_h)
    trace = {j: [] for j in trace_starts} if trace_starts else None
    k = _kernel(fleet, plan, mk, start_idx, trace)
    reason = np.where(k["gap"], "gap", np.where(k["end"], "end", "")).astype(object)
    cens = reason != ""
    state_h = k["steps"].astype(float) * step_h
    state_h[:, :, cens] = np.nan
    cost, fuel, co2 = _costs(fleet, state_h)
    base = nominal(fleet, step_h)
    dur = (k["completion"] - start_idx).astype(float) * step_h
    dur[cens] = np.nan
    # wow excludes calendar time (docs/methods.md 8): the reference is the same campaign with every step
    # workable and the calendars kept; calendar_h is that run's excess over the plain nominal.
    has_cal = any(st.calendar is not None for st in [plan.load, *plan.transit, *plan.items])
    if has_cal:
        perfect = _kernel(fleet, plan, _Masks(None, n, step_h, index=series.index), start_idx)
        ref = (perfect["completion"] - start_idx).astype(float) * step_h
        ref[perfect["end"] | cens] = np.nan
    else:
        ref = np.where(cens, np.nan, base["duration_h"])
    res = FleetResult(
        fleet=fleet.name,
        currency=fleet.currency,
        vessels=tuple(v.name for v in fleet.vessels),
        step_h=step_h,
        start=pd.DatetimeIndex(starts),
        duration_h=dur,
        wow_h=dur - ref,
        reason=reason,
        state_h=state_h,
        trips=k["trips"],
        cost=cost,
        fuel_t=fuel,
        co2_t=co2,
        base_h=base["duration_h"],
        base_cost=base["cost"],
        record_start=series.index[0],
        record_end=series.index[-1],
        n_record=n,
        notes=notes,
        calendar_h=ref - base["duration_h"],
        has_calendar=has_cal,
    )
    if trace is not None:
        res.segments = trace
    if cens.all():
        raise DataError(
            f"no start can complete fleet campaign {fleet.name!r} inside the record "
            f"({series.index[0]:%Y-%m-%d} to {series.index[-1]:%Y-%m-%d}): all "
            f"{len(start_idx)} starts are censored ({res.n_censored_gap} by gaps); it needs "
            f"at least {base['duration_h']:g} h"
        )
    return res


def _pct(x: np.ndarray, q: float) -> float:
    return float(np.percentile(x, q)) if x.size else float("nan")


def fleet_summary(
    result: FleetResult, *, by: str = "month", deadline_h: float | None = None
) -> pd.DataFrame:
    """Per start period: the network statistics of :func:`wxops.activities.aggregate.summarise`
    (counts, P10/P50/P90/mean of duration and waiting), the censoring reasons
    (``n_censored_end``/``_gap``), cost (``cost_p10`` ... ``cost_mean``), CO2 (``co2_p10_t``, ``co2_p50_t``,
    ``co2_p90_t``, ``co2_mean_t``) and per vessel ``<v>_utilisation`` (share of its hours working)."""
    from wxops.activities.aggregate import period_labels, summarise

    out = summarise(result, by=by, deadline_h=deadline_h)  # type: ignore[arg-type]
    keys, _ = period_labels(result.start, by)
    ok = ~result.censored
    extra = []
    for kk in np.unique(keys):
        sel = keys == kk
        g = sel & ok
        c, co2 = result.cost[g], result.co2_t[g]
        row: dict[str, Any] = {
            "n_censored_end": int((sel & (result.reason == "end")).sum()),
            "n_censored_gap": int((sel & (result.reason == "gap")).sum()),
            "cost_p10": _pct(c, 10),
            "cost_p50": _pct(c, 50),
            "cost_p90": _pct(c, 90),
            "cost_mean": float(c.mean()) if c.size else float("nan"),
            "co2_p10_t": _pct(co2, 10),
            "co2_p50_t": _pct(co2, 50),
            "co2_p90_t": _pct(co2, 90),
            "co2_mean_t": float(co2.mean()) if co2.size else float("nan"),
        }
        for i, v in enumerate(result.vessels):
            h = result.state_h[i][:, g]
            tot = h.sum()
            row[f"{v}_utilisation"] = (
                float(h[_S["working"]].sum() / tot) if tot > 0 else float("nan")
            )
        extra.append(row)
    extra_df = pd.DataFrame(extra, index=out.index)
    return pd.concat(
        [out.drop(columns=[c for c in extra_df.columns if c in out.columns]), extra_df], axis=1
    )


#: What ``campaign --rank-by`` accepts and the summary column each sorts on first.
RANK_BY: dict[str, list[str]] = {
    "p50": ["p50_h", "p90_h", "cost_p50"],
    "p90": ["p90_h", "p50_h", "cost_p50"],
    "cost_p50": ["cost_p50", "cost_p90", "p50_h"],
    "cost_p90": ["cost_p90", "cost_p50", "p50_h"],
}


def rank_fleet(result: FleetResult, *, by: str = "month", rank_by: str = "p50") -> pd.DataFrame:
    """Start periods ranked by ``rank_by`` (:data:`RANK_BY`), best first, ``rank`` from 1."""
    s = fleet_summary(result, by=by)
    s = s.sort_values(RANK_BY[rank_by], kind="stable", na_position="last")
    s.insert(0, "rank", np.arange(1, len(s) + 1))
    return s.reset_index(drop=True)


def compare_fleets(a: FleetResult, b: FleetResult, *, by: str = "month") -> pd.DataFrame:
    """Two fleet options side by side per start period (same starts): P50/P90 duration and cost
    of each, their differences (A - B), and the share of start years in which A is cheaper
    (per period, the mean cost of A's completed starts in a year below B's)."""
    from wxops.activities.aggregate import period_labels

    if not a.start.equals(b.start):
        raise DataError("the two fleet options were simulated on different start dates")
    sa, sb = fleet_summary(a, by=by), fleet_summary(b, by=by)
    keep = ["period", "n", "p50_h", "p90_h", "cost_p50", "cost_p90", "co2_p50_t"]
    out = sa[keep].merge(sb[keep], on="period", suffixes=("_a", "_b"))
    for c in ("p50_h", "p90_h", "cost_p50", "cost_p90"):
        out[f"d_{c}"] = out[f"{c}_a"] - out[f"{c}_b"]
    keys, labels = period_labels(a.start, by)
    both = ~a.censored & ~b.censored
    share = {}
    years = np.asarray(a.start.year)
    for kk in np.unique(keys):
        sel = (keys == kk) & both
        if not sel.any():
            share[labels[kk]] = float("nan")
            continue
        df = pd.DataFrame({"y": years[sel], "a": a.cost[sel], "b": b.cost[sel]}).groupby("y").mean()
        share[labels[kk]] = float((df["a"] < df["b"]).mean())
    out["p_a_cheaper_years"] = out["period"].map(share)
    return out


def summary_json(
    result: FleetResult,
    *,
    by: str = "month",
    deadline_h: float | None = None,
    site: str | None = None,
) -> dict[str, Any]:
    """The JSON object of ``wxops simulate`` on a fleet file."""
    return {
        "fleet": result.fleet,
        "site": site,
        "currency": result.currency,
        "method": result.method,
        "step_h": result.step_h,
        "record_start": result.record_start,
        "record_end": result.record_end,
        "base_duration_h": result.base_h,
        "base_cost": result.base_cost,
        "n_starts": result.n_starts,
        "n_censored": result.n_censored,
        "n_censored_end": result.n_censored_end,
        "n_censored_gap": result.n_censored_gap,
        "by": by,
        "vessels": list(result.vessels),
        "utilisation": result.utilisation(),
        "by_period": fleet_summary(result, by=by, deadline_h=deadline_h).to_dict(orient="records"),
        **({"notes": list(result.notes)} if result.notes else {}),
    }


def median_start(result: FleetResult) -> int:
    """Position of the completed start whose duration is the median (the lower one of two)."""
    ok = np.flatnonzero(~result.censored)
    d = result.duration_h[ok]
    order = np.argsort(d, kind="stable")
    return int(ok[order[(len(order) - 1) // 2]])


def timeline(
    series: pd.DataFrame, fleet: Fleet, start: pd.Timestamp, *, max_gap_h: float = 6.0
) -> pd.DataFrame:
    """Per-vessel segments of one start: ``vessel, activity, state, ready, begin, end`` (UTC).

    Waiting is ``[ready, begin)``; the state runs ``[begin, end)``.
    """
    res = simulate_fleet(
        series, fleet, starts=pd.DatetimeIndex([start]), max_gap_h=max_gap_h, trace_starts=[0]
    )
    dt = pd.Timedelta(hours=res.step_h)
    t0 = res.record_start
    rows = [
        {
            "vessel": s.vessel,
            "activity": s.activity,
            "state": s.state,
            "ready": t0 + s.ready * dt,
            "begin": t0 + s.begin * dt,
            "end": t0 + s.end * dt,
        }
        for s in res.segments[0]
    ]
    return pd.DataFrame(rows, columns=["vessel", "activity", "state", "ready", "begin", "end"])
