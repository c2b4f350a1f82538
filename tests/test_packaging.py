"""The wheel carries what the docs read, and every package under the mapped folders.

A newcomer installs the wheel and runs the README's examples: each ``data/...`` file the
README or ``docs/`` names must be in the wheel (the grid tour's ERA-Interim files once were
not). The oracle is setuptools' own globbing rule (fnmatch of the ``package-data`` patterns
relative to the package folder) applied to the paths the docs name, and a walk of the folders
for ``__init__.py`` files against what ``setup.py`` lists.
"""

from __future__ import annotations

import fnmatch
import re
import runpy
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DOC_PATH = re.compile(r"(?<![\w/.])data/[\w./-]+\.\w+")


def _doc_data_paths() -> set[str]:
    docs = [REPO / "README.md", *sorted((REPO / "docs").rglob("*.md"))]
    found: set[str] = set()
    for doc in docs:
        for m in DOC_PATH.finditer(doc.read_text(encoding="utf-8")):
            path = m.group(0).rstrip(".")
            if (REPO / path).is_file():
                found.add(path)
    return found


def test_every_data_file_the_docs_read_is_package_data():
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    patterns = config["package-data"]["wxops.data"]
    paths = _doc_data_paths()
    assert "data/erai_test.nc" in paths  # the grid tour reads it: the scan sees the tour
    missing = [
        p
        for p in sorted(paths)
        if not any(fnmatch.fnmatch(p.removeprefix("data/"), pat) for pat in patterns)
    ]
    assert not missing, f"files the docs read but the wheel leaves out: {missing}"


def test_setup_lists_every_package_under_the_mapping():
    listed = set(runpy.run_path(str(REPO / "setup.py"), run_name="not_main")["packages"]())
    mapping = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"][
        "package-dir"
    ]
    walked = set()
    for name, folder in mapping.items():
        for init in (REPO / folder).rglob("__init__.py"):
            rel = init.parent.relative_to(REPO / folder).parts
            walked.add(".".join((name, *rel)))
    assert listed == walked
    assert "wxops.weather.readers" in listed


def test_every_bundled_data_file_is_package_data():
    """What ``wxops demo`` and the tour read without naming it (``wxops.bundled``): every file
    of ``data/`` is in the wheel. Checked on a built wheel too (``python -m build --wheel``
    listed 31 data files, none of ``data/`` missing, 2026-12-25)."""
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    patterns = config["package-data"]["wxops.data"]
    files = [
        p.relative_to(REPO / "data").as_posix()
        for p in (REPO / "data").rglob("*")
        if p.is_file() and p.suffix not in (".py", ".pyc") and "__pycache__" not in p.parts
    ]
    assert "nora10_NORA_test.txt.gz" in files and "examples/ndbc44007_ens_archive.nc" in files
    # setuptools globs each pattern in the package folder (``*`` does not cross a ``/``)
    covered = {
        q.relative_to(REPO / "data").as_posix()
        for pat in patterns
        for q in (REPO / "data").glob(pat)
    }
    missing = sorted(set(files) - covered)
    assert not missing, f"bundled files the wheel leaves out: {missing}"
