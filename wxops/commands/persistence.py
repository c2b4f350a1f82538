"""Persistence, weather-window and extreme-value commands.

``persistence``, ``windows`` and ``extremes`` (RP-H103 8.5, docs/methods.md 1-3).

Each command reads the site's series from the store, calls one library
function of :mod:`weather` and prints the result with :func:`wxops.output.emit`.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import click

from wxops.context import AliasOption, AppContext, pass_app
from wxops.options import refuse_unused
from wxops.output import emit, format_option
from wxops.params import HS_MAX_M, MAX_BOOT, MAX_HOURS, MAX_SECTORS, Float, FloatList, Int, Time
from wxops.weather.choices import BY_CHOICES, EXTREMES_METHODS, MODES, WEIBULL_METHODS
from wxops.weather.errors import InputError, WxopsWarning

if TYPE_CHECKING:  # pandas, numpy and scipy load inside the commands (`wxops --help` stays fast)
    import pandas as pd

__all__ = ["COMMANDS", "persistence", "windows", "extremes"]

# column sets of `persistence --view` (table and CSV; JSON always has every key)
_VIEWS = {
    "main": [
        "criterion",
        "period",
        "Ttot_h",
        "Nc",
        "Ns",
        "tau_c_h",
        "tau_s_h",
        "Tc_h",
        "Ts_h",
        "censored_calm",
        "censored_storm",
        "wc_scale_h",
        "wc_shape",
        "wc_ks",
        "wc_supported",
        "note",
    ],
    "fits": [
        "criterion",
        "period",
        "Nc",
        "censored_calm",
        "wc_method",
        "wc_scale_h",
        "wc_shape",
        "wc_ks",
        "wc_ks_critical",
        "wc_supported",
        "tau_c_h",
        "tau_c_weibull_h",
        "Ns",
        "censored_storm",
        "ws_scale_h",
        "ws_shape",
        "ws_ks",
        "tau_s_h",
        "tau_s_weibull_h",
    ],
    "approx": [
        "criterion",
        "period",
        "p_calm",
        "Nc",
        "tau_c_h",
        "tau_c_weibull_h",
        "tau_c_fhs_h",
        "tau_c_graham_ns_h",
        "graham_A_h",
        "graham_beta",
        "tau_c_graham_h",
    ],
    "spread": [
        "criterion",
        "period",
        "n_years",
        "tau_c_h",
        "tau_c_h_p10",
        "tau_c_h_p50",
        "tau_c_h_p90",
        "Nc",
        "Nc_p10",
        "Nc_p50",
        "Nc_p90",
        "p_calm",
        "p_calm_p10",
        "p_calm_p50",
        "p_calm_p90",
    ],
    "functions": [],  # a table of its own: wxops.weather.persistence.tidy_functions
}
_VIEW_HELP = {
    "main": "the statistics of RP-H103 8.5.2",
    "fits": "calm and storm Weibull fits",
    "approx": "the 8.5.2.4 approximations (Graham's site A, beta over an --hs sweep)",
    "spread": "P10/P50/P90 across years",
    "functions": "8.5.2.5-6 at --t-prime",
}
# table headers: p10/p50/p90 before the unit suffix, as wait_p50_h (JSON/CSV keys unchanged)
_SPREAD_TABLE_NAMES = {f"tau_c_h_p{q}": f"tau_c_p{q}_h" for q in (10, 50, 90)}


def _series_options(f):
    for opt in reversed(
        [
            click.option(
                "--kind",
                default=None,
                help="Dataset kind (hindcast, measured, nrt) [default: the site's one "
                "hindcast or measured dataset].",
            ),
            click.option("--dataset", default=None, help="Dataset name within the site."),
            click.option(
                "--start",
                type=Time(),
                default=None,
                help="First time to use (UTC, e.g. 1990-01-01).",
            ),
            click.option("--end", type=Time(), default=None, help="Last time to use (UTC)."),
        ]
    ):
        f = opt(f)
    return f


def _period_options(f):
    for opt in reversed(
        [
            click.option(
                "--by",
                type=click.Choice(BY_CHOICES),
                default="all",
                show_default=True,
                help="Periods: the whole record, calendar months, seasons or years.",
            ),
            click.option(
                "--season",
                "seasons",
                multiple=True,
                metavar="NAME=Mon-Mon",
                help="A season for --by season, e.g. --season summer=Apr-Sep "
                "(repeatable; default DJF, MAM, JJA, SON).",
            ),
        ]
    ):
        f = opt(f)
    return f


def _load(app: AppContext, site: str, kind, dataset, start, end) -> pd.DataFrame:
    df = app.store(read_only=True).series(site, kind=kind, dataset=dataset, start=start, end=end)
    if len(df) < 2:
        span = f" between {start or 'the start'} and {end or 'the end'}" if (start or end) else ""
        raise InputError(f"site {site!r} has no data{span} (empty period)")
    return df


def _criteria(hs: str | None, criterion: tuple[str, ...]):
    if hs is not None and criterion:
        raise click.UsageError("give either --hs or --criterion, not both")
    if hs is None and not criterion:
        raise click.UsageError("give --hs 1,1.5,2 or --criterion 'hs < 2 and wind_speed < 15'")
    from wxops.weather.criteria import hs_criteria

    return hs_criteria(hs) if hs is not None else list(criterion)


def _title(
    site: str, df: pd.DataFrame, row: pd.Series, extra: str, max_gap_h: float | None = None
) -> str:
    return (
        f"{site} ({df.attrs.get('kind', '?')} '{df.attrs.get('dataset', '?')}'): "
        f"{row['start']:%Y-%m-%d %H:%M} to {row['end']:%Y-%m-%d %H:%M} UTC, "
        f"step {_step(float(row['step_h']))}, {int(row['n_samples'])} samples, "
        f"{_coverage(row, max_gap_h)}, {int(row['n_segments'])} segment(s); {extra}"
    )


def _coverage(row: pd.Series, max_gap_h: float | None = None) -> str:
    """'10.4 % missing; 1.1 % filled (gaps <= 6 h), so 90.7 % usable': the parts add up."""
    missing, usable = float(row["missing_pct"]), _usable(row)
    filled = max(0.0, usable - (100.0 - missing))  # usable = present + filled
    within = f" (gaps <= {max_gap_h:g} h)" if max_gap_h is not None else ""
    return (
        f"{missing:.1f} % missing, {filled:.1f} % filled{within}: {usable:.1f} % usable "
        f"= {100.0 - missing:.1f} % present + {filled:.1f} % filled"
    )


def _step(step_h: float) -> str:
    return f"{step_h * 60:.4g} min" if step_h < 1 else f"{step_h:g} h"


def _usable(row: pd.Series) -> float:
    """Percent of the steps the statistics use (known after filling short gaps)."""
    return 100.0 * float(row["data_years"]) / float(row["record_years"])


def _length_note(years: float) -> None:
    """Years of usable data (after gap filling) against RP-H103 8.3.4 / docs/methods.md 3."""
    from wxops.weather.extremes import years_text

    if years < 5:
        click.echo(
            f"warning: THE RECORD HOLDS ONLY {years_text(years).upper()} OF DATA (< 5): "
            "too short for planning statistics; RP-H103 8.3.4 asks for 5-10 years for "
            "planning, 20+ for climatic variability (docs/methods.md 3)",
            err=True,
        )
    elif years < 20:
        click.echo(
            f"warning: the record holds {years_text(years)} of data (< 20): RP-H103 "
            "8.3.4 asks for 20+ years to cover climatic variability",
            err=True,
        )


def _flat(table: pd.DataFrame) -> pd.DataFrame:
    """The library's tidy form (:func:`wxops.weather.persistence.tidy`); kept for importers."""
    from wxops.weather.persistence import tidy

    return tidy(table)


def _functions_long(table: pd.DataFrame) -> pd.DataFrame:
    """One row per criterion x period x t' (:func:`wxops.weather.persistence.tidy_functions`)."""
    from wxops.weather.persistence import tidy_functions

    return tidy_functions(table)


def _drop_empty_note(df: pd.DataFrame) -> pd.DataFrame:
    if "note" in df.columns and not df["note"].astype(str).str.len().any():
        return df.drop(columns=["note"])
    return df


@click.command()
@click.argument("site")
@click.option(
    "--hs",
    type=FloatList(Float(0, HS_MAX_M, lo_open=True, unit="m")),
    default=None,
    metavar="H1,H2,...",
    help="Hs thresholds [m]: calm is hs < H (RP-H103 8.2.2), e.g. --hs 1,1.5,2.",
)
@click.option(
    "--criterion",
    multiple=True,
    metavar="EXPR",
    help="A criterion, e.g. 'hs < 2.5 and wind_speed < 15 and 6 <= tp <= 12' (repeatable).",
)
@_period_options
@click.option(
    "--mode",
    type=click.Choice(MODES),
    default="samples",
    show_default=True,
    help="Durations as n samples x dt, or between interpolated crossing times.",
)
@click.option(
    "--max-gap-h",
    "--max-gap",
    "max_gap_h",
    cls=AliasOption,
    type=Float(0, MAX_HOURS, unit="h"),
    default=6.0,
    show_default=True,
    help="Fill gaps up to this many hours by linear interpolation [h].",
)
@click.option(
    "--weibull",
    type=click.Choice(WEIBULL_METHODS),
    default="mle",
    show_default=True,
    help="Weibull fit of durations: MLE (loc 0), least squares on "
    "the Weibull plot, or right-censored MLE.",
)
@click.option(
    "--t-prime",
    "t_prime",
    type=FloatList(Float(0, MAX_HOURS, lo_open=True, unit="h")),
    default=None,
    metavar="T1,T2,...",
    help="Also give the RP-H103 8.5.2.5-6 functions at t' [h], fitted and empirical "
    "side by side (a second table; --view functions for CSV).",
)
@click.option(
    "--view",
    type=click.Choice(list(_VIEWS)),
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
    app: AppContext,
    site: str,
    hs,
    criterion,
    by,
    seasons,
    mode,
    max_gap_h,
    weibull,
    t_prime,
    view,
    all_columns,
    kind,
    dataset,
    start,
    end,
    fmt,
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
            "seasons": None if by == "season" else "only applies with --by season",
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
    crits = _criteria(hs, criterion)
    t_primes = None if t_prime is None else _numbers(t_prime, "t'")
    if view == "functions" and not t_primes:
        raise click.UsageError("--view functions needs --t-prime, e.g. --t-prime 12,24,48")
    df = _load(app, site, kind, dataset, start, end)
    # a table of years also gets their spread (the "all" rows' P10/P50/P90), events found once
    with_spread = by == "year" and fmt == "table" and view is None and not all_columns
    table = persistence_table(
        df,
        crits,
        by=("year", "all") if with_spread else by,
        seasons=list(seasons) or None,
        mode=mode,
        max_gap_h=max_gap_h,
        weibull=weibull,
        t_prime_h=t_primes,
    )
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
        out = flat[[c for c in _VIEWS[view or "main"] if c in flat.columns]]
    if fmt == "csv":
        emit(out, fmt)
        return
    more = ", ".join(k for k in _VIEWS if k != (view or "main"))
    title = _title(site, df, first, f"{mode} mode, Weibull {weibull} (wc_*: calm)", max_gap_h)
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
            spread_rows[_VIEWS["spread"]].rename(columns=_SPREAD_TABLE_NAMES),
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


def _numbers(spec: str | list[float], what: str, unit: str = "hours") -> list[float]:
    """``"1,2,3"`` -> floats; InputError naming the item (``is not a number of <unit>``).

    A list (an option already parsed and bounded by :class:`wxops.params.FloatList`) passes as is.
    """
    if isinstance(spec, list | tuple):
        return [float(x) for x in spec]
    out = []
    for s in spec.split(","):
        try:
            out.append(float(s))
        except ValueError:
            of = f" of {unit}" if unit else ""
            raise InputError(f"{what} {s.strip()!r} is not a number{of}") from None
    return out


@click.command()
@click.argument("site")
@click.option(
    "--hs",
    type=FloatList(Float(0, HS_MAX_M, lo_open=True, unit="m")),
    default=None,
    metavar="H1,H2,...",
    help="Hs limits [m]: the criteria hs < H, e.g. --hs 1,1.5,2,2.5.",
)
@click.option(
    "--criterion",
    multiple=True,
    metavar="EXPR",
    help="A criterion, e.g. 'hs < 2 and wind_speed < 12' (repeatable).",
)
@click.option(
    "--durations",
    type=FloatList(Float(0, MAX_HOURS, lo_open=True, unit="h")),
    required=True,
    metavar="D1,D2,...",
    help="Window lengths [h], e.g. --durations 6,12,24,48.",
)
@_period_options
@click.option(
    "--max-gap-h",
    "--max-gap",
    "max_gap_h",
    cls=AliasOption,
    type=Float(0, MAX_HOURS, unit="h"),
    default=6.0,
    show_default=True,
    help="Fill gaps up to this many hours by linear interpolation [h].",
)
@click.option(
    "--all-columns", is_flag=True, help="Table: every column (CSV and JSON always have all)."
)
@_series_options
@format_option
@pass_app
def windows(
    app: AppContext,
    site: str,
    hs,
    criterion,
    durations,
    by,
    seasons,
    max_gap_h,
    all_columns,
    kind,
    dataset,
    start,
    end,
    fmt,
) -> None:
    """Weather windows: probability, waiting time and count per period (docs/methods.md 2.5).

    \b
    Examples:
      wxops windows field --hs 2 --durations 12,24,48
      wxops windows field --hs 1.5 --durations 24 --by month --format json
      wxops windows field --hs 1,1.5,2,2.5 --durations 12,24
      wxops windows field --criterion 'hs < 2 and wind_speed < 12' --durations 6,12 --by season

    p_window: fraction of steps where a window of the duration begins; waits:
    from each step to the next window start (censored when the data end first);
    p_year_with_window: fraction of years with at least one window in the period.
    """
    from wxops.weather.windows import HEADERS, MAIN_COLUMNS, window_table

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
    crits = _criteria(hs, criterion)
    df = _load(app, site, kind, dataset, start, end)
    table = window_table(
        df, crits, durations, by=by, seasons=list(seasons) or None, max_gap_h=max_gap_h
    )
    first = table.iloc[0]
    _length_note(float(first["data_years"]))
    if fmt == "table":
        if not all_columns:
            table = _drop_empty_note(table[[c for c in MAIN_COLUMNS if c in table.columns]])
        # the count is of waits that run past the data (JSON/CSV keep the key `censored`)
        table = table.rename(columns=HEADERS)
    emit(
        table,
        fmt,
        title=_title(
            site,
            df,
            first,
            "waits [h]; censored_waits: waits running past the end of the data or an unfilled gap",
            max_gap_h,
        ),
    )


@click.command()
@click.argument("site")
@click.option("--variable", default="hs", show_default=True, help="Canonical variable.")
@click.option(
    "--by",
    type=click.Choice(["all", "month", "season"]),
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
    type=click.Choice(["derived", "fit"]),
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
      wxops extremes field --diagnostics
      wxops extremes field --variable wind_speed --return-periods 1,10,50

    The year is derived from its parts (F_year = prod F_season), so it is never
    below a season, month or sector. Warnings: record shorter than 20 years
    (RP-H103 8.3.4), a record maximum the fit makes improbable, the largest
    storms concentrated in a few months (a second population). JSON: an object
    with rows, warnings and (with --diagnostics) diagnostics.
    """
    from wxops.weather.extremes import MAIN_COLUMNS, check_n_boot, fit_extremes, years_text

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


COMMANDS = [persistence, windows, extremes]
