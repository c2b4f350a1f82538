"""CLI start-up: CPU time of `wxops --version` and `wxops --help` (goal: under 0.3 s each).

The reference in the same run is the start-up as it was before lazy loading: a process that
imports the libraries the command modules used to pull in at import time (click, duckdb,
numpy, pandas, pydantic and scipy's stats/optimize/special, as listed by ``sys.modules`` after
``import wxops.cli`` at commit 6a92b0e). It names the libraries rather than the wxops modules,
so it stays the old cost however the modules change. CPU time (user + system of the child) is
used rather than wall time, so a loaded machine disturbs the figure less; each figure is the
median of 7 runs. The script also lists the heavy libraries a ``--help`` process imports
(none, since the start-up work; ``tests/test_startup.py`` pins that).

Run: ``python benchmarks/startup.py``
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys

RUNS = 7
EAGER = "import click, duckdb, numpy, pandas, pydantic, scipy.optimize, scipy.special, scipy.stats"
#: libraries that must not load when the CLI starts (the commands import them when they run)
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
LOADED = (
    "import sys, click.testing, wxops.cli\n"
    "click.testing.CliRunner().invoke(wxops.cli.cli, ['--help'])\n"
    f"print(','.join(m for m in {HEAVY!r} if m in sys.modules))"
)


def cpu_s(args: list[str]) -> float:
    """Median child CPU seconds of running ``args``."""
    times = []
    for _ in range(RUNS):
        before = os.times()
        subprocess.run(args, check=True, capture_output=True)
        after = os.times()
        times.append(
            (after.children_user - before.children_user)
            + (after.children_system - before.children_system)
        )
    return statistics.median(times)


def main() -> None:
    py = sys.executable
    base = cpu_s([py, "-c", "pass"])
    version = cpu_s([py, "-m", "wxops.cli", "--version"])
    helps = cpu_s([py, "-m", "wxops.cli", "--help"])
    sub_help = cpu_s([py, "-m", "wxops.cli", "persistence", "--help"])
    eager = cpu_s([py, "-c", EAGER])
    loaded = subprocess.run(
        [py, "-c", LOADED], check=True, capture_output=True, text=True
    ).stdout.strip()
    print(f"python itself:              {base:.3f} s CPU")
    print(f"wxops --version:            {version:.3f} s CPU (goal < 0.3 s)")
    print(f"wxops --help:               {helps:.3f} s CPU (goal < 0.3 s)")
    print(f"wxops persistence --help:   {sub_help:.3f} s CPU")
    print(
        f"eager imports (reference):  {eager:.3f} s CPU (the start-up before; the issue measured 0.85 s)"
    )
    print(f"ratio reference / --version: {eager / version:.1f}x, / --help: {eager / helps:.1f}x")
    print(f"heavy libraries loaded by --help: {loaded or 'none'}")


if __name__ == "__main__":
    main()
