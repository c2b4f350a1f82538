"""``wxops scatter SITE`` and ``wxops operability SITE``: a site's series against limits (RP-H103 8.3)."""

from __future__ import annotations

import click

from wxops.commands.operability.options import _series, site_options
from wxops.context import pass_app
from wxops.operability.analyses import OPERABILITY, SCATTER
from wxops.options import given, refuse_unused, spec_options, spec_params
from wxops.output import apply_options, emit, format_option
from wxops.weather.choices import OPERABILITY_FORMS

__all__ = ["scatter", "operability_cmd"]


@click.command()
@click.argument("site")
@spec_options(SCATTER)
@apply_options(site_options)
@format_option
@pass_app
def scatter(app, site, kind, dataset, fmt, **values):
    """Scatter diagram of Hs against Tz or Tp (cells [lo, hi), 0.5 m x 1 s by default), with limit curves.

    \b
    Examples:
      wxops scatter ndbc44007 --values ppt --limit data/examples/limit_crane_tip.csv
      wxops scatter nora10 --period tp --by month --format json
      wxops scatter nora10 --sectors 8 --values ppt --format csv
    """
    params, kernel = spec_params(SCATTER, values)
    frame = _series(app, site, kind, dataset)
    data, table_rows = SCATTER.run(frame, site=site, **kernel)
    if fmt == "json":
        emit(data, fmt)
        return
    for note in [data.get("note")] + [c.get("note") for c in data["limits"]]:
        if note:  # the period conversions used (RP-H103 2.2.6.8), stated with the table
            click.echo(f"note: {note}", err=True)
    emit(
        table_rows,
        fmt,
        title=f"{site}: Hs x {data['period']} ({params['values']}, {data['n_steps']} steps)",
    )


@click.command("operability")
@click.argument("site")
@spec_options(OPERABILITY)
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
@format_option
@pass_app
def operability_cmd(app, site, form, kind, dataset, fmt, **values):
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
    from wxops.operability.operability import table_8_2

    method, by = values["method"], values["by"]
    refuse_unused(
        {
            "method": (
                "both: Table 8-2 is from one method; give --method series or --method scatter"
                if form == "8-2" and method == "both"
                else None
            ),
        }
    )
    _params, kernel = spec_params(OPERABILITY, values)
    frame = _series(app, site, kind, dataset)
    res = OPERABILITY.run(frame, **kernel)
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
