"""Forecast commands: ``forecasts``, ``alpha`` (lookup, ``tables``, ``fit``), ``gonogo``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from wxops.activities.gonogo.analyses import GONOGO
from wxops.context import AppContext, pass_app
from wxops.options import param_options, spec_options, spec_params
from wxops.output import TABLE_SUFFIXES, emit, format_option, to_jsonable
from wxops.params import MAX_HOURS, OutputFile
from wxops.weather.analysis import Param, parse_numbers
from wxops.weather.choices import TRUTH_KINDS
from wxops.weather.errors import DataError

__all__ = ["COMMANDS", "EXIT_NO_GO", "iso_time"]

EXIT_NO_GO = 10


def iso_time(ctx: click.Context, param: click.Parameter, value: str | None) -> str | None:
    """Click callback: an ISO 8601 time (UTC unless an offset is given), checked before any work."""
    if value is None or value == "latest":
        return value
    import pandas as pd

    try:
        pd.Timestamp(value)
    except (ValueError, TypeError):
        raise click.BadParameter(
            f"{value!r} is not an ISO 8601 time (e.g. 2026-12-14T18:00Z)"
        ) from None
    return value


@click.command()
@click.argument("site")
@click.option("--dataset", default=None, help="Only this forecast dataset.")
@format_option
@pass_app
def forecasts(app: AppContext, site: str, dataset: str | None, fmt: str) -> None:
    """List a site's forecast issues with their horizon, step and ensemble members (1: deterministic).

    \b
    Example:
      wxops forecasts field --format json
    """
    df = app.store(read_only=True).forecast_issues(site, dataset=dataset)
    if df.empty:
        raise DataError(
            f"site {site!r} has no forecast issues (wxops ingest FILE --site {site} --kind forecast)"
        )
    emit(
        df[["dataset", "issued", "start", "end", "horizon_h", "step_h", "n_steps", "members"]], fmt
    )


def _t_pop(name: str, kind: Any, help: str, **kw: Any) -> Param:
    """``--t-pop`` of ``alpha`` (one T_POP) and ``alpha fit`` (its rows): T_POP [h]."""
    return Param(name, kind, help, lo=0, hi=MAX_HOURS, lo_open=True, unit="h", flag="--t-pop", **kw)


def _op_lim(name: str, kind: Any, help: str, **kw: Any) -> Param:
    """``--op-lim`` of ``alpha`` (one OP_LIM) and ``alpha fit`` (its columns): Hs [m], or a wind speed."""
    return Param(name, kind, help, lo=0, hi=1000, lo_open=True, flag="--op-lim", **kw)


@click.group(invoke_without_command=True)
@param_options(
    (
        _t_pop("t_pop_h", "float", "Planned operation period T_POP [h]."),
        _op_lim("op_lim", "float", "Operational limit OP_LIM (Hs [m] for wave tables)."),
        Param(
            "table",
            "text",
            "Shipped table (os-h101-4-1 .. 4-6) or a table file [default: os-h101-4-1].",
            metavar="NAME|FILE",
        ),
        Param(
            "column",
            "text",
            "Column of a named-column table (os-h101-4-6: lt_0.5_10yr, gt_0.5_10yr).",
        ),
        Param(
            "below_min",
            "float",
            "Alpha to use below the table's first OP_LIM column.",
            lo=0,
            hi=1,
            lo_open=True,
        ),
    )
)
@format_option
@click.pass_context
def alpha(
    ctx: click.Context,
    t_pop_h: float | None,
    op_lim: float | None,
    table: str | None,
    column: str | None,
    below_min: float | None,
    fmt: str,
) -> None:
    """Alpha factor and forecast limit OP_WF = alpha x OP_LIM (DNV-OS-H101 2011 Sec. 4 B700).

    \b
    Examples:
      wxops alpha --t-pop 24 --op-lim 2.5
      wxops alpha --t-pop 12 --op-lim 3.5 --table os-h101-4-2 --format json
      wxops alpha --t-pop 24 --op-lim 15 --table os-h101-4-6 --column gt_0.5_10yr
      wxops alpha tables
      wxops alpha fit field --forecast-dataset met --truth-dataset buoy --out site_alpha.csv
    """
    if ctx.invoked_subcommand is not None:
        return
    if t_pop_h is None or (op_lim is None):
        raise click.UsageError("give --t-pop and --op-lim (or a subcommand: tables, fit)")
    from wxops.weather.alpha import alpha_lookup

    emit(alpha_lookup(t_pop_h, op_lim, table=table, column=column, below_min=below_min), fmt)


@alpha.command("tables")
@format_option
def alpha_tables(fmt: str) -> None:
    """List the shipped alpha tables with their source and confidence.

    \b
    Example:
      wxops alpha tables
    """
    from wxops.weather.alpha import shipped_tables

    emit(shipped_tables(), fmt)


@alpha.command("fit")
@click.argument("site")
@param_options(
    (
        Param("forecast_dataset", "text", "Forecast dataset name [default: every forecast]."),
        Param("truth_dataset", "text", "Measured/hindcast dataset to pair with.", required=True),
        Param(
            "truth_kind",
            "choice",
            "Kind of the truth dataset (when the name is ambiguous).",
            choices=TRUTH_KINDS,
        ),
        Param(
            "min_count",
            "int",
            "Pairs needed per band x lead group.",
            default=30,
            lo=1,
            hi=1_000_000,
            show_default=True,
        ),
        _t_pop(
            "t_pops",
            "floats",
            "T_POP rows [h], comma-separated (each uses the statistics at lead time T_POP).",
            default=(12, 24, 36, 48, 72),
            show_default=True,
        ),
        _op_lim(
            "op_lims",
            "floats",
            "OP_LIM Hs columns [m], comma-separated (each uses its 1 m observed-Hs band).",
            default=(1, 2, 4, 6),
            show_default=True,
        ),
        Param(
            "tolerance_min",
            "float",
            "Pair each forecast with the nearest observation within this many minutes "
            "(0 = same time).",
            default=0.0,
            lo=0,
            hi=1440,
            unit="min",
            show_default=True,
        ),
    )
)
@click.option(
    "--out",
    "out",
    type=OutputFile([".csv"]),
    default=None,
    help="Write the derived table as a user alpha table (CSV) usable with --table.",
)
@click.option(
    "--stats", "show_stats", is_flag=True, help="Print the error statistics instead of the table."
)
@format_option
@pass_app
def alpha_fit(
    app: AppContext,
    site: str,
    forecast_dataset: str | None,
    truth_dataset: str,
    truth_kind: str | None,
    min_count: int,
    t_pops: str,
    op_lims: str,
    tolerance_min: float,
    out: Path | None,
    show_stats: bool,
    fmt: str,
) -> None:
    """Site-specific alpha from archived forecasts paired with measured/hindcast Hs (ALPHA.md method).

    Prints the derived table beside OS-H101 Table 4-1.

    \b
    Example:
      wxops alpha fit field --forecast-dataset met --truth-dataset nora10 --out field_alpha.csv
      wxops alpha --t-pop 12 --op-lim 2 --table field_alpha.csv
    """
    import numpy as np
    import pandas as pd

    from wxops.weather.alpha import load_alpha_table
    from wxops.weather.alpha_fit import fit_site_alpha

    # the texts their FloatList types checked (items and bounds), as numbers
    rows_h = tuple(parse_numbers(t_pops, name="--t-pop"))
    cols_m = tuple(parse_numbers(op_lims, name="--op-lim"))
    store = app.store(read_only=True)
    archive = store.forecast_archive(site, variables=["hs"], dataset=forecast_dataset)
    if archive.empty:
        raise DataError(
            f"site {site!r} has no archived forecasts"
            + (f" in dataset {forecast_dataset!r}" if forecast_dataset else "")
        )
    truth = store.series(
        site,
        ["hs"],
        archive["time"].min(),
        archive["time"].max(),
        kind=truth_kind,
        dataset=truth_dataset,
        regular=False,
    )
    fit = fit_site_alpha(
        archive,
        truth,
        t_pop_h=rows_h,
        op_lim_m=cols_m,
        min_count=min_count,
        tolerance_min=tolerance_min,
        name=f"{site}-site-alpha",
        meta={
            "source": f"wxops alpha fit: site {site}, forecasts "
            f"{forecast_dataset or 'all'} vs {truth_dataset}"
        },
    )
    if out is not None:
        if np.isnan(fit.table.values).any():
            raise DataError(
                f"not enough pairs (< {min_count}) for some cells of the table; "
                "lower --min-count or archive more forecasts before writing it"
            )
        out.write_text(fit.table.to_csv(), encoding="utf-8")
        click.echo(f"wrote {out}", err=True)
    if show_stats:
        emit(fit.stats, fmt)
        return
    std = load_alpha_table().to_frame()
    site_t = fit.table.to_frame()
    rows = []
    for t_pop in site_t.index:
        row = {"t_pop_h": t_pop}
        for c in site_t.columns:
            row[f"{c} m site"] = site_t.loc[t_pop, c]
            row[f"{c} m 4-1"] = (
                std.loc[t_pop, c] if t_pop in std.index and c in std.columns else None
            )
            # the standard's value by its own lookup rule when T_POP/OP_LIM are not tabulated there
            if row[f"{c} m 4-1"] is None and t_pop <= std.index.max() and float(c) >= 1:
                row[f"{c} m 4-1"] = load_alpha_table().alpha(t_pop, float(c))
        rows.append(row)
    emit(pd.DataFrame(rows), fmt)


@click.command()
@click.argument("site")
@click.argument("operation", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@spec_options(GONOGO)
@click.option("--exit-code", is_flag=True, help=f"Exit 0 for GO, {EXIT_NO_GO} for NO-GO.")
@click.option(
    "--candidates",
    "candidates_csv",
    type=OutputFile(TABLE_SUFFIXES),
    default=None,
    help="Write every candidate start (alpha_go, p_exceed, ensemble_go, go) to this CSV or "
    "Parquet file.",
)
@format_option
@pass_app
def gonogo(
    app: AppContext,
    site: str,
    operation: Path,
    exit_code: bool,
    candidates_csv: Path | None,
    fmt: str,
    **values: Any,
) -> None:
    """GO / NO-GO for an operation on a forecast: every forecast value in [start, start + T_R] below OP_WF.

    Also gives the reason, the earliest GO start within the forecast and the GO windows. On an
    ensemble, p_exceed (share of members reaching OP_LIM in the window) against the file's
    p_accept, with the alpha rule on the ensemble mean beside it (rule = ensemble|alpha|both).
    The decision names the forecast dataset and issue it used; a site with several forecast
    datasets that could serve needs --dataset (or forecast_dataset in the operation file), and
    a rule that needs members on a deterministic forecast is an error (docs/methods.md 11).

    \b
    Examples:
      wxops gonogo field data/examples/operation_spool_lift.toml
      wxops gonogo field lift.toml --start 2026-12-15T06:00Z --now 2026-12-14T18:00Z --format json
      wxops gonogo field lift.toml --exit-code || echo "no go"
      wxops gonogo field data/examples/operation_ensemble_lift.toml --candidates starts.csv
    """
    import pandas as pd

    from wxops.activities.gonogo.operation import load_operation

    _params, kernel = spec_params(GONOGO, values)
    res = GONOGO.run(app.store(read_only=True), site, load_operation(operation), **kernel)
    d = to_jsonable(res.to_dict())
    if candidates_csv is not None and res.candidates is not None:
        from wxops.output import write_table

        write_table(res.candidates, candidates_csv, time_cols=["start"])
        click.echo(f"wrote {candidates_csv} ({len(res.candidates)} candidate starts)", err=True)
    if fmt == "json":
        emit(d, fmt)
    else:
        keys = (
            "operation",
            "decision",
            "planned_start",
            "start_rule",
            "reason",
            "earliest_go",
            "forecast_dataset",
            "issued",
            "now",
            "t_pop_h",
            "t_r_h",
            "standard",
            "forecast_end",
            "forecast_age_h",
            "rule",
            "members",
            "p_exceed",
            "p_accept",
            "alpha_decision",
            "ensemble_decision",
        )
        rows = [{"field": k, "value": d[k]} for k in keys]
        g = lambda x: "?" if x is None else f"{x:.4g}" if isinstance(x, float) else str(x)
        rows += [
            {
                "field": f"limit {p}",
                "value": f"OP_LIM {g(v.get('op_lim'))} x alpha {g(v.get('alpha'))} "
                f"= OP_WF {g(v.get('op_wf'))}",
            }
            for p, v in d["limits"].items()
        ]
        rows += [
            {
                "field": "GO window",
                "value": f"start {w['start']} .. {w['latest_start']}, clear until "
                f"{w['end']} ({w['length_h']:g} h)",
            }
            for w in d["go_windows"]
        ]
        rows += [{"field": "flag", "value": f} for f in d["flags"]]
        emit(pd.DataFrame(rows) if fmt == "csv" else rows, fmt)
    if exit_code and d["decision"] != "GO":
        raise SystemExit(EXIT_NO_GO)


COMMANDS: list[click.Command] = [forecasts, alpha, gonogo]
