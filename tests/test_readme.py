"""The README's promises: its Python API block runs, and every CLI command is documented.

* The ``## Python API`` code block is executed as written, against a store built from the
  bundled NORA10 hindcast at the path the block names.
* Walking the click command tree: every command and subcommand has a runnable example in its
  ``--help`` (an indented line starting with ``wxops``), and is mentioned in the README.
"""

from __future__ import annotations

import re
from pathlib import Path

import click
import pytest
from helpers import bundled_store

REPO = Path(__file__).resolve().parents[1]
README = (REPO / "README.md").read_text(encoding="utf-8")
#: the README and the tour it links (docs/tour/): where a newcomer looks a command up
TOUR = "\n".join(
    [
        README,
        *(p.read_text(encoding="utf-8") for p in sorted((REPO / "docs" / "tour").glob("*.md"))),
    ]
)


def _python_api_block() -> str:
    section = README.split("## Python API", 1)[1].split("\n## ", 1)[0]
    m = re.search(r"```python\n(.*?)```", section, re.S)
    assert m, "the README's Python API section has no python code block"
    return m.group(1)


@pytest.fixture(scope="module")
def demo_store(tmp_path_factory):
    root = tmp_path_factory.mktemp("readme")
    (root / "wxops-demo").mkdir()
    bundled_store(root / "wxops-demo" / "wxops.duckdb", "nora10")
    return root


def test_python_api_block_runs(demo_store, monkeypatch, capsys):
    import matplotlib

    matplotlib.use("Agg")
    monkeypatch.chdir(demo_store)
    exec(compile(_python_api_block(), "README.md:Python API", "exec"), {"__name__": "readme"})
    out = capsys.readouterr().out
    assert "p_window" in out and "P(a January calm below 2 m lasts over 24 h) = 0." in out
    assert "p50_h" in out
    assert (demo_store / "windows.png").stat().st_size > 10_000


def _commands(group: click.Group, prefix: tuple[str, ...] = ()):
    ctx = click.Context(group)
    for name in group.list_commands(ctx):
        cmd = group.get_command(ctx, name)
        if cmd is None or cmd.hidden:
            continue
        path = (*prefix, name)
        yield path, cmd
        if isinstance(cmd, click.Group):
            yield from _commands(cmd, path)


def _all_commands():
    from wxops.cli import cli

    return list(_commands(cli))


def test_every_command_has_a_runnable_example_in_its_help():
    from click.testing import CliRunner

    from wxops.cli import cli

    missing = []
    for path, _ in _all_commands():
        res = CliRunner().invoke(cli, [*path, "--help"])
        assert res.exit_code == 0, (path, res.output)
        examples = [
            ln.strip()
            for ln in res.output.splitlines()
            if ln.strip().startswith(f"wxops {path[0]}")
            or re.match(r"^\s+wxops(\s+--db\s+\S+)?\s+" + re.escape(path[0]), ln)
        ]
        if not examples:
            missing.append(" ".join(path))
    assert not missing, f"commands without an example in --help: {missing}"


def test_every_command_is_in_the_readme_or_its_tour():
    missing = [
        " ".join(path)
        for path, _ in _all_commands()
        if not re.search(
            r"wxops(\s+--db\s+\S+)?\s+" + r"\s+".join(map(re.escape, path)) + r"\b", TOUR
        )
    ]
    assert not missing, f"commands neither the README nor docs/tour/ mentions: {missing}"
