"""The grid analyses offer the site commands' options (issues 11, 17; docs/methods.md 12).

Walks the click parameters of each ``wxops grid ANALYSIS`` and of its site command and
compares every option: names (and aliases), type and its bounds, default, help, flags.
The site-only options are listed here, each with the reason it cannot apply per point;
they must still be known to the grid command and refused with that reason (exit 2),
not ignored and not "no such option". The grid-only options are where the run goes.
"""

from __future__ import annotations

from typing import Any

import click
import pytest
from click.testing import CliRunner

from wxops.cli import cli
from wxops.commands import grid_analyses, persistence
from wxops.commands.campaign.decide import DECIDE_ONLY
from wxops.commands.campaign.simulate import simulate_cmd
from wxops.commands.operability.site import operability_cmd
from wxops.params import Float, FloatList, OutputFile

SITE = {
    "windows": persistence.windows,
    "persistence": persistence.persistence,
    "operability": operability_cmd,
    "simulate": simulate_cmd,
}
GRID = {c.name: c for c in grid_analyses.ANALYSIS_COMMANDS}

# a grid is one dataset (registered under NAME): no --kind / --dataset to choose within a site
ONE_DATASET = {"kind", "dataset"}
SITE_ONLY = {
    # table layout of the site's printed table; the grid result holds every variable
    "windows": ONE_DATASET | {"all_columns"},
    # --t-prime: a second table per criterion x period x t', not a value per point
    "persistence": ONE_DATASET | {"all_columns", "view", "t_prime_h"},
    # --form 8-2: a per-site table (the grid has operability and downtime per point)
    "operability": ONE_DATASET | {"form"},
    # per-start / per-activity files, schedules and perturbed re-runs are per-site outputs
    "simulate": ONE_DATASET
    | {
        "perturb",
        "per_start",
        "per_activity",
        "schedule",
        "activity_summary",
        "exceedance_file",
        "forecasts",
    },
}
# the rest of the --decide-on group (docs/methods.md 13) is not copied at all: a site's own
# (its --workers/--scheduler run realisations, not grid blocks)
NOT_COPIED = {"simulate": set(DECIDE_ONLY)}
RUN = {"out", "points_file", "workers", "scheduler", "chunks", "progress"}
GRID_ONLY = {
    "windows": RUN,
    "persistence": RUN,
    # the site commands take the whole series; a grid run may take a span (as windows does)
    "operability": RUN | {"start", "end"},
    "simulate": RUN | {"start", "end"},
}


def _state(obj: Any) -> Any:
    """A comparable picture of a value: classes by name, objects by their attributes."""
    if isinstance(obj, click.ParamType):  # equal types, not the same object
        return {"class": type(obj).__name__, **{k: _state(v) for k, v in vars(obj).items()}}
    if isinstance(obj, (list, tuple)):
        return [_state(x) for x in obj]
    if isinstance(obj, dict):
        return {k: _state(v) for k, v in obj.items()}
    if hasattr(obj, "__dict__") and not callable(obj):
        return {"class": type(obj).__name__, **{k: _state(v) for k, v in vars(obj).items()}}
    return obj


def _describe(p: click.Parameter) -> dict[str, Any]:
    info = p.to_info_dict()
    info["class"] = type(p).__name__
    info["type_state"] = _state(p.type)
    info["show_default"] = getattr(p, "show_default", None)
    info["metavar"] = p.metavar
    return info


def _options(cmd: click.Command) -> dict[str, click.Option]:
    return {p.name: p for p in cmd.params if isinstance(p, click.Option) and p.name != "help"}


@pytest.mark.parametrize("analysis", list(SITE))
def test_grid_offers_every_site_option_with_the_same_definition(analysis):
    site, grid = _options(SITE[analysis]), _options(GRID[analysis])
    for name in NOT_COPIED.get(analysis, ()):
        site.pop(name)
    offered = set(site) - SITE_ONLY[analysis]
    assert SITE_ONLY[analysis] <= set(site), "a listed site-only option is gone from the site"
    for name in sorted(offered):
        assert name in grid, f"grid {analysis} lacks --{name} of the site command"
        assert _describe(grid[name]) == _describe(site[name]), name
        assert not grid[name].hidden
    assert set(grid) - set(site) == GRID_ONLY[analysis]
    for name in SITE_ONLY[analysis]:  # known, hidden, refused when given (next test)
        assert grid[name].hidden and not grid[name].expose_value
    # the refusals the grid states are this list
    assert set(_refused(analysis)) == SITE_ONLY[analysis]


def _refused(analysis: str) -> dict[str, str]:
    """Option -> the reason the grid gives: the analysis' spec (``Param.grid``) and the site
    command's own options (``FACE_REFUSED``)."""
    from wxops.declared import specs

    own = {n: r for n, r in grid_analyses.FACE_REFUSED.items() if n in _options(SITE[analysis])}
    return specs()[analysis].grid_refused() | own


def _value(p: click.Option) -> list[str]:
    flag = max(p.opts, key=len)
    if p.is_flag:
        return [flag]
    if isinstance(p.type, click.Choice):
        return [flag, str(p.type.choices[0])]
    if isinstance(p.type, (Float, FloatList)):
        return [flag, "12"]
    if isinstance(p.type, OutputFile):
        return [flag, "x.csv"]
    return [flag, "x"]


REQUIRED = {
    "windows": ["g", "--hs", "2", "--durations", "6"],
    "persistence": ["g", "--hs", "2"],
    "operability": ["g", "--limit", "wind_speed_max=12"],
    "simulate": ["g", "n.toml"],
}


@pytest.mark.parametrize("analysis,name", [(a, n) for a in SITE_ONLY for n in sorted(SITE_ONLY[a])])
def test_site_only_options_are_refused_with_the_reason(analysis, name, tmp_path):
    p = _options(GRID[analysis])[name]
    args = ["--db", str(tmp_path / "w.duckdb"), "grid", analysis, *REQUIRED[analysis]]
    res = CliRunner().invoke(cli, [*args, "--out", str(tmp_path / "x.nc"), *_value(p)])
    assert res.exit_code == 2, res.output
    assert f"{max(p.opts, key=len)} does not apply here: " in res.output
    assert _refused(analysis)[name] in " ".join(res.output.split())
    assert not (tmp_path / "w.duckdb").exists()  # refused while parsing, before any work


@pytest.mark.parametrize(
    "site_args,grid_args",
    [
        (["windows", "s", "--hs", "2"], ["grid", "windows", "g", "--hs", "2"]),
        (["persistence", "s", "--hs", "2"], ["grid", "persistence", "g", "--hs", "2"]),
    ],
)
def test_the_same_validation_and_rules(site_args, grid_args, tmp_path):
    """The same bad values and option rules give the same error on the site and the grid."""
    run = CliRunner()
    db = ["--db", str(tmp_path / "w.duckdb")]
    for extra in (["--max-gap-h", "nan"], ["--season", "s=Apr-Sep"], ["--hs", "1,-1"]):
        durs = ["--durations", "6"] if "windows" in site_args else []
        a = run.invoke(cli, [*db, *site_args, *durs, *extra])
        b = run.invoke(cli, [*db, *grid_args, *durs, "--out", str(tmp_path / "x.nc"), *extra])
        assert a.exit_code == b.exit_code != 0, (a.output, b.output)
        last = [line for line in a.output.splitlines() if line.strip()][-1]
        assert last in b.output


def test_a_site_option_no_kernel_takes_is_a_loud_error():
    """A site option added later and neither passed on nor refused is never silently ignored."""
    from wxops.commands.grid_run import run

    with pytest.raises(RuntimeError, match=r"grid windows: options \['new_option'\] reach no"):
        run(None, "g", "windows", {}, {}, {"new_option": 1, "out": None})
