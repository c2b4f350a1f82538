"""weather/extremes.py after the split: old import paths, one object per name, import direction.

The extreme-value code was split by concept (GPD, GEV, Weibull-3P, the group's fitted model,
periods and blocks, one group's fit, warnings, record length, diagnostics, the result);
``wxops.weather.extremes`` keeps the orchestration (under 400 lines too) and stays the public
façade: every name it had is importable there and is the very object of its new home (a
re-export, not a copy).
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
WEATHER = ROOT / "weather"

# name -> new home (wxops.weather.<home>); public names first, then the moved private helpers
MOVED = {
    "MAIN_COLUMNS": "extremes_result",
    "ExtremesResult": "extremes_result",
    "ExtremesWarning": "extremes_warnings",
    "GroupFit": "extremes_groups",
    "auto_quantile": "extremes_periods",
    "block_maxima": "extremes_periods",
    "sector_names": "extremes_periods",
    "read_event_list": "extremes_populations",
    "decluster_peaks": "extremes_gpd",
    "fit_gpd": "extremes_gpd",
    "gpd_return_level": "extremes_gpd",
    "fit_gev": "extremes_gev",
    "fit_weibull3": "extremes_weibull3",
    "record_length_warning": "extremes_record",
    "years_text": "extremes_record",
    "threshold_diagnostics": "extremes_diagnostics",
}
MOVED_PRIVATE = {
    "MIN_BLOCK_COVERAGE": "extremes_periods",
    "_DAYS_IN_MONTH": "extremes_periods",
    "_Group": "extremes_periods",
    "_is_partition": "extremes_periods",
    "_year_fraction": "extremes_periods",
    "_PHI": "extremes_gpd",
    "_profile_ll": "extremes_gpd",
    "_fit_gpd": "extremes_gpd",
    "_gev_nll": "extremes_gev",
    "_gev_derivatives": "extremes_gev",
    "_gev_fit_rows": "extremes_gev",
    "_W3_RESOLUTION": "extremes_weibull3",
    "_w3_profile": "extremes_weibull3",
    "_fit_w3_rows": "extremes_weibull3",
    "_w3_boot": "extremes_weibull3",
    "_solve": "extremes_groups",
    "_combined": "extremes_groups",
    "_values": "extremes_groups",
    "_fit_group": "extremes_fit_group",
    "_second_population": "extremes_warnings",
    "_record_max_warning": "extremes_warnings",
    "_method_text": "extremes_result",
}
#: the façade's __all__ before the split (it may grow, never lose a name)
ALL_BEFORE = {
    "DEFAULT_RETURN_PERIODS",
    "MAX_BOOT",
    "MAIN_COLUMNS",
    "METHOD_CHOICES",
    "ExtremesResult",
    "ExtremesWarning",
    "GroupFit",
    "auto_quantile",
    "block_maxima",
    "check_n_boot",
    "decluster_peaks",
    "fit_extremes",
    "fit_gev",
    "fit_gpd",
    "fit_weibull3",
    "gpd_return_level",
    "record_length_warning",
    "return_levels",
    "sector_names",
    "threshold_diagnostics",
    "years_text",
}
#: the modules that fit a distribution: they import no other extremes module
FITS = ("extremes_gpd", "extremes_gev", "extremes_weibull3")
NEW_MODULES = sorted(p.stem for p in WEATHER.glob("extremes_*.py"))
MAX_LINES = 400


def _extremes_imports(stem: str) -> set[str]:
    """The ``wxops.weather.extremes*`` modules that ``weather/<stem>.py`` imports (any depth)."""
    out = set()
    for node in ast.walk(ast.parse((WEATHER / f"{stem}.py").read_text())):
        names = []
        if isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        out |= {n.split(".")[2] for n in names if n.startswith("wxops.weather.extremes")}
    return out


def test_the_new_modules_are_the_ones_pinned_here():
    assert set(NEW_MODULES) == set(MOVED.values()) | set(MOVED_PRIVATE.values())


def test_public_names_stay_importable_and_are_their_homes_objects():
    ex = importlib.import_module("wxops.weather.extremes")
    assert set(ex.__all__) >= ALL_BEFORE
    for name in ex.__all__:
        assert hasattr(ex, name), f"wxops.weather.extremes.{name}"
    for name, home in MOVED.items():
        new = importlib.import_module(f"wxops.weather.{home}")
        assert name in ex.__all__, f"{name} left the __all__ of extremes"
        assert name in new.__all__, f"{name} is not in the __all__ of {home}"
        assert getattr(ex, name) is getattr(new, name), f"extremes.{name} is not {home}.{name}"


@pytest.mark.parametrize("name", sorted(MOVED_PRIVATE))
def test_moved_helpers_stay_importable_from_the_old_path(name: str):
    ex = importlib.import_module("wxops.weather.extremes")
    new = importlib.import_module(f"wxops.weather.{MOVED_PRIVATE[name]}")
    assert getattr(ex, name) is getattr(new, name)


@pytest.mark.parametrize("stem", ["extremes", *NEW_MODULES])
def test_new_modules_are_small(stem: str):
    n = len((WEATHER / f"{stem}.py").read_text().splitlines())
    assert n < MAX_LINES, f"weather/{stem}.py has {n} lines"


def test_import_direction_fits_below_orchestration_no_cycles():
    graph = {stem: _extremes_imports(stem) for stem in NEW_MODULES}
    # nothing below the façade imports the orchestration module
    assert {s: g for s, g in graph.items() if "extremes" in g} == {}
    # the distribution fits stand alone
    assert {s: graph[s] for s in FITS if graph[s]} == {}
    # no cycles: every module can be placed after the ones it imports
    placed: list[str] = []
    todo = dict(graph)
    while todo:
        ready = [s for s, deps in todo.items() if deps <= set(placed)]
        assert ready, f"import cycle among {sorted(todo)}"
        placed += sorted(ready)
        for s in ready:
            del todo[s]
    assert set(_extremes_imports("extremes")) <= set(NEW_MODULES)
