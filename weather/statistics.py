"""Statistics of one variable per period: the planner's first table of a site (docs/methods.md 1.5).

Per period (the record, calendar months, seasons or years) the number of steps with data,
the mean, standard deviation, minimum, the requested quantiles and the maximum of one
variable, in its units. Missing steps (NaN) are left out; a period without data has
``n_values`` 0 and NaN statistics.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from wxops.weather.errors import InputError
from wxops.weather.seasons import Period, periods_for

__all__ = ["variable_statistics"]


def _quantile_name(q: float) -> str:
    """0.1 -> ``p10``, 0.995 -> ``p99.5`` (percent, as the other tables name quantiles)."""
    return f"p{100 * q:.6g}"


def variable_statistics(
    frame: pd.DataFrame,
    *,
    variable: str = "hs",
    by: str = "month",
    seasons: Sequence[Period | str] | None = None,
    quantiles: Sequence[float] = (0.1, 0.5, 0.9, 0.99),
) -> pd.DataFrame:
    """Mean, standard deviation, extremes and quantiles of ``variable`` per period.

    Parameters
    ----------
    frame : regular UTC series (canonical names; NaN = missing).
    variable : the column, e.g. ``hs`` [m] or ``wind_speed`` [m/s].
    by : ``all`` | ``month`` | ``season`` | ``year``.
    seasons : seasons for ``by = "season"`` (default DJF, MAM, JJA, SON).
    quantiles : probabilities in (0, 1); each is a column ``p<percent>`` (linear
        interpolation between order statistics, numpy's default).

    Returns
    -------
    One row per period: ``period, n_values, mean, std`` (sample standard deviation,
    ddof 1), ``min, p.., max, unit``.
    """
    if variable not in frame.columns:
        have = ", ".join(c for c in frame.columns if not str(c).startswith("_"))
        raise InputError(f"variable {variable!r} is not in the series (it has: {have})")
    values = frame[variable].to_numpy(dtype=float)
    index = pd.DatetimeIndex(frame.index)
    month, year = index.month.to_numpy(), index.year.to_numpy()
    unit = frame.attrs.get("units", {}).get(variable, "")
    rows = []
    for p in periods_for(by, index, seasons):  # a handful of periods; the work is vectorised
        x = values[p.mask(month, year)]
        x = x[~np.isnan(x)]
        row: dict[str, object] = {"period": p.name, "n_values": int(x.size)}
        if x.size:
            qs = np.quantile(x, list(quantiles))
            row |= {
                "mean": float(x.mean()),
                "std": float(x.std(ddof=1)) if x.size > 1 else float("nan"),
                "min": float(x.min()),
            }
            row |= {_quantile_name(q): float(v) for q, v in zip(quantiles, qs)}
            row["max"] = float(x.max())
        else:
            row |= dict.fromkeys(
                ["mean", "std", "min", *map(_quantile_name, quantiles), "max"], float("nan")
            )
        row["unit"] = unit
        rows.append(row)
    return pd.DataFrame(rows)
