"""Operability commands: ``limits`` (from-rao, from-response, barge-hit, slack-sling), ``scatter``, ``operability``."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import click

from wxops.context import AppContext, pass_app
from wxops.options import given, refuse_unused
from wxops.output import apply_options, emit, format_option
from wxops.params import HS_STEP_MIN_M, MAX_HOURS, MAX_SECTORS, T_STEP_MIN_S, Float, Int, OutputFile
from wxops.weather.choices import (
    BY_CHOICES,
    OPERABILITY_FORMS,
    OPERABILITY_METHODS,
    PERIOD_VARIABLES,
    RAO_CONVENTIONS,
    RESPONSE_CONVERSIONS,
    RESPONSE_STATISTICS,
    SCATTER_CELLS,
    SCATTER_VALUES,
)
from wxops.weather.errors import InputError

if TYPE_CHECKING:  # numpy loads inside the commands (`wxops --help` stays fast)
    import numpy as np

__all__ = [
    "COMMANDS",
    "limits",
    "scatter",
    "operability_cmd",
    "parse_periods",
    "parse_gamma",
    "operability_criteria",
    "bin_options",
]


def parse_periods(text: str | None, default: np.ndarray) -> np.ndarray:
    """``"3:13:1"`` (start:stop:step, inclusive) or ``"4,5,6"`` -> array [s]; None -> ``default``."""
    import numpy as np

    if text is None:
        return default
    try:
        if ":" in text:
            a, b, *s = (float(x) for x in text.split(":"))
            step = s[0] if s else 1.0
            if step <= 0:
                raise ValueError
            return np.arange(a, b + step * 1e-6, step)
        return np.array([float(x) for x in text.split(",") if x.strip()])
    except ValueError:
        raise click.BadParameter(
            f"{text!r}: expected start:stop:step or a comma list of periods in s"
        ) from None


def parse_gamma(text: str | None):
    """``pm``/None -> None (Pierson-Moskowitz), ``auto`` -> default rule, else a number."""
    if text is None or text.lower() in ("pm", "1", "1.0"):
        return None
    if text.lower() == "auto":
        return "auto"
    try:
        g = float(text)
    except ValueError:
        raise click.BadParameter(f"{text!r}: pm, auto or a number", param_hint="--gamma") from None
    if not 1.0 <= g < 7.0:
        raise click.BadParameter("gamma must be in [1, 7) (RP-H103 2.2.6.8)", param_hint="--gamma")
    return g


gamma_option = click.option(
    "--gamma",
    default=None,
    metavar="pm|auto|G",
    help="Spectrum for period conversions: pm (default, Tp = 1.4049 Tz), a JONSWAP gamma, or auto "
    "(the RP-H103 2.2.6.9 default rule).",
)
out_option = click.option(
    "--out",
    type=OutputFile([".csv"]),
    default=None,
    help="Write the limiting-Hs table CSV here (readable by --limit).",
)


#: the scatter diagram's bins, one definition for `scatter` and `operability` (and the grid's)
bin_options = [
    click.option(
        "--hs-step",
        type=Float(HS_STEP_MIN_M, 20, unit="m"),
        default=0.5,
        show_default=True,
        help=f"Scatter Hs bin width [m] ({HS_STEP_MIN_M:g} .. 20).",
    ),
    click.option(
        "--t-step",
        type=Float(T_STEP_MIN_S, 60, unit="s"),
        default=1.0,
        show_default=True,
        help=f"Scatter period bin width [s] ({T_STEP_MIN_S:g} .. 60).",
    ),
]


_x_max_option = click.option(
    "--x-max",
    type=Float(0, 1e6, lo_open=True),
    required=True,
    help="Response limit X_max [response unit].",
)


def _duration_option(used_by: str):
    """``--duration-h`` [h], the duration of a most probable maximum, for the option ``used_by``."""
    return click.option(
        "--duration-h",
        type=Float(0, MAX_HOURS, lo_open=True, unit="h"),
        default=None,
        help=f"Duration for {used_by} [h].",
    )


def _write_or_emit(table, out: Path | None, fmt: str, extra=None) -> None:
    from wxops.operability.limits_io import format_csv

    if out is not None:
        try:
            out.write_text(format_csv(table), encoding="utf-8")
        except OSError as exc:
            raise InputError(
                f"{out}: cannot write the limiting-Hs table: {exc.strerror or exc}"
            ) from exc
        click.echo(
            f"wrote {out} ({table.name}, {table.periods_s.size} periods"
            f"{'' if not table.directional else f', {table.directions_deg.size} directions'})",
            err=True,
        )
    data = extra if extra is not None else table.to_frame()
    if out is None or extra is not None:
        emit(data, fmt, title=table.name)


@click.group()
def limits() -> None:
    """Build limiting-Hs tables (Hs_max by Tz) from responses, lift-off and slack-sling criteria.

    \b
    Examples:
      wxops limits from-rao rao.csv --x-max 1.0 --out limit_crane.csv
      wxops limits from-response response.csv --x-max 0.75
      wxops limits barge-hit --hoist-speed 0.3 --tz 7 --probability 0.001
      wxops limits slack-sling object.toml --out limit_anchor.csv
    """


@limits.command("from-rao")
@click.argument("rao_file", type=click.Path(path_type=Path))
@_x_max_option
@click.option(
    "--statistic",
    type=click.Choice(RESPONSE_STATISTICS),
    default="significant",
    show_default=True,
    help="X: significant amplitude 2 sqrt(m0), most probable maximum, or sqrt(m0).",
)
@_duration_option("--statistic mpm")
@click.option(
    "--tz", "tz_text", default=None, help="Tz grid, start:stop:step or list [default 3:15:0.5]."
)
@click.option(
    "--rao-convention",
    type=click.Choice(RAO_CONVENTIONS),
    default="wxops",
    show_default=True,
    help="RAO headings: wxops = waves coming from, clockwise from the bow, 0 = head seas; "
    "wamit = propagation direction anticlockwise, 180 = head seas.",
)
@click.option(
    "--name", default=None, help="Table name [default: RAO file, statistic, limit, spectrum]."
)
@click.option(
    "--gamma",
    default=None,
    metavar="pm|G",
    help="Wave spectrum of the response: pm (default, Pierson-Moskowitz as docs/methods.md 5) or a "
    "JONSWAP gamma in [1, 7) (Tp = Tz / (Tz/Tp)(gamma), RP-H103 2.2.6.8).",
)
@out_option
@format_option
def from_rao(
    rao_file, x_max, statistic, duration_h, tz_text, rao_convention, name, gamma, out, fmt
):
    """Hs_max(Tz) = X_max / X(Tz)|Hs=1 from an RAO and a PM/JONSWAP spectrum (RP-H103 8.2.2).

    \b
    X is the significant response 2 sqrt(m0) (default), sqrt(m0), or the most
    probable maximum over --duration-h; m0 = integral |H(w)|^2 S(w) dw for Hs = 1 m.

    \b
    Examples:
      wxops limits from-rao data/examples/rao_heave_crane_tip.csv --x-max 1.0 --out limit_heave.csv
      wxops limits from-rao rao.csv --x-max 1.5 --statistic mpm --duration-h 3 --gamma 3.3
    """
    import numpy as np

    from wxops.operability.response import hs_max_from_rao, read_rao

    g = parse_gamma(gamma)
    if g == "auto":
        raise click.BadParameter("auto needs Hs; give pm or a number", param_hint="--gamma")
    rao = read_rao(rao_file, convention=rao_convention)
    table = hs_max_from_rao(
        rao,
        x_max,
        tz_s=parse_periods(tz_text, np.arange(3.0, 15.01, 0.5)),
        gamma=g,
        statistic=statistic,
        duration_h=duration_h,
        name=name,
    )
    _write_or_emit(table, out, fmt)


@limits.command("from-response")
@click.argument("response_file", type=click.Path(path_type=Path))
@_x_max_option
@click.option(
    "--convert",
    type=click.Choice(RESPONSE_CONVERSIONS),
    default=None,
    help="Turn significant amplitudes into most probable maxima over --duration-h.",
)
@_duration_option("--convert")
@click.option("--name", default=None, help="Table name.")
@out_option
@format_option
def from_response(response_file, x_max, convert, duration_h, name, out, fmt):
    """Hs_max = X_max / X|Hs=1 from a response-per-unit-Hs table (columns tz|tp[, direction_deg], x_per_hs).

    \b
    Example:
      wxops limits from-response moonpool_response.csv --x-max 0.5 --out limit_moonpool_050.csv
    """
    from wxops.operability.response import hs_max_from_response

    if not Path(response_file).is_file():
        raise InputError(f"{response_file}: response table not found")
    table = hs_max_from_response(
        response_file, x_max, convert=convert, duration_h=duration_h, name=name
    )
    _write_or_emit(table, out, fmt)


@limits.command("barge-hit")
@click.option(
    "--hoist-speed",
    type=Float(0, 20, lo_open=True, unit="m/s"),
    required=True,
    help="Hoisting speed U [m/s].",
)
@click.option(
    "--tz",
    "tz_text",
    default=None,
    help="Tz of the relative motion [s]: one value, a list or start:stop:step [default 3:13:1].",
)
@click.option(
    "--probability",
    type=Float(0, 1, lo_open=True, hi_open=True),
    default=0.001,
    show_default=True,
    help="Acceptable probability of a re-hit per lift.",
)
@click.option(
    "--sigma-per-hs",
    type=Float(0, 10, lo_open=True, unit="m/m"),
    default=0.25,
    show_default=True,
    help="Std. dev. of the relative motion for Hs = 1 m [m/m]; 0.25 = relative motion = wave motion.",
)
@out_option
@format_option
def barge_hit_cmd(hoist_speed, tz_text, probability, sigma_per_hs, out, fmt):
    """Lift-off from a barge, RP-H103 9.5.2: tau = U Tz / sigma for P(tau) < probability, sigma_max, Hs_max.

    \b
    Example (the RP's: tau > 2.9, sigma < 0.72 m, Hs_max = 2.9 m):
      wxops limits barge-hit --hoist-speed 0.3 --tz 7 --probability 0.001 --format json
    """
    import numpy as np

    from wxops.operability.liftoff import barge_hit, barge_hit_table

    tz = parse_periods(tz_text, np.arange(3.0, 13.01, 1.0))
    rows = [
        barge_hit(hoist_speed, float(t), probability, sigma_per_hs=sigma_per_hs).as_dict()
        for t in tz
    ]
    table = barge_hit_table(hoist_speed, probability, tz, sigma_per_hs=sigma_per_hs)
    if out is not None:
        _write_or_emit(table, out, fmt, extra=rows[0] if len(rows) == 1 else rows)
    else:
        emit(rows[0] if len(rows) == 1 else rows, fmt)


@limits.command("slack-sling")
@click.argument("object_file", type=click.Path(path_type=Path))
@click.option(
    "--tz", "tz_text", default=None, help="Tz grid [default: the file's tz_s, else 3:13:1]."
)
@click.option(
    "--details", is_flag=True, help="Print the forces per stage and Tz instead of the table."
)
@out_option
@format_option
def slack_sling_cmd(object_file, tz_text, details, out, fmt):
    """Limiting Hs by Tz from the slack-sling criterion F_hyd <= 0.9 F_static_min (RP-H103 4.3-4.4).

    \b
    Example:
      wxops limits slack-sling data/examples/object_suction_anchor.toml --out limit_anchor.csv
    """
    from wxops.operability.slack_sling import load_object, slack_sling_table

    obj = load_object(object_file)
    res = slack_sling_table(obj, tz_s=parse_periods(tz_text, obj.tz_s))
    _write_or_emit(res.table, out, fmt, extra=res.details if details else None)


def _series(app: AppContext, site: str, kind: str | None, dataset: str | None):
    return app.store(read_only=True).series(site, kind=kind, dataset=dataset)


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


site_options = [
    click.option(
        "--kind",
        default=None,
        help="Dataset kind (hindcast, measured, ...) when the site has several.",
    ),
    click.option("--dataset", default=None, help="Dataset name when the site has several."),
]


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


COMMANDS: list[click.Command] = [limits, scatter, operability_cmd]
