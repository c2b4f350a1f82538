"""Long-term commands: ``contours``, ``design`` and the planner tables under ``climate``.

docs/methods.md 10 and 2.5; RP-H103 8.5.1.1, 4.3.2.1; DNV-RP-C205 3.6.3. Each command
reads the site's series, calls one library function and prints with
:func:`wxops.output.emit`.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import click

from wxops.commands.series import _load, _max_gap_option, _numbers, _series_options
from wxops.context import AppContext, pass_app
from wxops.output import emit, format_option, snap_zeros
from wxops.params import MAX_BOOT, Float, Int
from wxops.weather.choices import (
    CALENDAR_BY,
    CONTOUR_MARGINALS,
    EXCEEDANCE_BY,
    EXTREMES_METHODS,
    PERIOD_VARIABLES,
)
from wxops.weather.errors import WxopsWarning

if TYPE_CHECKING:  # pandas and numpy load inside the commands (`wxops --help` stays fast)
    import pandas as pd

__all__ = ["COMMANDS", "climate", "contours", "design"]


@click.command()
@click.argument("site")
@click.option(
    "--return-periods",
    default="1,10,100",
    show_default=True,
    metavar="T1,T2,...",
    help="Return periods [years].",
)
@click.option(
    "--period",
    type=click.Choice(PERIOD_VARIABLES),
    default=None,
    help="Wave period of the joint model [default: tz when the series has it, else tp].",
)
@click.option(
    "--sea-state-h",
    type=float,
    default=3.0,
    show_default=True,
    help="Sea-state duration [h]: the exceedance probability per sea state is d / (T 365.25 24).",
)
@click.option(
    "--n-points",
    type=click.IntRange(8, 3600),
    default=180,
    show_default=True,
    help="Points on each contour.",
)
@click.option(
    "--scatter",
    is_flag=True,
    help="Also the scatter diagram generated from the model beside the record's own "
    "(0.5 m x 1 s, probabilities).",
)
@click.option(
    "--marginal",
    type=click.Choice(CONTOUR_MARGINALS),
    default="weibull",
    show_default=True,
    help="Hs marginal: the Weibull-3P of all sea states (C205), or 'tail': above the "
    "--tail-quantile threshold the GPD of all sea states above it (continuous at it).",
)
@click.option(
    "--tail-quantile",
    type=Float(0.5, 1, hi_open=True),
    default=0.99,
    show_default=True,
    help="Threshold of --marginal tail, as a quantile of the sea states' Hs.",
)
@click.option(
    "--n-boot",
    type=Int(0, MAX_BOOT),
    default=200,
    show_default=True,
    help="Bootstrap resamples of the POT/GPD interval the contours are checked against.",
)
@_series_options
@format_option
@pass_app
def contours(
    app: AppContext,
    site: str,
    return_periods,
    period,
    sea_state_h,
    n_points,
    scatter,
    marginal,
    tail_quantile,
    n_boot,
    kind,
    dataset,
    start,
    end,
    fmt,
) -> None:
    """IFORM environmental contours of Hs and Tz (or Tp) from the DNV-RP-C205 joint model (docs/methods.md 10).

    \b
    Examples:
      wxops contours field --return-periods 1,10,100
      wxops contours field --marginal tail
      wxops contours field --period tp --format json
      wxops contours field --return-periods 50 --sea-state-h 1 --format csv
      wxops contours field --scatter

    Joint model: 3-parameter Weibull Hs (maximum likelihood), or with --marginal tail its
    tail-consistent form (GPD above the 0.99 quantile); log-normal T | Hs with
    mu = a0 + a1 Hs^a2 and sigma = b0 + b1 exp(b2 Hs) fitted to 0.5 m Hs bins.
    Beside each contour: the marginal's N-year Hs, the POT/GPD estimate of the same N (the
    year fitted on its own) with its interval, the record maximum and the sea states outside
    it; a warning when the marginal is below the interval or more sea states lie outside
    than expected (any, for N at least the record's years).
    JSON: {"model": ..., "checks": [...], "warnings": [...],
    "contours": [{"return_period_y", "points": [{"hs", "tz"}]}]}.
    """
    import pandas as pd

    from wxops.weather.longterm import contour_checks, fit_joint_model, iform_contour

    rps = _numbers(return_periods, "return period", "years")
    df = _load(app, site, kind, dataset, start, end)
    model = fit_joint_model(df, period=period, marginal=marginal, tail_quantile=tail_quantile)
    p = model.period
    cs = [(T, iform_contour(model, T, sea_state_h=sea_state_h, n_points=n_points)) for T in rps]
    chk = contour_checks(df, model, rps, sea_state_h=sea_state_h, n_boot=n_boot)
    sc = _scatter_pair(df, model) if scatter else None
    for w in chk.warnings:
        click.echo(f"warning: {w}", err=True)
    checks = chk.table.set_index("return_period_y").to_dict(orient="index")
    if fmt == "json":
        out = {
            "model": model.as_dict() | {"sea_state_h": sea_state_h},
            "checks": chk.table.to_dict(orient="records"),
            "pot_method": chk.pot_method,
            "ci": chk.ci,
            "record_years": chk.record_years,
            "warnings": chk.warnings,
            "contours": [
                {"return_period_y": T, "points": c.to_dict(orient="records")} for T, c in cs
            ],
        }
        if sc is not None:
            out["scatter"] = {"model": sc[0], "record": sc[1]}
        emit(out, fmt)
        return
    if fmt == "csv":
        cols = ["hs_marginal_m", "pot_hs_m", "pot_ci_low_m", "pot_ci_high_m", "record_max_m"]
        parts: list[pd.DataFrame] = []
        for T, c in cs:
            extra = {col: checks[T][col] for col in cols}
            parts.append(c.assign(return_period_y=T, **extra)[["return_period_y", "hs", p, *cols]])
        emit(pd.concat(parts, ignore_index=True), fmt)
        return
    rows = []
    for T, c in cs:
        i = int(c["hs"].idxmax())
        k = checks[T]
        rows.append(
            {
                "return_period_y": T,
                "hs_max_m": c["hs"].iloc[i],
                f"{p}_at_hs_max_s": c[p].iloc[i],
                f"{p}_min_s": c[p].min(),
                f"{p}_max_s": c[p].max(),
                **{c: k[c] for c in ("pot_hs_m", "pot_ci_low_m", "pot_ci_high_m", "record_max_m")},
                "n_outside": int(k["n_outside"]),
                "n_points": len(c),
            }
        )
    m = model
    # sigma's b0 often ends at its bound 0 (1.58e-21 on NDBC 44007): noise beside b1 prints 0
    b0, b1 = snap_zeros([float(m.sigma[0]), float(m.sigma[1])])
    emit(
        pd.DataFrame(rows),
        fmt,
        title=(
            f"{site}: IFORM contours, {sea_state_h:g}-h sea states; joint model (DNV-RP-C205 3.6.3) "
            f"from {m.n} sea states: {m.describe_marginal()}; ln {p} | Hs: mu = {m.mu[0]:.3f} + "
            f"{m.mu[1]:.3f} Hs^{m.mu[2]:.3f}, sigma = {b0:.3g} + {b1:.3f} "
            f"exp({m.sigma[2]:.3f} Hs); hs_max_m is the marginal's N-year Hs, pot_* the "
            f"{chk.pot_method} ({chk.ci:.0%} interval), n_outside the recorded sea states "
            f"outside the contour ({chk.record_years:.1f} years)  (points: --format csv or json)"
        ),
    )
    if sc is not None:
        click.echo()
        diff = (sc[0] - sc[1]).abs().to_numpy().max()
        emit(
            sc[0].mul(1000).round(2).reset_index(),
            fmt,
            title=f"scatter diagram from the model [per mille]; the record's own differs by at "
            f"most {1000 * diff:.2f} per mille in a cell",
        )


def _scatter_pair(df: pd.DataFrame, model) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Model and record scatter diagrams on the same 0.5 m x 1 s cells (probabilities)."""
    import numpy as np
    import pandas as pd

    from wxops.operability.scatter import scatter_diagram

    h = df["hs"].to_numpy(float)
    he = np.arange(0.0, np.nanmax(h) + 0.5 + 1e-9, 0.5)
    te = np.arange(0.0, np.nanmax(df[model.period].to_numpy(float)) + 1.0 + 1e-9, 1.0)
    rec = scatter_diagram(df, period=model.period, hs_edges=he, t_edges=te)
    tot = rec.total
    record = pd.DataFrame(
        tot / tot.sum(),
        index=pd.Index(he[:-1], name="hs_low_m"),
        columns=pd.Index(te[:-1], name=f"{model.period}_low_s"),
    )
    return model.scatter(he, te), record


@click.command()
@click.argument("site")
@click.option(
    "--t-r",
    "t_r_h",
    type=float,
    required=True,
    help="Reference period T_R of the operation [h] (planned duration + contingency).",
)
@click.option(
    "--months",
    default="Jan-Dec",
    show_default=True,
    metavar="Mon-Mon",
    help="The months the operation may run in, e.g. Jun-Aug (may wrap: Nov-Feb).",
)
@click.option(
    "--return-period",
    "return_period_y",
    type=float,
    required=True,
    help="Return period [years] per the governing standard (the user's choice; wxops "
    "holds no standard's table).",
)
@click.option(
    "--method",
    type=click.Choice(EXTREMES_METHODS),
    default="pot",
    show_default=True,
    help="Extreme-value method (see wxops extremes --help).",
)
@click.option(
    "--n-boot",
    type=click.IntRange(0, 10_000),
    default=200,
    show_default=True,
    help="Bootstrap resamples for the confidence interval.",
)
@_series_options
@format_option
@pass_app
def design(
    app: AppContext,
    site: str,
    t_r_h,
    months,
    return_period_y,
    method,
    n_boot,
    kind,
    dataset,
    start,
    end,
    fmt,
) -> None:
    """Design Hs and Tz range of a weather-unrestricted operation (RP-H103 8.5.1.1, 4.3.2.1).

    \b
    Examples:
      wxops design field --t-r 120 --months Jun-Aug --return-period 10
      wxops design field --t-r 240 --months Nov-Feb --return-period 10 --format json
      wxops design field --t-r 96 --return-period 1 --method gev

    The characteristic Hs is the T-year value of the months (extremes of that
    period); the Tz range is 8.9 sqrt(Hs/g) <= Tz <= 13 s (4.3.2.1).
    """
    from wxops.weather.longterm import design_criteria

    df = _load(app, site, kind, dataset, start, end)
    out = design_criteria(
        df,
        t_r_h=t_r_h,
        months=months,
        return_period_y=return_period_y,
        method=method,
        n_boot=n_boot,
    )
    for w in out["warnings"]:
        click.echo(f"warning: {w}", err=True)
    if fmt == "json":
        emit(out, fmt)
        return
    row = {
        k: out[k]
        for k in (
            "hs_design_m",
            "ci_low_m",
            "ci_high_m",
            "return_period_y",
            "months",
            "t_r_h",
            "tz_min_s",
            "tz_max_s",
        )
    }
    emit(
        [row],
        fmt,
        title=f"{site}: design sea state for a weather-unrestricted operation; {out['method']}",
    )
    if fmt == "table":
        for n in out["notes"]:
            click.echo(f"note: {n}")


@click.group()
def climate() -> None:
    """Planner tables: hours below thresholds, window starts through the year (docs/methods.md 2.5, 3).

    \b
    Examples:
      wxops climate hours-below field --thresholds 1,1.5,2
      wxops climate window-starts field --criterion 'hs < 2' --duration 24
    """


@climate.command("hours-below")
@click.argument("site")
@click.option("--variable", default="hs", show_default=True, help="Canonical variable.")
@click.option(
    "--thresholds",
    default="0.5,1,1.5,2,2.5,3,4,5",
    show_default=True,
    metavar="X1,X2,...",
    help="Thresholds (units of the variable): hours with x < X.",
)
@click.option(
    "--by",
    type=click.Choice(EXCEEDANCE_BY),
    default="month",
    show_default=True,
    help="Per calendar year, or per year and month.",
)
@click.option(
    "--per-year",
    is_flag=True,
    help="Every year (or year-month) as its own row instead of the spread across years.",
)
@_series_options
@format_option
@pass_app
def hours_below_cmd(
    app: AppContext, site: str, variable, thresholds, by, per_year, kind, dataset, start, end, fmt
) -> None:
    """Hours (and share of time) below each threshold per year or month.

    \b
    Examples:
      wxops climate hours-below field --thresholds 1,1.5,2
      wxops climate hours-below field --by year --per-year --format csv
      wxops climate hours-below field --variable wind_speed --thresholds 10,15 --format json

    Default: per threshold (and month) the min / mean / max and P10 / P50 / P90 of
    the hours across years with data for at least 90 % of the period.
    """
    from wxops.weather.climate_tables import hours_below, hours_below_summary

    df = _load(app, site, kind, dataset, start, end)
    t = hours_below(df, variable, _numbers(thresholds, "threshold", ""), by=by)
    out = t if per_year else hours_below_summary(t)
    emit(
        out,
        fmt,
        title=f"{site}: hours with {variable} below each threshold "
        f"({'per year' if by == 'year' else 'per month'}; steps with data only)",
    )


@climate.command("window-starts")
@click.argument("site")
@click.option(
    "--criterion",
    required=True,
    metavar="EXPR",
    help="The window's criterion, e.g. 'hs < 2' or 'hs < 2 and wind_speed < 12'.",
)
@click.option("--duration", "duration_h", type=float, required=True, help="Window length [h].")
@click.option(
    "--by",
    type=click.Choice(CALENDAR_BY),
    default="week",
    show_default=True,
    help="Day of year (1-366) or 7-day week of the year (1-53).",
)
@_max_gap_option
@_series_options
@format_option
@pass_app
def window_starts_cmd(
    app: AppContext, site: str, criterion, duration_h, by, max_gap_h, kind, dataset, start, end, fmt
) -> None:
    """Probability that a weather window starts on each day or week of the year.

    \b
    Examples:
      wxops climate window-starts field --criterion 'hs < 2' --duration 24
      wxops climate window-starts field --criterion 'hs < 1.5' --duration 12 --by day --format csv

    p_start = fraction of the years in which a window of the duration begins in
    that day / week (docs/methods.md 2.5 "begins").
    """
    from wxops.weather.climate_tables import window_start_probability

    df = _load(app, site, kind, dataset, start, end)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", WxopsWarning)
        out = window_start_probability(df, criterion, duration_h, by=by, max_gap_h=max_gap_h)
    for w in caught:
        if issubclass(w.category, WxopsWarning):
            click.echo(f"warning: {w.message}", err=True)
    emit(
        out,
        fmt,
        title=f"{site}: probability that a {duration_h:g}-h window with "
        f"{out.attrs['criterion']} starts in each {by} of the year",
    )


COMMANDS = [contours, design, climate]
