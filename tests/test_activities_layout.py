"""The activities package after the split (issue #11): old import paths, one object per name, layering.

The large modules (simulate, network, fleet, gonogo, gonogo_operation) were split by
responsibility; what users and the CLI import from them must stay importable there and be
the very object of its new home (a re-export, not a second copy).
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# old module -> {name: new home}
MOVED = {
    "simulate": {
        "PlanStep": "plan",
        "AlphaSource": "plan",
        "compile_plan": "plan",
        "n_steps": "plan",
        "PlanRun": "plan_run",
        "run_plan": "plan_run",
        "SimulationResult": "simulate_result",
        "REASONS": "simulate_result",
        "record_frame": "record",
    },
    "network": {"MODES": "network_parse", "MAX_ACTIVITIES": "network_parse"},
    "fleet_io": {
        "Fleet": "fleet_model",
        "Vessel": "fleet_model",
        "STATES": "fleet_model",
        "CO2_PER_T_FUEL": "fleet_model",
    },
    "fleet": {
        "Segment": "fleet_kernel",
        "FleetResult": "fleet_result",
        "fleet_summary": "fleet_summaries",
        "rank_fleet": "fleet_summaries",
        "compare_fleets": "fleet_summaries",
        "summary_json": "fleet_summaries",
        "median_start": "fleet_summaries",
        "RANK_KEYS": "fleet_summaries",
        "SUMMARY_COLUMNS": "fleet_summaries",
    },
    "gonogo": {
        "ensemble_mean": "gonogo_ensemble",
        "member_reach": "gonogo_ensemble",
        "nrt_check": "gonogo_nrt",
    },
    "gonogo_operation": {
        "LimitSpec": "operation_model",
        "Step": "operation_model",
        "Operation": "operation_model",
        "next_start_at": "operation_model",
        "OperationFile": "operation_schema",
        "DEFAULT_MAX_AGE_H": "operation_schema",
        "DEFAULT_NRT_MAX_AGE_H": "operation_schema",
        "DEFAULT_NRT_MARGIN_FRACTION": "operation_schema",
    },
}


@pytest.mark.parametrize("old", sorted(MOVED))
def test_public_names_stay_importable(old: str) -> None:
    mod = importlib.import_module(f"wxops.activities.{old}")
    for name in mod.__all__:
        assert hasattr(mod, name), f"wxops.activities.{old}.{name}"
    for name, home in MOVED[old].items():
        new = importlib.import_module(f"wxops.activities.{home}")
        assert name in mod.__all__, f"{name} left the __all__ of {old}"
        assert getattr(mod, name) is getattr(new, name), f"{old}.{name} is not {home}.{name}"


def test_activities_import_no_upper_layer() -> None:
    """Imports point one way: activities may use weather and operability, never wxops/ or reports."""
    bad = []
    for path in sorted((ROOT / "activities").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            for n in names:
                if not n.startswith("wxops."):
                    continue
                top = n.split(".")[1]
                if top not in ("activities", "weather", "operability"):
                    bad.append(f"{path.name}: {n}")
    assert bad == []
