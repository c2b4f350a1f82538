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

from typing import Any

import numpy as np
import pandas as pd

from wxops.activities.fleet.kernel import (
    ActivityRun,
    FleetMasks,
    FleetPlan,
    Segment,
    costs,
    kernel,
)
from wxops.activities.fleet.model import STATES, Fleet
from wxops.activities.fleet.result import FleetResult
from wxops.activities.plan import alpha_name, n_steps
from wxops.activities.record import conversion_notes, record_frame, step_h_of
from wxops.activities.starts import start_indices
from wxops.weather.choices import GAP_RULES, check_choice
from wxops.weather.errors import DataError

# The kernel, the result and the summaries live in fleet.kernel, fleet.result and
# fleet.summaries; import their names from there.
__all__ = [
    "nominal",
    "nominal_calendar",
    "simulate_fleet",
    "timeline",
]


def nominal(fleet: Fleet, step_h: float = 1.0) -> dict[str, Any]:
    """The campaign without weather (every step workable): duration, cost, trips per vessel.

    Returns ``duration_h``, ``cost``, ``fuel_t``, ``co2_t``, ``trips`` (per vessel) and
    ``state_h`` (per vessel, per state) [h].
    """
    plan = FleetPlan.of(fleet, step_h)
    per_trip = (
        plan.load.n_pop
        + 2 * max(p.n_pop for p in plan.transit)
        + max(v.capacity or 1 for v in fleet.vessels) * sum(p.n_pop for p in plan.items)
    )
    mob = max(n_steps(v.mobilisation_h, step_h) for v in fleet.vessels)
    n = mob + (fleet.n_items + 2) * per_trip + 4 * max(p.n_pop for p in plan.transit) + 1
    mk = FleetMasks(None, n, step_h)
    k = kernel(fleet, plan, mk, np.zeros(1, dtype=np.int64))
    state_h = k["steps"].astype(float) * step_h
    cost, fuel, co2 = costs(fleet, state_h)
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


def nominal_calendar(
    fleet: Fleet,
    lat: float | None = None,
    lon: float | None = None,
    *,
    step_h: float = 1.0,
    year: int = 2001,
) -> dict[str, float | None]:
    """The campaign without weather but with its calendars (docs/methods.md 8, 9): per start
    month, the duration [h] of a start on its 1st (00:00 UTC) of ``year`` with every step
    workable and daylight, working hours and closures kept (what ``network check`` prints).

    None for a month whose start cannot complete within ten times the plain nominal duration
    plus a year (a calendar that hardly ever permits the work). Daylight needs ``lat``/``lon``
    (ConfigError otherwise, from :meth:`Fleet.with_site`).
    """
    from wxops.activities.starts import MONTHS

    fleet = fleet.with_site(lat, lon)
    plan = FleetPlan.of(fleet, step_h)
    base = n_steps(nominal(fleet, step_h)["duration_h"], step_h)
    n = n_steps(366 * 24, step_h) + 10 * base
    idx = pd.date_range(
        f"{year}-01-01", periods=n, freq=pd.Timedelta(hours=step_h), tz="UTC", name="time"
    )
    firsts = pd.DatetimeIndex([pd.Timestamp(year, m, 1, tz="UTC") for m in range(1, 13)])
    start_idx = start_indices(idx, firsts, step_h)
    k = kernel(fleet, plan, FleetMasks(None, n, step_h, index=idx), start_idx)
    dur = (k["completion"] - start_idx).astype(float) * step_h
    return {MONTHS[m]: (None if k["end"][m] else float(dur[m])) for m in range(12)}


def simulate_fleet(
    series: pd.DataFrame,
    fleet: Fleet,
    *,
    starts: pd.DatetimeIndex | None = None,
    max_gap_h: float = 6.0,
    gaps: str = "censor",
    trace_starts: list[int] | None = None,
    per_activity: bool = False,
    alpha: Any = None,
    standard: str | None = None,
) -> FleetResult:
    """Simulate a fleet campaign on ``series`` from every start (docs/methods.md 9 on 6 and 8).

    Parameters
    ----------
    series : regular UTC record with canonical columns (``Store.series``), ``attrs["step_h"]``.
    fleet : a validated :class:`~wxops.activities.fleet.model.Fleet`.
    starts : start times on the record's grid (default daily at 00:00 UTC).
    max_gap_h : gaps up to this length [h] are filled (docs/methods.md 1.3).
    gaps : ``censor`` (docs/methods.md 6: a start meeting a missing step is censored ``gap``) or
        ``unworkable`` (missing = not workable, the old reading; the notes say so).
    trace_starts : positions (in ``starts``) whose per-vessel segments to keep, in
        ``result.segments`` (for the timeline plot).
    per_activity : keep every activity's start and end per start (``result.per_activity()``,
        the schedule: docs/methods.md 8, 9).
    alpha, standard : forecast uncertainty as in :func:`wxops.activities.simulate.simulate`:
        ``OP_WF = alpha OP_LIM`` on the start decision of continuous activities (load,
        transits, item activities; RP-H103 8.5.3.6); the record stays the truth.

    Raises
    ------
    DataError : a needed variable is absent, a start off the record, or every start censored.
    """
    if len(series) == 0:
        raise DataError("the series is empty")
    check_choice("--gaps", gaps, GAP_RULES)
    step_h = step_h_of(series)
    fleet = fleet.with_site(
        series.attrs.get("lat"), series.attrs.get("lon"), series.attrs.get("site")
    )
    net = fleet.network()
    frame = record_frame(series, net, max_gap_h=max_gap_h)
    n = len(frame)
    if starts is None:
        from wxops.activities.starts import select_starts

        starts = select_starts(pd.DatetimeIndex(series.index))
    start_idx = start_indices(pd.DatetimeIndex(series.index), starts, step_h)
    mk = FleetMasks(frame, n, step_h, index=series.index, gaps=gaps)
    notes = conversion_notes(net, frame)
    if gaps == "unworkable":
        notes.append("missing data counted as bad weather (--gaps unworkable)")
    plan = FleetPlan.of(fleet, step_h, alpha, notes, standard)
    trace: dict[int, list[Segment]] | None = {j: [] for j in trace_starts} if trace_starts else None
    record: list[ActivityRun] | None = [] if per_activity else None
    k = kernel(fleet, plan, mk, start_idx, trace, record)
    reason = np.where(k["gap"], "gap", np.where(k["end"], "end", "")).astype(object)
    cens = reason != ""
    state_h = k["steps"].astype(float) * step_h
    state_h[:, :, cens] = np.nan
    cost, fuel, co2 = costs(fleet, state_h)
    base = nominal(fleet, step_h)
    dur = (k["completion"] - start_idx).astype(float) * step_h
    dur[cens] = np.nan
    # wow excludes calendar time (docs/methods.md 8): the reference is the same campaign with every step
    # workable and the calendars kept; calendar_h is that run's excess over the plain nominal.
    has_cal = any(st.calendar is not None for st in [plan.load, *plan.transit, *plan.items])
    if has_cal:
        cals = [st.calendar for st in [plan.load, *plan.transit, *plan.items] if st.calendar]
        for cal in dict.fromkeys(cals):
            notes.append(
                f"calendar: {cal.describe()} (wow excludes calendar time; calendar_h "
                "reported apart)"
            )
        perfect = kernel(fleet, plan, FleetMasks(None, n, step_h, index=series.index), start_idx)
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
        method="record"
        if alpha is None
        else f"alpha {alpha_name(alpha)} on the start decision of continuous activities",
        calendar_h=ref - base["duration_h"],
        has_calendar=has_cal,
        activity_runs=record or [],
        gap_step=np.where(reason == "gap", k["gap_step"], -1),
        gap_activity=np.where(reason == "gap", k["gap_activity"], ""),
        gap_item=k["gap_item"],
        gap_trip=k["gap_trip"],
        gap_vessel=k["gap_vessel"],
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
