"""The near-real-time check of a go/no-go: the latest observation against the forecast.

RP-H103 8.1.2.3: the latest NRT observation at or before ``now`` is compared with the
forecast at that time (linear in time); a disagreement beyond the margin (``[nrt]
margin``, default 10 % of the scalar OP_LIM) is flagged, and an underestimation beyond it
makes the decision NO-GO when the operation says ``action = "no-go"`` (docs/methods.md 7).
"""

from __future__ import annotations

from typing import cast

import numpy as np
import pandas as pd

from wxops.activities.gonogo.evaluate import unit_text
from wxops.activities.gonogo.model import Operation
from wxops.activities.gonogo.schema import DEFAULT_NRT_MARGIN_FRACTION
from wxops.weather.timeaxis import iso_utc

__all__ = ["nrt_check"]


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
    t_ns = cast(pd.DatetimeIndex, forecast.index).as_unit("ns").asi8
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
        u = unit_text(prm)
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
