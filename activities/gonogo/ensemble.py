"""Ensemble forecasts in a go/no-go: the mean the alpha rule reads, the members' reach.

docs/methods.md 11: ``p_exceed(t)`` is the share of members with any value in
``[t, t + T_R]`` (with the bracketing values, as :func:`~wxops.activities.gonogo.evaluate.window_bounds`)
at or above ``OP_LIM`` (a minimum limit: below it; a missing value or a window the member
does not cover counts as reaching it), over every limited parameter and checked activity.
The alpha rule runs on :func:`ensemble_mean`; :func:`apply_rule` combines the two under
the operation's ``rule`` (``ensemble``, ``alpha`` or ``both``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from wxops.activities.gonogo.evaluate import NS_PER_H, eval_limit, window_bounds
from wxops.activities.gonogo.model import Operation

__all__ = ["apply_rule", "ensemble_mean", "member_reach", "utc_index"]


def ensemble_mean(members: Sequence[pd.DataFrame]) -> pd.DataFrame:
    """Mean of the members per valid time (a value missing in any member: missing), attrs of the first."""
    if len(members) == 1:
        return members[0]
    mean = pd.concat(list(members)).groupby(level=0).mean()
    counts = pd.concat([m.notna() for m in members]).groupby(level=0).sum()
    mean = mean.where(counts == len(members))
    mean.attrs = dict(members[0].attrs)
    return mean


def utc_index(frame: pd.DataFrame) -> pd.DatetimeIndex:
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
        t_ns = utc_index(fm).as_unit("ns").asi8
        lead_h = (t_ns - (issued.value if issued is not None else t_ns[0])) / NS_PER_H
        for step in op.steps:
            if not step.checked:
                continue
            reach = np.zeros(t_ns.size, bool)
            for lim in step.limits:
                e = eval_limit(step, lim, fm, lead_h)
                with np.errstate(invalid="ignore"):
                    reach |= e.bad if lim.bound == "min" else ~(e.x < e.op_lim)
            cs = np.concatenate([[0], np.cumsum(reach)])
            lo, hi, cov = window_bounds(t_ns, cand, step.offset_h, step.t_r_h)
            out[m] |= ~cov | (cs[hi] - cs[lo] > 0)
    return out


def apply_rule(rule: str, alpha_go: np.ndarray, ens_go: np.ndarray | None) -> np.ndarray:
    """GO per candidate start under ``rule``: ``ensemble`` (the members decide), ``both``
    (GO only when both allow) or ``alpha``; without an ensemble verdict the alpha rule."""
    if rule == "ensemble" and ens_go is not None:
        return ens_go.copy()
    if rule == "both" and ens_go is not None:
        return alpha_go & ens_go
    return alpha_go.copy()
