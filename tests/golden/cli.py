"""The CLI's JSON and CSV outputs on the bundled data, byte for byte.

``python tests/golden/cli.py --regenerate`` rewrites ``tests/golden/cli/`` (one file per
command and format); ``tests/test_golden_cli.py`` runs the same commands and compares the
bytes. A refactor of how a command is declared (issue #24: one declaration per analysis)
must leave every file unchanged; a deliberate change of an answer is a reviewed diff here.

The commands run in process (click's ``CliRunner``) from the repository root, on a store
holding the bundled series (``wxops.bundled.BUNDLED``), so paths in outputs are relative
and the same on every machine.
"""

from __future__ import annotations

import os
import re
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

HERE = Path(__file__).resolve().parent
GOLDEN = HERE / "cli"
REPO = HERE.parents[1]

_EX = "data/examples"
#: name -> the command line after ``wxops --db STORE`` (``--format`` added per format)
COMMANDS: dict[str, list[str]] = {
    "windows_month": [
        "windows",
        "nora10",
        "--hs",
        "1.5,2",
        "--durations",
        "12,24",
        "--by",
        "month",
    ],
    "windows_season_criterion": [
        "windows",
        "nora10",
        "--criterion",
        "hs < 2 and wind_speed < 12",
        "--durations",
        "6,24",
        "--by",
        "season",
    ],
    "windows_buoy": ["windows", "ndbc44007", "--hs", "1.5", "--durations", "24", "--max-gap", "3"],
    "persistence_month": ["persistence", "nora10", "--hs", "1.5,2", "--by", "month"],
    "persistence_censored": ["persistence", "ndbc44007", "--hs", "2", "--weibull", "censored"],
    "operability": ["operability", "nora10", "--limit", f"{_EX}/limit_crane_tip.csv"],
    "scatter": ["scatter", "nora10", "--period", "tp", "--by", "season"],
    "extremes_pot": ["extremes", "nora10"],
    "extremes_gev_season": ["extremes", "nora10", "--method", "gev", "--by", "season"],
    "extremes_weibull3": ["extremes", "nora10", "--method", "weibull3"],
    "contours": ["contours", "nora10", "--return-periods", "1,10,100"],
    "design": ["design", "nora10", "--t-r", "120", "--months", "Jun-Aug", "--return-period", "10"],
    "climate_hours_below": ["climate", "hours-below", "nora10", "--thresholds", "1,1.5,2"],
    "climate_window_starts": [
        "climate",
        "window-starts",
        "nora10",
        "--criterion",
        "hs < 2",
        "--duration",
        "24",
    ],
    "simulate": ["simulate", "nora10", f"{_EX}/network_module_lift.toml", "--by", "month"],
    "campaign_network": [
        "campaign",
        "nora10",
        f"{_EX}/network_campaign.toml",
        "--start-months",
        "Apr-Sep",
    ],
    "campaign_fleet": ["campaign", "nora10", f"{_EX}/campaign_fleet.toml", "--rank-by", "cost_p50"],
    "info": ["info", "nora10"],
}
FORMATS = ("json", "csv")
#: commands whose output has no CSV form
JSON_ONLY = {"info"}


def cases() -> Iterator[tuple[str, str, list[str]]]:
    """``(file name, format, argv)`` of every golden output."""
    for name, argv in COMMANDS.items():
        for fmt in FORMATS:
            if fmt == "csv" and name in JSON_ONLY:
                continue
            yield f"{name}.{fmt}", fmt, [*argv, "--format", fmt]


def build_store(db: Path) -> None:
    """A store holding the bundled series, as ``wxops demo`` ingests them."""
    from wxops.bundled import BUNDLED
    from wxops.weather.store import Store

    with Store(db) as store:
        for b in BUNDLED:
            b.ingest(store)


@contextmanager
def at_repo() -> Iterator[None]:
    old = os.getcwd()
    os.chdir(REPO)
    try:
        yield
    finally:
        os.chdir(old)


def run(db: Path, argv: list[str]) -> str:
    """The command's stdout (its exit status must be 0)."""
    from click.testing import CliRunner

    from wxops.cli import cli

    with at_repo():
        res = CliRunner().invoke(cli, ["--db", str(db), *argv], catch_exceptions=False)
    if res.exit_code != 0:
        raise AssertionError(f"wxops {' '.join(argv)} exited {res.exit_code}: {res.output}")
    # when the series went in is the one thing that differs between two identical stores
    return re.sub(r'("ingested_at": )"[^"]*"', r'\1"(when)"', res.stdout)


def main(argv: list[str]) -> int:
    import tempfile

    if argv != ["--regenerate"]:
        print(__doc__)
        return 2
    GOLDEN.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        db = Path(tmp) / "golden.duckdb"
        build_store(db)
        for fname, _fmt, args in cases():
            (GOLDEN / fname).write_text(run(db, args), encoding="utf-8")
            print("wrote", GOLDEN / fname)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
