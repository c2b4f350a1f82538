"""``wxops simulate SITE NETWORK.toml``: a network or a fleet from every start on a site's record
(RP-H103 8.5.3; docs/methods.md 6, 9).

The options are :data:`wxops.activities.analyses.SIMULATE`'s; this module keeps the output
files and the views (a network's, a fleet's in :mod:`wxops.commands.campaign.fleet`).
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import click

from wxops.activities.analyses import SIMULATE
from wxops.commands.campaign.decide import decide_options
from wxops.commands.campaign.options import (
    SITE_OPTIONS,
    _censored_text,
    _check_writable,
    _write_table,
    plan_argument,
    plan_run,
)
from wxops.commands.synth import campaign_bands
from wxops.context import AppContext, pass_app
from wxops.options import spec_options, spec_params
from wxops.output import apply_options, emit, format_option
from wxops.params import OutputFile

__all__ = ["simulate_cmd"]


def _alpha_as_text(f: Any) -> Any:
    """Hand ``--alpha`` on as ``alpha_text``, the keyword the ``--decide-on`` group's run
    (:func:`wxops.commands.campaign.decide.run_decided`) takes."""

    @functools.wraps(f)
    def wrapper(*args: Any, **kw: Any) -> Any:
        kw["alpha_text"] = kw.pop("alpha")
        return f(*args, **kw)

    return wrapper


def _output(flag: str, name: str, what: str):
    return click.option(
        flag, name, type=OutputFile([".csv", ".parquet"]), default=None, help=f"Write {what}."
    )


OUTPUTS = [
    _output("--per-start", "per_start", "one row per start to this .csv or .parquet file"),
    _output(
        "--per-activity",
        "per_activity",
        "every activity's start and end per start to this .csv or .parquet file",
    ),
    _output(
        "--activity-summary",
        "activity_summary",
        "per start period and activity the P10/P50/P90 start and end [h] to this "
        ".csv or .parquet file",
    ),
    _output(
        "--exceedance",
        "exceedance_file",
        "the exceedance curves P(duration > d) per start period to this "
        ".csv or .parquet file (columns period, duration_h, p_exceed)",
    ),
]


@click.command("simulate")
@_alpha_as_text
@decide_options
@click.argument("site")
@plan_argument
@spec_options(SIMULATE)
@apply_options(OUTPUTS)
@apply_options(SITE_OPTIONS)
@format_option
@pass_app
def simulate_cmd(
    app: AppContext,
    site: str,
    network_file: Path,
    alpha_text: str | None,
    per_start: Path | None,
    per_activity: Path | None,
    activity_summary: Path | None,
    exceedance_file: Path | None,
    kind: str | None,
    dataset: str | None,
    fmt: str,
    **values: Any,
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
    from wxops.activities.campaign import (
        perturbation,
        plan_deadline,
        refuse_for_fleets,
        simulation_summary,
    )

    params, kernel = spec_params(SIMULATE, {**values, "alpha": alpha_text})
    by, day, spec = params["by"], params["schedule"], kernel["perturb"]
    _check_writable(per_start, per_activity, exceedance_file, activity_summary)
    pr = plan_run(app, site, network_file, kernel, kind, dataset, schedule=day)
    if pr.fleet:  # [[vessel]] tables: a fleet campaign (docs/methods.md 9)
        refuse_for_fleets(perturb=spec)
    res = pr.result(per_activity=bool(per_activity or activity_summary or day))
    deadline_h = plan_deadline(pr.plan, params["deadline_h"])
    out = simulation_summary(
        res, by=by, deadline_h=deadline_h, site=site, with_exceedance=fmt == "json"
    )
    if not pr.fleet:  # a synthetic record: each period's P50/P90 with its band across blocks
        import pandas as pd

        bands = campaign_bands(app, pr.series, res, by, pd.DataFrame(out["by_period"]))
        out["by_period"] = bands.to_dict(orient="records")
    if day is not None:
        from wxops.activities.aggregate import schedule

        out["schedule_day"] = day
        out["schedule"] = schedule(res, day)
    if spec is not None:
        by_period = pr.spread(spec, by).to_dict(orient="records")
        out["perturbation"] = perturbation(spec) | {"by_period": by_period}
    _write_outputs(res, by, per_start, per_activity, activity_summary, exceedance_file)
    if fmt == "json":
        emit(out, fmt)
    elif pr.fleet:
        from wxops.commands.campaign import fleet

        fleet.simulation(out, res, site, fmt, day)
    else:
        _network_view(out, res, pr.plan, site, fmt, day, spec)


def _write_outputs(res, by, per_start, per_activity, activity_summary, exceedance_file) -> None:
    """The per-start, per-activity, activity-summary and exceedance files asked for."""
    from wxops.activities.aggregate import activity_summary as act_summary
    from wxops.activities.aggregate import exceedance

    if per_start is not None:
        _write_table(res.per_start(), per_start, ["start", "end"])
    if per_activity is not None:
        _write_table(res.per_activity(), per_activity, ["start", "activity_start", "activity_end"])
    if activity_summary is not None:
        _write_table(act_summary(res, by=by), activity_summary, [])
    if exceedance_file is not None:
        _write_table(exceedance(res, by=by), exceedance_file, [])


#: a network's schedule as the table shows it
_SCHEDULE_DATES = [
    "activity",
    "start_p10_date",
    "start_p50_date",
    "start_p90_date",
    "end_p10_date",
    "end_p50_date",
    "end_p90_date",
]


def _network_view(out, res, net, site: str, fmt: str, day: str | None, spec) -> None:
    """A network's table or CSV: its header lines, the per-period table (or the schedule), the
    perturbed spread."""
    import pandas as pd

    from wxops.activities.starts import schedule_header, start_time_of_day

    if day is not None and fmt == "table":
        click.echo(
            schedule_header(day, res.n_starts, _censored_text(res), start_time_of_day(res.start))
        )
        for w in out["censoring_warnings"]:
            click.echo(f"  warning: {w}")
        emit(pd.DataFrame(out["schedule"])[_SCHEDULE_DATES], fmt)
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
