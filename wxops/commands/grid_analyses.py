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
from typing import TYPE_CHECKING

import click

from wxops.commands import declared
from wxops.commands import persistence as site_persistence
from wxops.commands.activities_decide import DECIDE_ONLY
from wxops.commands.activities_options import network_params
from wxops.commands.activities_simulate import simulate_cmd
from wxops.commands.grid_run import RUN_OPTIONS, file_key, run
from wxops.commands.operability.site import operability_cmd
from wxops.context import AppContext, pass_app
from wxops.operability.analyses import OPERABILITY
from wxops.options import options_of, spec_options, spec_params
from wxops.output import apply_options
from wxops.weather.analyses import PERSISTENCE, WINDOWS
from wxops.weather.errors import InputError

if TYPE_CHECKING:
    from wxops.weather.analysis import AnalysisSpec

__all__ = ["ANALYSIS_COMMANDS", "FACE_REFUSED", "REFUSED", "SITE_COMMANDS"]

_ONE_DATASET = "a grid is one dataset, chosen by NAME (register another grid for another one)"
_COLUMNS = "chooses the site table's columns; the grid result (--out) holds every variable"
_PER_START = (
    "writes a file of one row per start (or activity) for one site; run the site command "
    "`wxops simulate SITE` on the points you want (`wxops ingest FILES --lat --lon`)"
)

#: the site commands' own options (not an analysis' parameters) a grid run refuses, and why
FACE_REFUSED: dict[str, str] = {
    "kind": _ONE_DATASET,
    "dataset": _ONE_DATASET,
    "all_columns": _COLUMNS,
    "view": _COLUMNS,
    "form": "Table 8-2 is a table per site; the result holds operability and downtime "
    "(fractions) per limit, method and period at every point",
}

#: per analysis not yet declared as a spec, the site command's options a grid run refuses
REFUSED: dict[str, dict[str, str]] = {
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
        "forecasts": "decisions on forecasts run per site: `wxops simulate SITE --decide-on` "
        "at the points you want",
    },
}

#: the site command whose options each grid analysis offers
SITE_COMMANDS: dict[str, click.Command] = {
    "windows": site_persistence.windows,
    "persistence": site_persistence.persistence,
    "operability": operability_cmd,
    "simulate": simulate_cmd,
    # the generic analyses' commands (wxops.commands.declared), each from its spec alone
    **{c.name.replace("-", "_"): c for c in declared.COMMANDS if c.name},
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


def _declared(spec: AnalysisSpec):
    """The grid face of a declared analysis: the spec's options (those that cannot apply per
    point refused with the spec's reason), the site command's own options refused
    (:data:`FACE_REFUSED`), then where the run goes."""
    site = SITE_COMMANDS[spec.name]
    # the site command's own options (its time span, its output format) apply to the grid
    # run too, but those of FACE_REFUSED
    face = [
        p.name
        for p in site.params
        if isinstance(p, click.Option) and p.name and p.name not in spec.names
    ]
    refuse = options_of(
        site, refuse={n: FACE_REFUSED[n] for n in face if n in FACE_REFUSED}, only=face
    )

    def deco(f):
        return spec_options(spec, grid=True)(refuse(apply_options(RUN_OPTIONS)(f)))

    return deco


@click.command("windows")
@click.argument("name")
@_declared(WINDOWS)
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
    _params, kernel = spec_params(WINDOWS, opts)
    run(app, name, "windows", kernel, kernel, opts)


@click.command("persistence")
@click.argument("name")
@_declared(PERSISTENCE)
@pass_app
def persistence(app: AppContext, name: str, **opts) -> None:
    """Persistence statistics at every point (RP-H103 8.5.2, docs/methods.md 2): tau_c_h, Nc, Weibull fits.

    The options and kernel of `wxops persistence SITE` (its CSV columns: wc_*/ws_* fits).

    \b
    Examples:
      wxops grid persistence erai --hs 1.5,2 --out p.nc
      wxops grid persistence erai --hs 2 --by month --mode interpolate --weibull censored --out p.nc
    """
    _params, kernel = spec_params(PERSISTENCE, opts)
    kernel.pop("t_prime_h")  # refused above: a per-site table
    run(app, name, "persistence", kernel, kernel, opts)


@click.command("operability")
@click.argument("name")
@_declared(OPERABILITY)
@_time_span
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
    params, kernel = spec_params(OPERABILITY, opts)
    key = kernel | {"limits": file_key(params["limit"]), "combine": params["combine"]}
    run(app, name, "operability", kernel, key, opts)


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


def _generic(spec: AnalysisSpec) -> click.Command:
    """The grid analysis of a generic spec (``grid = True``): its options, its kernel per point."""

    @pass_app
    def cmd(app: AppContext, name: str, **opts) -> None:
        _params, kernel = spec_params(spec, opts)
        run(app, name, spec.name, kernel, kernel, opts)

    f = _declared(spec)(cmd)
    f = click.argument("name")(f)
    help_text = (
        f"{spec.title[:1].upper()}{spec.title[1:]}, at every point.\n\n"
        f"The options and kernel of `wxops {spec.name.replace('_', '-')} SITE`, plus where the "
        "run goes (--out, --workers ...).\n\n\b\nExamples:\n"
        f"  wxops grid {spec.name.replace('_', '-')} erai --out {spec.name}.nc\n"
        f"  wxops grid {spec.name.replace('_', '-')} erai --by month --out {spec.name}.nc "
        "--points points.csv"
    )
    return click.command(spec.name.replace("_", "-"), help=help_text)(f)


def _generic_commands() -> list[click.Command]:
    from wxops.declared import generic_specs

    return [_generic(s) for s in generic_specs() if s.grid]


ANALYSIS_COMMANDS: list[click.Command] = [
    windows,
    persistence,
    operability,
    simulate,
    *_generic_commands(),
]
