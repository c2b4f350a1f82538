"""The plain hour-by-hour reference of docs/methods.md 9 (vessels, trips, dispatch, states) and strategies.

Every vessel steps through time one step at a time: at each step it either takes the next
trip (when free, in file order), waits, or progresses its current activity; every step from
its mobilisation to its release gets one state label. Written from docs/methods.md 6/9 directly, on
the raw fleet mapping (not on the parsed Fleet), so that tests/test_fleet_reference.py
compares two independent readings.
"""

from __future__ import annotations

import datetime as dt
import math

import pandas as pd
from calendar_reference import ref_permitted
from hypothesis import strategies as st
from simulate_reference import ref_conditions, ref_fill_h, ref_workable
from simulate_strategies import CLOSED, HOURS

STATES = ("port", "transit", "working", "waiting")


def _steps(hours: float, step_h: float) -> int:
    return math.ceil(round(hours / step_h, 9))


class _Task:
    """One activity of one vessel: kind from its limits and mode; progress counted in steps."""

    def __init__(self, name, state, spec, step_h, item=None, with_=None):
        self.name, self.state, self.item, self.with_ = name, state, item, with_
        self.limits = spec.get("limits", {})
        self.cal = {k: spec[k] for k in ("daylight", "hours", "closed") if spec.get(k)}
        self.first: int | None = None  # the step it first progressed (its start)
        self.mode = spec.get("mode", "continuous")
        self.n_pop = _steps(spec["duration_h"], step_h)
        self.n_r = _steps(spec["duration_h"] + spec.get("contingency_h", 0), step_h)
        self.started = False
        self.done_steps = 0
        self.alongside = False  # a feeder waiting at site for its items' ``with`` activities


def _label(task: _Task) -> str:
    """The kernel's name of a task: transits are ``transit out`` and ``transit back``."""
    return {"out": "transit out", "back": "transit back"}.get(task.name, task.name)


def reference(
    spec: dict,
    columns: dict[str, list[float]],
    step_h: float,
    starts: list[int],
    max_gap_h: float = 6.0,
    t_first: str = "2001-03-01",
    lat: float | None = None,
    lon: float | None = None,
) -> list[dict]:
    """Per start: ``completion`` (step or None), ``reason`` ('', 'gap', 'end'),
    ``state`` {vessel: {state: steps}}, ``trips`` {vessel: n}, ``activities`` (sorted
    ``(vessel, activity, item, start step, end step)`` of every activity that ended inside
    the record; item 1-based, 0 for load and transits) and ``met_gap`` (None, or the
    earliest missing step met and the ``(activity, item)`` that met it there).

    Calendars (docs/methods.md 8: ``daylight``, ``hours``, ``closed`` on the load and the item
    activities, in the file's ``tz``) are decided by tests/calendar_reference.py per step:
    a step is usable when it is workable and permitted; an activity with a calendar and no
    limits waits for permitted steps as its mode says. ``t_first``, ``lat``, ``lon``: the
    first step's UTC time and the site."""
    rows = {k: ref_fill_h(v, step_h, max_gap_h) for k, v in columns.items()}
    n = len(next(iter(rows.values())))
    vessels = spec["vessel"]
    names = [v["name"] for v in vessels]
    acts = spec["items"]["activity"]
    groups = {a["with"] for a in acts if "with" in a}
    feeder = [v["name"] in groups or v.get("role") in groups for v in vessels]
    feeder_mode = bool(groups)
    dist = spec["port"]["distance_nm"]
    load = spec["items"].get("load", {"duration_h": 1.0})
    last_with = [a["name"] for a in acts if "with" in a][-1:] or [None]
    out = []
    tz = spec.get("tz", "UTC")
    t_base = pd.Timestamp(t_first, tz="UTC").to_pydatetime()
    memo: dict[tuple, bool] = {}

    def permit(task, u: int) -> bool:
        key = (repr(sorted(task.cal.items())), u)
        if key not in memo:
            memo[key] = ref_permitted(
                task.cal, t_base + dt.timedelta(hours=u * step_h), step_h, tz, lat, lon
            )
        return memo[key]

    def usable(task, u: int) -> bool:
        lim = task.limits
        if lim and not ref_workable(rows, ref_conditions({"limits": lim}), u):
            return False
        return not task.cal or permit(task, u)

    def missing(limits, t):
        return any(math.isnan(rows[k.rsplit("_", 1)[0]][t]) for k in limits)

    def transit_spec(v):
        d = {
            "duration_h": dist / v["speed_kn"],
            "mode": v.get("transit_mode", "interruptible"),
            "contingency_h": v.get("transit_contingency_h", 0),
        }
        if v.get("transit_limits"):
            d["limits"] = v["transit_limits"]
        return d

    def item_tasks(i):
        return [_Task(a["name"], "working", a, step_h, item=i, with_=a.get("with")) for a in acts]

    for t0 in starts:
        mob = [t0 + _steps(v.get("mobilisation_h", 0), step_h) for v in vessels]
        queue: list[list[_Task]] = [[] for _ in vessels]
        released: list[int | None] = [None] * len(vessels)
        state = [{s: 0 for s in STATES} for _ in vessels]
        trips = [0] * len(vessels)
        next_item = 0
        arrived: dict[int, int] = {}  # item -> step its carrier arrived at site
        with_done: dict[int, int] = {}  # item -> step its last ``with`` activity ended
        busy: dict[int, int] = {}  # item -> last step a ``with`` activity of it was worked
        gap = False
        hits: list[tuple[int, str, int]] = []
        done_acts: list[tuple] = []
        started_inst = [False] * len(vessels)
        order = [j for j in range(len(vessels)) if not feeder[j]] + [
            j for j in range(len(vessels)) if feeder[j]
        ]
        for t in range(t0, n + 1):
            for j in order:
                v = vessels[j]
                if t < mob[j] or released[j] is not None:
                    continue
                carrier = feeder[j] or not feeder_mode
                while True:
                    if not queue[j]:
                        if carrier and next_item < spec["items"]["count"]:
                            k = min(v["capacity"], spec["items"]["count"] - next_item)
                            its = list(range(next_item, next_item + k))
                            next_item += k
                            trips[j] += 1
                            q = [
                                _Task("load", "port", load, step_h),
                                _Task("out", "transit", transit_spec(v), step_h),
                            ]
                            if feeder_mode:
                                a = _Task(
                                    "alongside", "waiting", {"duration_h": 1}, step_h, item=its
                                )
                                a.alongside = True
                                q.append(a)
                            else:
                                for i in its:
                                    q += item_tasks(i)
                            q.append(_Task("back", "transit", transit_spec(v), step_h))
                            queue[j] = q
                        elif not carrier and not started_inst[j]:
                            started_inst[j] = True
                            q = [_Task("out", "transit", transit_spec(v), step_h)]
                            for i in range(spec["items"]["count"]):
                                q += item_tasks(i)
                            q.append(_Task("back", "transit", transit_spec(v), step_h))
                            queue[j] = q
                        else:
                            released[j] = t
                            break
                    task = queue[j][0]
                    if task.alongside:
                        last = task.item[-1]
                        if last in with_done and with_done[last] <= t:
                            queue[j].pop(0)
                            continue
                        if t < n:
                            state[j][
                                "working" if any(busy.get(i) == t for i in task.item) else "waiting"
                            ] += 1
                        break
                    if t >= n:
                        break
                    if task.with_ is not None and not (
                        task.item in arrived and arrived[task.item] <= t
                    ):
                        state[j]["waiting"] += 1
                        break
                    lim = task.limits
                    progress = False
                    item_no = 0 if task.item is None or task.alongside else task.item + 1
                    if not lim and not task.cal:
                        progress = True
                    elif task.mode == "continuous":
                        if task.started:
                            progress = True
                        elif t + task.n_r <= n and all(
                            usable(task, u) for u in range(t, t + task.n_r)
                        ):
                            task.started = progress = True
                        elif missing(lim, t):
                            gap = True
                            hits.append((t, _label(task), item_no))
                    else:
                        if missing(lim, t):
                            gap = True
                            hits.append((t, _label(task), item_no))
                        progress = usable(task, t)
                    if not progress:
                        state[j]["waiting"] += 1
                        break
                    state[j][task.state] += 1
                    if task.first is None:
                        task.first = t
                    if task.with_ is not None:
                        busy[task.item] = t
                    task.done_steps += 1
                    if task.done_steps == task.n_pop:
                        queue[j].pop(0)
                        done_acts.append((names[j], _label(task), item_no, task.first, t + 1))
                        if task.name == "out" and feeder_mode and feeder[j]:
                            for i in queue[j][0].item:
                                arrived[i] = t + 1
                        if task.with_ is not None and task.name == last_with[0]:
                            with_done[task.item] = t + 1
                    break
        ok = all(r is not None for r in released) and next_item >= spec["items"]["count"]
        comp = max(released) if ok else None
        if comp is not None and comp > n:
            comp = None
        reason = "gap" if gap else ("" if comp is not None else "end")
        out.append(
            {
                "completion": comp if reason == "" else None,
                "reason": reason,
                "state": {names[j]: state[j] for j in range(len(vessels))},
                "trips": {names[j]: trips[j] for j in range(len(vessels))},
                "activities": sorted(done_acts),
                "met_gap": None
                if not hits
                else (hits[0][0], {(a, i) for u, a, i in hits if u == hits[0][0]}),
            }
        )
    return out


# ---------------------------------------------------------------- strategies


@st.composite
def activity_specs(draw, prefix="a", with_=None, calendars=False):
    k = draw(st.integers(1, 3))
    acts = []
    for i in range(k):
        a = {"name": f"{prefix}{i}", "duration_h": draw(st.sampled_from([1, 2, 3, 4.5]))}
        if draw(st.booleans()):
            a["contingency_h"] = draw(st.sampled_from([0, 1, 2.5]))
        if draw(st.integers(0, 3)):
            a["limits"] = {"hs_max": draw(st.sampled_from([1.0, 1.5, 2.0, 2.5]))}
            if draw(st.booleans()):
                a["mode"] = "interruptible"
        if calendars:
            if draw(st.integers(0, 2)) == 0:
                a["daylight"] = draw(st.sampled_from([True, "civil"]))
            if draw(st.integers(0, 2)) == 0:
                a["hours"] = draw(st.sampled_from(HOURS))
            if draw(st.integers(0, 3)) == 0:
                a["closed"] = draw(st.sampled_from(CLOSED))
            if "limits" not in a and draw(st.booleans()):
                a["mode"] = "interruptible"
        acts.append(a)
    if with_ is not None:
        for i in sorted(draw(st.sets(st.integers(0, k - 1), min_size=1))):
            acts[i]["with"] = with_
    return acts


@st.composite
def fleets(draw, feeder: bool | None = None, calendars: bool = False):
    """A random fleet mapping: 1-3 vessels (or one installer and 1-2 feeders), few items;
    ``calendars``: daylight, working hours and closures on the load and item activities, a tz."""
    feeder = draw(st.booleans()) if feeder is None else feeder
    nv = draw(st.integers(1, 3)) if not feeder else draw(st.integers(2, 3))
    vessels = []
    for j in range(nv):
        v = {
            "name": f"v{j}",
            "speed_kn": draw(st.sampled_from([5, 8, 10, 12])),
            "capacity": draw(st.integers(1, 3)),
        }
        if draw(st.booleans()):
            v["transit_limits"] = {"hs_max": draw(st.sampled_from([2.0, 2.5, 3.0]))}
            if draw(st.booleans()):
                v["transit_mode"] = "continuous"
        if draw(st.booleans()):
            v["mobilisation_h"] = draw(st.sampled_from([1, 2, 5]))
        v["rates"] = {s: draw(st.sampled_from([0, 24, 48, 100])) for s in STATES}
        v["fuel_t_per_day"] = {s: draw(st.sampled_from([0, 1, 2.4])) for s in STATES}
        vessels.append(v)
    if feeder:
        for v in vessels[1:]:
            v["role"] = "feeder"
        del vessels[0]["capacity"]
    load = {"duration_h": draw(st.sampled_from([1, 2, 3]))}
    if draw(st.integers(0, 2)) == 0:
        load["limits"] = {"hs_max": 2.5}
    if calendars and draw(st.integers(0, 2)) == 0:
        load["hours"] = draw(st.sampled_from(HOURS))
    out = {
        "name": "f",
        "port": {"distance_nm": draw(st.sampled_from([5, 10, 20]))},
        "vessel": vessels,
        "items": {
            "count": draw(st.integers(1, 6)),
            "load": load,
            "activity": draw(
                activity_specs(with_="feeder" if feeder else None, calendars=calendars)
            ),
        },
    }
    if calendars:
        out["tz"] = draw(st.sampled_from(["UTC", "Europe/Oslo", "America/New_York"]))
    return out
