"""The import layers, checked by import-linter on the installed layout.

``[tool.importlinter]`` in pyproject.toml holds one ``layers`` contract: reports -> activities
-> operability -> weather (a layer may import only those below it). The modules of ``wxops/``
itself (CLI, commands, API, service, grid, ...) wire everything: this script puts all of them
in one layer on top (siblings that may import each other, ``a : b : ...``), read from the folder, so a new
wiring module needs no edit and none of the four layers may import one.

import-linter reads packages from their folders, which the package-dir mapping hides
(``wxops.weather`` is ``weather/``), so the layout is staged as symlinks the way
``mypy_ratchet.py`` does. Usage: ``python .ci/import_layers.py``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mypy_ratchet import MAPPED, ROOT, stage


def wiring_modules() -> list[str]:
    names = []
    for entry in sorted((ROOT / "wxops").iterdir()):
        if entry.name.startswith(("_", ".")) or entry.name in MAPPED:
            continue
        if entry.suffix == ".py":
            names.append(f"wxops.{entry.stem}")
        elif (entry / "__init__.py").is_file():
            names.append(f"wxops.{entry.name}")
    return names


def config() -> str:
    linter = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    (contract,) = linter["contracts"]
    layers = [" : ".join(wiring_modules()), *contract["layers"]]
    lines = ["[importlinter]", f"root_package = {linter['root_package']}", ""]
    lines += [f"[importlinter:contract:{contract['id']}]", f"name = {contract['name']}"]
    lines += [f"type = {contract['type']}", "layers ="] + [f"    {layer}" for layer in layers]
    return "\n".join(lines) + "\n"


def main() -> int:
    with tempfile.TemporaryDirectory(prefix="wxops-layers-") as tmp:
        staged = stage(Path(tmp))
        ini = staged / "importlinter.ini"
        ini.write_text(config())
        env = dict(os.environ, PYTHONPATH=str(staged))
        exe = Path(sys.executable).with_name("lint-imports")
        cmd = [str(exe) if exe.exists() else "lint-imports", "--no-cache", str(ini)]
        return subprocess.run(cmd, cwd=staged, env=env, check=False).returncode


if __name__ == "__main__":
    raise SystemExit(main())
