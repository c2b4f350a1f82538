"""Scatter section: Table 8-1 (Hs x Tz/Tp), operable cells per limit table, Table 8-2 by month."""

from __future__ import annotations

from functools import partial

import numpy as np
import pandas as pd

from wxops.operability.analyses import BINS, OPERABILITY
from wxops.reports.cells import count_text
from wxops.reports.config import SectionConfig
from wxops.reports.model import FigureItem, Section, Table
from wxops.reports.plots.scatter import (
    operability_bars_figure,
    scatter_grid_figure,
    scatter_limits_figure,
)
from wxops.reports.sections.context import SectionContext
from wxops.reports.sections.registry import SectionSpec
from wxops.weather.choices import PERIOD_VARIABLES, SCATTER_BY, SEASONAL_BY
from wxops.weather.validation import ConfigPath, Schema, choice, param_type

#: the bins' and the heading's types are the declared parameters' (wxops.operability.analyses):
#: the bounds and units of `wxops scatter --hs-step/--t-step` and `wxops operability --heading`
_HS_BIN, _T_BIN = (param_type(p) for p in BINS)
_HEADING = param_type(OPERABILITY.param("heading_deg"))

__all__ = ["SPEC", "build", "operability_wide", "operable_cells"]


def _needs(sec, config) -> list[list[str]]:
    return [["hs"], list(PERIOD_VARIABLES)]


class ScatterOptions(Schema):
    """``[scatter]`` of REPORT.toml (docs/reports.md)."""

    period: choice(PERIOD_VARIABLES) = "tp"  # type: ignore[valid-type]
    hs_bin_m: _HS_BIN = BINS[0].default  # type: ignore[valid-type]
    t_bin_s: _T_BIN = BINS[1].default  # type: ignore[valid-type]
    limits: list[ConfigPath] = []
    heading_deg: _HEADING | None = None  # type: ignore[valid-type]
    by: choice(SCATTER_BY) = "month"  # type: ignore[valid-type]
    diagrams_by: list[str] = ["month", "season"]
    table_8_1_by: choice(SEASONAL_BY) = "all"  # type: ignore[valid-type]


SPEC = SectionSpec(
    name="scatter",
    title="Scatter diagram and operability",
    order=30,
    options=ScatterOptions,
    files={"limits": "wxops.operability.limits:load_limit_table"},
    needs=_needs,
)


def operable_cells(diagram, table) -> np.ndarray:
    """Boolean ``(n_hs, n_t)``: cells operable under ``table`` by the cell-centre convention.

    The convention of :func:`wxops.operability.operability.operability_scatter` with
    ``cell="centre"``: a cell is operable when its centre Hs is below
    ``hs_max`` at its centre period (the table's period converted from the
    diagram's with the PM relation when they differ); a directional table is
    taken at its most restrictive direction.
    """
    from wxops.operability.limits import conversion_factor

    f = conversion_factor(table.period_variable, diagram.period_variable)
    tc = 0.5 * (diagram.t_edges[:-1] + diagram.t_edges[1:])
    hc = 0.5 * (diagram.hs_edges[:-1] + diagram.hs_edges[1:])
    hmax = np.nan_to_num(table.hs_max_by_period(tc * f), nan=-np.inf).min(axis=0)
    return hc[:, None] < hmax[None, :]


def operability_wide(result: pd.DataFrame) -> pd.DataFrame:
    """Table 8-2 per period: operability/downtime [%] per limit and method, periods as rows."""
    r = result.copy()
    r["operability_pct"] = 100.0 * r["operability"]
    r["downtime_pct"] = 100.0 * r["downtime"]
    wide = r.pivot_table(
        index="period",
        columns=["limit", "method"],
        values=["operability_pct", "downtime_pct"],
        sort=False,
    )
    cols = []
    for lim in dict.fromkeys(r["limit"]):
        for m in dict.fromkeys(r["method"]):
            cols.append(("operability_pct", lim, m))
        cols.append(("downtime_pct", lim, "series"))
    kept = [c for c in cols if c in wide.columns]  # (what, limit, method), the new columns
    wide = wide.reindex(columns=kept)
    wide = wide.reindex(list(dict.fromkeys(r["period"])))
    wide.columns = [f"{lim}: {what.split('_')[0]} % ({m})" for what, lim, m in kept]
    wide.index.name = "period"
    return wide


def build(ctx: SectionContext, cfg: SectionConfig) -> Section:
    """The scatter-diagram section (RP-H103 8.2.2, Tables 8-1 and 8-2; docs/methods.md 5)."""
    from wxops.operability.operability import operability, table_8_2
    from wxops.operability.scatter import scatter_diagram

    df = ctx.series
    tables = [ctx.extra["loaded"][str(p)] for p in cfg.get("limits", [])]
    hs_step, t_step = float(cfg.get("hs_bin_m", 0.5)), float(cfg.get("t_bin_s", 1.0))
    diag = scatter_diagram(df, period=cfg.get("period", "tp"), hs_step=hs_step, t_step=t_step)
    pv = diag.period_variable
    s = Section("scatter", "Scatter diagram and operability")
    n = int(diag.total.sum())
    s.text.append(
        f"Scatter diagram of Hs against {pv.capitalize()} (RP-H103 Table 8-1 form) over {n} sea "
        f"states with both values ({count_text(diag.n_missing, 'step')} with a missing value left out); bins "
        f"{hs_step:g} m x {t_step:g} s, a cell is [h0, h1) x [t0, t1). Values in parts per thousand."
        + (f" {diag.note}." if diag.note else "")
    )
    ppt = diag.to_frame(values="ppt")
    if not tables:
        s.tables.append(
            Table(
                "table_8_1",
                f"Table 8-1: Hs x {pv.capitalize()} [1/1000]",
                ppt,
                floatfmt="{:.2f}",
                zero_blank=True,
                note="blank: no sea state in the cell; 0.00: fewer than 0.005 per thousand.",
            )
        )
    for t in tables:
        shade = pd.DataFrame(operable_cells(diag, t), index=ppt.index, columns=ppt.columns)
        s.tables.append(
            Table(
                f"table_8_1_{t.name}",
                f"Table 8-1: Hs x {pv.capitalize()} [1/1000], operable cells for {t.name} shaded",
                ppt,
                shade=shade,
                floatfmt="{:.2f}",
                zero_blank=True,
                note=f"Blank: no sea state in the cell. Shaded: cell centre below the {t.name} limit "
                f"(the scatter method's centre "
                f"convention); operable share of the diagram "
                f"{100.0 * float((diag.total * shade.to_numpy()).sum()) / max(n, 1):.1f} %.",
            )
        )
    s.figures.append(
        FigureItem(
            "scatter",
            f"Scatter diagram Hs x {pv.capitalize()}",
            partial(scatter_limits_figure, diag, tables, ctx.caption),
        )
    )
    first_op = operable_cells(diag, tables[0]) if tables else None
    groups = {}
    for by in dict.fromkeys(
        list(cfg.get("diagrams_by", ["month", "season"]))
        + ([cfg["table_8_1_by"]] if cfg.get("table_8_1_by", "all") != "all" else [])
    ):
        # same bins as the whole-record diagram, so the panels and tables line up with it
        groups[by] = scatter_diagram(
            df, period=pv, hs_edges=diag.hs_edges, t_edges=diag.t_edges, by=by
        )
    for by in cfg.get("diagrams_by", ["month", "season"]):
        s.figures.append(
            FigureItem(
                f"scatter_by_{by}",
                f"Scatter diagrams per {by}",
                partial(scatter_grid_figure, groups[by], first_op, tables, ctx.caption, what=by),
            )
        )
    t81 = cfg.get("table_8_1_by", "all")
    if t81 != "all":
        g = groups[t81]
        for name in g.groups:
            f = g.to_frame(values="ppt", group=name)
            group_shade = (
                pd.DataFrame(first_op, index=f.index, columns=f.columns)
                if first_op is not None
                else None
            )
            s.tables.append(
                Table(
                    f"table_8_1_{name}",
                    f"Table 8-1, {name}: Hs x {pv.capitalize()} [1/1000]"
                    + (f", operable cells for {tables[0].name} shaded" if tables else ""),
                    f,
                    shade=group_shade,
                    floatfmt="{:.2f}",
                    zero_blank=True,
                    note=f"{int(g.counts[g.groups.index(name)].sum())} sea states in {name}; "
                    "blank: none in the cell.",
                )
            )
    if tables:
        res = operability(
            df,
            tables,
            by=cfg.get("by", "month"),
            method="both",
            hs_step=hs_step,
            t_step=t_step,
            heading_deg=cfg.get("heading_deg"),
        )
        notes = sorted({x for x in res["note"] if isinstance(x, str) and x})
        year = table_8_2(res, method="series", period="all")
        s.results["operability_year"] = [
            {
                "limit": r["criterion"],
                "operability_pct": float(r["operability_pct"]),
                "anchor": "tab-scatter-table_8_2",
            }
            for _, r in year.iterrows()
        ]
        s.tables.append(
            Table(
                "table_8_2",
                "Table 8-2: downtime and operability for the year (series method)",
                year,
                floatfmt="{:.1f}",
            )
        )
        s.tables.append(
            Table(
                "operability_by_month",
                "Operability and downtime per month [% of time]",
                operability_wide(res),
                floatfmt="{:.1f}",
                note="series: each step judged against the limit; scatter: whole cells of the "
                "diagram (centre convention), the difference comes from the binning. "
                + " ".join(notes),
            )
        )
        s.tables.append(
            Table(
                "operability_long",
                "Operability result (all rows)",
                res,
                floatfmt="{:.4g}",
                export_only=True,
                note="fractions 0-1; hours = valid steps x step.",
            )
        )
        s.figures.append(
            FigureItem(
                "operability_bars",
                "Monthly operability per limit",
                partial(operability_bars_figure, res, ctx.caption),
            )
        )
    else:
        s.text.append("No limiting-Hs tables configured (scatter.limits): no operability table.")
    return s
