"""Climate section: monthly Hs/wind distributions, the Hs exceedance curve, return-period Hs."""

from __future__ import annotations

import re

import pandas as pd

from wxops.reports.config import SectionConfig
from wxops.reports.model import FigureItem, Section, Table
from wxops.reports.plots_climate import (
    LABELS,
    exceedance_figure,
    monthly_distribution_figure,
    return_level_figure,
)
from wxops.reports.sections.context import SectionContext, captured_warnings
from wxops.reports.sections.registry import SectionSpec

__all__ = ["SPEC", "build", "return_level_tables"]


def _needs(sec, config) -> list[list[str]]:
    return [["hs"]]  # the other variables are shown when the site has them


SPEC = SectionSpec(
    name="climate",
    title="Climate",
    order=20,
    options={
        "variables": ("list[str]", ["hs", "wind_speed"]),
        "return_periods_y": ("list[num>0]", [1, 3, 5, 10, 25]),
        "seasons": ("list[str]", None),
        "exceedance_variable": ("str", "hs"),
    },
    needs=_needs,
)


def return_level_tables(rl: pd.DataFrame, variable: str) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(wide table period x T of the return values, long table with CI and fit details)."""
    wide = rl.pivot(index="period", columns="return_period_y", values="value")
    wide = wide.reindex(list(dict.fromkeys(rl["period"])))
    wide.columns = [f"{variable}_{t:g}y" for t in wide.columns]
    wide.index.name = "period"
    cols = [
        "period",
        "return_period_y",
        "value",
        "ci_low",
        "ci_high",
        "threshold",
        "n_peaks",
        "rate_per_year",
        "shape",
        "scale",
        "years",
        "note",
    ]
    return wide, rl[[c for c in cols if c in rl.columns]].reset_index(drop=True)


def _band(method: str) -> str:
    """'90 % confidence interval' from a method text such as '... bootstrap 90% CI)'."""
    m = re.search(r"(\d+(?:\.\d+)?)\s*% CI", method)
    return f"{m.group(1)} % confidence interval" if m else "confidence interval"


def build(ctx: SectionContext, cfg: SectionConfig) -> Section:
    """The Climate section (RP-H103 8.3.4, METHODS 3): what the site's weather is like, by month."""
    from wxops.weather.extremes import return_levels
    from wxops.weather.seasons import periods_for

    df = ctx.series
    s = Section("climate", "Climate")
    variables = [v for v in cfg.get("variables", ["hs"]) if v in ctx.variables]
    skipped = [v for v in cfg.get("variables", []) if v not in ctx.variables]
    if skipped:
        s.text.append(f"Not in this site's data, so not shown: {', '.join(skipped)}.")
    for v in variables:
        s.figures.append(
            FigureItem(
                f"monthly_{v}",
                f"Monthly distribution of {LABELS.get(v, v)}",
                monthly_distribution_figure(df, v, ctx.caption),
            )
        )
    xv = cfg.get("exceedance_variable", "hs")
    seasons = cfg.get("seasons")
    idx = df.index
    month, year = idx.month.to_numpy(), idx.year.to_numpy()
    periods = periods_for("season", idx, seasons)
    masks = [(p.name, p.mask(month, year)) for p in periods]
    s.figures.append(
        FigureItem(
            "exceedance",
            f"Exceedance curve of {LABELS.get(xv, xv)}",
            exceedance_figure(df, xv, ctx.caption, masks),
        )
    )
    rps = cfg.get("return_periods_y", [1, 3, 5, 10, 25])
    with captured_warnings() as cw:
        rl_all = return_levels(df, "hs", by="all", return_periods=rps)
        rl_season = return_levels(df, "hs", by="season", seasons=seasons, return_periods=rps)
    s.warnings = cw.messages
    rl = pd.concat([rl_all, rl_season], ignore_index=True)
    wide, long = return_level_tables(rl, "hs")
    method = str(rl["method"].iloc[0]) if len(rl) else ""
    s.text.append(
        "Return-period Hs per season and for the year (METHODS 3, RP-H103 8.3.4.2); method: "
        f"{method}. The season values are the levels exceeded on average once in T years "
        "within that season."
    )
    s.tables = [
        Table(
            "return_hs",
            "Return-period Hs [m] per season",
            wide,
            floatfmt="{:.2f}",
            note=f"Method: {method}. Seasons: {', '.join(p.name for p in periods)}.",
        ),
        Table(
            "return_hs_detail",
            "Return-period Hs: confidence intervals and fits",
            long,
            floatfmt="{:.3g}",
            note="value, ci_low, ci_high, threshold [m]; rate_per_year = "
            "declustered peaks per year of data in the period.",
        ),
    ]
    s.figures.append(
        FigureItem(
            "return_hs",
            "Return-period Hs per season",
            return_level_figure(rl, "hs", ctx.caption, band=_band(method)),
        )
    )
    return s
