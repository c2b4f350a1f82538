"""The fleet campaign kernel: trips, vessels and states advanced for every start at once.

Holds what :func:`wxops.activities.fleet.simulate.simulate_fleet` runs (docs/methods.md 9): the
masks of the compiled activities (:class:`FleetMasks`, shared with the network simulation
through :func:`wxops.activities.masks.usable_masks`), the compiled load, transit and item
steps (:class:`FleetPlan`), the vectorised :func:`kernel` and the :func:`costs` per start.
The only Python loops are over trips, the items of a trip and the activities of the item
chain; in each, every start advances at once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from wxops.activities.calendar import Calendar, permitted
from wxops.activities.fleet.model import STATES, Fleet
from wxops.activities.masks import StepMasks, sentinel, usable_masks
from wxops.activities.network import Network
from wxops.activities.plan import PlanStep, compile_plan, n_steps

__all__ = [
    "ActivityRun",
    "FleetMasks",
    "FleetPlan",
    "STATE_INDEX",
    "Segment",
    "costs",
    "kernel",
    "one_step",
]

#: position of each state (:data:`~wxops.activities.fleet.model.STATES`) on the state axis
STATE_INDEX = {s: i for i, s in enumerate(STATES)}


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


class FleetMasks:
    """Per (condition, calendar), once: the usable-step indices and the missing-step counts.

    The same masks the network simulation uses (:func:`~wxops.activities.masks.usable_masks`:
    usable = workable and permitted by the calendar, docs/methods.md 8; missing steps from
    :func:`~wxops.activities.masks.known`, the docs/methods.md 6 gap rule), so a fleet's item
    network and the same network simulated alone agree step for step.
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
            p = None
            if cal is not None and self.index is not None:
                p = self._perm.get(cal)
                if p is None:
                    p = self._perm[cal] = permitted(cal, self.index, self.step_h)
            m = self._m[key] = usable_masks(cond, self.frame, self.n, permitted=p, gaps=self.gaps)
        return m

    def run(
        self, step: PlanStep, ready: np.ndarray, need: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Start and end step of ``step`` ready at ``ready`` (sentinel past the record) and the
        first missing step it met (``-1`` where none; docs/methods.md 6 Gaps; only where
        ``need``, elsewhere some step of the range, see :meth:`StepMasks.first_unknown`)."""
        n, sent = self.n, sentinel(self.n)
        if step.kind == "independent":
            e = ready + step.n_pop
            return ready, np.where(e > n, sent, e), np.full(ready.shape, -1, dtype=np.int64)
        m = self.masks(step)
        if step.kind == "continuous":
            s, e = m.continuous(ready, step.n_pop, step.n_r)
            gap = m.first_unknown(ready, s, need)  # candidate starts [ready, s), or to the end
        else:
            s, e = m.interruptible(ready, step.n_pop)
            gap = m.first_unknown(ready, e, need)
        return s, e, np.where(ready < sent, gap, -1)


def one_step(
    activity: Any,
    step_h: float,
    alpha: Any = None,
    notes: list[str] | None = None,
    standard: str | None = None,
) -> PlanStep:
    return compile_plan(Network(activity.name, (activity,)), step_h, alpha, notes, standard)[0]


@dataclass(frozen=True)
class ActivityRun:
    """One activity of the campaign as the kernel ran it, for the starts ``on``
    (docs/methods.md 9: per-activity rows name the vessel and the trip).

    ``activity`` is the activity's name (``load``, ``transit out``, ``transit back`` or an
    item activity); ``trip`` the campaign's trip number (1, 2, ... in dispatch order; 0 for
    the installation vessel's own transits); ``item`` the item number per start (1-based;
    None for load and transits); ``vessel`` the vessel index per start; ``start``/``end``
    step indices per start.
    """

    activity: str
    trip: int
    item: np.ndarray | None
    vessel: np.ndarray
    on: np.ndarray
    start: np.ndarray
    end: np.ndarray


@dataclass
class FleetPlan:
    load: PlanStep
    transit: list[PlanStep]
    items: list[PlanStep]
    with_: list[bool]

    @classmethod
    def of(
        cls,
        fleet: Fleet,
        step_h: float,
        alpha: Any = None,
        notes: list[str] | None = None,
        standard: str | None = None,
    ) -> FleetPlan:
        """The fleet's activities compiled for a step ``dt`` [h]; ``alpha`` (one number or a
        table) reduces the start decisions of continuous activities as in a network
        (RP-H103 8.5.3.6, :func:`~wxops.activities.plan.compile_plan`), ``notes`` says so."""
        items = compile_plan(fleet.items, step_h, alpha, notes, standard)
        return cls(
            load=one_step(fleet.load, step_h, alpha, notes, standard),
            transit=[one_step(v.transit, step_h, alpha, notes, standard) for v in fleet.vessels],
            items=items,
            with_=[s.name in fleet.with_ for s in items],
        )


def kernel(
    fleet: Fleet,
    plan: FleetPlan,
    mk: FleetMasks,
    start_idx: np.ndarray,
    trace: dict[int, list[Segment]] | None = None,
    record: list[ActivityRun] | None = None,
) -> dict[str, np.ndarray]:
    """Vectorised docs/methods.md 9 over all starts: completion, state steps, trips, censor flags.

    Returns ``completion``, ``release``, ``steps`` (vessel, state, start), ``trips``,
    ``gap``, ``end`` and, for the gap rule's message, per start the first missing step met
    (``gap_step``, ``-1`` none) and the activity, item (0 none), trip and vessel that met it
    (``gap_activity``, ``gap_item``, ``gap_trip``, ``gap_vessel``). ``record`` (if given)
    receives every :class:`ActivityRun`.
    """
    n, sent = mk.n, sentinel(mk.n)
    V, S = len(fleet.vessels), start_idx.size
    ar = np.arange(S)
    steps = np.zeros((V, len(STATES), S), dtype=np.int64)
    trips = np.zeros((V, S), dtype=np.int64)
    gap = np.zeros(S, bool)
    gap_step = np.full(S, -1, dtype=np.int64)
    gap_act = np.full(S, "", dtype=object)
    gap_item = np.zeros(S, dtype=np.int64)
    gap_trip = np.zeros(S, dtype=np.int64)
    gap_vessel = np.full(S, -1, dtype=np.int64)
    trip_no = 0
    mob = np.array([n_steps(v.mobilisation_h, mk.step_h) for v in fleet.vessels])
    caps = np.array([v.capacity or 0 for v in fleet.vessels], dtype=np.int64)

    def add(vi: Any, state: str, x: Any, on: np.ndarray) -> None:
        steps[vi, STATE_INDEX[state], ar] += np.where(on, x, 0)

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
        label: str | None = None,
        item: np.ndarray | None = None,
        trip: int | None = None,
    ) -> np.ndarray:
        """Run one activity on vessel(s) ``vi`` for the starts ``on``; waiting from ``wait_from``."""
        # the first missing step is searched only where it could be earlier than the one known
        s, e, g = mk.run(step, ready, (gap_step < 0) | (ready < gap_step))
        met = on & (g >= 0)
        if met.any():
            gap[:] |= met
            first = met & ((gap_step < 0) | (g < gap_step))
            gap_step[first] = g[first]
            gap_act[first] = label or step.name
            gap_item[first] = 0 if item is None else item[first]
            gap_trip[first] = trip_no if trip is None else trip
            gap_vessel[first] = np.broadcast_to(np.asarray(vi), (S,))[first]
        if record is not None:
            record.append(
                ActivityRun(
                    label or step.name,
                    trip_no if trip is None else trip,
                    None if item is None else item.copy(),
                    np.broadcast_to(np.asarray(vi), (S,)).copy(),
                    on.copy(),
                    s,
                    e,
                )
            )
        add(vi, state, step.n_pop, on)
        w0 = ready if wait_from is None else wait_from
        add(vi, "waiting", e - w0 - step.n_pop, on)
        note(vi, state, step.name, w0, e, step.n_pop, on)
        return np.where(on, e, ready)

    def transit(vi: np.ndarray, ready: np.ndarray, on: np.ndarray, label: str) -> np.ndarray:
        out = ready.copy()
        for v in np.unique(vi[on]):
            sel = on & (vi == v)
            e = activity(int(v), plan.transit[v], "transit", ready, sel, label=label)
            out = np.where(sel, e, out)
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
        ti = activity(
            inst, plan.transit[inst], "transit", start_at(inst), ones, label="transit out", trip=0
        )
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
        trip_no += 1
        done = fleet.n_items - remaining  # items installed before this trip
        r = activity(vi, plan.load, "port", t, act, label="load")
        r = transit(vi, r, act, "transit out")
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
                    e = activity(inst, step, "working", rd, on, wait_from=ri, item=done + i + 1)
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
                    r = activity(vi, step, "working", r, on, item=done + i + 1)
        r = transit(vi, r, act, "transit back")
        free[c, ar] = np.where(act, r, t)
        remaining = np.where(act, remaining - k, remaining)
    release = np.full((V, S), -1, dtype=np.int64)
    release[carriers] = free
    if feeder_mode:
        release[inst] = activity(
            inst, plan.transit[inst], "transit", ti, np.ones(S, bool), label="transit back", trip=0
        )
    completion = release.max(axis=0)
    end = (remaining > 0) | (completion > n)
    return {
        "completion": np.where(end, sent, completion),
        "release": release,
        "steps": steps,
        "trips": trips,
        "gap": gap,
        "end": end & ~gap,
        "gap_step": gap_step,
        "gap_activity": gap_act,
        "gap_item": gap_item,
        "gap_trip": gap_trip,
        "gap_vessel": gap_vessel,
    }


def costs(fleet: Fleet, state_h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cost [currency], fuel [t] and CO2 [t] per start from hours per vessel and state."""
    rate = np.array([[v.rates[s] for s in STATES] for v in fleet.vessels]) / 24.0
    fuel = np.array([[v.fuel_t_per_day[s] for s in STATES] for v in fleet.vessels]) / 24.0
    co2 = np.array([v.co2_per_t_fuel for v in fleet.vessels])
    mob = sum(v.mobilisation for v in fleet.vessels)
    cost = np.einsum("vs,vsn->n", rate, state_h) + mob
    fuel_v = np.einsum("vs,vsn->vn", fuel, state_h)
    return cost, fuel_v.sum(axis=0), (fuel_v * co2[:, None]).sum(axis=0)
