"""The ``extremes`` command: return-period values per period or sector (docs/methods.md 3, 10)."""

from __future__ import annotations

import warnings

import click

from wxops.commands.series import _drop_empty_note, _load, _numbers, _series_options
from wxops.context import AppContext, pass_app
from wxops.options import refuse_unused
from wxops.output import emit, format_option
from wxops.params import MAX_BOOT, MAX_HOURS, MAX_SECTORS, Float, FloatList, Int
from wxops.weather.choices import ANNUAL_METHODS, EXTREMES_METHODS, SEASONAL_BY
from wxops.weather.errors import InputError, WxopsWarning

__all__ = ["extremes"]


@click.command()
@click.argument("site")
@click.option("--variable", default="hs", show_default=True, help="Canonical variable.")
@click.option(
    "--by",
    type=click.Choice(SEASONAL_BY),
    default="all",
    show_default=True,
    help="Periods: the year, calendar months or seasons.",
)
@click.option(
    "--season",
    "seasons",
    multiple=True,
    metavar="NAME=Mon-Mon",
    help="A season for --by season (repeatable; default DJF, MAM, JJA, SON).",
)
@click.option(
    "--sectors",
    type=Int(1, MAX_SECTORS),
    default=None,
    metavar="N",
    help="Directional extremes in N equal sectors (e.g. 8), sector 0 centred on "
    "north; the year is derived from the sectors.",
)
@click.option(
    "--direction",
    default=None,
    metavar="VARIABLE",
    help="Direction column for --sectors [default: wave_dir for hs, wind_dir for wind_speed].",
)
@click.option(
    "--method",
    type=click.Choice(EXTREMES_METHODS),
    default="pot",
    show_default=True,
    help="pot: peaks over threshold, GPD; gev: annual (season-year) maxima, GEV; "
    "weibull3: 3-parameter Weibull of all sea states (DNV-RP-C205).",
)
@click.option(
    "--annual",
    type=click.Choice(ANNUAL_METHODS),
    default="derived",
    show_default=True,
    help="The year's value: derived from the seasons/months/sectors (F_year = prod "
    "F), or fitted on its own with any x_T(year) < x_T(season) flagged.",
)
@click.option(
    "--return-periods",
    type=FloatList(Float(0, 10_000, lo_open=True, unit="years")),
    default="1,3,5,10,25",
    show_default=True,
    metavar="T1,T2,...",
    help="Return periods [years].",
)
@click.option(
    "--threshold-quantile",
    type=Float(0, 1, lo_open=True, hi_open=True),
    default=None,
    help="POT threshold as a quantile of each period's values [default: 0.99 for "
    "the year; for a season or month 1 - 0.01/(its fraction of the year), "
    "e.g. 0.96 and 0.88: the same exceedance time per year].",
)
@click.option(
    "--separation",
    "separation_h",
    type=Float(0, MAX_HOURS, unit="h"),
    default=48.0,
    show_default=True,
    help="Declustering: storms closer than this are one [h].",
)
@click.option(
    "--sea-state-h",
    type=Float(0, MAX_HOURS, lo_open=True, unit="h"),
    default=3.0,
    show_default=True,
    help="Sea-state duration for --method weibull3 [h].",
)
@click.option(
    "--n-boot",
    type=Int(0, MAX_BOOT),
    default=200,
    show_default=True,
    help=f"Bootstrap resamples for the confidence interval (0 .. {MAX_BOOT}).",
)
@click.option(
    "--ci",
    type=Float(0, 1, lo_open=True, hi_open=True),
    default=0.90,
    show_default=True,
    help="Confidence level.",
)
@click.option(
    "--populations",
    type=click.Path(dir_okay=False),
    default=None,
    metavar="FILE",
    help="An event list (CSV: start,end,type, e.g. tropical / extratropical storms): each "
    "population fitted apart, the steps outside every event as 'other', the year derived "
    "from them (F = prod F_i) as from seasons. With --by all.",
)
@click.option(
    "--diagnostics",
    is_flag=True,
    help="Also the threshold diagnostics: mean residual life and GPD parameter "
    "stability over thresholds q0.90-q0.995.",
)
@click.option(
    "--all-columns", is_flag=True, help="Table: every column (CSV and JSON always have all)."
)
@_series_options
@format_option
@pass_app
def extremes(
    app: AppContext,
    site: str,
    variable,
    by,
    seasons,
    sectors,
    direction,
    method,
    annual,
    return_periods,
    threshold_quantile,
    separation_h,
    sea_state_h,
    n_boot,
    ci,
    populations,
    diagnostics,
    all_columns,
    kind,
    dataset,
    start,
    end,
    fmt,
) -> None:
    """Return-period values (1, 3, 5, 10, 25 years) for the year and per season, month or sector (docs/methods.md 3, 10).

    \b
    Examples:
      wxops extremes field
      wxops extremes field --by season --format json
      wxops extremes field --method gev --by season
      wxops extremes field --method weibull3 --return-periods 1,10,100
      wxops extremes field --sectors 8
      wxops extremes field --populations storms.csv
      wxops extremes field --diagnostics
      wxops extremes field --variable wind_speed --return-periods 1,10,50

    The year is derived from its parts (F_year = prod F_season), so it is never
    below a season, month or sector. Warnings: record shorter than 20 years
    (RP-H103 8.3.4), a record maximum the fit makes improbable, the largest
    storms concentrated in a few months (a second population). JSON: an object
    with rows, warnings and (with --diagnostics) diagnostics.
    """
    from wxops.weather.extremes.analysis import check_n_boot, fit_extremes
    from wxops.weather.extremes.record import years_text
    from wxops.weather.extremes.result import MAIN_COLUMNS

    rps = _numbers(return_periods, "return period", "years")
    refuse_unused(
        {
            "seasons": None if by == "season" else "only applies with --by season",
            "all_columns": (
                "is for the table; JSON and CSV always have every column"
                if fmt != "table"
                else None
            ),
        }
    )
    if not 0 < ci < 1:
        raise InputError(f"--ci {ci} must be between 0 and 1")
    try:
        check_n_boot(n_boot)
    except InputError:
        raise InputError(f"--n-boot {n_boot} must be a whole number from 0 to 10000") from None
    df = _load(app, site, kind, dataset, start, end)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", WxopsWarning)
        res = fit_extremes(
            df,
            variable,
            by=by,
            seasons=list(seasons) or None,
            sectors=sectors,
            direction=direction,
            method=method,
            annual=annual,
            return_periods=rps,
            threshold_quantile=threshold_quantile,
            min_separation_h=separation_h,
            sea_state_h=sea_state_h,
            n_boot=n_boot,
            ci=ci,
            diagnostics=diagnostics,
            populations=populations,
        )
    texts = [str(w.message) for w in caught if issubclass(w.category, WxopsWarning)]
    for t in texts:
        click.echo(f"warning: {t}", err=True)
    table = res.table
    if fmt == "json":
        out = {"rows": table, "warnings": texts}
        if diagnostics:
            out["diagnostics"] = res.diagnostics
        emit(out, fmt)
        return
    units = df.attrs.get("units", {}).get(variable, "")
    years = years_text(res.record_years)
    if fmt == "table":
        if not all_columns:
            table = _drop_empty_note(table[[c for c in MAIN_COLUMNS[method] if c in table.columns]])
        if (
            units
        ):  # table headers carry the unit as a suffix, as elsewhere (JSON/CSV keys unchanged)
            table = table.rename(
                columns={
                    c: f"{c}_{units.replace(' ', '')}"
                    for c in (
                        "value",
                        "ci_low",
                        "ci_high",
                        "threshold",
                        "scale",
                        "p50",
                        "p99",
                        "max",
                    )
                    if c in table.columns
                }
            )
    how = res.table["method"].iloc[0]
    if method == "pot":
        if by == "all" and threshold_quantile is None:
            how += "; threshold: the 0.99 quantile of the values"
        elif threshold_quantile is not None:
            how += f"; threshold: the {threshold_quantile:g} quantile of each period's values"
        elif by != "all":
            how += (
                f"; threshold: the year's 0.99 quantile, for each {by} 1 - 0.01/(its share of "
                "the year): the same exceedance time per year"
            )
    emit(
        table,
        fmt,
        title=f"{site}: {variable} return values [{units}] from {years} of data, "
        f"{how}; {n_boot} resamples",
    )
    if diagnostics and fmt == "table":
        click.echo()
        emit(
            res.diagnostics,
            fmt,
            title="threshold diagnostics (whole record): mean residual "
            "life and GPD parameter stability",
        )
