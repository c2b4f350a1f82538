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

from typing import Any

import numpy as np
import pandas as pd

from wxops.activities.calendar import Calendar, permitted
from wxops.activities.masks import StepMasks, sentinel, usable_masks
from wxops.activities.network import Network
from wxops.activities.plan import (
    AlphaSource,
    PlanStep,
    alpha_name,
    base_steps,
    compile_plan,
    n_steps,
)
from wxops.activities.plan_run import PlanRun, run_plan
from wxops.activities.record import add_wind_heights, conversion_notes, record_frame, step_h_of
from wxops.activities.simulate_result import REASONS, SimulationResult
from wxops.activities.starts import start_indices
from wxops.weather.choices import GAP_RULES, check_choice
from wxops.weather.errors import DataError

# The plan, the kernel and the result live in their own modules (plan, plan_run,
# simulate_result); their names stay importable from here, where users met them first.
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
    "REASONS",
]

#: how a missing step (after filling short gaps) counts (docs/methods.md 6 Gaps)


def simulate(
    series: pd.DataFrame,
    network: Network,
    *,
    starts: pd.DatetimeIndex | None = None,
    alpha: float | AlphaSource | None = None,
    max_gap_h: float = 6.0,
    per_activity: bool = False,
    frame: pd.DataFrame | None = None,
    mask_cache: dict[tuple, Any] | None = None,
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
    check_choice("--gaps", gaps, GAP_RULES)
    step_h = step_h_of(series)
    network = network.with_site(
        series.attrs.get("lat"), series.attrs.get("lon"), series.attrs.get("site")
    )
    if frame is None:
        frame = record_frame(series, network, max_gap_h=max_gap_h)
    n = len(frame)
    idx = pd.DatetimeIndex(series.index)  # the store's series: a UTC DatetimeIndex
    if n > 1 and (idx[-1] - idx[0]) != (n - 1) * pd.Timedelta(hours=step_h):
        raise DataError(
            f"the series is not on a regular {step_h:g} h grid ({n} rows from {idx[0]} "
            f"to {idx[-1]}): give it regular (wxops.weather.timeaxis.regularize)"
        )
    if starts is None:
        from wxops.activities.starts import select_starts

        starts = select_starts(idx)
    start_idx = start_indices(idx, starts, step_h)
    # (condition, calendar) -> StepMasks, and ("permitted", calendar) -> the calendar's mask
    cache: dict[tuple, Any] = mask_cache if mask_cache is not None else {}

    def masks(key: tuple) -> StepMasks:
        m = cache.get(key)
        if m is None:
            cond, cal = key
            perm = permitted_steps(cal) if cal is not None else None
            m = cache[key] = usable_masks(cond, frame, n, permitted=perm, gaps=gaps)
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
    assert run.gap_step is not None and run.gap_activity is not None  # run_plan gives both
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
            else f"alpha {alpha_name(alpha)} on the start decision of continuous activities"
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
        gap_activity=np.where(reason == "gap", run.gap_activity, ""),
        gap_step=np.where(reason == "gap", run.gap_step, -1),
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
