"""``wxops grid windows|persistence|operability|simulate``: the site commands' options, per point.

Each grid analysis takes the options of its analysis' declaration
(:func:`wxops.options.spec_options`: the same names, help, validation and defaults as the
site command), checks them as the site command does (:func:`wxops.options.spec_params`) and
runs the kernel the site command calls at every point (docs/methods.md 12). An option that
cannot apply per point is still known here and refused with the reason, never silently
ignored: a parameter's with its :attr:`~wxops.weather.analysis.Param.grid` reason, the site
command's own (its dataset, its table's columns, its per-site files) with
:data:`FACE_REFUSED`'s; ``tests/test_grid_options.py`` checks both against the site commands.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from wxops.activities.analyses import SIMULATE
from wxops.commands import declared
from wxops.commands import persistence as site_persistence
from wxops.commands.campaign.decide import DECIDE_ONLY
from wxops.commands.campaign.options import plan_argument
from wxops.commands.campaign.simulate import simulate_cmd
from wxops.commands.grid_run import RUN_OPTIONS, file_key, run
from wxops.commands.operability.site import operability_cmd
from wxops.commands.series import _time_span_options
from wxops.context import AppContext, pass_app
from wxops.operability.analyses import OPERABILITY
from wxops.options import refuse_options, spec_options, spec_params
from wxops.output import apply_options, format_option
from wxops.weather.analyses import PERSISTENCE, WINDOWS
from wxops.weather.errors import InputError

if TYPE_CHECKING:
    from wxops.weather.analysis import AnalysisSpec

__all__ = ["ANALYSIS_COMMANDS", "FACE_REFUSED", "SITE_COMMANDS"]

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
    "per_start": _PER_START,
    "per_activity": _PER_START,
    "activity_summary": _PER_START,
    "exceedance_file": _PER_START,
    "decide_on": "decisions on forecasts run per site: `wxops simulate SITE --decide-on` "
    "at the points you want",
    "forecasts": "decisions on forecasts run per site: `wxops simulate SITE --decide-on` "
    "at the points you want",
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

#: the site command's own options a grid run takes as they are: where the series is cut
#: (every grid analysis has them, whether its site command has or not) and the summary's format
_FACE_APPLIES = {"start", "end", "fmt"}


def _grid_command(spec: AnalysisSpec, *arguments: Any, help: str | None = None):
    """The grid command of a declared analysis (``wxops grid NAME_OF_SPEC``): the argument
    ``NAME`` (the grid), then ``arguments``, the spec's options (those that cannot apply per
    point refused with :attr:`Param.grid`'s reason), the site command's own options refused
    (:data:`FACE_REFUSED`) or taken as they are (:data:`_FACE_APPLIES`), then where the run
    goes; the command gets the app first. A site option in neither list is an error here, at
    import (never ignored). ``help``: the command's help [default: its docstring]."""
    site = SITE_COMMANDS[spec.name]
    # the rest of simulate's --decide-on group stays with the site command (its --workers
    # run realisations, not grid blocks): not offered at all
    face = (
        {p.name for p in site.params if isinstance(p, click.Option) and p.name and p.name != "help"}
        - set(spec.names)
        - DECIDE_ONLY
    )
    unknown = face - set(FACE_REFUSED) - _FACE_APPLIES
    if unknown:
        raise ValueError(
            f"grid {spec.name}: site options {sorted(unknown)} neither taken nor refused"
        )
    refuse = refuse_options(site, {n: why for n, why in FACE_REFUSED.items() if n in face})

    def deco(f):
        f = format_option(_time_span_options(apply_options(RUN_OPTIONS)(pass_app(f))))
        f = apply_options([click.argument("name"), *arguments])(
            spec_options(spec, grid=True)(refuse(f))
        )
        return click.command(spec.name.replace("_", "-"), help=help)(f)

    return deco


@_grid_command(WINDOWS)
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


@_grid_command(PERSISTENCE)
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


@_grid_command(OPERABILITY)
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


@_grid_command(SIMULATE, plan_argument)
def simulate(app: AppContext, name: str, network_file: Path, **opts) -> None:
    """An activity network simulated from every start at every point (RP-H103 8.5.3, docs/methods.md 6).

    The options and kernel of `wxops simulate SITE NETWORK.toml`: per start
    period n, mean_h, p10_h .. p90_h, wow_*.

    \b
    Examples:
      wxops grid simulate erai data/examples/network_module_lift.toml --by month --out s.nc
      wxops grid simulate erai lift.toml --alpha os-h101-4-1 --gaps unworkable --out s.nc
    """
    from wxops.activities.campaign import fleet_plan, load_plan, plan_deadline

    params, kernel = spec_params(SIMULATE, opts)
    plan = load_plan(network_file)
    if fleet_plan(plan):
        raise InputError(
            f"{network_file}: a fleet campaign ([[vessel]] tables) runs per site only; "
            "`wxops grid simulate` takes an activity network"
        )
    for refused in SIMULATE.grid_refused():  # refused above (Param.grid): per-site outputs
        kernel.pop(refused)
    kernel["network"] = plan
    kernel["deadline_h"] = plan_deadline(plan, kernel["deadline_h"])
    key = kernel | {"network": file_key([network_file]), "alpha": params["alpha"]}
    run(app, name, "simulate", kernel, key, opts)


def _generic(spec: AnalysisSpec) -> click.Command:
    """The grid analysis of a generic spec (``grid = True``): its options, its kernel per point."""

    help_text = (
        f"{spec.title[:1].upper()}{spec.title[1:]}, at every point.\n\n"
        f"The options and kernel of `wxops {spec.name.replace('_', '-')} SITE`, plus where the "
        "run goes (--out, --workers ...).\n\n\b\nExamples:\n"
        f"  wxops grid {spec.name.replace('_', '-')} erai --out {spec.name}.nc\n"
        f"  wxops grid {spec.name.replace('_', '-')} erai --by month --out {spec.name}.nc "
        "--points points.csv"
    )

    @_grid_command(spec, help=help_text)
    def cmd(app: AppContext, name: str, **opts) -> None:
        _params, kernel = spec_params(spec, opts)
        run(app, name, spec.name, kernel, kernel, opts)

    return cmd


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
