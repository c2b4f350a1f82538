"""Fleet campaign summaries: per start period statistics, ranking, two options compared.

What ``wxops simulate`` prints for a fleet file and ``wxops campaign`` ranks: the network
statistics of :func:`wxops.activities.aggregate.summarise` with cost, CO2 and vessel
utilisation beside them (docs/methods.md 9), computed from a
:class:`~wxops.activities.fleet.result.FleetResult`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from wxops.activities.fleet.kernel import STATE_INDEX
from wxops.activities.fleet.result import FleetResult
from wxops.weather.choices import RANK_BY, check_choice

__all__ = [
    "RANK_KEYS",
    "SUMMARY_COLUMNS",
    "compare_fleets",
    "fleet_summary",
    "median_start",
    "rank_fleet",
    "summary_json",
]


def _pct(x: np.ndarray, q: float) -> float:
    return float(np.percentile(x, q)) if x.size else float("nan")


#: the columns of a fleet summary that people read (the CLI's table, the report's table);
#: every column of :func:`fleet_summary` is in the CLI's CSV and JSON
SUMMARY_COLUMNS: tuple[str, ...] = (
    "period",
    "n_starts",
    "n",
    "n_censored",
    "p10_h",
    "p50_h",
    "p90_h",
    "wow_p50_h",
    "cost_p10",
    "cost_p50",
    "cost_p90",
    "co2_p50_t",
)


def fleet_summary(
    result: FleetResult, *, by: str = "month", deadline_h: float | None = None
) -> pd.DataFrame:
    """Per start period: the network statistics of :func:`wxops.activities.aggregate.summarise`
    (counts, P10/P50/P90/mean of duration and waiting), the censoring reasons
    (``n_censored_end``/``_gap``), cost (``cost_p10`` ... ``cost_mean``), CO2 (``co2_p10_t``, ``co2_p50_t``,
    ``co2_p90_t``, ``co2_mean_t``) and per vessel ``<v>_utilisation`` (share of its hours working)."""
    from wxops.activities.aggregate import period_labels, summarise

    out = summarise(result, by=by, deadline_h=deadline_h)  # type: ignore[arg-type]
    keys, _ = period_labels(result.start, by)
    ok = ~result.censored
    extra = []
    for kk in np.unique(keys):
        sel = keys == kk
        g = sel & ok
        c, co2 = result.cost[g], result.co2_t[g]
        row: dict[str, Any] = {
            "n_censored_end": int((sel & (result.reason == "end")).sum()),
            "n_censored_gap": int((sel & (result.reason == "gap")).sum()),
            "cost_p10": _pct(c, 10),
            "cost_p50": _pct(c, 50),
            "cost_p90": _pct(c, 90),
            "cost_mean": float(c.mean()) if c.size else float("nan"),
            "co2_p10_t": _pct(co2, 10),
            "co2_p50_t": _pct(co2, 50),
            "co2_p90_t": _pct(co2, 90),
            "co2_mean_t": float(co2.mean()) if co2.size else float("nan"),
        }
        for i, v in enumerate(result.vessels):
            h = result.state_h[i][:, g]
            tot = h.sum()
            row[f"{v}_utilisation"] = (
                float(h[STATE_INDEX["working"]].sum() / tot) if tot > 0 else float("nan")
            )
        extra.append(row)
    extra_df = pd.DataFrame(extra, index=out.index)
    return pd.concat(
        [out.drop(columns=[c for c in extra_df.columns if c in out.columns]), extra_df], axis=1
    )


#: The summary columns each ``campaign --rank-by`` choice (:data:`~wxops.weather.choices.RANK_BY`)
#: sorts on, first key first.
RANK_KEYS: dict[str, list[str]] = {
    "p50": ["p50_h", "p90_h", "cost_p50"],
    "p90": ["p90_h", "p50_h", "cost_p50"],
    "cost_p50": ["cost_p50", "cost_p90", "p50_h"],
    "cost_p90": ["cost_p90", "cost_p50", "p50_h"],
}


def rank_fleet(result: FleetResult, *, by: str = "month", rank_by: str = "p50") -> pd.DataFrame:
    """Start periods ranked by ``rank_by`` (one of :data:`~wxops.weather.choices.RANK_BY`, sorted
    on :data:`RANK_KEYS`), best first, ``rank`` from 1."""
    check_choice("--rank-by", rank_by, RANK_BY)
    s = fleet_summary(result, by=by)
    s = s.sort_values(RANK_KEYS[rank_by], kind="stable", na_position="last")
    s.insert(0, "rank", np.arange(1, len(s) + 1))
    return s.reset_index(drop=True)


def compare_fleets(a: FleetResult, b: FleetResult, *, by: str = "month") -> pd.DataFrame:
    """Two fleet options compared start by start (docs/methods.md 9 "Comparing two
    campaigns"): :func:`wxops.activities.compare.compare_paired` (only the starts uncensored
    in both; percentiles of the per-start differences A - B, shares where A is cheaper and
    faster). Raises DataError when the two were simulated on different starts."""
    from wxops.activities.compare import compare_paired

    return compare_paired(a, b, by=by)


def summary_json(
    result: FleetResult,
    *,
    by: str = "month",
    deadline_h: float | None = None,
    site: str | None = None,
) -> dict[str, Any]:
    """The JSON object of ``wxops simulate`` on a fleet file."""
    return {
        "fleet": result.fleet,
        "site": site,
        "currency": result.currency,
        "method": result.method,
        "step_h": result.step_h,
        "record_start": result.record_start,
        "record_end": result.record_end,
        "base_duration_h": result.base_h,
        "base_cost": result.base_cost,
        "n_starts": result.n_starts,
        "n_censored": result.n_censored,
        "n_censored_end": result.n_censored_end,
        "n_censored_gap": result.n_censored_gap,
        "by": by,
        "vessels": list(result.vessels),
        "utilisation": result.utilisation(),
        "by_period": fleet_summary(result, by=by, deadline_h=deadline_h).to_dict(orient="records"),
        "censoring_warnings": result.censoring_warnings(by),
        **({"notes": list(result.notes)} if result.notes else {}),
    }


def median_start(result: FleetResult) -> int:
    """Position of the completed start whose duration is the median (the lower one of two)."""
    ok = np.flatnonzero(~result.censored)
    d = result.duration_h[ok]
    order = np.argsort(d, kind="stable")
    return int(ok[order[(len(order) - 1) // 2]])
