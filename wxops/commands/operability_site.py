"""``wxops scatter SITE`` and ``wxops operability SITE``: a site's series against limits (RP-H103 8.3)."""

from __future__ import annotations

from pathlib import Path

import click

from wxops.commands.operability_options import (
    _series,
    bin_options,
    gamma_option,
    parse_gamma,
    site_options,
)
from wxops.context import pass_app
from wxops.options import given, refuse_unused
from wxops.output import apply_options, emit, format_option
from wxops.params import MAX_SECTORS, Float, Int
from wxops.weather.choices import (
    BY_CHOICES,
    OPERABILITY_FORMS,
    OPERABILITY_METHODS,
    PERIOD_VARIABLES,
    SCATTER_CELLS,
    SCATTER_VALUES,
)

__all__ = ["scatter", "operability_cmd", "operability_criteria"]


def _load_limits(files: tuple[Path, ...]):
    from wxops.operability.limits import load_limit_table

    return [load_limit_table(f) for f in files]


def _load_criteria(items: tuple[str, ...]):
    """Each ``--limit``: a limiting-Hs table file, or ``<variable>_max=V`` / ``_min=V`` (e.g. wind)."""
    from wxops.operability.limits import load_limit_table
    from wxops.operability.operability import parse_limit

    out = []
    for text in items:
        if "=" in text and not Path(text).exists():
            out.append(parse_limit(text))
        else:
            out.append(load_limit_table(text))
    return out


def operability_criteria(limit_files: tuple[str, ...], combine: bool, method: str) -> list:
    """The criteria of ``--limit``/``--combine`` after the option rules (site and grid alike).

    Options with no effect in the chosen method are refused (exit 2), never ignored.
    """
    scatter_only = "only applies to the scatter method (--method scatter or both)"
    refuse_unused(
        {
            "cell": scatter_only if method == "series" else None,
            "hs_step": scatter_only if method == "series" else None,
            "t_step": scatter_only if method == "series" else None,
            "combine": "needs two or more --limit" if len(limit_files) < 2 else None,
        }
    )
    tables = _load_criteria(limit_files)
    return list(tables) + ([tables] if combine and len(tables) > 1 else [])


@click.command()
@click.argument("site")
@click.option(
    "--period",
    type=click.Choice(PERIOD_VARIABLES),
    default=None,
    help="Period axis [default: tz if the series has it, else tp].",
)
@click.option(
    "--by",
    type=click.Choice(BY_CHOICES),
    default="all",
    show_default=True,
    help="One diagram for the record, per calendar month, season or year.",
)
@apply_options(bin_options)
@click.option(
    "--sectors",
    type=Int(1, MAX_SECTORS),
    default=None,
    help=f"Split by N (1 .. {MAX_SECTORS}) wave-direction sectors (sector 0 centred on N; a sector_deg column, "
    "probabilities joint over the sectors).",
)
@click.option(
    "--heading",
    "heading_deg",
    type=Float(-360, 360, unit="deg"),
    default=None,
    help="With --sectors: directions relative to this vessel heading [deg from N] (0 = head seas).",
)
@click.option(
    "--values",
    type=click.Choice(SCATTER_VALUES),
    default="counts",
    show_default=True,
    help="Table cells: counts, probabilities or parts per thousand.",
)
@click.option(
    "--limit",
    "limit_files",
    multiple=True,
    type=click.Path(path_type=Path),
    help="Limiting-Hs table to draw as a curve (repeatable).",
)
@apply_options(site_options)
@gamma_option
@format_option
@pass_app
def scatter(
    app,
    site,
    period,
    by,
    hs_step,
    t_step,
    sectors,
    heading_deg,
    values,
    limit_files,
    kind,
    dataset,
    gamma,
    fmt,
):
    """Scatter diagram of Hs against Tz or Tp (cells [lo, hi), 0.5 m x 1 s by default), with limit curves.

    \b
    Examples:
      wxops scatter ndbc44007 --values ppt --limit data/examples/limit_crane_tip.csv
      wxops scatter nora10 --period tp --by month --format json
      wxops scatter nora10 --sectors 8 --values ppt --format csv
    """
    from wxops.operability.scatter_summary import scatter_report

    refuse_unused({"heading_deg": None if sectors else "only applies with --sectors"})
    frame = _series(app, site, kind, dataset)
    data, table_rows = scatter_report(
        frame,
        site=site,
        period=period,
        by=by,
        hs_step=hs_step,
        t_step=t_step,
        sectors=sectors,
        heading_deg=heading_deg,
        values=values,
        limits=_load_limits(limit_files),
        gamma=parse_gamma(gamma),
    )
    if fmt == "json":
        emit(data, fmt)
        return
    for note in [data.get("note")] + [c.get("note") for c in data["limits"]]:
        if note:  # the period conversions used (RP-H103 2.2.6.8), stated with the table
            click.echo(f"note: {note}", err=True)
    emit(
        table_rows, fmt, title=f"{site}: Hs x {data['period']} ({values}, {data['n_steps']} steps)"
    )


@click.command("operability")
@click.argument("site")
@click.option(
    "--limit",
    "limit_files",
    multiple=True,
    required=True,
    metavar="FILE|VAR_max=V",
    help="Limiting-Hs table (CSV/TOML), or a limit on one variable such as "
    "wind_speed_max=15 (x < 15) or tp_min=5 (x >= 5); repeatable, each is one criterion.",
)
@click.option("--combine", is_flag=True, help="Also report all limits together (most restrictive).")
@click.option(
    "--by",
    type=click.Choice(BY_CHOICES),
    default="month",
    show_default=True,
    help="Per calendar month, season or year (plus 'all'), or the record only.",
)
@click.option(
    "--method",
    type=click.Choice(OPERABILITY_METHODS),
    default="both",
    show_default=True,
    help="From the time series, from the scatter diagram, or both side by side.",
)
@click.option(
    "--cell",
    type=click.Choice(SCATTER_CELLS),
    default="centre",
    show_default=True,
    help="Scatter cell convention: centre below the curve, or whole cell below it.",
)
@apply_options(bin_options)
@click.option(
    "--heading",
    "heading_deg",
    type=Float(-360, 360, unit="deg"),
    default=None,
    help="Vessel heading [deg from N] for directional tables (relative = wave_dir - heading).",
)
@click.option(
    "--form",
    type=click.Choice(OPERABILITY_FORMS),
    default="long",
    show_default=True,
    help="Long table, or the RP-H103 Table 8-2 form (criterion, downtime %, operability %; "
    "from the series unless --method scatter): for the record, or one table per "
    "period when --by is given.",
)
@apply_options(site_options)
@gamma_option
@format_option
@pass_app
def operability_cmd(
    app,
    site,
    limit_files,
    combine,
    by,
    method,
    cell,
    hs_step,
    t_step,
    heading_deg,
    form,
    kind,
    dataset,
    gamma,
    fmt,
):
    """Operability and downtime (fractions 0-1) per month and for the record, for each limit table.

    A step is operable when hs < hs_max(period[, direction]); missing steps are left out.

    \b
    Examples:
      wxops operability ndbc44007 --limit data/examples/limit_crane_tip.csv --method both
      wxops operability nora10 --limit a.csv --limit b.csv --combine --form 8-2
      wxops operability nora10 --limit crane.csv --limit wind_speed_max=15 --combine --method series

    A limit on another variable (wind) has no curve in the Hs x period plane:
    its scatter rows are empty and say so; the series method handles it.
    """
    from wxops.operability.operability import operability, table_8_2

    refuse_unused(
        {
            "method": (
                "both: Table 8-2 is from one method; give --method series or --method scatter"
                if form == "8-2" and method == "both"
                else None
            ),
        }
    )
    crit = operability_criteria(limit_files, combine, method)
    frame = _series(app, site, kind, dataset)
    res = operability(
        frame,
        crit,
        by=by,
        method=method,
        hs_step=hs_step,
        t_step=t_step,
        cell=cell,
        heading_deg=heading_deg,
        gamma=parse_gamma(gamma),
    )
    notes = sorted({n for n in res["note"] if n})
    for n in notes:
        click.echo(f"note: {n}", err=True)
    if form == "8-2":
        src = "series" if method != "scatter" else "scatter"
        how = "from the time series" if src == "series" else "from the scatter diagram"
        # --by given: one Table 8-2 per period (then the record); else the record alone
        periods = list(dict.fromkeys(res["period"])) if given("by") and by != "all" else ["all"]
        parts = [table_8_2(res, method=src, period=p).assign(period=p) for p in periods]
        if fmt != "table":
            import pandas as pd

            out = pd.concat(parts, ignore_index=True)
            emit(out[["period"] + [c for c in out.columns if c != "period"]], fmt)
            return
        for k, (p, part) in enumerate(zip(periods, parts)):
            if k:
                click.echo()
            when = "the record" if p == "all" else p
            emit(
                part.drop(columns=["period"]),
                fmt,
                title=f"{site}: calculated operability, {when} (RP-H103 Table 8-2 form, {how})",
            )
        return
    cols = [c for c in res.columns if not (fmt == "table" and c == "note")]
    emit(res[cols], fmt, title=f"{site}: operability")
