"""Forecast values against OP_WF over a window: the per-limit evaluation of a go/no-go.

For one checked step of an operation and one limit, :func:`eval_limit` gives the forecast
values, OP_LIM (a number, or a limiting-Hs table at the forecast's period, docs/methods.md
5), alpha (by T_POP, OP_LIM and lead time) and ``OP_WF = alpha * OP_LIM`` per forecast time,
and where the value is not below it (RP-H103 8.4, docs/methods.md 7). :func:`window_bounds`
finds the forecast values covering each candidate window (with the bracketing values
outside it); :func:`first_exceedances` and :func:`limits_report` say what a decision
shows. The go/no-go (:mod:`wxops.activities.gonogo`) and the forecast verification
(:mod:`wxops.activities.verify`) share them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np
import pandas as pd

from wxops.activities.gonogo.model import LimitSpec, Operation, Step
from wxops.weather.timeaxis import iso_utc
from wxops.weather.variables import VARIABLES

__all__ = [
    "NS_PER_H",
    "LimitEval",
    "eval_limit",
    "first_exceedances",
    "limits_report",
    "missing_parameters",
    "unit_text",
    "window_bounds",
]

NS_PER_H = np.int64(3_600_000_000_000)  # ns per hour


@dataclass
class LimitEval:
    """Per limit of a step: forecast values, OP_WF per time, and the bad mask."""

    lim: LimitSpec
    x: np.ndarray
    op_lim: np.ndarray
    alpha: np.ndarray
    op_wf: np.ndarray
    bad: np.ndarray


def eval_limit(step: Step, lim: LimitSpec, fc: pd.DataFrame, lead_h: np.ndarray) -> LimitEval:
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
        op = np.full(n, float(cast(float, lim.op_lim)))  # a number when there is no table
    if lim.bound == "min":  # x >= value, unscaled
        a = np.ones(n)
        with np.errstate(invalid="ignore"):
            bad = ~(x >= op)
        return LimitEval(lim, x, op, a, op, bad)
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
                step.t_pop_h,
                op_for if lim.table is not None else float(cast(float, lim.op_lim)),
                lead_h,
            ),
            float,
        ),
        (n,),
    ).copy()
    op_wf = np.where(low | np.isnan(op), np.nan, a * op)
    with np.errstate(invalid="ignore"):
        bad = ~(x < op_wf)  # NaN value or NaN limit: not below OP_WF
    return LimitEval(lim, x, op, a, op_wf, bad)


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


def missing_parameters(op: Operation, fc: pd.DataFrame) -> list[str]:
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


def window_bounds(
    t_ns: np.ndarray, starts: np.ndarray, off_h: float, t_r_h: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Index bounds ``[lo, hi)`` of forecast values covering each window, and coverage."""
    a = starts + np.int64(round(off_h * NS_PER_H))
    b = a + np.int64(round(t_r_h * NS_PER_H))
    lo = np.maximum(np.searchsorted(t_ns, a, side="right") - 1, 0)
    hi = np.minimum(np.searchsorted(t_ns, b, side="left") + 1, t_ns.size)
    covered = (a >= t_ns[0]) & (b <= t_ns[-1])
    return lo, hi, covered


def _fmt(v: float) -> str:
    return "missing" if not np.isfinite(v) else f"{v:.4g}"


def unit_text(param: str) -> str:
    """`` m``, `` m/s``, `` s`` for a registry variable (its CF units, written for people)."""
    units = getattr(VARIABLES.get(param), "units", "")
    return {"m": " m", "m s-1": " m/s", "s": " s", "degree": " deg"}.get(
        units, f" {units}" if units else ""
    )


def first_exceedances(
    ev: list[LimitEval], lo: int, hi: int, t: pd.DatetimeIndex, step: Step, multi: bool
) -> list[str]:
    out = []
    for e in ev:
        idx = np.flatnonzero(e.bad[lo:hi])
        if idx.size == 0:
            continue
        i = lo + idx[0]
        who = f"{step.name}: " if multi else ""
        u = unit_text(e.lim.parameter)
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


def limits_report(step: Step, ev: list[LimitEval], lo: int, hi: int) -> dict:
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
