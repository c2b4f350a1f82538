"""Headline numbers pinned: the bundled data's key figures against tests/golden/headline.json.

Regenerate with ``python tests/golden/headline.py --regenerate`` after a deliberate change of
method, and say why in the commit.
"""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import pytest
from helpers import bundled_store

HERE = Path(__file__).resolve().parent / "golden"
_spec = importlib.util.spec_from_file_location("golden_headline", HERE / "headline.py")
golden = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(golden)


@pytest.fixture(scope="module")
def numbers(tmp_path_factory):
    db = bundled_store(tmp_path_factory.mktemp("golden") / "golden.duckdb")
    return golden.headline(db)


def test_headline_numbers_match_the_golden_file(numbers):
    pinned = json.loads(golden.GOLDEN.read_text())
    assert set(numbers) == set(pinned), "headline keys changed: regenerate and review"
    off = []
    for key, entry in pinned.items():
        tol = golden.TOLERANCE[entry["tol"]]
        got, want = numbers[key]["value"], entry["value"]
        if not math.isclose(got, want, rel_tol=tol, abs_tol=tol):
            off.append(f"{key}: {got!r} != {want!r} ({entry['what']})")
    assert not off, "headline numbers changed:\n" + "\n".join(off)
