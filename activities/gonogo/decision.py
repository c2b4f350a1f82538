"""Forecast go/no-go for weather-restricted operations (RP-H103 8.1.2.3, 8.4, 8.6.4; docs/methods.md 7).

An operation may start at ``t`` when every forecast value of every limited
parameter over ``[t, t + T_R]`` (both ends included) is below
``OP_WF = alpha * OP_LIM``. Conventions:

* When a window end falls between forecast times, the forecast value at the
  bracketing time outside the window is included too (the forecast says
  nothing finer; this never lets a window hold no value at all).
* Candidate starts are the planned start (default: now) and every forecast
  time after it; ``earliest_go`` is the first candidate that is GO.
* A missing forecast value inside a window is not below OP_WF (NO-GO).
* NO-GO whatever the weather (``earliest_go`` null): a weather-unrestricted
  operation under the chosen standard, a stale forecast (issued more than
  ``max_forecast_age_h`` before ``now``), a forecast issued after ``now``, a
  limited parameter the forecast lacks. NO-GO for the planned start when the
  forecast does not cover ``[start, start + T_R]`` (horizon).
* A network operation checks each continuous activity over its own ``T_R``
  under its own OP_WF, at its planned offset in the sequence (the schedule
  without weather: an activity that would have to wait makes the start NO-GO);
  interruptible and weather-independent activities need no window.
* NRT check: the latest near-real-time observation at or before ``now`` is
  compared with the forecast at that time (linear in time); a disagreement
  beyond the margin (the stated tolerance, ``[nrt] margin``) is flagged; an
  underestimation beyond it is NO-GO with ``action = "no-go"`` (docs/methods.md 7).
* Ensembles (docs/methods.md 11): ``p_exceed(t)`` is the share of members with any
  value in ``[t, t + T_R]`` (the same bracketing) at or above ``OP_LIM`` (a
  minimum limit: below it; a missing value or a window the member does not
  cover counts as reaching it), over every limited parameter and checked
  activity. The alpha rule runs on the ensemble mean. ``rule``: ``ensemble``
  (GO when ``p_exceed <= p_accept``), ``alpha``, or ``both`` (default: GO only
  when both allow); without ``p_accept`` the alpha rule governs alone.
* Which forecast (docs/methods.md 11): every decision names its forecast dataset
  (``forecast_dataset``) and issue (``issued``). A rule that needs members (``ensemble``,
  or ``both`` with a ``p_accept``) on a forecast without members (deterministic) is an
  error, never a quiet fall-back to the alpha rule.
* Planned start: ``start``, else the operation's ``planned_start``, else its
  ``start_at`` rule (the next ``HH:MM`` in ``tz`` after the issue), else the
  first forecast step at or after ``now`` (and the decision says so).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from wxops.activities.gonogo.ensemble import apply_rule, ensemble_mean, member_reach, utc_index
from wxops.activities.gonogo.evaluate import (
    NS_PER_H,
    eval_limit,
    first_exceedances,
    limits_report,
    missing_parameters,
    window_bounds,
)
from wxops.activities.gonogo.model import Operation
from wxops.activities.gonogo.nrt import nrt_check
from wxops.weather.errors import DataError, WxopsError
from wxops.weather.timeaxis import as_utc, iso_utc

# The per-limit evaluation (gonogo.evaluate), the NRT check (gonogo.nrt) and the ensemble rule
# (gonogo.ensemble) live apart: import their names from there.
__all__ = ["GO", "NO_GO", "GoNoGo", "decide"]

GO, NO_GO = "GO", "NO-GO"


def _tidy(v):
    """Floats to 12 significant digits, recursively: no binary noise (0.7675000000000001)."""
    if isinstance(v, float):
        return float(f"{v:.12g}") if np.isfinite(v) else v
    if isinstance(v, dict):
        return {k: _tidy(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_tidy(x) for x in v]
    return v


@dataclass
class GoNoGo:
    """One go/no-go decision (times UTC; durations in hours)."""

    operation: str
    issued: pd.Timestamp | None
    now: pd.Timestamp
    t_pop_h: float
    t_r_h: float
    standard: str
    limits: dict
    decision: str
    planned_start: pd.Timestamp
    reason: str
    earliest_go: pd.Timestamp | None
    go_windows: list = field(default_factory=list)
    window_end: pd.Timestamp | None = None
    forecast_end: pd.Timestamp | None = None
    forecast_age_h: float | None = None
    flags: list = field(default_factory=list)
    nrt: list = field(default_factory=list)
    activities: list = field(default_factory=list)
    rule: str = "alpha"
    members: int = 1
    p_exceed: float | None = None
    p_accept: float | None = None
    alpha_decision: str | None = None
    ensemble_decision: str | None = None
    start_rule: str = "given"
    forecast_dataset: str | None = None
    candidates: pd.DataFrame | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """JSON-ready dict: ISO times, floats to 12 significant digits (no binary noise).

        ``candidates`` (one row per candidate start) is left out: see :attr:`candidates`.
        """
        cands, self.candidates = self.candidates, None
        try:
            d = asdict(self)
        finally:
            self.candidates = cands
        d.pop("candidates")
        for k in ("issued", "now", "planned_start", "earliest_go", "window_end", "forecast_end"):
            d[k] = iso_utc(d[k])
        for w in d["go_windows"]:
            for k in ("start", "latest_start", "end"):
                w[k] = iso_utc(w[k])
        for a in d["activities"]:
            for k in ("start", "window_end"):
                a[k] = iso_utc(a[k])
        return _tidy(d)


def decide(
    op: Operation,
    forecast: pd.DataFrame | None = None,
    *,
    start=None,
    now=None,
    issued=None,
    nrt: pd.DataFrame | None = None,
    max_age_h: float | None = None,
    members: Sequence[pd.DataFrame] | None = None,
    dataset: str | None = None,
) -> GoNoGo:
    """Go/no-go for ``op`` on one forecast issue (module docstring for the rules).

    Parameters
    ----------
    forecast : valid-time series (UTC DatetimeIndex, canonical columns, NaN =
        missing), ``attrs["issued"]`` its issue time unless ``issued`` is given;
        default: the ensemble mean of ``members``.
    start : planned start (default: the operation's ``planned_start``, else its
        ``start_at`` rule after the issue, else the first forecast step at or after ``now``).
    now : decision time (default: the clock), for the forecast age and the NRT check.
    max_age_h : forecast age beyond which GO is refused [h] (default: the operation's, 12 h).
    members : the ensemble's members (frames like ``forecast``) for ``p_exceed``.
    dataset : the forecast dataset's name, recorded in the decision (default:
        ``forecast.attrs["dataset"]``).

    Raises
    ------
    DataError : the operation's rule needs members (``ensemble``, ``both``) and the forecast
        has none (module docstring, "Which forecast").
    """
    if forecast is None:
        if not members:
            raise DataError("no forecast given (neither a forecast nor ensemble members)")
        forecast = ensemble_mean(members)
    now = as_utc(now) if now is not None else pd.Timestamp.now(tz="UTC")
    issued = issued if issued is not None else forecast.attrs.get("issued")
    issued = as_utc(issued) if issued is not None else None
    if dataset is None:
        dataset = forecast.attrs.get("dataset") or (
            members[0].attrs.get("dataset") if members else None
        )
    n_members = len(members) if members else 1
    if op.needs_members and not members:
        what = f"forecast {dataset!r}" if dataset else "the forecast"
        when = f" issued {iso_utc(issued)}" if issued is not None else ""
        raise DataError(
            f"operation {op.name!r}: rule {op.governing_rule!r} needs ensemble members "
            f"(p_exceed against p_accept {op.p_accept:g}), but {what}{when} has none "
            '(deterministic): decide on an ensemble dataset, or set rule = "alpha" in the '
            "operation file (no quiet fall-back to the alpha rule)"
        )
    max_age = float(max_age_h if max_age_h is not None else op.max_forecast_age_h)
    fc = forecast.sort_index()
    if fc.empty:
        raise DataError("the forecast has no values")
    t = utc_index(fc)
    t_ns = t.as_unit("ns").asi8
    start, start_rule = _planned_start(op, start, issued, now, t_ns)
    res = GoNoGo(
        op.name,
        issued,
        now,
        op.t_pop_h,
        op.t_r_h,
        op.standard.name,
        {},
        NO_GO,
        start,
        "",
        None,
        window_end=start + pd.Timedelta(hours=op.t_r_h),
        forecast_end=t[-1],
    )
    res.start_rule = start_rule
    res.forecast_dataset = dataset
    res.rule, res.p_accept = op.governing_rule, op.p_accept
    res.members = n_members
    refuse: list[str] = []
    unres = op.unrestricted_steps()
    if unres:
        s = unres[0]
        refuse.append(
            f"weather-unrestricted operation{f' ({s.name})' if op.network else ''}: T_POP "
            f"{s.t_pop_h:g} h, T_R {s.t_r_h:g} h; {op.standard.describe()}: plan it on "
            "extreme-value statistics, a forecast go/no-go does not apply"
        )
    if issued is None:
        refuse.append("the forecast's issue time is unknown: its age cannot be checked")
    else:
        res.forecast_age_h = (now - issued) / pd.Timedelta(hours=1)
        if res.forecast_age_h > max_age:
            refuse.append(
                f"stale forecast: issued {iso_utc(issued)}, {res.forecast_age_h:.1f} h before "
                f"{iso_utc(now)} (more than {max_age:g} h)"
            )
        elif res.forecast_age_h < 0:
            refuse.append(
                f"forecast issued {iso_utc(issued)} after the decision time {iso_utc(now)}"
            )
    missing = missing_parameters(op, fc)
    if missing:
        refuse.append(f"the forecast lacks limited parameter(s): {', '.join(missing)}")
    if refuse and (unres or missing):
        res.reason = "; ".join(refuse)
        res.limits = {
            lim.parameter: {"op_lim": lim.op_lim_label, "alpha": lim.alpha.label, "op_wf": None}
            for s in op.steps
            for lim in s.limits
        }
        return res
    lead_h = (t_ns - (issued.value if issued is not None else t_ns[0])) / NS_PER_H
    cand = np.concatenate([[start.value], t_ns[t_ns > start.value]]).astype(np.int64)
    go = np.ones(cand.size, bool)
    planned: list[str] = []
    multi = op.network is not None
    for step in op.steps:
        if not step.checked:
            res.activities.append(
                {
                    "name": step.name,
                    "mode": step.mode,
                    "checked": False,
                    "start": start + pd.Timedelta(hours=step.offset_h),
                    "t_pop_h": step.t_pop_h,
                    "t_r_h": step.t_r_h,
                    "window_end": None,
                }
            )
            continue
        try:
            ev = [eval_limit(step, lim, fc, lead_h) for lim in step.limits]
        except WxopsError as exc:
            raise DataError(f"operation {op.name!r}, {step.name}: {exc}") from exc
        bad = np.zeros(len(t), bool)
        for e in ev:
            bad |= e.bad
        cs = np.concatenate([[0], np.cumsum(bad)])
        lo, hi, cov = window_bounds(t_ns, cand, step.offset_h, step.t_r_h)
        go &= cov & (cs[hi] - cs[lo] == 0)
        rep = limits_report(step, ev, int(lo[0]), int(hi[0]))
        if multi:
            res.limits.update({f"{step.name}:{k}": v for k, v in rep.items()})
        else:
            res.limits = rep
        s0 = start + pd.Timedelta(hours=step.offset_h)
        res.activities.append(
            {
                "name": step.name,
                "mode": step.mode,
                "checked": True,
                "start": s0,
                "t_pop_h": step.t_pop_h,
                "t_r_h": step.t_r_h,
                "window_end": s0 + pd.Timedelta(hours=step.t_r_h),
                "limits": rep,
            }
        )
        if not cov[0]:
            planned.append(
                f"{step.name + ': ' if multi else ''}the forecast ({iso_utc(t[0])} to "
                f"{iso_utc(t[-1])}) does not cover the T_R window {iso_utc(s0)} to "
                f"{iso_utc(s0 + pd.Timedelta(hours=step.t_r_h))}"
            )
        else:
            planned += first_exceedances(ev, int(lo[0]), int(hi[0]), t, step, multi)
    if not multi:
        res.activities = []
    alpha_go = go.copy()
    p = member_reach(op, members, cand, issued).mean(axis=0) if members else None
    if p is not None:
        res.p_exceed = float(p[0])
    ens_go = p <= op.p_accept if p is not None and op.p_accept is not None else None
    go = apply_rule(res.rule, alpha_go, ens_go)
    res.alpha_decision = GO if alpha_go[0] else NO_GO
    if ens_go is not None:
        res.ensemble_decision = GO if ens_go[0] else NO_GO
    res.candidates = pd.DataFrame(
        {
            "start": pd.to_datetime(cand, utc=True),
            "alpha_go": alpha_go,
            "p_exceed": p if p is not None else np.full(cand.size, np.nan),
            "ensemble_go": ens_go if ens_go is not None else np.full(cand.size, None),
            "go": go,
        }
    )
    nrt_rows, flags = nrt_check(op, fc, nrt, now)
    if start_rule.startswith("no planned start"):
        flags.insert(0, f"{start_rule} ({iso_utc(start)})")
    if start < now:
        flags.insert(
            0, f"the planned start {iso_utc(start)} is before the decision time {iso_utc(now)}"
        )
    res.nrt, res.flags = nrt_rows, flags
    if op.nrt_action == "no-go" and any(r["underestimated"] for r in nrt_rows):
        refuse.append("NRT check: " + "; ".join(f for f in flags if "underestimates" in f))
    if refuse:
        res.reason = "; ".join(refuse)
        return res
    res.go_windows = _go_windows(cand, go, op.t_r_h)
    res.earliest_go = pd.Timestamp(int(cand[np.argmax(go)]), tz="UTC") if go.any() else None
    names = ", ".join(op.parameters())
    alpha_text = (
        f"every forecast value of {names}{' (ensemble mean)' if res.members > 1 else ''} in "
        f"{iso_utc(start)} .. {iso_utc(res.window_end)} is below OP_WF"
        if alpha_go[0]
        else "; ".join(planned)
    )
    if ens_go is None:
        res.decision = GO if go[0] else NO_GO
        res.reason = alpha_text
        if p is not None:
            res.reason += f" (p_exceed {p[0]:.3g} of {res.members} members; no p_accept set: the alpha rule governs)"
        return res
    n_reach = int(round(p[0] * res.members))
    ens_text = (
        f"p_exceed {p[0]:.3g} ({n_reach} of {res.members} members reach OP_LIM in the window) "
        f"{'<=' if ens_go[0] else '>'} p_accept {op.p_accept:g}"
    )
    res.decision = GO if go[0] else NO_GO
    if res.rule == "ensemble":
        res.reason = (
            f"rule ensemble: {ens_text}; alpha rule beside it: {res.alpha_decision} ({alpha_text})"
        )
    else:
        res.reason = f"rule both: alpha {res.alpha_decision} ({alpha_text}); ensemble {res.ensemble_decision} ({ens_text})"
    return res


def _planned_start(
    op: Operation,
    start: Any,
    issued: pd.Timestamp | None,
    now: pd.Timestamp,
    t_ns: np.ndarray,
) -> tuple[pd.Timestamp, str]:
    """The planned start and how it was chosen (module docstring, "Planned start"):
    ``start``, else the operation's ``planned_start``, else its ``start_at`` rule after the
    issue, else the first forecast step at or after ``now`` (``t_ns``: forecast times [ns])."""
    start_rule = "given"
    if start is not None:
        start = as_utc(start)
    elif op.planned_start is not None:
        start, start_rule = op.planned_start, "planned_start"
    elif op.start_at is not None:
        start = op.start_for(issued, now)
        start_rule = f"start_at {op.start_at} {op.tz}: the next such time after the issue"
    else:  # issue #16: decide for the first forecast step at or after now, and say so
        later = t_ns[t_ns >= now.value]
        start = pd.Timestamp(int(later[0]), tz="UTC") if later.size else now.floor("s")
        start_rule = (
            "no planned start: the first forecast step at or after now"
            if later.size
            else "no planned start and no forecast step after now: now"
        )
    return start, start_rule


def _go_windows(cand: np.ndarray, go: np.ndarray, t_r_h: float) -> list[dict]:
    """Runs of consecutive GO candidate starts: first and latest start, and the window end."""
    if not go.any():
        return []
    g = np.concatenate([[False], go, [False]]).astype(np.int8)
    d = np.diff(g)
    first, last = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    out = []
    for a, b in zip(first, last):
        s, ls = pd.Timestamp(int(cand[a]), tz="UTC"), pd.Timestamp(int(cand[b]), tz="UTC")
        end = ls + pd.Timedelta(hours=t_r_h)
        out.append(
            {
                "start": s,
                "latest_start": ls,
                "end": end,
                "length_h": (end - s) / pd.Timedelta(hours=1),
            }
        )
    return out
