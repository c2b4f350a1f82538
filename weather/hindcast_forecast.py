"""Hindcast-as-forecast: forecast-shaped slices of a real hindcast, for demos and tests.

There are no real archived forecasts in the bundled data. A *hindcast-as-
forecast* issue is a slice ``[issued, issued + horizon]`` of a hindcast with
an ``issued`` column, optionally with synthetic forecast errors
(``Hs_forecast = Hs + bias(band) + std(lead) * z``, ``z ~ N(0, 1)``) so that
the alpha fit has something to recover. Everything it produces is labelled
(``source`` column) as such: it is never a real forecast.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from wxops.weather.errors import DataError

__all__ = ["hindcast_as_forecast", "LABEL"]

LABEL = "hindcast-as-forecast (NOT a real forecast)"


def hindcast_as_forecast(
    series: pd.DataFrame,
    issued: Sequence | pd.DatetimeIndex,
    *,
    horizon_h: float = 72.0,
    variables: Sequence[str] | None = None,
    bias_by_band_m: Mapping[float, float] | None = None,
    std_by_lead_h: Mapping[float, float] | None = None,
    seed: int = 0,
    label: str = LABEL,
) -> pd.DataFrame:
    """Long table ``issued, time, <variables>, source`` of forecast issues cut from ``series``.

    Parameters
    ----------
    series : hindcast on a UTC DatetimeIndex with canonical columns.
    issued : issue times (UTC); each issue holds the values at
        ``issued <= time <= issued + horizon_h``.
    horizon_h : forecast horizon [h].
    bias_by_band_m : synthetic Hs bias [m] by observed band (nearest whole
        metre, the ALPHA.md 1 m bands); absent bands get 0.
    std_by_lead_h : synthetic Hs error standard deviation [m] by lead time [h],
        linearly interpolated in lead (held beyond the ends). None: no noise.
    """
    if "hs" not in series.columns and (bias_by_band_m or std_by_lead_h):
        raise DataError("synthetic Hs errors need an 'hs' column")
    cols = list(variables) if variables is not None else list(series.columns)
    t = pd.DatetimeIndex(series.index).as_unit("ns")
    iss = pd.DatetimeIndex(pd.to_datetime(list(issued), utc=True)).as_unit("ns")
    t_ns, i_ns = t.asi8, iss.asi8
    lo = np.searchsorted(t_ns, i_ns, side="left")
    hi = np.searchsorted(t_ns, i_ns + int(round(horizon_h * 3600e9)), side="right")
    n = hi - lo
    if np.any(n == 0):
        raise DataError(
            f"the series has no values in {iss[int(np.argmax(n == 0))]} + {horizon_h:g} h"
        )
    # row indices of every issue's slice, without a loop over issues
    owner = np.repeat(np.arange(iss.size), n)
    rows = lo[owner] + (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n))
    out = series.iloc[rows][cols].reset_index(drop=True)
    out.insert(0, "issued", iss[owner])
    out.insert(0, "time", t[rows])
    out["lead_h"] = (t_ns[rows] - i_ns[owner]) / 3600e9
    if "hs" in out.columns and (bias_by_band_m or std_by_lead_h):
        rng = np.random.default_rng(seed)
        hs = out["hs"].to_numpy(float)
        band = np.floor(hs + 0.5)
        bias = np.zeros(hs.size)
        for b, v in (bias_by_band_m or {}).items():
            bias[band == float(b)] = float(v)
        noise = np.zeros(hs.size)
        if std_by_lead_h:
            leads = np.array(sorted(std_by_lead_h), float)
            sd = np.interp(
                out["lead_h"].to_numpy(float),
                leads,
                [std_by_lead_h[k] for k in sorted(std_by_lead_h)],
            )
            noise = sd * rng.standard_normal(hs.size)
        out["hs"] = np.maximum(hs + bias + noise, 0.0)
    out["source"] = label
    return out.drop(columns="lead_h")
