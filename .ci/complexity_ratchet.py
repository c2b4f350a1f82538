"""Complexity ratchet: ruff's C901 (McCabe complexity > 10) and PLR0915 (more than 50
statements) measure what hurts, instead of a cap on a module's lines.

New code meets both limits. The functions that exceeded them when the rules came in are listed
in ``.ci/complexity-baseline.json`` with their figure, which may only go down: a listed function
that grows fails, one that falls below the limit leaves the list (``--update`` rewrites it with
the lower figures). A function is named ``path::qualified name`` so that a move elsewhere in its
file keeps its entry.

Usage: ``python .ci/complexity_ratchet.py [--update]``
"""

from __future__ import annotations

import ast
import json
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ROOT / ".ci" / "complexity-baseline.json"
LIBRARY = ("weather", "operability", "activities", "reports", "wxops", "data")
FIGURE = re.compile(r"\((\d+) > \d+\)")


def _qualnames(path: Path) -> dict[int, str]:
    """Line of each ``def`` -> its qualified name (``Class.method``, ``outer.inner``)."""
    names: dict[int, str] = {}

    def walk(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                name = f"{prefix}{child.name}"
                if not isinstance(child, ast.ClassDef):
                    names[child.lineno] = name
                walk(child, f"{name}.")
            else:
                walk(child, prefix)

    walk(ast.parse(path.read_text(encoding="utf-8")), "")
    return names


def measure() -> dict[str, int]:
    proc = subprocess.run(
        [sys.executable, "-m", "ruff", "check", *LIBRARY, "--select", "C901,PLR0915",
         "--output-format", "json", "--quiet", "--exit-zero"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    )  # fmt: skip
    found: dict[str, int] = {}
    cache: dict[Path, dict[int, str]] = {}
    for v in json.loads(proc.stdout or "[]"):
        path = Path(v["filename"])
        names = cache.setdefault(path, _qualnames(path))
        rel = path.relative_to(ROOT).as_posix()
        key = f"{rel}::{names.get(v['location']['row'], str(v['location']['row']))}::{v['code']}"
        m = FIGURE.search(v["message"])
        found[key] = int(m.group(1)) if m else 0
    return dict(sorted(found.items()))


def main() -> int:
    now = measure()
    base: dict[str, int] = json.loads(BASELINE.read_text()) if BASELINE.exists() else {}
    if "--update" in sys.argv[1:]:
        BASELINE.write_text(json.dumps(now, indent=1) + "\n")
        print(f"complexity baseline: {len(now)} functions over the limits")
        return 0
    worse = {k: (base.get(k), n) for k, n in now.items() if k not in base or n > base[k]}
    for key, (was, n) in worse.items():
        what = "complexity" if key.endswith("C901") else "statements"
        if was is None:
            print(f"error: {key.rsplit('::', 1)[0]}: {what} {n} over the limit (new code meets it)")
        else:
            print(f"error: {key.rsplit('::', 1)[0]}: {what} {was} -> {n} (may only go down)")
    better = [k for k in base if k not in now or now[k] < base[k]]
    print(f"complexity: {len(now)} functions over the limits (baseline {len(base)})")
    if better and not worse:
        print(f"{len(better)} improved: run `python .ci/complexity_ratchet.py --update`")
    return 1 if worse else 0


if __name__ == "__main__":
    raise SystemExit(main())
