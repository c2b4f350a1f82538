"""mypy ratchet: the count of type errors per module may only go down.

mypy cannot follow setuptools' package-dir mapping (wxops.weather = weather/, ...), so the
script stages the installed layout as symlinks in a temporary folder and checks ``-p wxops``
there. Errors are counted per module and compared with ``.ci/mypy-baseline.json``:

* a module with more errors than its baseline, or errors in a module without one: fail;
* fewer errors: pass, and say so (``--update`` writes the lower counts into the baseline).

Modules at zero errors are also held to ``check_untyped_defs`` through the overrides in
pyproject.toml, so a clean module cannot quietly grow untyped code paths.

Usage: ``python .ci/mypy_ratchet.py [--update]``
"""

from __future__ import annotations

import collections
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ROOT / ".ci" / "mypy-baseline.json"
#: every package whose types or rules the checkers read, pinned (CI installs with ``-c``)
PINS = ROOT / ".ci" / "checkers.txt"
MAPPED = ["weather", "operability", "activities", "reports", "data"]


def stage(tmp: Path) -> Path:
    pkg = tmp / "wxops"
    pkg.mkdir()
    for entry in (ROOT / "wxops").iterdir():
        (pkg / entry.name).symlink_to(entry)
    for name in MAPPED:
        (pkg / name).symlink_to(ROOT / name)
    return tmp


def run() -> dict[str, int]:
    with tempfile.TemporaryDirectory(prefix="wxops-mypy-") as tmp:
        staged = stage(Path(tmp))
        env = dict(os.environ, MYPYPATH=str(staged))
        proc = subprocess.run(
            [
                sys.executable,
                "-m",
                "mypy",
                "-p",
                "wxops",
                "--config-file",
                str(ROOT / "pyproject.toml"),
                "--no-error-summary",
                "--show-error-codes",
                "--no-pretty",
            ],
            cwd=staged,
            env=env,
            capture_output=True,
            text=True,
            check=False,
        )
    if proc.returncode not in (0, 1):
        sys.exit(f"mypy failed to run:\n{proc.stderr or proc.stdout}")
    counts: collections.Counter[str] = collections.Counter()
    for line in proc.stdout.splitlines():
        m = re.match(r"^(wxops/[^:]+\.py):\d+: error:", line)
        if m:
            counts[m.group(1)] += 1
    return dict(sorted(counts.items()))


def unpinned() -> list[str]:
    """Installed packages whose version differs from ``.ci/checkers.txt`` (counts may differ)."""
    from importlib import metadata

    off = []
    for line in PINS.read_text().splitlines() if PINS.exists() else []:
        name, sep, version = line.partition("==")
        if not sep or line.startswith("#"):
            continue
        try:
            have = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
        if have != version.strip():
            off.append(f"{name} {have} (pinned {version.strip()})")
    return off


def main() -> int:
    update = "--update" in sys.argv[1:]
    off = unpinned()
    if off:
        print(
            "warning: not the pinned checker set, counts may differ from CI: "
            + ", ".join(off)
            + ' (pip install -c .ci/checkers.txt -e ".[test,dev]")',
            file=sys.stderr,
        )
    now = run()
    base: dict[str, int] = json.loads(BASELINE.read_text()) if BASELINE.exists() else {}
    worse = {m: (base.get(m, 0), n) for m, n in now.items() if n > base.get(m, 0)}
    total_now, total_base = sum(now.values()), sum(base.values())
    print(f"mypy ratchet: {total_now} errors in {len(now)} modules (baseline {total_base})")
    if worse and not update:
        for m, (b, n) in worse.items():
            print(f"  {m}: {n} errors (baseline {b})")
        print("error: type errors went up; fix them (the ratchet only goes down)")
        return 1
    if update or total_now < total_base:
        BASELINE.write_text(json.dumps(now, indent=1, sort_keys=True) + "\n")
        print(f"baseline written: {BASELINE.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
