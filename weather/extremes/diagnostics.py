"""POT threshold diagnostics: mean residual life and GPD parameter stability (docs/methods.md 10).

Run by :mod:`wxops.weather.extremes.analysis` (``fit_extremes(..., diagnostics=True)``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from wxops.weather.errors import DataError
from wxops.weather.events import _check_frame
from wxops.weather.extremes.gpd import _fit_gpd, decluster_peaks

__all__ = ["threshold_diagnostics"]


def threshold_diagnostics(
    df: pd.DataFrame,
    variable: str = "hs",
    *,
    quantiles: Sequence[float] | None = None,
    min_separation_h: float = 48.0,
) -> pd.DataFrame:
    """Mean residual life and GPD parameter stability over thresholds (POT diagnostics).

    For each threshold ``u`` (quantiles of the whole record, default 0.90 to
    0.995): ``n_peaks`` declustered peaks, ``mean_excess`` = mean(peak - u) [units]
    with a 95 % normal band, the GPD ``shape`` and ``modified_scale`` =
    ``sigma - xi u``. Above a threshold where the GPD holds, the mean excess is
    linear in u and shape and modified scale are constant: choose the lowest
    such threshold.
    """
    if variable not in df.columns:
        raise DataError(f"variable {variable!r} is not in the series")
    idx, _ = _check_frame(df)
    x = df[variable].to_numpy(dtype=float)
    ok = ~np.isnan(x)
    t_h = (idx.as_unit("ns").asi8 - idx.as_unit("ns").asi8[0]) / 3.6e12
    qs = np.linspace(0.90, 0.995, 20) if quantiles is None else np.asarray(quantiles, float)
    rows = []
    for q in qs:  # thresholds, a few dozen
        u = float(np.quantile(x[ok], q))
        pk = decluster_peaks(x, t_h, u, min_separation_h)
        ex = pk - u
        n = int(pk.size)
        me = float(ex.mean()) if n else np.nan
        half = 1.96 * float(ex.std(ddof=1)) / np.sqrt(n) if n > 1 else np.nan
        if n >= 10:
            xi, sig = _fit_gpd(ex)
        else:
            xi = sig = np.nan
        rows.append(
            {
                "threshold_quantile": float(q),
                "threshold": u,
                "n_peaks": n,
                "mean_excess": me,
                "mean_excess_low": me - half,
                "mean_excess_high": me + half,
                "shape": xi,
                "scale": sig,
                "modified_scale": sig - xi * u,
            }
        )
    return pd.DataFrame(rows)
