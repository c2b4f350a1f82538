"""The CLI tour (README and docs/tour/): its parser and elision rules (fast), the whole tour (slow)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import readme_tour as rt

SAMPLE = """# t

Into a fresh store:

```text
$ wxops info x | head -2
line one
line two

$ wxops ingest y --site z
...
```

```sh
wxops not-a-tour-command
```

```text
$ wxops windows x
header
a 1
...

footer
b 2
...
```
"""


def test_parse_splits_commands_outputs_and_skips_other_fences():
    blocks = rt.parse(SAMPLE)
    assert [len(b.commands) for b in blocks] == [2, 1]
    first, second = blocks[0].commands
    assert first.text == "wxops info x | head -2"
    assert first.shown == ["line one", "line two"]
    assert first.trailing_blank == 1
    assert second.shown == ["..."]
    assert "fresh store" in blocks[0].prose
    assert "fresh store" not in blocks[1].prose


def test_project_keeps_each_elided_segment_and_its_length():
    shown = ["header", "a 1", "...", "", "footer", "b 2", "..."]
    real = ["header", "a 9", "a 2", "x", "", "footer", "b 3", "b 4", "tail"]
    assert rt.project(shown, real) == ["header", "a 9", "...", "", "footer", "b 3", "..."]
    # an anchor that is gone is reported, never guessed
    assert isinstance(rt.project(shown, ["header", "a 1"]), str)
    # without an elision the whole real output is the projection
    assert rt.project(["a"], ["a", "b"]) == ["a", "b"]


def test_normalise_is_the_documented_short_list():
    wd = "/tmp/readme-tour-abc"
    got = rt.normalise(
        [
            "== step (12.3 s)",
            f"wrote {wd}/x.csv",
            " 40%|####      | 4/10\r",
            "Tz 7 s, hs 2.5 m  ",
            "issued 2023-11-30T16:00Z",
            "",
        ],
        wd,
    )
    assert got == ["== step (<t> s)", "wrote x.csv", "Tz 7 s, hs 2.5 m", "issued 2023-11-30T16:00Z"]
    year = rt.datetime.now(rt.UTC).year + 1
    assert rt.normalise([f"{year}-06-01T11:00Z"]) == ["<year>-06-01T11:00Z"]


def test_readme_parses_into_the_tour():
    files = rt.tour_files()
    assert files[0] == rt.README
    # every part of docs/tour/ is linked from the README, so every part is run
    assert set(files[1:]) == set(rt.TOUR_DIR.glob("*.md"))
    blocks = [b for f in files for b in rt.parse(f.read_text(encoding="utf-8"), f)]
    cmds = [c.text for b in blocks for c in b.commands]
    assert cmds[0] == "wxops demo"
    assert len(cmds) >= 60
    assert all(c.startswith(("wxops ", "head ")) for c in cmds)


def test_the_readme_is_a_front_door():
    assert len(rt.README.read_text(encoding="utf-8").splitlines()) <= 250


@pytest.mark.slow
def test_readme_tour_matches_the_program():
    p = subprocess.run(
        [sys.executable, str(Path(rt.__file__)), "--check"],
        capture_output=True,
        text=True,
        timeout=1800,
    )
    assert p.returncode == 0, p.stdout[-5000:] + p.stderr[-2000:]


def _block(shown: list[str], real: list[str], rc: int = 0) -> rt.Block:
    block = rt.Block(0, 0, "", "")
    block.commands.append(rt.Command("wxops x", 1, shown, 0, real=real, rc=rc))
    return block


def test_compare_finds_a_changed_number_and_ignores_a_timing():
    wd = "/tmp/w"
    same = _block(["== step (8.3 s)", "n 5"], ["== step (1.2 s)", "n 5"])
    assert rt.compare(same, wd)[0] == rt.compare(same, wd)[1]
    changed = _block(["== step (8.3 s)", "n 5"], ["== step (1.2 s)", "n 6"])
    shown, real, problems = rt.compare(changed, wd)
    assert shown != real and real[-1] == "n 6" and not problems


def test_update_keeps_equal_lines_as_shown_and_takes_changed_ones():
    cmd = rt.Command(
        "wxops x",
        1,
        ["== a (8.3 s)", "n 5", "..."],
        0,
        real=["== a (1.2 s)", "n 6", "more", "rows"],
        rc=0,
    )
    assert rt.merged_output(cmd, "/tmp/w") == ["== a (8.3 s)", "n 6", "..."]


def test_set_up_says_fresh_venv_and_how_before_its_two_commands():
    """Issue 21: before the set-up commands the README says they run in a fresh virtual
    environment and gives the one line that makes one."""
    text = rt.README.read_text(encoding="utf-8")
    setup = text.split("## Set up", 1)[1].split("\n## ", 1)[0]
    before = setup.split("```sh", 1)[0]
    assert "fresh virtual environment" in before and "python -m venv" in before
    cmds = re.findall(r"```sh\n(.*?)```", setup, re.S)
    assert [c.strip() for c in cmds] == [
        "pip install -e . && wxops demo",
        'pip install -e ".[test]" && python -m pytest',
    ]


def _png(path: Path, title: str, size: tuple[int, int] = (400, 300)) -> Path:
    """A PNG as ``wxops.figures.save_figure`` writes one: its words in ``Description``."""
    from PIL import Image, PngImagePlugin

    info = PngImagePlugin.PngInfo()
    info.add_text("Description", f"{title} | P50 decided")
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.new("RGB", size, "white").save(path, pnginfo=info)
    return path


def test_image_drift_compares_size_and_words_not_pixels(tmp_path):
    """The image check of the tour: a committed image whose title the code no longer draws
    (the grid map's "METHODS 2.5") is drift; the same words and size are not."""
    repo_img, work = tmp_path / "repo_img", tmp_path / "work"
    _png(repo_img / "a.png", "weather windows (METHODS 2.5)")
    _png(repo_img / "b.png", "same words")
    _png(repo_img / "c.png", "same words", size=(500, 300))
    _png(work / "docs" / "img" / "a.png", "weather windows (docs/methods.md 2.5)")
    _png(work / "docs" / "img" / "b.png", "same words")
    _png(work / "docs" / "img" / "c.png", "same words")
    _png(work / "docs" / "img" / "d.png", "new")
    assert rt.image_signature(repo_img / "a.png")[1] == (
        "weather windows (METHODS 2.5) | P50 decided"
    )
    drift = {p.name: why for p, why in rt.image_drift(work, repo_img)}
    assert set(drift) == {"a.png", "c.png", "d.png"}
    assert "METHODS 2.5" in drift["a.png"] and "docs/methods.md 2.5" in drift["a.png"]
    assert drift["c.png"].startswith("size 500x300 committed, 400x300 drawn")
    assert drift["d.png"] == "not committed"
