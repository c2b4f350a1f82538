"""The ``extremes`` command: return-period values per period or sector (docs/methods.md 3, 10)."""

from __future__ import annotations

import warnings

import click

from wxops.commands.series import _drop_empty_note, _load, _refuse_all_columns, _site_table_options
from wxops.context import AppContext, pass_app
from wxops.options import spec_params
from wxops.output import emit
from wxops.weather.analyses import EXTREMES
from wxops.weather.errors import WxopsWarning

__all__ = ["extremes"]


@click.command()
@_site_table_options(EXTREMES)
@pass_app
def extremes(
    app: AppContext, site: str, all_columns, kind, dataset, start, end, fmt, **values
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
    from wxops.weather.extremes.record import years_text
    from wxops.weather.extremes.result import MAIN_COLUMNS

    _refuse_all_columns(fmt)
    params, kernel = spec_params(EXTREMES, values)
    variable, by, method = params["variable"], params["by"], params["method"]
    threshold_quantile, diagnostics = params["threshold_quantile"], params["diagnostics"]
    df = _load(app, site, kind, dataset, start, end)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", WxopsWarning)
        res = EXTREMES.run(df, **kernel)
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
        f"{how}; {params['n_boot']} resamples",
    )
    if diagnostics and fmt == "table":
        click.echo()
        emit(
            res.diagnostics,
            fmt,
            title="threshold diagnostics (whole record): mean residual "
            "life and GPD parameter stability",
        )
