"""Two campaigns compared start by start (docs/methods.md 9 "Comparing two campaigns").

A comparison is paired: only the starts uncensored in both results count. Per start period it
gives their number, the P10/P50/P90 of the per-start differences A - B (duration, and cost and
CO2 when both are fleet campaigns) and the share of paired starts in which A is faster and in
which A is cheaper. A difference of two marginal percentiles taken over different sets of
starts is never reported as the difference between the campaigns: the median of the
differences is not the difference of the medians.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from wxops.weather.errors import DataError

__all__ = ["PAIRED_COLUMNS", "compare_paired"]

#: the columns a reader needs (the CLI's table): the paired statistics, no marginals
PAIRED_COLUMNS: tuple[str, ...] = (
    "period",
    "n_paired",
    "d_duration_p10_h",
    "d_duration_p50_h",
    "d_duration_p90_h",
    "p_a_faster",
    "d_cost_p10",
    "d_cost_p50",
    "d_cost_p90",
    "p_a_cheaper",
    "d_co2_p10_t",
    "d_co2_p50_t",
    "d_co2_p90_t",
)


def _q(x: np.ndarray, q: float) -> float:
    return float(np.percentile(x, q)) if x.size else float("nan")


def _share(m: np.ndarray, p: np.ndarray) -> float:
    """Share of the paired starts ``p`` where ``m`` holds (NaN without a paired start)."""
    return float(m[p].mean()) if p.any() else float("nan")


def compare_paired(a: Any, b: Any, *, by: str = "month") -> pd.DataFrame:
    """Campaign A against B start by start, per start period (docs/methods.md 9).

    Parameters
    ----------
    a, b : two results on the same starts (network :class:`SimulationResult` or fleet
        :class:`FleetResult`): ``start``, ``duration_h``, ``reason`` and, for fleets,
        ``cost`` and ``co2_t``.
    by : start period (``month``, ``week``, ``all``).

    Returns
    -------
    One row per start period: ``n_starts``, ``n_paired`` (uncensored in both),
    ``n_censored_a``, ``n_censored_b``, ``d_duration_p10_h/p50_h/p90_h`` (percentiles of
    A - B over the paired starts [h]), ``p_a_faster`` (share of paired starts with
    ``duration_A < duration_B``), ``p_a_slower``; when both have costs ``d_cost_p10/p50/p90``,
    ``p_a_cheaper`` (``cost_A < cost_B``), ``p_a_dearer``, ``d_co2_p10_t/p50_t/p90_t`` [t] and
    ``p_a_cheaper_years`` (share of start years whose paired starts cost less on average
    with A); and, for reference, each option's own P50 over the same paired starts
    (``p50_h_a``, ``p50_h_b``, ``cost_p50_a``, ``cost_p50_b``). Percentiles interpolate
    linearly (docs/methods.md 8); NaN where a period has no paired start.

    Raises
    ------
    DataError : the two results were simulated on different starts.
    """
    from wxops.activities.aggregate import period_labels

    if not pd.DatetimeIndex(a.start).equals(pd.DatetimeIndex(b.start)):
        raise DataError(
            "the two campaigns were simulated on different start dates: a paired comparison "
            "needs the same starts"
        )
    costs = hasattr(a, "cost") and hasattr(b, "cost")
    keys, labels = period_labels(a.start, by)
    ca, cb = np.asarray(a.reason) != "", np.asarray(b.reason) != ""
    both = ~ca & ~cb
    dd = np.asarray(a.duration_h) - np.asarray(b.duration_h)
    if costs:
        dc = np.asarray(a.cost) - np.asarray(b.cost)
        dco2 = np.asarray(a.co2_t) - np.asarray(b.co2_t)
        years = np.asarray(a.start.year)
    rows = []
    for k in np.unique(keys):  # a loop over start periods
        sel = keys == k
        p = sel & both
        n = int(p.sum())
        row: dict[str, Any] = {
            "period": labels[k],
            "n_starts": int(sel.sum()),
            "n_paired": n,
            "n_censored_a": int((sel & ca).sum()),
            "n_censored_b": int((sel & cb).sum()),
            "d_duration_p10_h": _q(dd[p], 10),
            "d_duration_p50_h": _q(dd[p], 50),
            "d_duration_p90_h": _q(dd[p], 90),
            "p_a_faster": _share(dd < 0, p),
            "p_a_slower": _share(dd > 0, p),
            "p50_h_a": _q(np.asarray(a.duration_h)[p], 50),
            "p50_h_b": _q(np.asarray(b.duration_h)[p], 50),
        }
        if costs:
            yr = (
                pd.DataFrame({"y": years[p], "a": a.cost[p], "b": b.cost[p]}).groupby("y").mean()
                if n
                else None
            )
            row.update(
                {
                    "d_cost_p10": _q(dc[p], 10),
                    "d_cost_p50": _q(dc[p], 50),
                    "d_cost_p90": _q(dc[p], 90),
                    "p_a_cheaper": _share(dc < 0, p),
                    "p_a_dearer": _share(dc > 0, p),
                    "d_co2_p10_t": _q(dco2[p], 10),
                    "d_co2_p50_t": _q(dco2[p], 50),
                    "d_co2_p90_t": _q(dco2[p], 90),
                    "p_a_cheaper_years": (
                        float((yr["a"] < yr["b"]).mean()) if yr is not None else float("nan")
                    ),
                    "cost_p50_a": _q(np.asarray(a.cost)[p], 50),
                    "cost_p50_b": _q(np.asarray(b.cost)[p], 50),
                }
            )
        rows.append(row)
    return pd.DataFrame(rows)
