"""CLI start-up stays light: no heavy library is imported to build `--help` or print `--version`.

Each check runs in a fresh interpreter (``sys.modules`` of the test process is full of pandas).
The CPU figures themselves are in ``benchmarks/startup.py`` (goal < 0.3 s); this pins the cause.
"""

from __future__ import annotations

import functools
import json
import subprocess
import sys
from pathlib import Path

import click

import wxops

#: libraries a command imports when it runs, never when the CLI starts
HEAVY = (
    "pandas",
    "numpy",
    "scipy",
    "duckdb",
    "xarray",
    "matplotlib",
    "tabulate",
    "pydantic",
    "dask",
    "astral",
    "cfgrib",
    "pyarrow",
)

# Import the CLI, render `wxops --help` and the help of every command and subcommand (what a
# user may ask for before any work), then report the heavy modules loaded and what was rendered.
_PROBE = """
import json, sys
import click
from click.testing import CliRunner
import wxops.cli

top = CliRunner().invoke(wxops.cli.cli, ["--help"])
helps = {}
def walk(cmd, path, parent):
    ctx = click.Context(cmd, info_name=path[-1], parent=parent)
    helps[" ".join(path)] = cmd.get_help(ctx)
    if isinstance(cmd, click.Group):
        for name in cmd.list_commands(ctx):
            walk(cmd.get_command(ctx, name), path + [name], ctx)
walk(wxops.cli.cli, ["wxops"], None)
heavy = HEAVY
print(json.dumps({"exit": top.exit_code, "help": top.output, "n": len(helps),
                  "empty": [k for k, v in helps.items() if not v.strip()],
                  "loaded": sorted(m for m in heavy if m in sys.modules)}))
""".replace("HEAVY", repr(HEAVY))


def test_help_of_every_command_imports_no_heavy_library():
    out = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, check=True)
    res = json.loads(out.stdout)
    assert res["loaded"] == [], f"imported when the CLI starts: {res['loaded']}"
    assert res["exit"] == 0 and "Usage:" in res["help"] and "persistence" in res["help"]
    assert res["n"] > 30 and res["empty"] == []  # the whole tree was rendered, not just the top


def test_version_works_without_heavy_imports():
    code = (
        "import runpy, sys\n"
        "sys.argv = ['wxops', '--version']\n"
        "try:\n"
        "    runpy.run_module('wxops.cli', run_name='__main__')\n"
        "except SystemExit as e:\n"
        "    assert e.code in (0, None), e.code\n"
        f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    version_line, loaded = out.stdout.strip().splitlines()
    assert version_line == f"wxops, version {wxops.__version__}"
    assert loaded == "[]"


def test_cli_choices_are_the_library_ones():
    # the light tuples the CLI's click.Choice options use are the very objects the library checks
    from wxops.cli import cli
    from wxops.operability import scatter
    from wxops.weather import choices, events, seasons, store, weibull

    assert store.KINDS is choices.KINDS and store.OBSERVED_KINDS is choices.OBSERVED_KINDS
    assert events.MODES is choices.MODES and weibull.METHODS is choices.WEIBULL_METHODS
    assert seasons.BY_CHOICES is choices.BY_CHOICES and scatter.BY_CHOICES is choices.BY_CHOICES
    ctx = click.Context(cli)
    persistence = cli.get_command(ctx, "persistence")
    kinds = {p.name: p for p in cli.get_command(ctx, "ingest").params}["kind"]
    opts = {p.name: p for p in persistence.params}
    assert tuple(kinds.type.choices) == store.KINDS
    assert tuple(opts["mode"].type.choices) == events.MODES
    assert tuple(opts["weibull"].type.choices) == weibull.METHODS
    assert tuple(opts["by"].type.choices) == seasons.BY_CHOICES


def test_read_result_still_importable_from_readers():
    from wxops.weather.readers import ReadResult
    from wxops.weather.readers.common import ReadResult as Common

    assert ReadResult is Common


# -- what a command pays for when it runs (#25, benchmarks/compare/startup.py) -------------------

#: command module, command function, libraries its run must not import (it does not need them)
_COMMAND_PATHS = (
    ("wxops.commands.extremes", "extremes", ("scipy.stats", "xarray", "matplotlib", "pydantic")),
    ("wxops.commands.longterm", "contours", ("scipy.stats", "xarray", "matplotlib", "pydantic")),
    ("wxops.commands.campaign.simulate", "simulate_cmd", ("scipy", "xarray", "matplotlib")),
)


def _imports(nodes, module: str) -> list[str]:
    """Modules named by the import statements among ``nodes`` (``from a import b``: a and a.b)."""
    import ast

    out = []
    for node in nodes:
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:  # relative: resolve against the importing module's package
                base = ".".join(module.split(".")[: -node.level] + ([base] if base else []))
            out += [base] + [f"{base}.{a.name}" for a in node.names]
    return out


def _module_level(tree) -> list:
    """The statements a module runs when imported (not functions, not ``if TYPE_CHECKING:``)."""
    import ast

    todo, out = list(tree.body), []
    while todo:
        node = todo.pop()
        if isinstance(node, ast.If):
            test = ast.unparse(node.test)
            todo += node.orelse if test.endswith("TYPE_CHECKING") else node.body + node.orelse
        elif isinstance(node, ast.Try):
            todo += node.body + node.orelse + node.finalbody
            todo += [s for h in node.handlers for s in h.body]
        elif isinstance(node, ast.With):
            todo += node.body
        elif isinstance(node, ast.Import | ast.ImportFrom):
            out.append(node)
    return out


def _source(name: str) -> Path | None:
    """The file of wxops module ``name``, found without importing anything but ``wxops``.

    (``find_spec`` of a.b.c imports a.b, and wxops.weather's package would bring pandas into a
    fresh test process.)
    """
    import importlib.util

    top, *rest = name.split(".")[1:] or [""]
    try:
        spec = importlib.util.find_spec(f"wxops.{top}") if top else None
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return Path(spec.origin) if spec and spec.origin and not rest else None
    base = Path(next(iter(spec.submodule_search_locations)), *rest)
    for cand in (base / "__init__.py", base.with_suffix(".py")):
        if cand.is_file():
            return cand
    return None


@functools.cache
def _imported_by(name: str) -> tuple[str, ...]:
    """What importing wxops module ``name`` imports: its packages and its module-level imports."""
    import ast

    parts = name.split(".")  # importing a.b.c runs the packages a and a.b first
    found = [".".join(parts[:i]) for i in range(1, len(parts))]
    if not name.startswith("wxops") or (path := _source(name)) is None:
        return tuple(found)
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return tuple(found + _imports(_module_level(tree), name))


def _closure(seeds: list[str]) -> dict[str, str]:
    """Every module imported when ``seeds`` are, following wxops' module-level imports.

    Returns module -> the wxops module that imports it (for the failure message).
    """
    seen: dict[str, str] = {s: "(command)" for s in seeds}
    todo = list(seeds)
    while todo:
        name = todo.pop()
        for mod in _imported_by(name) if name.startswith("wxops") else ():
            if mod not in seen:
                seen[mod] = name
                todo.append(mod)
    return seen


def test_extremes_contours_simulate_import_only_what_they_need():
    # Static, so it costs no process: the modules a run of each command imports (the imports in
    # the command's body, then the module-level imports of wxops modules, transitively) hold
    # none of the libraries it does not need. scipy.stats alone was 0.6 s CPU of `extremes`
    # and `contours` (the GEV fit imports it where it runs).
    import ast
    import importlib.util

    for module, func, banned in _COMMAND_PATHS:
        path = importlib.util.find_spec(module).origin
        tree = ast.parse(Path(path).read_text(encoding="utf-8"))
        (fn,) = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == func]
        seeds = [module, "wxops.weather.store"] + _imports(ast.walk(fn), module)
        reached = _closure(seeds)
        bad = {
            m: reached[m] for m in reached if any(m == b or m.startswith(b + ".") for b in banned)
        }
        assert not bad, f"{func}: imports {bad} (module: imported by)"
        assert "wxops.weather.store" in reached and len(reached) > 10  # the walk did walk


def test_binomial_tail_and_normal_match_scipy_stats_bit_for_bit():
    # extremes_warnings and longterm use scipy.special's kernels instead of scipy.stats (see
    # above): the very functions binom.sf and norm call, so the results are unchanged.
    import numpy as np
    from scipy import special, stats

    p = np.concatenate([np.linspace(0, 1, 201), [1 / 12, 0.25, 1 / 3]])
    for n in (10, 11, 22, 37, 64, 150):
        k_top = np.arange(0, n + 1)[:, None]  # P(K >= k_top), as _second_population asks
        ours = np.where(k_top > 0, special.betainc(np.maximum(k_top, 1), n - k_top + 1, p), 1.0)
        assert np.array_equal(ours, stats.binom.sf(k_top - 1, n, p))
    x = np.concatenate([np.linspace(-9, 9, 1001), [-np.inf, np.inf, np.nan]])
    q = np.concatenate([np.linspace(0, 1, 1001), [1e-300, 1e-12, np.nan]])
    assert np.array_equal(special.ndtr(x), stats.norm.cdf(x), equal_nan=True)
    assert np.array_equal(special.ndtr(-x), stats.norm.sf(x), equal_nan=True)
    assert np.array_equal(special.ndtri(q), stats.norm.ppf(q), equal_nan=True)
    inner = (q > 0) & (q < 1)  # -ndtri(q) is -0.0 where isf gives 0.0 (q = 0.5): same value
    assert np.array_equal(-special.ndtri(q[inner]), stats.norm.isf(q[inner]))
