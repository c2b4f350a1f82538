"""Print one of the README's two set-up commands, so that CI runs the README's own text.

``python .ci/readme_command.py tests`` prints the command of the README's "The tests" block
(``pip install -e ".[test]" && python -m pytest``); ``demo`` the main job's. CI runs it with
``bash -c`` inside a fresh virtual environment: if a newcomer's copy of the command would fail,
CI fails.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"
#: the line of prose that introduces each command's ```sh block
INTRO = {"demo": "The main job", "tests": "The tests"}


def command(which: str) -> str:
    text = README.read_text(encoding="utf-8")
    start = text.find(INTRO[which])
    if start < 0:
        raise SystemExit(f"error: README.md has no {INTRO[which]!r} paragraph")
    m = re.compile(r"```sh\n(.+?)\n```", re.S).search(text, start)
    if m is None or "\n" in m.group(1).strip():
        raise SystemExit(f"error: README.md's {which} block is not one command")
    return m.group(1).strip()


if __name__ == "__main__":
    print(command(sys.argv[1] if len(sys.argv) > 1 else "tests"))
