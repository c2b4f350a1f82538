"""``wxops simulate SITE NETWORK.toml``: a network from every start on a site's record (RP-H103 8.5.3)."""

from __future__ import annotations

from pathlib import Path

import click

from wxops.commands.activities_decide import decide_options
from wxops.commands.activities_options import (
    _alpha_option,
    _censored_text,
    _check_standard,
    _check_writable,
    _perturb_option,
    _series,
    _site_options,
    _spread,
    _standard_option,
    _starts_option,
    _write_table,
    network_params,
    parse_alpha,
)
from wxops.commands.synth import campaign_bands
from wxops.context import AppContext, pass_app
from wxops.output import apply_options, emit, format_option
from wxops.params import MAX_HOURS, Float, OutputFile
from wxops.weather.choices import SIMULATION_BY

__all__ = ["simulate_cmd"]


@click.command("simulate")
@decide_options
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
    metavar="[YYYY-]MM-DD",
    help="Probabilistic schedule: one start per record year on this day (00:00 UTC); "
    "per activity P10/P50/P90 start and end, as hours and as dates for YYYY-MM-DD "
    "(a planned start), or for the next MM-DD (replaces --starts).",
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
      wxops simulate nora10 data/examples/campaign_fleet.toml --per-activity trips.csv
    """
    import pandas as pd

    from wxops.activities import (
        exceedance,
        schedule_header,
        select_starts,
        simulate,
        summary_dict,
    )
    from wxops.activities.fleet.io import is_fleet_file
    from wxops.activities.perturb import parse_perturb

    if is_fleet_file(network_file):  # [[vessel]] tables: a fleet campaign (docs/methods.md 9)
        from wxops.commands import fleet

        fleet.refuse_network_options(perturb=perturb_text)
        _check_writable(per_start, per_activity, exceedance_file, activity_summary)
        _check_standard(standard)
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
            per_activity=per_activity,
            schedule_day=schedule_day,
            activity_summary=activity_summary,
            exceedance_file=exceedance_file,
            alpha=parse_alpha(alpha_text),
            standard=standard,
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
    # a synthetic record: each period's P50/P90 with its 90 % band across record-length blocks
    out["by_period"] = campaign_bands(app, series, res, by, pd.DataFrame(out["by_period"])).to_dict(
        orient="records"
    )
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
        click.echo(schedule_header(schedule_day, res.n_starts, _censored_text(res)))
        for w in out["censoring_warnings"]:
            click.echo(f"  warning: {w}")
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
        for w in out["censoring_warnings"]:
            click.echo(f"  warning: {w}")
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
