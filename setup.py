"""Package discovery under the design card's folder mapping (the rest is in pyproject.toml).

The top-level folders stay where the design card puts them (``weather/``, ``operability/``, ...)
and are installed as subpackages of the one import name ``wxops`` (``package-dir`` in
pyproject.toml). setuptools' own discovery cannot name a folder ``weather/readers`` as
``wxops.weather.readers``, so this file walks each mapped folder and lists every package under
it: a new subpackage needs no pyproject edit.
"""

from pathlib import Path

from setuptools import setup

ROOT = Path(__file__).resolve().parent
#: import name -> folder, the same mapping as ``[tool.setuptools.package-dir]``
MAPPING = {
    "wxops": "wxops",
    "wxops.weather": "weather",
    "wxops.operability": "operability",
    "wxops.activities": "activities",
    "wxops.reports": "reports",
    "wxops.data": "data",
}


def packages() -> list[str]:
    found = []
    for name, folder in MAPPING.items():
        base = ROOT / folder
        for init in sorted(base.rglob("__init__.py")):
            rel = init.parent.relative_to(base)
            if "__pycache__" in rel.parts:
                continue
            found.append(".".join((name, *rel.parts)) if rel.parts else name)
    return found


if __name__ == "__main__":  # setuptools' build backend runs this file as __main__
    setup(packages=packages())
