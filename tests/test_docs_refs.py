"""The README and docs/ name tests as ``test_FILE.py::test_name`` (or ``::test_name`` after one):
each must name a test function of that file, so the references survive the next module split."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_REF = re.compile(r"(?:(test_\w+\.py)|(?<![\w.]))::(test_\w+)")


def _defs() -> dict[str, set[str]]:
    return {
        f.name: set(re.findall(r"^(?:async )?def (test_\w+)", f.read_text(), re.M))
        for f in (ROOT / "tests").glob("test_*.py")
    }


def test_every_named_test_exists_in_the_file_named():
    defs = _defs()
    docs = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
    seen, broken = 0, []
    for doc in docs:
        last = None  # a bare ``::test_x`` continues the last file named (a table row's list)
        for n, line in enumerate(doc.read_text().splitlines(), 1):
            for m in _REF.finditer(line):
                last = m.group(1) or last
                seen += 1
                if last is None or m.group(2) not in defs.get(last, set()):
                    broken.append(f"{doc.name}:{n}: {last}::{m.group(2)}")
    assert seen >= 20  # the docs do cite tests this way
    assert not broken, broken
