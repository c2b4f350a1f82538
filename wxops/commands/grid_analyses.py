"""``wxops grid windows|persistence|operability|simulate``: the site commands' options, per point.

Each grid analysis takes the options of its site command itself (:func:`wxops.options.options_of`
copies that command's click options: one definition, the same names, help, validation and
defaults), parses them with the site command's own helpers, and runs the kernel the site
command calls at every point (docs/methods.md 12). A site option that cannot apply per point
is still known here and refused with the reason (:data:`REFUSED`), never silently ignored;
``tests/test_grid_options.py`` checks both lists against the site commands.
"""

from __future__ import annotations

from pathlib import Path

import click

from wxops.commands import persistence as site_persistence
from wxops.commands.activities_decide import DECIDE_ONLY
from wxops.commands.activities_options import network_params
from wxops.commands.activities_simulate import simulate_cmd
from wxops.commands.grid_run import RUN_OPTIONS, file_key, run
from wxops.commands.operability_options import parse_gamma
from wxops.commands.operability_site import operability_cmd, operability_criteria
from wxops.context import AppContext, pass_app
from wxops.options import options_of, refuse_unused
from wxops.output import apply_options
from wxops.weather.errors import InputError

__all__ = ["ANALYSIS_COMMANDS", "REFUSED", "SITE_COMMANDS"]

_ONE_DATASET = "a grid is one dataset, chosen by NAME (register another grid for another one)"
_COLUMNS = "chooses the site table's columns; the grid result (--out) holds every variable"
_PER_START = (
    "writes a file of one row per start (or activity) for one site; run the site command "
    "`wxops simulate SITE` on the points you want (`wxops ingest FILES --lat --lon`)"
)

#: per analysis, the site command's options a grid run refuses, and why
REFUSED: dict[str, dict[str, str]] = {
    "windows": {"all_columns": _COLUMNS, "kind": _ONE_DATASET, "dataset": _ONE_DATASET},
    "persistence": {
        "t_prime": "the RP-H103 8.5.2.5-6 functions at t' are a second table per criterion and "
        "period, not a value per point; run `wxops persistence SITE --t-prime` at a point",
        "view": _COLUMNS,
        "all_columns": _COLUMNS,
        "kind": _ONE_DATASET,
        "dataset": _ONE_DATASET,
    },
    "operability": {
        "form": "Table 8-2 is a table per site; the result holds operability and downtime "
        "(fractions) per limit, method and period at every point",
        "kind": _ONE_DATASET,
        "dataset": _ONE_DATASET,
    },
    "simulate": {
        "perturb_text": "repeats the whole simulation N times; run `wxops simulate SITE "
        "--perturb` on the points you want",
        "per_start": _PER_START,
        "per_activity": _PER_START,
        "activity_summary": _PER_START,
        "exceedance_file": _PER_START,
        "schedule_day": "a schedule is a table of activities for one site, not a value per "
        "point; run `wxops simulate SITE --schedule` at a point",
        "kind": _ONE_DATASET,
        "dataset": _ONE_DATASET,
        "decide_on": "decisions on forecasts run per site: `wxops simulate SITE --decide-on` "
        "at the points you want",
    },
}

#: the site command whose options each grid analysis offers
SITE_COMMANDS: dict[str, click.Command] = {
    "windows": site_persistence.windows,
    "persistence": site_persistence.persistence,
    "operability": operability_cmd,
    "simulate": simulate_cmd,
}

# the time span of the run, as `wxops windows SITE --start/--end` takes it (every analysis)
_time_span = options_of(site_persistence.windows, only=("start", "end"))


def _site_options(analysis: str):
    """The site command's options (those in :data:`REFUSED` hidden and refused when given)."""
    cmd = SITE_COMMANDS[analysis]
    # the --decide-on group stays with the site command (its other options, --workers
    # among them, are not copied: only --decide-on itself, refused)
    only = [
        p.name
        for p in cmd.params
        if isinstance(p, click.Option) and p.name and p.name not in DECIDE_ONLY
    ]
    return options_of(cmd, refuse=REFUSED[analysis], only=only)


def _refuse_seasons(by: str) -> None:
    # the site commands' rule for --season (windows, persistence)
    refuse_unused({"seasons": None if by == "season" else "only applies with --by season"})


@click.command("windows")
@click.argument("name")
@_site_options("windows")
@apply_options(RUN_OPTIONS)
@pass_app
def windows(app: AppContext, name: str, **opts) -> None:
    """Weather windows at every point (docs/methods.md 2.5): p_window, waits, n_windows per period.

    The options and kernel of `wxops windows SITE`, plus where the run goes (--out, --workers ...).

    \b
    Examples:
      wxops grid windows erai --hs 2 --durations 24,48 --by month --out w.nc
      wxops grid windows nsea --hs 1,1.5,2 --durations 24 --by season --season summer=Apr-Sep \\
          --season winter=Oct-Mar --out w.nc --points w.parquet --workers 8
    """
    from wxops.weather.windows import parse_durations

    _refuse_seasons(opts["by"])
    params = {
        "criteria": site_persistence._criteria(opts.pop("hs"), opts.pop("criterion")),
        "durations_h": parse_durations(opts.pop("durations")),
        "by": opts.pop("by"),
        "seasons": list(opts.pop("seasons")) or None,
        "max_gap_h": opts.pop("max_gap_h"),
    }
    run(app, name, "windows", params, params, opts)


@click.command("persistence")
@click.argument("name")
@_site_options("persistence")
@apply_options(RUN_OPTIONS)
@pass_app
def persistence(app: AppContext, name: str, **opts) -> None:
    """Persistence statistics at every point (RP-H103 8.5.2, docs/methods.md 2): tau_c_h, Nc, Weibull fits.

    The options and kernel of `wxops persistence SITE` (its CSV columns: wc_*/ws_* fits).

    \b
    Examples:
      wxops grid persistence erai --hs 1.5,2 --out p.nc
      wxops grid persistence erai --hs 2 --by month --mode interpolate --weibull censored --out p.nc
    """
    _refuse_seasons(opts["by"])
    params = {
        "criteria": site_persistence._criteria(opts.pop("hs"), opts.pop("criterion")),
        "by": opts.pop("by"),
        "seasons": list(opts.pop("seasons")) or None,
        "mode": opts.pop("mode"),
        "max_gap_h": opts.pop("max_gap_h"),
        "weibull": opts.pop("weibull"),
    }
    run(app, name, "persistence", params, params, opts)


@click.command("operability")
@click.argument("name")
@_site_options("operability")
@_time_span
@apply_options(RUN_OPTIONS)
@pass_app
def operability(app: AppContext, name: str, **opts) -> None:
    """Operability (fraction 0-1) at every point for limiting-Hs tables (docs/methods.md 5).

    The options and kernel of `wxops operability SITE`.

    \b
    Examples:
      wxops grid operability erai --limit data/examples/limit_crane_tip.csv --out op.nc
      wxops grid operability erai --limit crane.csv --limit wind_speed_max=15 --combine \\
          --method series --out op.nc
    """
    limit_files, combine = opts.pop("limit_files"), opts.pop("combine")
    params = {
        "limits": operability_criteria(limit_files, combine, opts["method"]),
        "by": opts.pop("by"),
        "method": opts.pop("method"),
        "hs_step": opts.pop("hs_step"),
        "t_step": opts.pop("t_step"),
        "cell": opts.pop("cell"),
        "heading_deg": opts.pop("heading_deg"),
        "gamma": parse_gamma(opts.pop("gamma")),
    }
    key = params | {"limits": file_key(limit_files), "combine": combine}
    run(app, name, "operability", params, key, opts)


@click.command("simulate")
@click.argument("name")
@click.argument(
    "network_file", metavar="NETWORK.toml", type=click.Path(dir_okay=False, path_type=Path)
)
@_site_options("simulate")
@_time_span
@apply_options(RUN_OPTIONS)
@pass_app
def simulate(app: AppContext, name: str, network_file: Path, **opts) -> None:
    """An activity network simulated from every start at every point (RP-H103 8.5.3, docs/methods.md 6).

    The options and kernel of `wxops simulate SITE NETWORK.toml`: per start
    period n, mean_h, p10_h .. p90_h, wow_*.

    \b
    Examples:
      wxops grid simulate erai data/examples/network_module_lift.toml --by month --out s.nc
      wxops grid simulate erai lift.toml --alpha os-h101-4-1 --gaps unworkable --out s.nc
    """
    from wxops.activities.fleet.io import is_fleet_file

    if is_fleet_file(network_file):
        raise InputError(
            f"{network_file}: a fleet campaign ([[vessel]] tables) runs per site only; "
            "`wxops grid simulate` takes an activity network"
        )
    alpha_text, standard = opts.pop("alpha_text"), opts.pop("standard")
    net, alpha, deadline_h = network_params(
        network_file, alpha_text, standard, opts.pop("deadline_h")
    )
    params = {
        "network": net,
        "starts": opts.pop("starts"),
        "start_months": opts.pop("start_months"),
        "by": opts.pop("by"),
        "deadline_h": deadline_h,
        "alpha": alpha,
        "max_gap_h": opts.pop("max_gap_h"),
        "standard": standard,
        "gaps": opts.pop("gaps"),
    }
    key = params | {"network": file_key([network_file]), "alpha": alpha_text}
    run(app, name, "simulate", params, key, opts)


ANALYSIS_COMMANDS: list[click.Command] = [windows, persistence, operability, simulate]
