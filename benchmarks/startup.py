"""CLI start-up: CPU time of `wxops --version` and `wxops --help` (goal: under 0.3 s each).

The reference in the same run is the start-up as it was before lazy loading: a process that
imports every command module and the libraries they pulled in at import time (pandas, duckdb,
numpy, matplotlib's pyplot is not among them). CPU time (user + system of the child) is used
rather than wall time, so a loaded machine disturbs the figure less. Each is the median of 7 runs.

Run: ``python benchmarks/startup.py``
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys

RUNS = 7
EAGER = ("import pandas, duckdb, numpy, tabulate, click; import wxops.weather.store; "
         "import wxops.commands.persistence, wxops.commands.activities, wxops.commands.forecast, "
         "wxops.commands.operability, wxops.commands.data, wxops.commands.report, "
         "wxops.commands.service")


def cpu_s(args: list[str]) -> float:
    """Median child CPU seconds of running ``args``."""
    times = []
    for _ in range(RUNS):
        before = os.times()
        subprocess.run(args, check=True, capture_output=True)
        after = os.times()
        times.append((after.children_user - before.children_user)
                     + (after.children_system - before.children_system))
    return statistics.median(times)


def main() -> None:
    py = sys.executable
    base = cpu_s([py, "-c", "pass"])
    version = cpu_s([py, "-m", "wxops.cli", "--version"])
    helps = cpu_s([py, "-m", "wxops.cli", "--help"])
    eager = cpu_s([py, "-c", EAGER])
    print(f"python itself:        {base:.3f} s CPU")
    print(f"wxops --version:      {version:.3f} s CPU (goal < 0.3 s)")
    print(f"wxops --help:         {helps:.3f} s CPU (goal < 0.3 s)")
    print(f"eager imports (ref.): {eager:.3f} s CPU; the issue measured 0.85 s")
    print(f"ratio reference / --version: {eager / version:.1f}x, / --help: {eager / helps:.1f}x")


if __name__ == "__main__":
    main()
