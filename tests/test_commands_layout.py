"""The command and wiring modules after the split: small modules, old import paths, light start-up.

``wxops/commands/activities.py`` and ``operability.py`` were split along their commands, and
``wxops/api.py`` and ``wxops/service.py`` along their seams; what other modules, tests and
users import from the old paths must stay importable there and be the very object of its new
home (a re-export, not a second copy).
"""

from __future__ import annotations

import importlib
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: the most lines a command module may have (the project wants small modules)
MAX_LINES = 450

# old module -> {name: new home}
MOVED = {
    "wxops.commands.activities": {
        "network": "wxops.commands.activities_network",
        "template_cmd": "wxops.commands.activities_network",
        "check_cmd": "wxops.commands.activities_network",
        "calendar_warnings": "wxops.commands.activities_network",
        "simulate_cmd": "wxops.commands.activities_simulate",
        "campaign_cmd": "wxops.commands.activities_campaign",
        "parse_alpha": "wxops.commands.activities_options",
        "network_params": "wxops.commands.activities_options",
    },
    "wxops.commands.operability": {
        "limits": "wxops.commands.operability_limits",
        "from_rao": "wxops.commands.operability_limits",
        "from_response": "wxops.commands.operability_limits",
        "barge_hit_cmd": "wxops.commands.operability_limits",
        "slack_sling_cmd": "wxops.commands.operability_limits",
        "parse_periods": "wxops.commands.operability_limits",
        "out_option": "wxops.commands.operability_limits",
        "scatter": "wxops.commands.operability_site",
        "operability_cmd": "wxops.commands.operability_site",
        "operability_criteria": "wxops.commands.operability_site",
        "parse_gamma": "wxops.commands.operability_options",
        "gamma_option": "wxops.commands.operability_options",
        "bin_options": "wxops.commands.operability_options",
        "site_options": "wxops.commands.operability_options",
    },
    "wxops.api": {"Site": "wxops.api_site", "Result": "wxops.api_result"},
    "wxops.service": {"RunResult": "wxops.service_job", "run_job": "wxops.service_job"},
}


@pytest.mark.parametrize("path", sorted((ROOT / "wxops" / "commands").glob("*.py")), ids=str)
def test_command_modules_are_small(path: Path) -> None:
    n = len(path.read_text(encoding="utf-8").splitlines())
    assert n < MAX_LINES, f"{path.name}: {n} lines (split it along its commands)"


@pytest.mark.parametrize("old", sorted(MOVED))
def test_moved_names_are_reexported(old: str) -> None:
    mod = importlib.import_module(old)
    for name in getattr(mod, "__all__", ()):
        assert hasattr(mod, name), f"{old}.{name} is in __all__ but missing"
    for name, home in MOVED[old].items():
        new = importlib.import_module(home)
        assert getattr(mod, name) is getattr(new, name), f"{old}.{name} is not {home}.{name}"


def test_commands_registered_once_from_the_old_modules() -> None:
    # COMMANDS of the split modules still list their commands, in the order `wxops` shows them
    from wxops.commands import COMMANDS, activities, operability

    assert [c.name for c in activities.COMMANDS] == ["network", "simulate", "campaign"]
    assert [c.name for c in operability.COMMANDS] == ["limits", "scatter", "operability"]
    names = [c.name for c in COMMANDS]
    assert len(names) == len(set(names))
    assert {"network", "simulate", "campaign", "limits", "scatter", "operability"} <= set(names)


def test_grid_commands_offer_the_site_commands_of_the_new_modules() -> None:
    from wxops.commands import activities_simulate, grid_analyses, operability_site

    assert grid_analyses.SITE_COMMANDS["simulate"] is activities_simulate.simulate_cmd
    assert grid_analyses.SITE_COMMANDS["operability"] is operability_site.operability_cmd


_PROBE = """
import json, sys
from click.testing import CliRunner
import wxops.cli
import wxops.commands.activities_campaign, wxops.commands.activities_network
import wxops.commands.activities_options, wxops.commands.activities_simulate
import wxops.commands.operability_limits, wxops.commands.operability_options
import wxops.commands.operability_site
res = CliRunner().invoke(wxops.cli.cli, ["--help"])
print(json.dumps({"exit": res.exit_code, "out": res.output,
                  "loaded": sorted(m for m in ("pandas", "numpy") if m in sys.modules)}))
"""


def test_help_and_the_new_command_modules_import_no_pandas_or_numpy() -> None:
    out = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, check=True)
    res = json.loads(out.stdout)
    assert res["exit"] == 0 and "simulate" in res["out"] and "limits" in res["out"]
    assert res["loaded"] == [], f"imported at start-up: {res['loaded']}"
