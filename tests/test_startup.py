"""CLI start-up stays light: no heavy library is imported to build `--help` or print `--version`.

Each check runs in a fresh interpreter (``sys.modules`` of the test process is full of pandas).
The CPU figures themselves are in ``benchmarks/startup.py`` (goal < 0.3 s); this pins the cause.
"""

from __future__ import annotations

import json
import subprocess
import sys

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
