"""Statistics of simulated networks per start period (docs/methods.md 6, RP-H103 8.5.3, 8.5.4).

Per start period (calendar month of the start, week of the year, or all):
the number of starts, of censored starts (excluded from every statistic), the
mean and P10/P50/P90 of total duration and of waiting on weather, the
probability of completing within a deadline, and exceedance curves.
Percentiles interpolate linearly (numpy's default, as docs/methods.md 2.5).
Weeks are 7-day blocks of the year from 1 January (``W01`` .. ``W53``), so
every year has the same weeks.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
import pandas as pd

from wxops.activities.simulate_result import SimulationResult
from wxops.activities.starts import MONTHS, parse_schedule_day, start_time_of_day
from wxops.weather.choices import CAMPAIGN_BY, SIMULATION_BY, check_choice
from wxops.weather.errors import InputError

__all__ = [
    "BY",
    "period_labels",
    "summarise",
    "exceedance",
    "rank_campaign",
    "summary_dict",
    "activity_summary",
    "schedule",
    "censoring_warnings",
    "CENSORED_SHARE",
]

#: docs/methods.md 8 "Censoring is reported where it may bias": a period with more than this
#: share of its starts censored is flagged (and a start month censored more than twice as
#: often as another)
CENSORED_SHARE = 0.10

BY = SIMULATION_BY  # one list: wxops.weather.choices
_QUANTS = np.linspace(0.0, 1.0, 21)


def period_labels(start: pd.DatetimeIndex, by: str) -> tuple[np.ndarray, list[str]]:
    """Period key of each start and the ordered list of all labels for ``by``."""
    if by == "month":
        keys = np.asarray(start.month) - 1
        return keys, list(MONTHS)
    if by == "week":
        keys = (np.asarray(start.day_of_year) - 1) // 7
        return keys, [f"W{k + 1:02d}" for k in range(53)]
    if by == "all":
        return np.zeros(len(start), dtype=int), ["all"]
    raise InputError(f"--by {by!r}: use one of {', '.join(BY)}")


def _stats(d: np.ndarray, w: np.ndarray, deadline_h: float | None) -> dict[str, float]:
    if d.size == 0:
        nan = float("nan")
        out = dict(
            mean_h=nan,
            p10_h=nan,
            p50_h=nan,
            p90_h=nan,
            wow_mean_h=nan,
            wow_p50_h=nan,
            wow_p90_h=nan,
        )
    else:
        p = np.percentile(d, [10, 50, 90])
        q = np.percentile(w, [50, 90])
        out = dict(
            mean_h=float(d.mean()),
            p10_h=float(p[0]),
            p50_h=float(p[1]),
            p90_h=float(p[2]),
            wow_mean_h=float(w.mean()),
            wow_p50_h=float(q[0]),
            wow_p90_h=float(q[1]),
        )
    if deadline_h is not None:
        out["p_deadline"] = float(np.mean(d <= deadline_h)) if d.size else float("nan")
    return out


def summarise(
    result: SimulationResult, *, by: str = "month", deadline_h: float | None = None
) -> pd.DataFrame:
    """One row per start period with ``n`` (completed starts), ``n_censored`` and the statistics [h].

    Columns: ``period, n_starts, n, n_censored, n_censored_end, n_censored_gap,
    n_censored_restarts`` (docs/methods.md 6, 8: censored starts by reason, never in the
    statistics), ``mean_h, p10_h, p50_h, p90_h,
    wow_mean_h, wow_p50_h, wow_p90_h`` (+ ``calendar_mean_h, calendar_p50_h`` when
    an activity has a calendar; + ``p_deadline``: the fraction of the
    period's completed starts with ``duration_h <= deadline_h``). Periods
    without a start are left out.
    """
    keys, labels = period_labels(result.start, by)
    ok = ~result.censored
    rows = []
    for k in np.unique(keys):
        sel = keys == k
        d = result.duration_h[sel & ok]
        w = result.wow_h[sel & ok]
        extra = {}
        if result.has_calendar and result.calendar_h is not None:
            # the calendar's own share (docs/methods.md 8), beside the waiting
            c = result.calendar_h[sel & ok]
            extra = {
                "calendar_mean_h": float(c.mean()) if c.size else float("nan"),
                "calendar_p50_h": float(np.percentile(c, 50)) if c.size else float("nan"),
            }
        rows.append(
            {
                "period": labels[k],
                "n_starts": int(sel.sum()),
                "n": int(d.size),
                "n_censored": int((sel & ~ok).sum()),
                **{
                    f"n_censored_{r}": int((sel & (result.reason == r)).sum())
                    for r in ("end", "gap", "restarts")
                },
                **_stats(d, w, deadline_h),
                **extra,
            }
        )
    return pd.DataFrame(rows)


def censoring_warnings(result: Any, *, by: str = "month") -> list[str]:
    """Where censoring may bias the percentiles (docs/methods.md 8), in words.

    One line per start period (``by``) with more than :data:`CENSORED_SHARE` of its starts
    censored (``gap``, ``end``, ``restarts``), and one when the share of one start month
    censored by the weather (``gap``, ``restarts``; not ``end``, the record's last starts) is
    more than twice that of another (start months with starts only). ``result`` is
    a network or fleet result (``start``, ``reason``). Empty when nothing may bias.
    """
    reason = np.asarray(result.reason, dtype=object)
    cens = reason != ""
    if not cens.any():
        return []
    out: list[str] = []
    keys, labels = period_labels(result.start, by)
    for k in np.unique(keys):
        sel = keys == k
        n, c = int(sel.sum()), int((sel & cens).sum())
        if c > CENSORED_SHARE * n:
            why = ", ".join(
                f"{int((sel & (reason == r)).sum())} {r}"
                for r in ("gap", "end", "restarts")
                if (sel & (reason == r)).any()
            )
            out.append(
                f"{labels[k]}: {c} of {n} starts censored ({c / n:.0%}; {why}): its "
                "percentiles describe only the starts that completed and may be biased"
            )
    # unevenness by month counts the censoring the weather may cause (a gap, restarts run
    # out); `end` falls on the record's last starts whatever the weather, so a record ending
    # in December would always "censor" December more
    weather = np.isin(reason, ("gap", "restarts"))
    if not weather.any():
        return out
    m = np.asarray(result.start.month) - 1
    months = np.unique(m)
    n_m = np.array([(m == k).sum() for k in months])  # a loop over months
    c_m = np.array([weather[m == k].sum() for k in months])
    share = c_m / n_m
    hi, lo = int(np.argmax(share)), int(np.argmin(share))
    if len(months) > 1 and share[hi] > 2 * share[lo]:

        def pct(x: float) -> str:
            return f"{x:.0%}" if x == 0 or x >= 0.095 else f"{x:.1%}"

        out.append(
            f"censoring is uneven by start month: {MONTHS[months[hi]]} {c_m[hi]} of "
            f"{n_m[hi]} starts ({pct(share[hi])}) against {MONTHS[months[lo]]} {c_m[lo]} of "
            f"{n_m[lo]} ({pct(share[lo])}) (buoys fail in storms: the starts that survive may "
            "be the benign ones)"
        )
    return out


def exceedance(result: SimulationResult, *, by: str = "month") -> pd.DataFrame:
    """Exceedance curves: per period, ``duration_h`` at 21 levels and ``p_exceed = P(D > d)``.

    The levels are the period's duration quantiles 0, 5, ..., 100 % (linear
    interpolation); ``p_exceed`` is the empirical fraction of completed starts
    whose duration is strictly greater than the level.
    """
    keys, labels = period_labels(result.start, by)
    ok = ~result.censored
    rows: list[dict[str, Any]] = []
    for k in np.unique(keys):
        d = np.sort(result.duration_h[(keys == k) & ok])
        if d.size == 0:
            continue
        levels = np.unique(np.quantile(d, _QUANTS))
        p = 1.0 - np.searchsorted(d, levels, side="right") / d.size
        rows.extend(
            {"period": labels[k], "duration_h": float(x), "p_exceed": float(y)}
            for x, y in zip(levels, p)
        )
    return pd.DataFrame(rows, columns=["period", "duration_h", "p_exceed"])


def rank_campaign(
    result: SimulationResult, *, by: str = "week", rank_by: str = "p50"
) -> pd.DataFrame:
    """Start periods ranked by P50 then P90 duration, then P50 waiting (best first), ``rank`` from 1;
    ``rank_by="p90"``: by P90 then P50.

    Periods with no completed start rank last (their statistics are NaN).
    """
    check_choice("--by", by, CAMPAIGN_BY)
    check_choice("--rank-by", rank_by, ("p50", "p90"))
    s = summarise(result, by=by)
    s = s.sort_values(["p50_h", "p90_h", "wow_p50_h"], kind="stable", na_position="last")
    s.insert(0, "rank", np.arange(1, len(s) + 1))
    s = s.reset_index(drop=True)
    if rank_by == "p90":
        s = s.sort_values(["p90_h", "p50_h"], kind="stable", na_position="last")
        s["rank"] = range(1, len(s) + 1)
        s = s.reset_index(drop=True)
    return s


def summary_dict(
    result: SimulationResult,
    *,
    by: str = "month",
    deadline_h: float | None = None,
    site: str | None = None,
    with_exceedance: bool = True,
) -> dict[str, Any]:
    """The JSON object of ``wxops simulate``: network, record, counts, ``by_period`` (and curves)."""
    out: dict[str, Any] = {
        "network": result.network,
        "site": site,
        "method": result.method,
        "step_h": result.step_h,
        "record_start": result.record_start,
        "record_end": result.record_end,
        "base_duration_h": result.base_h,
        "gaps": result.gaps,
        "n_starts": result.n_starts,
        **result.censored_counts(),
        "by": by,
    }
    if deadline_h is not None:
        out["deadline_h"] = float(deadline_h)
    out["by_period"] = summarise(result, by=by, deadline_h=deadline_h).to_dict(orient="records")
    out["censoring_warnings"] = censoring_warnings(result, by=by)
    if result.notes:
        out["notes"] = list(result.notes)
    if with_exceedance:
        ex = exceedance(result, by=by)
        out["exceedance"] = {
            p: g[["duration_h", "p_exceed"]].to_dict(orient="records")
            for p, g in ex.groupby("period", sort=False)
        }
    return out


_SCHED = ("start_p10_h", "start_p50_h", "start_p90_h", "end_p10_h", "end_p50_h", "end_p90_h")


def activity_summary(
    result: SimulationResult,
    *,
    by: str = "month",
    method: Literal["linear", "inverted_cdf"] = "linear",
) -> pd.DataFrame:
    """Per start period and activity: P10/P50/P90 of its start and end [h from the start date].

    Uncensored starts only; after restarts, an activity's start and end are
    those of its last attempt (docs/methods.md 8 Schedules). Columns ``period,
    activity, n, start_p10_h, start_p50_h, start_p90_h, end_p10_h, end_p50_h,
    end_p90_h``. Needs ``simulate(..., per_activity=True)``. ``method`` is numpy's
    percentile method: ``linear`` (docs/methods.md 8 Percentiles) or ``inverted_cdf`` (the
    schedule's dates: every value one a start reached). An activity some starts do not
    have (a fleet's later trips, start step ``-1``) counts over the starts that have it.
    """
    if not result.activity_steps:
        raise ValueError("activity_summary needs simulate(..., per_activity=True)")
    keys, labels = period_labels(result.start, by)
    ok = ~result.censored
    t0 = (result.start - result.record_start) / pd.Timedelta(hours=result.step_h)
    t0 = np.rint(np.asarray(t0, dtype=float)).astype(np.int64)
    rows = []
    for k in np.unique(keys):
        sel = (keys == k) & ok
        for name, (s, e) in result.activity_steps.items():  # a loop over activities
            has = sel & (s >= 0)
            row: dict[str, Any] = {"period": labels[k], "activity": name, "n": int(has.sum())}
            if has.any():
                hs = (s[has] - t0[has]) * result.step_h
                he = (e[has] - t0[has]) * result.step_h
                qs = np.percentile(hs, [10, 50, 90], method=method)
                qe = np.percentile(he, [10, 50, 90], method=method)
                row.update(zip(_SCHED, [*map(float, qs), *map(float, qe)]))
            else:
                row.update({c: float("nan") for c in _SCHED})
            rows.append(row)
    return pd.DataFrame(rows, columns=["period", "activity", "n", *_SCHED])


def schedule(
    result: SimulationResult, day: str, *, today: pd.Timestamp | None = None
) -> list[dict]:
    """The probabilistic schedule of starts on ``MM-DD`` (docs/methods.md 8): per activity P10/P50/P90
    of start and end in hours, and as dates for the next ``MM-DD`` on or after ``today`` (UTC), or,
    when ``day`` is ``YYYY-MM-DD``, for that day (``today`` is then not read).

    The hours interpolate linearly (docs/methods.md 8 Percentiles); the dates take numpy's
    ``inverted_cdf``, so every date is one a start reached and falls on the record's step
    (docs/methods.md 8 Schedule dates).
    """
    table = activity_summary(result, by="all")
    on_step = activity_summary(result, by="all", method="inverted_cdf")
    month, dd, year = parse_schedule_day(day)
    if year is not None:  # a planned start day: dates for it, whatever today is
        nxt = pd.Timestamp(year, month, dd, tz="UTC")
    else:
        now = pd.Timestamp.now(tz="UTC") if today is None else pd.Timestamp(today)
        now = now.tz_localize("UTC") if now.tzinfo is None else now
        nxt = pd.Timestamp(now.year, month, dd, tz="UTC")
        if nxt < now.normalize():
            nxt = pd.Timestamp(now.year + 1, month, dd, tz="UTC")
    # a buoy's starts lie at its step after 00:00 (00:50): the dates keep that offset
    nxt = nxt + start_time_of_day(result.start)
    out = []
    for r, q in zip(table.itertuples(index=False), on_step.itertuples(index=False)):
        item = {"activity": r.activity, **{c: getattr(r, c) for c in _SCHED}}
        for c in _SCHED:
            v = getattr(q, c)
            item[c[:-2] + "_date"] = (
                None
                if not np.isfinite(v)
                else (nxt + pd.Timedelta(hours=v)).strftime("%Y-%m-%dT%H:%MZ")
            )
        out.append(item)
    return out
