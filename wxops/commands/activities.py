"""Activity-network commands: ``network template|check``, ``simulate``, ``campaign`` (RP-H103 8.5.3)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from wxops.commands.series import _max_gap_option
from wxops.context import AppContext, pass_app
from wxops.output import apply_options, emit, format_option
from wxops.params import MAX_HOURS, Float, OutputFile
from wxops.weather.choices import CAMPAIGN_BY, GAP_RULES, RANK_BY, SIMULATION_BY
from wxops.weather.errors import InputError

if TYPE_CHECKING:  # pandas loads inside the commands (`wxops --help` stays fast)
    import pandas as pd

__all__ = ["COMMANDS", "network", "simulate_cmd", "campaign_cmd", "parse_alpha", "network_params"]


def _progress(iterable, **kw):
    """tqdm on stderr when it is a terminal; the bare iterable otherwise."""
    if not sys.stderr.isatty():
        return iterable
    from tqdm import tqdm

    return tqdm(iterable, file=sys.stderr, **kw)


def parse_alpha(text: str | None) -> Any:
    """``--alpha 0.8`` (a number) or ``--alpha os-h101-4-1`` / ``--alpha my_table.csv`` (a table)."""
    if text is None:
        return None
    try:
        value = float(text)
    except ValueError:
        from wxops.weather.alpha import load_alpha_table

        return load_alpha_table(text)
    if not 0 < value <= 1:
        raise InputError(f"--alpha {text}: a factor must be in (0, 1] (OP_WF = alpha * OP_LIM)")
    return value


def _series(app: AppContext, site: str, kind: str | None, dataset: str | None) -> pd.DataFrame:
    return app.store(read_only=True).series(site, kind=kind, dataset=dataset)


def _iso(ts: pd.DatetimeIndex) -> list[str]:
    import pandas as pd

    return ["" if pd.isna(t) else t.strftime("%Y-%m-%dT%H:%M:%SZ") for t in ts]


def _check_writable(*paths: Path | None) -> None:
    """Fail before the run, not after it, when an output file's folder does not exist."""
    for path in paths:
        if path is not None and not path.parent.is_dir():
            raise InputError(f"{path}: cannot write, folder {str(path.parent)!r} does not exist")


def _write_table(df: pd.DataFrame, path: Path, time_cols: list[str]) -> None:
    """CSV (times as ISO 8601 UTC, empty when censored) or Parquet (UTC timestamps, null) by suffix."""
    import pandas as pd

    try:
        if path.suffix.lower() == ".parquet":
            df.to_parquet(path, index=False)
            return
        out = df.copy()
        for c in time_cols:
            out[c] = _iso(pd.DatetimeIndex(out[c]))
        out.to_csv(path, index=False, float_format="%.6g")
    except OSError as exc:
        raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from exc


# ---------------------------------------------------------------- network group


@click.group()
def network() -> None:
    """Activity networks (TOML): print a template, validate one and show its critical path.

    \b
    Examples:
      wxops network template > plan.toml
      wxops network check plan.toml
    """


@network.command("template")
def template_cmd() -> None:
    """Print a commented example network (valid as it stands).

    \b
    Example:
      wxops network template > lift.toml && wxops network check lift.toml
    """
    from wxops.activities.template import TEMPLATE

    click.echo(TEMPLATE, nl=False)


def calendar_warnings(net, lat: float | None, lon: float | None) -> list[str]:
    """Continuous activities whose window can never fit their calendar, per month (docs/methods.md 8)."""
    from wxops.activities.calendar import months_without_window
    from wxops.activities.simulate import n_steps
    from wxops.activities.starts import MONTHS

    out = []
    law, par = net.wind_profile
    for z in sorted({a.wind_height_m for a in net.activities if a.wind_height_m is not None}):
        prof = f"power law, exponent {par:g}" if law == "power" else f"log law, z0 {par:g} m"
        out.append(
            f"wind limits at {z:g} m: the dataset's own wind_speed_{z:g}m where it has one, "
            f"else the 10 m wind by the {prof} (the simulation says which)"
        )
    seen: dict[tuple, list[int]] = {}
    for a in net.activities:
        cal = a.calendar
        if not cal.active or a.mode != "continuous":
            continue
        if cal.daylight is not None and (lat is None or lon is None):
            out.append(f"{a.name}: daylight not checked (give --site or --lat/--lon)")
            continue
        from dataclasses import replace

        cal = replace(cal, lat=lat, lon=lon) if cal.daylight is not None else cal
        key = (cal, n_steps(a.reference_h, 1.0))
        if key not in seen:
            seen[key] = months_without_window(cal, key[1])
        bad = seen[key]
        if bad:
            out.append(
                f"{a.name}: its {a.reference_h:g} h window (T_R) never fits its calendar "
                f"({cal.describe()}) in {', '.join(MONTHS[m - 1] for m in bad)}"
            )
    return out


@network.command("check")
@click.argument("file", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--site", default=None, help="Take the latitude/longitude for daylight from this site."
)
@click.option("--lat", type=float, default=None, help="Latitude [deg N] for daylight calendars.")
@click.option("--lon", type=float, default=None, help="Longitude [deg E] for daylight calendars.")
@format_option
@pass_app
def check_cmd(
    app: AppContext, file: Path, site: str | None, lat: float | None, lon: float | None, fmt: str
) -> None:
    """Validate FILE (every problem at once) and print its critical path without weather.

    The schedule uses planned durations T_POP only (every step workable). It
    also names the months in which a continuous activity's window (T_R) can
    never fit its calendar (daylight, hours, closures; docs/methods.md 8), checked on
    the hourly steps of 2001.

    \b
    Examples:
      wxops network check data/examples/network_module_lift.toml
      wxops network check lift.toml --site nora10
    """
    from wxops.activities.fleet_io import is_fleet_file
    from wxops.activities.network import load_network

    if is_fleet_file(file):  # [[vessel]] tables: a fleet campaign (docs/methods.md 9)
        from wxops.commands import fleet

        return fleet.check(file, fmt)
    net = load_network(file)
    if site is not None:
        info = app.store(read_only=True).site(site)
        lat, lon = info.get("lat"), info.get("lon")
    cp = net.critical_path()
    warnings = calendar_warnings(net, lat, lon)
    if fmt == "json":
        emit(
            {
                "network": net.name,
                "n_activities": len(net),
                "total_h": cp.total_h,
                "critical_path": cp.path,
                "deadline_h": net.deadline_h,
                "tz": net.tz,
                "calendar_warnings": [w for w in warnings if not w.startswith("wind limits")],
                "wind": [w for w in warnings if w.startswith("wind limits")],
                "activities": cp.table,
            },
            fmt,
        )
        return
    table = cp.table.copy()
    modes = {
        a.name: (a.mode if a.weather_dependent or a.calendar.active else "independent")
        for a in net.activities
    }
    table.insert(1, "mode", table["activity"].map(modes))
    if fmt == "table":
        click.echo(
            f"network {net.name!r}: {len(net)} activities, OK; without weather {cp.total_h:g} h"
        )
        path = cp.path
        if len(path) > 12:  # a campaign: the head and tail of the chain say enough
            path = [*path[:5], f"... ({len(cp.path) - 8} more) ...", *path[-3:]]
        click.echo("critical path: " + " -> ".join(path))
        for w in warnings:
            click.echo(w if w.startswith("wind limits") else f"warning: {w}")
    emit(table, fmt)


# ---------------------------------------------------------------- simulate

_site_options = [
    click.option(
        "--kind", default=None, help="Dataset kind of the site (hindcast, measured, ...)."
    ),
    click.option("--dataset", default=None, help="Dataset name within the site."),
    click.option(
        "--start-months",
        default=None,
        metavar="MONTHS",
        help="Only starts in these months: Apr-Sep, Nov-Feb, May,Jun or 5-9.",
    ),
    _max_gap_option,
    click.option(
        "--gaps",
        type=click.Choice(GAP_RULES),
        default="censor",
        show_default=True,
        help="A longer gap is unknown weather: censor the starts that meet it (docs/methods.md 6), "
        "or count missing data as bad weather (unworkable).",
    ),
]


def _censored_text(res) -> str:
    """``"12 censored (3 end, 9 gap)"``: how many starts each reason removed (docs/methods.md 6, 8)."""
    c = res.censored_counts()
    parts = [
        f"{c[f'n_censored_{r}']} {r}"
        for r in ("end", "gap", "restarts")
        if c[f"n_censored_{r}"] or r == "end"
    ]
    return f"{c['n_censored']} censored ({', '.join(parts)})"


_standard_option = click.option(
    "--standard",
    default=None,
    metavar="NAME",
    help="Which operations an alpha TABLE applies to (weather-restricted by T_R/T_POP): "
    "os-h101-2011 (default: T_R < 96 h and T_POP < 72 h), rp-h103-2010 (T_R < 72 h) or st-n001 "
    "(T_POP < 72 h). A single --alpha number applies to every continuous activity.",
)
_starts_option = click.option(
    "--starts",
    default="daily",
    show_default=True,
    help="daily (00:00 UTC), hourly (every step), or dates: 2000-05-01,2001-05-01T06.",
)
_alpha_option = click.option(
    "--alpha",
    "alpha_text",
    default=None,
    metavar="TABLE|NUMBER",
    help="Alpha factor on the start decision of continuous activities: a table "
    "(os-h101-4-1 .. 4-5, or a file) or a number such as 0.8.",
)
_perturb_option = click.option(
    "--perturb",
    "perturb_text",
    default=None,
    metavar="sd=M,bias=M,n=N,seed=S",
    help="Also repeat on the record plus N(bias, sd) error on hs [m]; report the spread.",
)


def _check_standard(standard: str | None) -> None:
    """An unknown --standard is an error even when no alpha table uses it."""
    if standard is not None:
        from wxops.weather.alpha import get_standard

        get_standard(standard)


def network_params(
    network_file: Path, alpha_text: str | None, standard: str | None, deadline_h: float | None
):
    """``(network, alpha, deadline_h)`` as ``simulate`` reads its options (site and grid alike).

    The network file's own ``deadline_h`` overrides ``--deadline-h`` (docs/methods.md 8).
    """
    from wxops.activities import load_network

    net = load_network(network_file)
    if net.deadline_h is not None:
        deadline_h = net.deadline_h
    alpha = parse_alpha(alpha_text)
    _check_standard(standard)
    return net, alpha, deadline_h


def _spread(series, net, spec, starts, by, alpha, max_gap_h, standard, gaps):
    """``--perturb``: the run repeated on the record plus Hs error, P10/P50/P90 across realisations."""
    from wxops.activities.perturb import perturbed_spread

    return perturbed_spread(
        series,
        net,
        spec,
        starts=starts,
        by=by,
        alpha=alpha,
        max_gap_h=max_gap_h,
        standard=standard,
        gaps=gaps,
        progress=lambda it: _progress(it, desc="realisations", total=spec.n),
    )


@click.command("simulate")
@click.argument("site")
@click.argument(
    "network_file", metavar="NETWORK.toml", type=click.Path(dir_okay=False, path_type=Path)
)
@_starts_option
@click.option(
    "--by",
    type=click.Choice(SIMULATION_BY),
    default="month",
    show_default=True,
    help="Start period the statistics are grouped by.",
)
@click.option(
    "--deadline-h",
    type=Float(0, MAX_HOURS, lo_open=True, unit="h"),
    default=None,
    help="Also give the probability of completing within this many hours (the network "
    "file's own deadline_h overrides it).",
)
@_alpha_option
@_standard_option
@_perturb_option
@click.option(
    "--per-start",
    type=OutputFile([".csv", ".parquet"]),
    default=None,
    help="Write one row per start to this .csv or .parquet file.",
)
@click.option(
    "--per-activity",
    type=OutputFile([".csv", ".parquet"]),
    default=None,
    help="Write every activity's start and end per start to this .csv or .parquet file.",
)
@click.option(
    "--schedule",
    "schedule_day",
    default=None,
    metavar="MM-DD",
    help="Probabilistic schedule: one start per record year on this day (00:00 UTC); "
    "per activity P10/P50/P90 start and end, as hours and as dates of the next "
    "such day (replaces --starts).",
)
@click.option(
    "--activity-summary",
    type=OutputFile([".csv", ".parquet"]),
    default=None,
    help="Write per start period and activity the P10/P50/P90 start and end [h] to this "
    ".csv or .parquet file.",
)
@click.option(
    "--exceedance",
    "exceedance_file",
    type=OutputFile([".csv", ".parquet"]),
    default=None,
    help="Write the exceedance curves P(duration > d) per start period to this "
    ".csv or .parquet file (columns period, duration_h, p_exceed).",
)
@apply_options(_site_options)
@format_option
@pass_app
def simulate_cmd(
    app: AppContext,
    site: str,
    network_file: Path,
    starts: str,
    by: str,
    deadline_h: float | None,
    alpha_text: str | None,
    standard: str | None,
    perturb_text: str | None,
    per_start: Path | None,
    per_activity: Path | None,
    schedule_day: str | None,
    activity_summary: Path | None,
    exceedance_file: Path | None,
    kind: str | None,
    dataset: str | None,
    start_months: str | None,
    max_gap_h: float,
    gaps: str,
    fmt: str,
) -> None:
    """Simulate NETWORK.toml on SITE's series from every start (RP-H103 8.5.3, docs/methods.md 6).

    Per start: completion, duration and waiting on weather (duration minus the
    network's duration with every step workable). Per start period: n, mean,
    P10/P50/P90 of duration and waiting. Censored starts are counted by reason
    and left out of the statistics: ``end`` (the network cannot finish inside
    the record), ``gap`` (a weather-dependent activity met a missing step
    longer than --max-gap-h, docs/methods.md 6; --gaps unworkable counts missing data
    as bad weather instead).

    Forecast uncertainty (RP-H103 8.5.3.6): --alpha reduces the upper limits
    that decide the START of continuous activities (OP_WF = alpha x OP_LIM over
    the window T_R; a table picks alpha by T_POP and the limit, and skips
    weather-unrestricted activities); the record itself stays the truth.
    --perturb instead repeats the run on the record plus random Hs error.

    \b
    Examples:
      wxops simulate nora10 data/examples/network_module_lift.toml --by month
      wxops simulate nora10 lift.toml --start-months Apr-Sep --deadline-h 120 --format json
      wxops simulate nora10 lift.toml --alpha os-h101-4-1 --per-start starts.csv
      wxops simulate nora10 lift.toml --perturb sd=0.2,bias=0.1,n=50,seed=1
      wxops simulate nora10 lift.toml --by month --exceedance curves.csv
      wxops simulate nora10 lift.toml --schedule 05-01 --activity-summary acts.csv
      wxops simulate nora10 data/examples/campaign_fleet.toml --per-start fleet.csv
    """
    import pandas as pd

    from wxops.activities import exceedance, select_starts, simulate, summary_dict
    from wxops.activities.fleet_io import is_fleet_file
    from wxops.activities.perturb import parse_perturb

    if is_fleet_file(network_file):  # [[vessel]] tables: a fleet campaign (docs/methods.md 9)
        from wxops.commands import fleet

        fleet.refuse_network_options(
            alpha=alpha_text,
            perturb=perturb_text,
            per_activity=per_activity,
            exceedance=exceedance_file,
        )
        _check_writable(per_start)
        return fleet.simulate(
            app,
            site,
            network_file,
            starts=starts,
            by=by,
            deadline_h=deadline_h,
            per_start=per_start,
            kind=kind,
            dataset=dataset,
            start_months=start_months,
            max_gap_h=max_gap_h,
            fmt=fmt,
            write_table=_write_table,
            gaps=gaps,
        )
    net, alpha, deadline_h = network_params(network_file, alpha_text, standard, deadline_h)
    _check_writable(per_start, per_activity, exceedance_file, activity_summary)
    spec = parse_perturb(perturb_text) if perturb_text else None
    series = _series(app, site, kind, dataset)
    if schedule_day is not None:
        from wxops.activities.starts import schedule_starts

        st = schedule_starts(series.index, schedule_day)
    else:
        st = select_starts(series.index, starts, start_months)
    keep = per_activity is not None or activity_summary is not None or schedule_day is not None
    res = simulate(
        series,
        net,
        starts=st,
        alpha=alpha,
        max_gap_h=max_gap_h,
        per_activity=keep,
        standard=standard,
        gaps=gaps,
    )
    out = summary_dict(res, by=by, deadline_h=deadline_h, site=site, with_exceedance=fmt == "json")
    if schedule_day is not None:
        from wxops.activities.aggregate import schedule

        out["schedule_day"] = schedule_day
        out["schedule"] = schedule(res, schedule_day)
    if activity_summary is not None:
        from wxops.activities.aggregate import activity_summary as act_summary

        _write_table(act_summary(res, by=by), activity_summary, [])
    if spec is not None:
        spread = _spread(series, net, spec, st, by, alpha, max_gap_h, standard, gaps)
        out["perturbation"] = {
            "sd_m": spec.sd_m,
            "bias_m": spec.bias_m,
            "n": spec.n,
            "seed": spec.seed,
            "by_period": spread.to_dict(orient="records"),
        }
    if per_start is not None:
        _write_table(res.per_start(), per_start, ["start", "end"])
    if per_activity is not None:
        _write_table(res.per_activity(), per_activity, ["start", "activity_start", "activity_end"])
    if exceedance_file is not None:
        _write_table(exceedance(res, by=by), exceedance_file, [])
    if fmt == "json":
        emit(out, fmt)
        return
    if schedule_day is not None and fmt == "table":
        click.echo(
            f"schedule for a start on {schedule_day} 00:00 UTC ({res.n_starts} record years, "
            f"{_censored_text(res)}); dates for the next {schedule_day}:"
        )
        sched = pd.DataFrame(out["schedule"])
        cols = [
            "activity",
            "start_p10_date",
            "start_p50_date",
            "start_p90_date",
            "end_p10_date",
            "end_p50_date",
            "end_p90_date",
        ]
        emit(sched[cols], fmt)
        return
    if fmt == "table":
        click.echo(
            f"network {net.name!r} on {site}: {res.n_starts} starts, {_censored_text(res)}; "
            f"{'no forecast uncertainty' if res.method == 'record' else res.method}; "
            f"without weather {res.base_h:g} h (step {res.step_h:g} h)"
        )
        for note in res.notes:
            click.echo(f"  {note}")
        empty = [r["period"] for r in out["by_period"] if r["n"] == 0]
        if empty:  # say why their statistics are blank
            click.echo(
                f"  no start in {', '.join(empty)} completes inside the record (all censored)"
            )
    emit(pd.DataFrame(out["by_period"]), fmt)
    if spec is not None:
        if fmt == "table":
            click.echo(
                f"\nperturbed: hs + N({spec.bias_m:g}, {spec.sd_m:g}) m, {spec.n} realisations "
                "(P10/P50/P90 across realisations)"
            )
        emit(pd.DataFrame(out["perturbation"]["by_period"]), fmt)


@click.command("campaign")
@click.argument("site")
@click.argument(
    "network_file", metavar="NETWORK.toml", type=click.Path(dir_okay=False, path_type=Path)
)
@click.option(
    "--by",
    type=click.Choice(CAMPAIGN_BY),
    default="month",
    show_default=True,
    help="Rank start weeks or start months.",
)
@_starts_option
@_alpha_option
@_standard_option
@_perturb_option
@click.option(
    "--rank-by",
    type=click.Choice(RANK_BY),
    default="p50",
    show_default=True,
    help="Rank by P50 or P90 duration, or (fleet files) P50/P90 cost.",
)
@click.option(
    "--compare",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    metavar="B.toml",
    help="Fleet files: NETWORK.toml (A) and B side by side per start period.",
)
@apply_options(_site_options)
@format_option
@pass_app
def campaign_cmd(
    app: AppContext,
    site: str,
    network_file: Path,
    by: str,
    starts: str,
    alpha_text: str | None,
    standard: str | None,
    perturb_text: str | None,
    rank_by: str,
    compare: Path | None,
    kind: str | None,
    dataset: str | None,
    start_months: str | None,
    max_gap_h: float,
    gaps: str,
    fmt: str,
) -> None:
    """Rank start months (or weeks) of a campaign by P50, then P90 duration, then P50 waiting.

    \b
    Examples:
      wxops campaign nora10 data/examples/network_campaign.toml --start-months Mar-Sep
      wxops campaign nora10 campaign.toml --by week --format csv
      wxops campaign nora10 campaign.toml --start-months Apr-Aug --perturb sd=0.2,n=20,seed=1
      wxops campaign nora10 data/examples/campaign_fleet.toml --rank-by cost_p50
      wxops campaign nora10 two_vessels.toml --compare one_vessel.toml

    With --perturb the ranking (on the record) gains the spread of each
    period's P50 and P90 across realisations of the record plus Hs error.
    """
    from wxops.activities import rank_campaign, select_starts, simulate
    from wxops.activities.fleet_io import is_fleet_file
    from wxops.activities.perturb import parse_perturb

    if is_fleet_file(network_file):  # [[vessel]] tables: a fleet campaign (docs/methods.md 9)
        from wxops.commands import fleet

        fleet.refuse_network_options(alpha=alpha_text, perturb=perturb_text)
        return fleet.campaign(
            app,
            site,
            network_file,
            by=by,
            starts=starts,
            rank_by=rank_by,
            compare=compare,
            kind=kind,
            dataset=dataset,
            start_months=start_months,
            max_gap_h=max_gap_h,
            fmt=fmt,
        )
    if compare is not None or rank_by.startswith("cost"):
        raise InputError("--compare and --rank-by cost_*: for fleet files ([[vessel]] tables)")
    net, alpha, _ = network_params(network_file, alpha_text, standard, None)
    spec = parse_perturb(perturb_text) if perturb_text else None
    series = _series(app, site, kind, dataset)
    st = select_starts(series.index, starts, start_months)
    res = simulate(
        series, net, starts=st, alpha=alpha, max_gap_h=max_gap_h, standard=standard, gaps=gaps
    )
    ranked = rank_campaign(res, by=by)
    if rank_by == "p90":
        ranked = ranked.sort_values(["p90_h", "p50_h"], kind="stable", na_position="last")
        ranked["rank"] = range(1, len(ranked) + 1)
        ranked = ranked.reset_index(drop=True)
    if spec is not None:
        spread = _spread(series, net, spec, st, by, alpha, max_gap_h, standard, gaps)
        keep = ["period", "p50_h_p10", "p50_h_p90", "p90_h_p10", "p90_h_p90"]
        ranked = ranked.merge(spread[keep], on="period", how="left")
    if fmt == "json":
        out = {
            "network": net.name,
            "site": site,
            "method": res.method,
            "gaps": res.gaps,
            "n_starts": res.n_starts,
            **res.censored_counts(),
            "base_duration_h": res.base_h,
            "by": by,
            "ranking": ranked,
        }
        if res.notes:
            out["notes"] = list(res.notes)
        if spec is not None:
            out["perturbation"] = {
                "sd_m": spec.sd_m,
                "bias_m": spec.bias_m,
                "n": spec.n,
                "seed": spec.seed,
            }
        emit(out, fmt)
        return
    if fmt == "table":
        click.echo(
            f"campaign {net.name!r} ({len(net)} activities) on {site}: {res.n_starts} starts, "
            f"{_censored_text(res)}; without weather {res.base_h:g} h; best start first"
        )
        for note in res.notes:
            click.echo(f"  {note}")
        if spec is not None:
            click.echo(
                f"  perturbed: hs + N({spec.bias_m:g}, {spec.sd_m:g}) m, {spec.n} realisations; "
                "p50_h_p10/p90 = P10/P90 of the period's P50 across realisations"
            )
    emit(ranked, fmt)


COMMANDS: list[click.Command] = [network, simulate_cmd, campaign_cmd]
