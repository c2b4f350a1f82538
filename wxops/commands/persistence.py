"""Persistence, weather-window and extreme-value commands.

``persistence`` here, ``windows`` (:mod:`wxops.commands.windows`) and ``extremes``
(:mod:`wxops.commands.extremes`) (RP-H103 8.5, docs/methods.md 1-3): :data:`COMMANDS` lists
the three. Their parameters are declared once (:mod:`wxops.weather.analyses`); the series
options and helpers they share live in :mod:`wxops.commands.series`.

Each command reads the site's series from the store, calls one library
function of :mod:`weather` and prints the result with :func:`wxops.output.emit`.
"""

from __future__ import annotations

import click

from wxops.commands.extremes import extremes
from wxops.commands.series import _drop_empty_note, _length_note, _load, _series_options, _title
from wxops.commands.windows import windows
from wxops.context import AppContext, pass_app
from wxops.options import refuse_unused, spec_options, spec_params
from wxops.output import emit, format_option
from wxops.weather.analyses import PERSISTENCE
from wxops.weather.persistence_columns import VIEWS

__all__ = ["COMMANDS", "persistence", "windows", "extremes"]

_VIEW_HELP = {
    "main": "the statistics of RP-H103 8.5.2",
    "fits": "calm and storm Weibull fits",
    "approx": "the 8.5.2.4 approximations (Graham's site A, beta over an --hs sweep)",
    "spread": "P10/P50/P90 across years",
    "functions": "8.5.2.5-6 at --t-prime",
}
# table headers: p10/p50/p90 before the unit suffix, as wait_p50_h (JSON/CSV keys unchanged)
_SPREAD_TABLE_NAMES = {f"tau_c_h_p{q}": f"tau_c_p{q}_h" for q in (10, 50, 90)}


@click.command()
@click.argument("site")
@spec_options(PERSISTENCE)
@click.option(
    "--view",
    type=click.Choice(list(VIEWS)),
    default=None,
    help="Columns of the table/CSV: "
    + "; ".join(f"{k}: {v}" for k, v in _VIEW_HELP.items())
    + " [default: main for tables, every column for CSV].",
)
@click.option(
    "--all-columns",
    is_flag=True,
    help="Table: every column (CSV has all unless --view; JSON always has all).",
)
@_series_options
@format_option
@pass_app
def persistence(
    app: AppContext, site: str, view, all_columns, kind, dataset, start, end, fmt, **values
) -> None:
    """Persistence statistics of calm and storm periods (RP-H103 8.5.2, docs/methods.md 1-3).

    \b
    Examples:
      wxops persistence field --hs 1,1.5,2
      wxops persistence field --hs 2 --by month --format json
      wxops persistence field --criterion 'hs < 2.5 and wind_speed < 15' --by season
      wxops persistence field --hs 2 --by season --season summer=Apr-Sep --season winter=Oct-Mar
      wxops persistence field --hs 1,1.5,2,2.5,3 --view approx
      wxops persistence field --hs 2 --t-prime 12,24,48
      wxops persistence field --hs 2 --by year          (per-year values, then P10/P50/P90)

    Events are followed to the next crossing; events touching the record's ends
    or an unfilled gap are censored (counted apart, used by --weibull censored).
    """
    from wxops.weather.persistence import persistence_table, tidy, tidy_functions

    refuse_unused(
        {
            "view": "chooses table/CSV columns; JSON always has every key"
            if fmt == "json"
            else None,
            "all_columns": (
                "is for the table; JSON always has every key, CSV every column"
                if fmt != "table"
                else None
            ),
        }
    )
    params, kernel = spec_params(PERSISTENCE, values)
    t_primes, by, mode, weibull = (kernel[k] for k in ("t_prime_h", "by", "mode", "weibull"))
    if view == "functions" and not t_primes:
        raise click.UsageError("--view functions needs --t-prime, e.g. --t-prime 12,24,48")
    df = _load(app, site, kind, dataset, start, end)
    # a table of years also gets their spread (the "all" rows' P10/P50/P90), events found once
    with_spread = by == "year" and fmt == "table" and view is None and not all_columns
    table = persistence_table(df, **(kernel | {"by": ("year", "all") if with_spread else by}))
    spread_rows = None
    if with_spread:
        spread_rows = table[table["period"] == "all"]
        table = table[table["period"] != "all"].reset_index(drop=True)
    first = table.iloc[0]
    _length_note(float(first["data_years"]))
    if fmt == "json":
        emit(table, fmt)
        return
    flat = tidy(table)
    if view == "functions":
        out = tidy_functions(table)
    elif all_columns or (fmt == "csv" and view is None):
        out = flat
    else:
        out = flat[[c for c in VIEWS[view or "main"] if c in flat.columns]]
    if fmt == "csv":
        emit(out, fmt)
        return
    more = ", ".join(k for k in VIEWS if k != (view or "main"))
    title = _title(
        site, df, first, f"{mode} mode, Weibull {weibull} (wc_*: calm)", params["max_gap_h"]
    )
    emit(
        _drop_empty_note(out),
        fmt,
        title=f"{title}\n(other columns: --view {more}; --all-columns; --format json)",
    )
    poor = flat[flat["wc_supported"].eq(False)]  # None = no fit
    if len(poor):
        click.echo(
            f"note: {len(poor)} calm-duration Weibull fit(s) with KS above the 5 % "
            "critical value 1.36/sqrt(n) (wc_supported False): the data indicate another "
            "distribution (RP-H103 8.5.2.3); see the Weibull plot in the report"
        )
    if spread_rows is not None:
        click.echo()
        emit(
            spread_rows[list(VIEWS["spread"])].rename(columns=_SPREAD_TABLE_NAMES),
            fmt,
            title="across the years (those with data for at least half the year): P10/P50/P90",
        )
    if t_primes and view != "functions":
        click.echo()
        emit(
            tidy_functions(table),
            fmt,
            title="RP-H103 8.5.2.5-6 at t' [h]: *_fit from the "
            "Weibull, *_emp from the calm events (t < t')",
        )


COMMANDS = [persistence, windows, extremes]
