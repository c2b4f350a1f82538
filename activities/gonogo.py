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
* Planned start: ``start``, else the operation's ``planned_start``, else its
  ``start_at`` rule (the next ``HH:MM`` in ``tz`` after the issue), else the
  first forecast step at or after ``now`` (and the decision says so).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass, field

import numpy as np
import pandas as pd

from wxops.activities.gonogo_operation import (
    DEFAULT_NRT_MARGIN_FRACTION,
    LimitSpec,
    Operation,
    Step,
)
from wxops.weather.errors import DataError, WxopsError
from wxops.weather.timeaxis import as_utc, iso_utc
from wxops.weather.variables import VARIABLES

__all__ = ["GO", "NO_GO", "GoNoGo", "decide", "ensemble_mean", "member_reach", "nrt_check"]

GO, NO_GO = "GO", "NO-GO"
_H = np.int64(3_600_000_000_000)  # ns per hour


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


@dataclass
class _Eval:
    """Per limit of a step: forecast values, OP_WF per time, and the bad mask."""

    lim: LimitSpec
    x: np.ndarray
    op_lim: np.ndarray
    alpha: np.ndarray
    op_wf: np.ndarray
    bad: np.ndarray


def _eval_limit(step: Step, lim: LimitSpec, fc: pd.DataFrame, lead_h: np.ndarray) -> _Eval:
    n = len(fc)
    x = fc[lim.parameter].to_numpy(float)
    if lim.table is not None:  # limiting-Hs table at the forecast's period (docs/methods.md 5)
        from wxops.operability.limits import period_source, relative_direction

        period, _ = period_source(lim.table, fc)
        direction = None
        if lim.table.directional:
            direction = relative_direction(fc["wave_dir"].to_numpy(float), lim.heading_deg)
        op = np.asarray(lim.table.hs_max(period, direction), float)
    else:
        op = np.full(n, float(lim.op_lim))
    if lim.bound == "min":  # x >= value, unscaled
        a = np.ones(n)
        with np.errstate(invalid="ignore"):
            bad = ~(x >= op)
        return _Eval(lim, x, op, a, op, bad)
    spec, low = lim.alpha, np.zeros(n, bool)
    t = spec.table
    if t is not None and t.columns_kind == "op_lim" and spec.below_min is None:
        low = op < float(t.columns[0])  # "case by case": no alpha, so not workable here
    op_for = np.where(
        low | np.isnan(op),
        float(t.columns[0]) if t is not None and t.columns_kind == "op_lim" else 1.0,
        op,
    )
    a = np.broadcast_to(
        np.asarray(
            spec.resolve(
                step.t_pop_h, op_for if lim.table is not None else float(lim.op_lim), lead_h
            ),
            float,
        ),
        (n,),
    ).copy()
    op_wf = np.where(low | np.isnan(op), np.nan, a * op)
    with np.errstate(invalid="ignore"):
        bad = ~(x < op_wf)  # NaN value or NaN limit: not below OP_WF
    return _Eval(lim, x, op, a, op_wf, bad)


def _needs(lim: LimitSpec) -> list[str]:
    if lim.table is None:
        return [lim.parameter]
    need = ["hs"]
    per = lim.table.period_variable
    other = "tp" if per == "tz" else "tz"
    need.append(f"{per}|{other}|tm01")
    if lim.table.directional:
        need.append("wave_dir")
    return need


def _missing(op: Operation, fc: pd.DataFrame) -> list[str]:
    have = {c for c in fc.columns if fc[c].notna().any()}
    out: list[str] = []
    for s in op.steps:
        if not s.checked:
            continue
        for lim in s.limits:
            for need in _needs(lim):
                if not any(n in have for n in need.split("|")) and need not in out:
                    out.append(need.replace("|", " or "))
    return out


def _windows(t_ns: np.ndarray, starts: np.ndarray, off_h: float, t_r_h: float):
    """Index bounds ``[lo, hi)`` of forecast values covering each window, and coverage."""
    a = starts + np.int64(round(off_h * _H))
    b = a + np.int64(round(t_r_h * _H))
    lo = np.maximum(np.searchsorted(t_ns, a, side="right") - 1, 0)
    hi = np.minimum(np.searchsorted(t_ns, b, side="left") + 1, t_ns.size)
    covered = (a >= t_ns[0]) & (b <= t_ns[-1])
    return lo, hi, covered


def _fmt(v: float) -> str:
    return "missing" if not np.isfinite(v) else f"{v:.4g}"


def _unit(param: str) -> str:
    """`` m``, `` m/s``, `` s`` for a registry variable (its CF units, written for people)."""
    units = getattr(VARIABLES.get(param), "units", "")
    return {"m": " m", "m s-1": " m/s", "s": " s", "degree": " deg"}.get(
        units, f" {units}" if units else ""
    )


def _first_exceedances(
    ev: list[_Eval], lo: int, hi: int, t: pd.DatetimeIndex, step: Step, multi: bool
) -> list[str]:
    out = []
    for e in ev:
        idx = np.flatnonzero(e.bad[lo:hi])
        if idx.size == 0:
            continue
        i = lo + idx[0]
        who = f"{step.name}: " if multi else ""
        u = _unit(e.lim.parameter)
        if e.lim.bound == "min":
            out.append(
                f"{who}{e.lim.parameter} {_fmt(e.x[i])} at {iso_utc(t[i])} below the minimum "
                f"{e.op_lim[i]:g}"
            )
        elif not np.isfinite(e.x[i]):
            out.append(
                f"{who}{e.lim.parameter} at {iso_utc(t[i])}: missing value (a missing forecast "
                f"value is not below OP_WF); {idx.size} value(s) of {hi - lo} in the window"
            )
        elif not np.isfinite(e.op_wf[i]):
            why = "no OP_LIM/alpha here"
            out.append(
                f"{who}{e.lim.parameter} at {iso_utc(t[i])}: {why} (OP_LIM "
                f"{_fmt(e.op_lim[i])} from {e.lim.op_lim_label})"
            )
        else:
            out.append(
                f"{who}{e.lim.parameter} forecast {_fmt(e.x[i])}{u} at {iso_utc(t[i])} "
                f">= OP_WF {e.op_wf[i]:.4g}{u} (alpha {e.alpha[i]:.4g} x OP_LIM "
                f"{e.op_lim[i]:.4g}{u}); {idx.size} value(s) of {hi - lo} in the window"
            )
    return out


def _limits_report(step: Step, ev: list[_Eval], lo: int, hi: int) -> dict:
    out = {}
    for e in ev:
        sl = slice(lo, max(hi, lo + 1))
        scalar = e.lim.table is None and np.allclose(e.alpha[sl], e.alpha[sl][0])
        r = {
            "op_lim": e.lim.op_lim_label,
            "alpha": float(e.alpha[sl][0]) if scalar else e.lim.alpha.label,
            "op_wf": float(e.op_wf[sl][0])
            if scalar
            else float(np.nanmin(e.op_wf[sl]))
            if np.isfinite(e.op_wf[sl]).any()
            else None,
            "alpha_source": e.lim.alpha.label,
        }
        if not scalar:
            r["op_wf_is"] = "minimum over the planned window (OP_WF varies per forecast step)"
        if e.lim.bound == "min":
            r = {"min": e.lim.op_lim_label}
        out[e.lim.parameter] = r
    return out


def nrt_check(
    op: Operation, forecast: pd.DataFrame, nrt: pd.DataFrame | None, now: pd.Timestamp
) -> tuple[list[dict], list[str]]:
    """Compare the latest NRT observation (<= now) with the forecast at that time (8.1.2.3).

    Returns the per-parameter comparison rows and the flags raised. The margin
    is ``[nrt] margin`` per parameter, default 10 % of the scalar OP_LIM.
    """
    rows: list[dict] = []
    flags: list[str] = []
    if nrt is None or nrt.empty:
        return rows, flags
    t_ns = forecast.index.as_unit("ns").asi8
    obs = nrt[nrt.index <= now]
    for prm in op.parameters():
        if prm not in obs.columns or prm not in forecast.columns:
            continue
        s = obs[prm].dropna()
        if s.empty:
            continue
        t_obs, v_obs = s.index[-1], float(s.iloc[-1])
        age = (now - t_obs) / pd.Timedelta(hours=1)
        f = forecast[prm].to_numpy(float)
        tn = t_obs.as_unit("ns").value
        fc_v = float(np.interp(tn, t_ns, f)) if t_ns[0] <= tn <= t_ns[-1] else float("nan")
        ops = [
            lim.op_lim
            for st in op.steps
            for lim in st.limits
            if lim.parameter == prm and lim.op_lim is not None
        ]
        margin = op.nrt_margin.get(prm, DEFAULT_NRT_MARGIN_FRACTION * min(ops) if ops else 0.0)
        under = bool(np.isfinite(fc_v) and v_obs - fc_v > margin)
        over = bool(np.isfinite(fc_v) and fc_v - v_obs > margin)
        rows.append(
            {
                "parameter": prm,
                "time": iso_utc(t_obs),
                "age_h": age,
                "observed": v_obs,
                "forecast": fc_v if np.isfinite(fc_v) else None,
                "difference": v_obs - fc_v if np.isfinite(fc_v) else None,
                "margin": margin,
                "underestimated": under,
                "disagree": under or over,
            }
        )
        u = _unit(prm)
        if under:
            flags.append(
                f"forecast underestimates present {prm}: observed {v_obs:.3g}{u} at "
                f"{iso_utc(t_obs)} vs forecast {fc_v:.3g}{u} (margin {margin:.3g}{u})"
            )
        elif over:
            flags.append(
                f"forecast and NRT disagree on {prm}: observed {v_obs:.3g}{u} at {iso_utc(t_obs)} "
                f"vs forecast {fc_v:.3g}{u}, more than the margin {margin:.3g}{u} (overestimate)"
            )
        if not np.isfinite(fc_v):
            flags.append(f"NRT {prm} at {iso_utc(t_obs)} lies outside the forecast: not compared")
        if age > op.nrt_max_age_h:
            flags.append(f"NRT {prm} is {age:.1f} h old (more than {op.nrt_max_age_h:g} h)")
    return rows, flags


def ensemble_mean(members: Sequence[pd.DataFrame]) -> pd.DataFrame:
    """Mean of the members per valid time (a value missing in any member: missing), attrs of the first."""
    if len(members) == 1:
        return members[0]
    mean = pd.concat(list(members)).groupby(level=0).mean()
    counts = pd.concat([m.notna() for m in members]).groupby(level=0).sum()
    mean = mean.where(counts == len(members))
    mean.attrs = dict(members[0].attrs)
    return mean


def _utc_index(frame: pd.DataFrame) -> pd.DatetimeIndex:
    t = pd.DatetimeIndex(frame.index)
    return t.tz_convert("UTC") if t.tz else t.tz_localize("UTC")


def member_reach(
    op: Operation, members: Sequence[pd.DataFrame], cand: np.ndarray, issued: pd.Timestamp | None
) -> np.ndarray:
    """(members, candidates) bool: any value of the member in each checked window at or above OP_LIM.

    A minimum limit is reached below its value; a missing value, or a window the
    member does not cover, counts as reaching (docs/methods.md 11, module docstring).
    """
    out = np.zeros((len(members), cand.size), bool)
    for m, frame in enumerate(members):
        fm = frame.sort_index()
        t_ns = _utc_index(fm).as_unit("ns").asi8
        lead_h = (t_ns - (issued.value if issued is not None else t_ns[0])) / _H
        for step in op.steps:
            if not step.checked:
                continue
            reach = np.zeros(t_ns.size, bool)
            for lim in step.limits:
                e = _eval_limit(step, lim, fm, lead_h)
                with np.errstate(invalid="ignore"):
                    reach |= e.bad if lim.bound == "min" else ~(e.x < e.op_lim)
            cs = np.concatenate([[0], np.cumsum(reach)])
            lo, hi, cov = _windows(t_ns, cand, step.offset_h, step.t_r_h)
            out[m] |= ~cov | (cs[hi] - cs[lo] > 0)
    return out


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
    """
    if forecast is None:
        if not members:
            raise DataError("no forecast given (neither a forecast nor ensemble members)")
        forecast = ensemble_mean(members)
    now = as_utc(now) if now is not None else pd.Timestamp.now(tz="UTC")
    issued = issued if issued is not None else forecast.attrs.get("issued")
    issued = as_utc(issued) if issued is not None else None
    max_age = float(max_age_h if max_age_h is not None else op.max_forecast_age_h)
    fc = forecast.sort_index()
    if fc.empty:
        raise DataError("the forecast has no values")
    t = _utc_index(fc)
    t_ns = t.as_unit("ns").asi8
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
    res.rule, res.p_accept = op.governing_rule, op.p_accept
    res.members = len(members) if members else 1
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
    missing = _missing(op, fc)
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
    lead_h = (t_ns - (issued.value if issued is not None else t_ns[0])) / _H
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
            ev = [_eval_limit(step, lim, fc, lead_h) for lim in step.limits]
        except WxopsError as exc:
            raise DataError(f"operation {op.name!r}, {step.name}: {exc}") from exc
        bad = np.zeros(len(t), bool)
        for e in ev:
            bad |= e.bad
        cs = np.concatenate([[0], np.cumsum(bad)])
        lo, hi, cov = _windows(t_ns, cand, step.offset_h, step.t_r_h)
        go &= cov & (cs[hi] - cs[lo] == 0)
        rep = _limits_report(step, ev, int(lo[0]), int(hi[0]))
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
            planned += _first_exceedances(ev, int(lo[0]), int(hi[0]), t, step, multi)
    if not multi:
        res.activities = []
    alpha_go = go.copy()
    p = member_reach(op, members, cand, issued).mean(axis=0) if members else None
    if p is not None:
        res.p_exceed = float(p[0])
    ens_go = p <= op.p_accept if p is not None and op.p_accept is not None else None
    if res.rule == "ensemble" and ens_go is not None:
        go = ens_go.copy()
    elif res.rule == "both" and ens_go is not None:
        go = alpha_go & ens_go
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
