"""Print a pip constraints file pinning every base dependency to its declared lower bound.

CI installs the built wheel with these constraints in a clean venv and runs the demo there, so
the lower bounds in pyproject.toml are versions that were actually tested, not wishes.
"""

from __future__ import annotations

import re
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    for dep in project["dependencies"]:
        m = re.match(r"^([A-Za-z0-9_.\-\[\]]+)\s*>=\s*([^,;\s]+)", dep)
        if not m:
            print(f"error: dependency without a lower bound: {dep!r}", file=sys.stderr)
            return 1
        name = re.sub(r"\[.*\]", "", m.group(1))
        print(f"{name}=={m.group(2)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
