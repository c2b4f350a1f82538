"""A scatter diagram with limiting curves, as plain data for the CLI and reports (no rendering here)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from wxops.operability.limits import GammaArg, LimitTable, conversion_factor
from wxops.operability.scatter import scatter_diagram

__all__ = ["limit_curve", "scatter_report"]


def limit_curve(
    table: LimitTable, t_values: np.ndarray, period: str, *, gamma: GammaArg = None
) -> dict[str, Any]:
    """``hs_max`` of ``table`` at scatter periods ``t_values`` (in ``period``), converted if needed.

    Returns ``{"name", "period_variable", "hs_max_m"}`` (a list per direction
    in ``"directions"`` for a directional table) and ``"note"`` when converted
    (fixed-gamma relation, RP-H103 2.2.6.8; ``"auto"`` is shown as PM).
    """
    g = None if gamma in (None, "auto") else float(gamma)
    f = conversion_factor(table.period_variable, period, g)
    rows = table.hs_max_by_period(np.asarray(t_values, dtype=float) * f)
    out: dict[str, Any] = {"name": table.name, "period_variable": table.period_variable}
    dirs = table.directions_deg
    if dirs is not None:
        out["directions"] = [{"direction_deg": float(d), "hs_max_m": r} for d, r in zip(dirs, rows)]
        out["hs_max_m"] = np.nanmin(np.where(np.isnan(rows), np.inf, rows), axis=0)
    else:
        out["hs_max_m"] = rows[0]
    if table.period_variable != period:
        out["note"] = (
            f"{table.name}: {table.period_variable} = {f:.4f} {period} "
            f"({'Pierson-Moskowitz' if g is None else f'JONSWAP gamma {g:g}'})"
        )
    return out


def scatter_report(
    frame: pd.DataFrame,
    *,
    site: str | None = None,
    period: str | None = None,
    by: str = "all",
    hs_step: float = 0.5,
    t_step: float = 1.0,
    sectors: int | None = None,
    heading_deg: float | None = None,
    values: str = "counts",
    limits: Sequence[LimitTable] = (),
    gamma: GammaArg = None,
) -> tuple[dict[str, Any], pd.DataFrame]:
    """The scatter diagram as a JSON-able dict and as a table with the limit curves as extra rows.

    Dict keys: ``site, period, by, hs_edges, t_edges, counts`` (whole record,
    ``[n_hs][n_t]``), ``groups`` (per group/sector counts), ``n_steps,
    n_missing, note, limits`` (curves at the period-bin centres).
    Table: rows = Hs bins (``"0-0.5"``) with a ``group`` column unless
    ``by="all"`` and a ``sector_deg`` column (sector centre, deg) with
    ``sectors``, columns = period bins; then one ``hs_max <name>`` row per
    limit (a directional table's curve is its minimum over directions).
    ``probability``/``ppt`` cells are joint within a group: they sum to 1
    (1000) over the group's sectors and cells.
    """
    sd = scatter_diagram(
        frame,
        period=period,
        hs_step=hs_step,
        t_step=t_step,
        by=by,
        direction_sectors=sectors,
        heading_deg=heading_deg,
        gamma=gamma,
    )
    tc = 0.5 * (sd.t_edges[:-1] + sd.t_edges[1:])
    curves = [limit_curve(t, tc, sd.period_variable, gamma=gamma) for t in limits]
    groups = []
    for gi, g in enumerate(sd.groups):
        for si in range(sd.counts.shape[1]):
            groups.append(
                {
                    "group": g,
                    "sector_deg": None if sd.sectors_deg is None else float(sd.sectors_deg[si]),
                    "n_steps": int(sd.counts[gi, si].sum()),
                    "counts": sd.counts[gi, si],
                }
            )
    data = {
        "site": site,
        "period": sd.period_variable,
        "by": by,
        "values": values,
        "hs_edges": sd.hs_edges,
        "t_edges": sd.t_edges,
        "t_centres": tc,
        "counts": sd.total,
        "groups": groups,
        "n_steps": int(sd.total.sum()),
        "n_missing": sd.n_missing,
        "note": sd.note,
        "limits": curves,
    }
    if values != "counts":
        tot = sd.total.sum()
        data["probability" if values == "probability" else "ppt"] = (
            sd.total / tot * (1000.0 if values == "ppt" else 1.0) if tot else sd.total * 0.0
        )
    cols = [f"{a:g}-{b:g}" for a, b in zip(sd.t_edges[:-1], sd.t_edges[1:])]
    hs_lab = [f"{a:g}-{b:g}" for a, b in zip(sd.hs_edges[:-1], sd.hs_edges[1:])]
    # (n_groups, n_sectors, n_hs, n_t); without sectors n_sectors = 1. Probabilities are joint
    # within a group: they sum to 1 over the group's sectors and cells.
    per_group = sd.counts.astype(float)
    if values != "counts":
        tot = per_group.sum(axis=(1, 2, 3), keepdims=True)
        per_group = np.divide(per_group, tot, out=np.zeros_like(per_group), where=tot > 0)
        per_group *= 1000.0 if values == "ppt" else 1.0
    lead = ([] if by == "all" else ["group"]) + ([] if sd.sectors_deg is None else ["sector_deg"])
    frames = []
    for gi, g in enumerate(sd.groups):
        for si in range(per_group.shape[1]):
            df = pd.DataFrame(per_group[gi, si], columns=cols)
            df.insert(0, "hs", hs_lab)
            if sd.sectors_deg is not None:
                df.insert(0, "sector_deg", float(sd.sectors_deg[si]))
            if by != "all":
                df.insert(0, "group", g)
            frames.append(df)
    for c in curves:
        row = pd.DataFrame([c["hs_max_m"]], columns=cols)
        row.insert(0, "hs", f"hs_max {c['name']}")
        for col in reversed(lead):
            row.insert(0, col, "")
        frames.append(row)
    table = pd.concat(frames, ignore_index=True)
    return data, table
