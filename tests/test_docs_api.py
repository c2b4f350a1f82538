"""docs/api.md runs as written: its python blocks in order, in one namespace, against a store of
the bundled series at the path the doc names; each block's printed output is the ``text`` block
that follows it, line for line.

The oracle of the numbers is the CLI tour (docs/tour/), whose output ``tests/readme_tour.py``
checks: the doc's tables repeat the tour's figures for the same options, so an API that drifted
from the CLI fails here.
"""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest
from helpers import bundled_store

DOC = Path(__file__).resolve().parents[1] / "docs" / "api.md"
#: a python block and the text block right after it (the output it prints), if any
BLOCK = re.compile(r"```python\n(.*?)```(?:\s*```text\n(.*?)```)?", re.S)


def _blocks() -> list[tuple[str, str | None]]:
    return [(m.group(1), m.group(2)) for m in BLOCK.finditer(DOC.read_text(encoding="utf-8"))]


def _lines(text: str) -> list[str]:
    return [ln.rstrip() for ln in text.strip("\n").splitlines()]


@pytest.fixture(scope="module")
def demo_folder(tmp_path_factory):
    root = tmp_path_factory.mktemp("docs_api")
    (root / "wxops-demo").mkdir()
    bundled_store(root / "wxops-demo" / "wxops.duckdb")
    return root


def test_the_doc_covers_every_campaign_and_forecast_face():
    text = DOC.read_text(encoding="utf-8")
    code = "\n".join(c for c, _ in _blocks())
    for call in (".simulate(", ".campaign(", "compare=", "start_months=", "schedule=",
                 ".gonogo(", ".verify(", ".splice(", ".decide("):  # fmt: skip
        assert call in code, call
    assert "campaign_fleet.toml" in code
    assert all(out is not None for _, out in _blocks()), "every block shows what it prints"
    assert "(docs/api.md)" in (DOC.parents[1] / "README.md").read_text(encoding="utf-8")
    assert text.count("```python") == len(_blocks())


def test_every_block_runs_and_prints_what_the_doc_shows(demo_folder, monkeypatch):
    monkeypatch.chdir(demo_folder)
    namespace: dict[str, object] = {"__name__": "docs_api"}
    for i, (code, shown) in enumerate(_blocks(), 1):
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(code, f"docs/api.md:block {i}", "exec"), namespace)
        if shown is not None:
            assert _lines(out.getvalue()) == _lines(shown), f"block {i} printed:\n{out.getvalue()}"
