"""Every golden CLI output (tests/golden/cli/) byte for byte: see tests/golden/cli.py."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent / "golden"
_spec = importlib.util.spec_from_file_location("golden_cli", HERE / "cli.py")
assert _spec is not None and _spec.loader is not None
golden = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(golden)

CASES = list(golden.cases())


@pytest.fixture(scope="module")
def db(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("golden") / "golden.duckdb"
    golden.build_store(path)
    return path


def test_every_command_has_its_golden_files():
    have = {p.name for p in golden.GOLDEN.iterdir()}
    assert have == {name for name, _, _ in CASES}


@pytest.mark.slow
@pytest.mark.parametrize(("fname", "fmt", "argv"), CASES, ids=[c[0] for c in CASES])
def test_output_is_byte_identical(db, fname, fmt, argv):
    want = (golden.GOLDEN / fname).read_text(encoding="utf-8")
    got = golden.run(db, argv)
    assert got == want, f"wxops {' '.join(argv)}: output changed (regenerate after review)"
