"""Whole-process cost of ``extremes``, ``contours`` and ``simulate`` against its parts (#25).

Goal: the process of each command on the bundled 22-year NORA10 hindcast costs at most 1.5x
``wxops --version`` (the interpreter, click and the CLI tree) plus the in-process time of the
same analysis, so the process pays for nothing the command does not need (imports, store work).

- version: a ``wxops --version`` process.
- in-process: the same command through click's ``CliRunner`` in one warm process (its modules
  imported and a first run done): the analysis and its store read alone.
- process: the command as a user runs it, ``python -m wxops.cli ...``.
- ratio: process / (version + in-process); the goal is <= 1.5.
- libraries: a process that only imports the third-party libraries the command needs
  (:data:`NEEDS`: pandas, DuckDB, tabulate and scipy.optimize/special or pydantic), less a bare
  ``python``; ``floor`` = version + libraries + in-process is the least a process can cost
  without dropping one of them, and ``process / floor`` is what wxops itself still adds.
- loaded: the heavy libraries a process of the command imported beyond :data:`NEEDS` (none).

CPU time (user + system, of the child or of the warm process) is the figure, so a loaded
machine disturbs it less; wall time is printed beside it. Each figure is the median of
``--runs`` runs (default 3). The store is built once in a temporary folder from the bundled
series (as ``wxops demo`` ingests them). The children cache their bytecode in a temporary
``PYTHONPYCACHEPREFIX`` (warmed by a first run), as an installed wxops does: with
``PYTHONDONTWRITEBYTECODE=1`` and an editable install every wxops module would be compiled
again at each start (about 0.4 s CPU more for these commands); ``--no-cache`` measures that.

Run: ``python benchmarks/compare/startup.py [--runs N] [--no-cache]``
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: the commands of #25, as a user types them after ``wxops``
COMMANDS: dict[str, list[str]] = {
    "extremes": ["extremes", "nora10"],
    "contours": ["contours", "nora10"],
    "simulate": ["simulate", "nora10", "{examples}/network_module_lift.toml"],
}
#: the third-party libraries each command needs (scipy.optimize: the GPD and Weibull fits;
#: scipy.special: the binomial tail, Phi; pydantic: the network file's validation)
NEEDS: dict[str, tuple[str, ...]] = {
    "extremes": ("pandas", "duckdb", "tabulate", "scipy.optimize", "scipy.special"),
    "contours": ("pandas", "duckdb", "tabulate", "scipy.optimize", "scipy.special"),
    "simulate": ("pandas", "duckdb", "tabulate", "pydantic.main"),
}
#: heavy libraries (or parts) that no command of :data:`COMMANDS` should load beyond NEEDS
HEAVY = ("scipy", "scipy.stats", "xarray", "matplotlib", "pydantic", "numba", "dask", "astral")
GOAL = 1.5

# The warm process: import the CLI, run each command once (imports, caches), then time `runs`
# more; prints per command the median CPU and wall seconds and the first output.
_WARM = """
import json, statistics, sys, time
from click.testing import CliRunner
import wxops.cli
cmds, runs = json.loads(sys.argv[1]), int(sys.argv[2])
out = {}
for name, args in cmds.items():
    runner = CliRunner()
    first = runner.invoke(wxops.cli.cli, args)
    assert first.exit_code == 0, (name, first.output)
    cpu, wall = [], []
    for _ in range(runs):
        t0, w0 = time.process_time(), time.perf_counter()
        r = runner.invoke(wxops.cli.cli, args)
        cpu.append(time.process_time() - t0)
        wall.append(time.perf_counter() - w0)
        assert r.exit_code == 0 and r.stdout == first.stdout, name
    out[name] = [statistics.median(cpu), statistics.median(wall), first.stdout]
print(json.dumps(out))
"""

# One run of the CLI in a process that then lists the heavy modules it loaded (on stderr).
_LOADED = """
import runpy, sys
heavy = {heavy!r}
sys.argv = ["wxops", *sys.argv[1:]]
try:
    runpy.run_module("wxops.cli", run_name="__main__")
except SystemExit:
    pass
print("LOADED " + ",".join(m for m in heavy if m in sys.modules), file=sys.stderr)
"""


def build_store(folder: Path) -> Path:
    """A store holding the bundled series (NORA10: 22 years, 3-hourly)."""
    from wxops.bundled import BUNDLED
    from wxops.weather.store import Store

    db = folder / "wxops.duckdb"
    store = Store(db)
    try:
        for b in BUNDLED:
            b.ingest(store)
    finally:
        store.close()
    return db


def process_s(args: list[str], env: dict[str, str], runs: int) -> tuple[float, float, str]:
    """Median child CPU and wall seconds of running ``args``, and the first run's stdout."""
    cpu, wall, first = [], [], None
    for _ in range(runs):
        before, w0 = os.times(), time.perf_counter()
        res = subprocess.run(args, check=True, capture_output=True, text=True, env=env)
        after = os.times()
        wall.append(time.perf_counter() - w0)
        cpu.append(
            (after.children_user - before.children_user)
            + (after.children_system - before.children_system)
        )
        first = res.stdout if first is None else first
    return statistics.median(cpu), statistics.median(wall), first or ""


def loaded_beyond_needs(py: str, name: str, args: list[str], env: dict[str, str]) -> list[str]:
    """The :data:`HEAVY` modules a process of the command loads that :data:`NEEDS` does not list."""
    res = subprocess.run(
        [py, "-c", _LOADED.format(heavy=HEAVY), *args],
        check=True,
        capture_output=True,
        text=True,
        env=env,
    )
    line = [x for x in res.stderr.splitlines() if x.startswith("LOADED ")][-1]
    mods = [m for m in line.removeprefix("LOADED ").split(",") if m]
    needed = NEEDS[name]
    # a needed "scipy.optimize" brings "scipy", a needed "pydantic.main" brings "pydantic"
    return [m for m in mods if not any(n == m or n.startswith(m + ".") for n in needed)]


def main() -> None:
    from wxops.bundled import examples_dir

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3, help="runs per figure (median)")
    parser.add_argument(
        "--no-cache",
        action="store_true",
        help="run the children in this environment as it is (e.g. PYTHONDONTWRITEBYTECODE=1)",
    )
    opts = parser.parse_args()
    runs = opts.runs
    py = sys.executable
    cmds = {k: [a.format(examples=examples_dir()) for a in v] for k, v in COMMANDS.items()}
    with tempfile.TemporaryDirectory() as tmp:
        db = build_store(Path(tmp))
        env = dict(os.environ, WXOPS_DB=str(db))
        if not opts.no_cache:
            env.pop("PYTHONDONTWRITEBYTECODE", None)
            env["PYTHONPYCACHEPREFIX"] = str(Path(tmp) / "pycache")
            for args in [["--version"], *cmds.values()]:  # warm the bytecode cache
                subprocess.run(
                    [py, "-m", "wxops.cli", *args], check=True, capture_output=True, env=env
                )
        bare, _, _ = process_s([py, "-c", "pass"], env, runs)
        v_cpu, v_wall, _ = process_s([py, "-m", "wxops.cli", "--version"], env, runs)
        warm = subprocess.run(
            [py, "-c", _WARM, json.dumps(cmds), str(runs)],
            check=True,
            capture_output=True,
            text=True,
            env=env,
        )
        inproc = json.loads(warm.stdout.strip().splitlines()[-1])
        cache = "no bytecode cache" if opts.no_cache else "bytecode cached"
        print(f"NORA10 hindcast, 22 years 3-hourly; CPU s (wall s); median of {runs} runs; {cache}")
        print(f"python -c pass: {bare:.3f};  wxops --version: {v_cpu:.3f} ({v_wall:.3f})")
        print(
            f"{'command':9s} {'in-process':>14s} {'process':>14s} {'version + in':>14s} "
            f"{'ratio':>5s} {'wall':>5s}  {'libraries':>9s} {'floor':>6s} {'/floor':>6s}  loaded"
        )
        worst = 0.0
        for name, args in cmds.items():
            p_cpu, p_wall, p_out = process_s([py, "-m", "wxops.cli", *args], env, runs)
            i_cpu, i_wall, i_out = inproc[name]
            assert p_out == i_out, f"{name}: the process printed something else than in-process"
            libs, _, _ = process_s([py, "-c", "import " + ", ".join(NEEDS[name])], env, runs)
            libs -= bare
            floor = v_cpu + libs + i_cpu
            extra = loaded_beyond_needs(py, name, args, env)
            ratio, ratio_wall = p_cpu / (v_cpu + i_cpu), p_wall / (v_wall + i_wall)
            worst = max(worst, ratio)
            print(
                f"{name:9s} {i_cpu:6.3f} ({i_wall:5.2f}) {p_cpu:6.3f} ({p_wall:5.2f}) "
                f"{v_cpu + i_cpu:6.3f} ({v_wall + i_wall:5.2f}) {ratio:5.2f} {ratio_wall:5.2f}  "
                f"{libs:9.3f} {floor:6.3f} {p_cpu / floor:6.2f}  {','.join(extra) or 'none'}"
            )
        print(
            f"worst ratio (CPU): {worst:.2f} (goal <= {GOAL}); libraries = "
            + "; ".join(f"{k}: {', '.join(v)}" for k, v in NEEDS.items())
        )


if __name__ == "__main__":
    main()
