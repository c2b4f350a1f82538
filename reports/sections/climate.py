"""Climate section: monthly Hs/wind distributions, the Hs exceedance curve, return-period Hs
(one :func:`wxops.weather.extremes.analysis.fit_extremes` call, the year derived from the section's
seasons), its goodness of fit, threshold diagnostics and IFORM contours (docs/methods.md 3, 10)."""

from __future__ import annotations

import re
from functools import partial
from typing import Annotated

import pandas as pd
from pydantic import AfterValidator

from wxops.reports.config import SectionConfig
from wxops.reports.model import FigureItem, Section, Table
from wxops.reports.plots.climate import (
    LABELS,
    exceedance_figure,
    monthly_distribution_figure,
    return_level_figure,
)
from wxops.reports.plots.extremes import (
    contour_figure,
    extremes_fit_figure,
    threshold_diagnostics_figure,
)
from wxops.reports.sections.context import SectionContext, captured_warnings
from wxops.reports.sections.registry import SectionSpec
from wxops.weather.analyses import CONTOURS, EXTREMES
from wxops.weather.validation import Schema, VariableName, param_type

#: the options' types are the declared parameters' (wxops.weather.analyses): the bounds, units
#: and words of `wxops extremes` / `wxops contours` and of Site.extremes / Site.contours
_RETURN_PERIODS = param_type(EXTREMES.param("return_periods"))
_CONTOUR_PERIODS = param_type(CONTOURS.param("return_periods"))
_METHOD = param_type(EXTREMES.param("method"))

__all__ = ["SPEC", "build", "return_level_tables"]


def _needs(sec, config) -> list[list[str]]:
    return [["hs"]]  # the other variables are shown when the site has them


def _season_spec(spec: str) -> str:
    """A ``NAME=Mon-Mon`` season, checked when the config is read (``climate.seasons[0]: ...``),
    not when the section renders."""
    from wxops.weather.errors import InputError
    from wxops.weather.seasons import parse_season

    try:
        parse_season(spec)
    except InputError as exc:
        raise ValueError(str(exc)) from None
    return spec


class ClimateOptions(Schema):
    """``[climate]`` of REPORT.toml (docs/reports.md)."""

    variables: list[VariableName] = ["hs", "wind_speed"]
    return_periods_y: _RETURN_PERIODS = list(EXTREMES.param("return_periods").default)  # type: ignore[valid-type]
    seasons: list[Annotated[str, AfterValidator(_season_spec)]] | None = None
    exceedance_variable: VariableName = "hs"
    method: _METHOD = EXTREMES.param("method").default  # type: ignore[valid-type]
    diagnostics: bool = True
    contours_return_periods: _CONTOUR_PERIODS = [1, 10, 100]  # type: ignore[valid-type]


SPEC = SectionSpec(
    name="climate",
    title="Climate",
    order=20,
    options=ClimateOptions,
    needs=_needs,
)


def return_level_tables(
    rl: pd.DataFrame, variable: str, method: str = "pot"
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(wide table period x T of the return values, long table with CI and fit details).

    The long table has the main columns of ``wxops extremes --method METHOD``
    (:data:`wxops.weather.extremes.result.MAIN_COLUMNS`).
    """
    from wxops.weather.extremes.result import MAIN_COLUMNS

    wide = rl.pivot(index="period", columns="return_period_y", values="value")
    wide = wide.reindex(list(dict.fromkeys(rl["period"])))
    wide.columns = [f"{variable}_{t:g}y" for t in wide.columns]
    wide.index.name = "period"
    cols = MAIN_COLUMNS.get(method, MAIN_COLUMNS["pot"])
    return wide, rl[[c for c in cols if c in rl.columns]].reset_index(drop=True)


def _band(method: str) -> str:
    """'90 % confidence interval' from a method text such as '... bootstrap 90% CI)'."""
    m = re.search(r"(\d+(?:\.\d+)?)\s*% CI", method)
    return f"{m.group(1)} % confidence interval" if m else "confidence interval"


def build(ctx: SectionContext, cfg: SectionConfig) -> Section:
    """The Climate section (RP-H103 8.3.4, docs/methods.md 3): what the site's weather is like, by month."""
    from wxops.weather.extremes.analysis import fit_extremes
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
                partial(monthly_distribution_figure, df, v, ctx.caption),
            )
        )
    xv = cfg.get("exceedance_variable", "hs")
    seasons = cfg.get("seasons")
    idx = pd.DatetimeIndex(df.index)
    month, year = idx.month.to_numpy(), idx.year.to_numpy()
    periods = periods_for("season", idx, seasons)
    masks = [(p.name, p.mask(month, year)) for p in periods]
    s.figures.append(
        FigureItem(
            "exceedance",
            f"Exceedance curve of {LABELS.get(xv, xv)}",
            partial(exceedance_figure, df, xv, ctx.caption, masks),
        )
    )
    rps = cfg.get("return_periods_y", [1, 3, 5, 10, 25])
    method_id = cfg.get("method", "pot")
    want_diag = bool(cfg.get("diagnostics", True)) and method_id == "pot"
    with captured_warnings() as cw:
        # one fit: the year is derived from these seasons (F_year = prod F_season)
        res = fit_extremes(
            df,
            "hs",
            by="season",
            seasons=seasons,
            method=method_id,
            return_periods=rps,
            diagnostics=want_diag,
        )
    s.warnings = list(dict.fromkeys(cw.messages + list(res.warnings)))
    rl = res.table
    wide, long = return_level_tables(rl, "hs", method_id)
    method = str(rl["method"].iloc[0]) if len(rl) else ""
    s.text.append(
        "Return-period Hs per season and for the year (docs/methods.md 3 and 10, RP-H103 8.3.4.2); "
        f"method: {method}"
        + ("" if res.year_from == "fit" else " (so the year is never below a season)")
        + ". "
        "The season values are the levels exceeded on average once in T years within that "
        "season."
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
            partial(return_level_figure, rl, "hs", ctx.caption, band=_band(method)),
        )
    )
    names = ["all"] + [p.name for p in periods if p.name in res.fits]
    s.figures.append(
        FigureItem(
            "extremes_fit",
            "Goodness of fit of the return-period Hs (return-level and quantile plot)",
            partial(extremes_fit_figure, res, names, caption=ctx.caption),
        )
    )
    if res.diagnostics is not None:
        s.tables.append(
            Table(
                "threshold_diagnostics",
                "POT threshold diagnostics: mean residual life and parameter stability",
                res.diagnostics,
                floatfmt="{:.3g}",
                note="threshold, mean excess [m]; above a threshold where the GPD holds the mean "
                "excess is linear in the threshold and shape and modified scale are constant.",
            )
        )
        s.figures.append(
            FigureItem(
                "threshold_diagnostics",
                "Threshold diagnostics (mean residual life, shape, modified scale)",
                partial(threshold_diagnostics_figure, res.diagnostics, caption=ctx.caption),
            )
        )
    _contours(s, ctx, cfg.get("contours_return_periods", [1, 10, 100]))
    return s


def _contours(s: Section, ctx: SectionContext, rps) -> None:
    """IFORM contours of the DNV-RP-C205 joint model (docs/methods.md 10), when the site has Tz or Tp."""
    from wxops.weather.longterm import contour_checks, fit_joint_model, iform_contour

    df = ctx.series
    if not rps:
        return
    if "hs" not in ctx.variables or not ({"tz", "tp"} & ctx.variables):
        s.text.append("No Tz or Tp in this site's data: no environmental contours.")
        return
    model = fit_joint_model(df)
    contours = [(float(t), iform_contour(model, float(t))) for t in rps]
    chk = contour_checks(df, model, [t for t, _ in contours])
    p = model.period
    rows = [
        {
            "return_period_y": t,
            "hs_max_m": float(c["hs"].max()),
            f"{p}_at_hs_max_s": float(c[p].iloc[int(c["hs"].to_numpy().argmax())]),
        }
        | {
            k: v
            for k, v in r.items()
            if k in ("pot_hs_m", "pot_ci_low_m", "pot_ci_high_m", "record_max_m", "n_outside")
        }
        for (t, c), r in zip(contours, chk.table.to_dict(orient="records"))
    ]
    s.tables.append(
        Table(
            "contours",
            f"IFORM environmental contours (Hs, {p.capitalize()}), 3-h sea states",
            pd.DataFrame(rows),
            floatfmt="{:.3g}",
            note=f"Joint model of DNV-RP-C205: {model.describe_marginal()}, log-normal "
            f"{p}|Hs; {model.n} sea states. hs_max_m is the marginal's N-year Hs; pot_* the "
            f"{chk.pot_method} with its {chk.ci:.0%} interval; n_outside the recorded sea "
            f"states outside the contour." + "".join(f" Warning: {w}." for w in chk.warnings),
        )
    )
    s.figures.append(
        FigureItem(
            "contours",
            "IFORM environmental contours",
            partial(contour_figure, contours, df, caption=ctx.caption, checks=chk.table),
        )
    )
