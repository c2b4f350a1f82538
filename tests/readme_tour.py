"""Run the CLI tour (the README and ``docs/tour/``) and compare (or rewrite) the output shown.

The tour is README.md followed by the parts of ``docs/tour/`` in the order the README links
them (``tour_files``). ``python tests/readme_tour.py`` (``--check``, the default) parses their
```text blocks into commands (each ``$ `` line, pipes and all) and the output shown under them,
runs every command in order through ``bash -c`` in a fresh temporary folder prepared like a
user's, and prints a unified diff for each block whose real output differs from the shown one
(exit 1). ``--update`` rewrites the output text in place; commands and prose are untouched.
``--only PAGE`` (repeatable) runs the README's ``wxops demo`` block and those pages alone.

The folder: ``data/`` is a symlink to the repository's ``data/`` (so ``data/examples/...``
resolves), ``docs/img/`` is an empty folder of its own (``grid map`` writes there), and
``wxops demo`` runs first, as the tour's first block, building ``wxops-demo/``.

Which store a block uses (``$WXOPS_DB``), read from the tour's own prose:

- by default the demo's store, ``wxops-demo/wxops.duckdb`` ("Unless a section says otherwise
  the commands run against the store `wxops demo` builds");
- ``wxops demo`` itself runs with ``$WXOPS_DB`` unset;
- a block whose preceding prose says "fresh store" gets a new empty store; the sites it
  ingests (``--site NAME``) that are not in the demo's store stay in that store, and a later
  block naming such a site (``wxops CMD SITE``) runs against it (``demo``, ``gulf``, ``buoy``);
- ``export WXOPS_DB=PATH`` in the prose before a block holds for the rest of its ``##``
  section of its file (the grid's ``grid.duckdb``);
- ``wxops run-job``/``wxops serve`` run with ``$WXOPS_DB`` unset: the README shows them
  refusing to fall back to ``./wxops.duckdb``.

Output is stdout and stderr together (warnings and notes are part of what the README shows).
When the shown output ends with ``(exit status N)`` the runner appends the real exit status the
same way (the README's annotation of ``--exit-code``).

Images: every file the tour writes under its ``docs/img/`` (``--sweep-plot docs/img/...``,
``--plots docs/img``, ``grid map --out docs/img/...``) is compared with the committed
``docs/img/`` file of the same name by its size in pixels and its words (titles, labels,
legends, captions: the PNG ``Description`` that ``wxops.figures.save_figure`` writes), not by
its pixels; a committed image that is missing, of another size or with other words is a
problem (drift), and ``--update`` copies the tour's image over it. An image whose file holds no
words (written by a plain ``savefig``) is compared by size only.

Normalisation before comparing (``normalise``), and nothing else:

1. timings: ``12.3 s`` -> ``<t> s`` (the demo's step times, the grid run's wall time);
2. the temporary folder's absolute path -> ``.``;
3. progress lines (carriage returns, tqdm's ``NN%|``, the grid's ``grid: 5/42 blocks (12 %), 3 s``
   printed when stderr is not a terminal) are dropped;
4. dates relative to "now": in a ``YYYY-MM-DDTHH:MMZ`` timestamp (the ``--schedule`` dates
   "for the next MM-DD" are printed so) a year that is this year or the next -> ``<year>``
   (the record's own dates, e.g. the GRIB's 2023 issue, are kept);
5. trailing whitespace of each line and trailing blank lines of each command's output.

Elided output: a shown line ``...`` stands for lines left out. The shown output is split at
those lines into segments; the first segment is matched against the start of the real output
(unless the output begins with ``...``), each later one from the first real line, after the
previous segment, equal to (or else starting with the same first word as) its first non-blank
line; each segment keeps its number of lines. Check and update both compare the README against
this projection of the real output, so ``--update`` keeps every elision. An output that is only
``...`` is not compared (the command still runs and must succeed).

``--update`` keeps a shown line wherever it equals the real one after normalisation (so the
README's timings stay as they were unless the line changed), and it never pastes a failure:
a command that exits non-zero while its shown output has no ``error:``/``Error:`` line, or
that times out, or whose elided segment cannot be found, is reported and its block left alone.
"""

from __future__ import annotations

import argparse
import difflib
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
TOUR_DIR = REPO / "docs" / "tour"
_TOUR_LINK = re.compile(r"\]\((docs/tour/[\w-]+\.md)\)")
DEMO_DB = "wxops-demo/wxops.duckdb"
#: Commands documented as refusing to run without an explicit store.
NO_STORE_COMMANDS = ("wxops run-job", "wxops serve")
ELISION = "..."

_TIMING = re.compile(r"\b\d+\.\d+ s\b")
_NOW_DATE = re.compile(r"\b(\d{4})-(\d\d-\d\dT\d\d:\d\dZ)")
_PROGRESS = re.compile(r"\r|\d+%\||^grid: \d+/\d+ blocks \(\d+ %\)")
_EXIT_NOTE = re.compile(r"^\(exit status \d+\)$")


@dataclass
class Command:
    """One ``$ `` line of a block and the output the README shows under it."""

    text: str
    line: int  # 0-based index of the ``$`` line in its file
    shown: list[str]  # output lines, trailing blank lines removed
    trailing_blank: int  # blank lines kept between this output and the next ``$``
    real: list[str] | None = None
    rc: int | None = None
    problem: str | None = None


@dataclass
class Block:
    """A ```text block holding at least one command."""

    start: int  # index of the ```text line
    end: int  # index of the closing ``` line
    prose: str  # text between the previous fence and this block
    section: str  # the ``##`` heading the block sits under
    commands: list[Command] = field(default_factory=list)
    path: Path = README  # the file it is in


def tour_files(readme: Path = README) -> list[Path]:
    """README.md, then the parts of ``docs/tour/`` in the order the README links them."""
    links = _TOUR_LINK.findall(readme.read_text(encoding="utf-8"))
    return [readme, *dict.fromkeys(REPO / link for link in links)]


def parse(text: str, path: Path = README) -> list[Block]:
    """Split a tour file's text into its ```text blocks of commands and shown output."""
    lines = text.split("\n")
    blocks: list[Block] = []
    section = ""
    prose: list[str] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("#"):
            if line.startswith("## "):
                section = f"{path.name}: {line}"
            prose.append(line)
        elif line.startswith("```"):
            lang = line[3:].strip()
            j = i + 1
            while j < len(lines) and not lines[j].startswith("```"):
                j += 1
            if lang == "text":
                block = Block(i, j, "\n".join(prose), section, path=path)
                body = lines[i + 1 : j]
                cmd_idx = [k for k, b in enumerate(body) if b.startswith("$ ")]
                for n, k in enumerate(cmd_idx):
                    stop = cmd_idx[n + 1] if n + 1 < len(cmd_idx) else len(body)
                    out = body[k + 1 : stop]
                    blank = 0
                    while out and not out[-1].strip():
                        out.pop()
                        blank += 1
                    block.commands.append(Command(body[k][2:], i + 1 + k, out, blank))
                if block.commands:
                    blocks.append(block)
            prose = []
            i = j
        else:
            prose.append(line)
        i += 1
    return blocks


def _now_year(m: re.Match[str]) -> str:
    """A year of "now" (this year or the next) in a minute-resolution timestamp -> <year>."""
    this = datetime.now(UTC).year
    year = int(m.group(1))
    return f"<year>-{m.group(2)}" if this <= year <= this + 1 else m.group(0)


def normalise(lines: list[str], workdir: str | None = None) -> list[str]:
    """The short, explicit list of differences that are not the program's (module docstring)."""
    out = []
    for line in lines:
        if _PROGRESS.search(line):
            continue
        if workdir:
            line = line.replace(workdir + "/", "").replace(workdir, ".")
        line = _TIMING.sub("<t> s", line)
        line = _NOW_DATE.sub(_now_year, line)
        out.append(line.rstrip())
    while out and not out[-1]:
        out.pop()
    return out


def _segments(shown: list[str]) -> tuple[list[list[str]], bool]:
    """Shown output split at ``...`` lines; True when it starts with an elision."""
    segs: list[list[str]] = [[]]
    for line in shown:
        if line.strip() == ELISION:
            segs.append([])
        else:
            segs[-1].append(line)
    leading = bool(shown) and shown[0].strip() == ELISION
    return segs, leading


def project(shown: list[str], real: list[str]) -> list[str] | str:
    """The real output cut to the shape of the shown one (its ``...`` elisions), or a problem."""
    if ELISION not in (s.strip() for s in shown):
        return real
    segs, leading = _segments(shown)
    out: list[str] = []
    pos = 0
    for n, seg in enumerate(segs):
        if n > 0 or leading:
            out.append(ELISION)
        if not seg:
            continue
        if n == 0 and not leading:
            start = 0
        else:
            lead = next((k for k, s in enumerate(seg) if s.strip()), len(seg))
            anchor = seg[lead] if lead < len(seg) else ""
            start = None
            for exact in (True, False):
                for k in range(pos, len(real)):
                    if exact and real[k] == anchor:
                        start = k
                        break
                    if not exact and anchor.split() and real[k].split()[:1] == anchor.split()[:1]:
                        start = k
                        break
                if start is not None:
                    break
            if start is None:
                return f"the elided segment starting {anchor!r} is not in the output"
            start -= lead
        out.extend(real[max(start, 0) : max(start, 0) + len(seg)])
        pos = max(start, 0) + len(seg)
    # a trailing "..." is the last (empty) segment, appended above
    return out


class Runner:
    """Runs the blocks in order in one prepared folder, tracking which store each needs."""

    def __init__(self, workdir: Path, timeout: float, verbose: bool = False):
        self.workdir = workdir
        self.timeout = timeout
        self.verbose = verbose
        self.fresh = 0
        self.site_store: dict[str, str] = {}
        self.demo_sites: set[str] = set()
        self.section_store: tuple[str, str] | None = None
        (workdir / "data").symlink_to(REPO / "data")
        (workdir / "docs" / "img").mkdir(parents=True)

    def store_for(self, block: Block) -> str | None:
        # a block that says "fresh store" gets one, even where the page's opening words name
        # the demo's store (`export WXOPS_DB=wxops-demo/wxops.duckdb`) in the same prose; a
        # command naming a site ingested into a fresh store runs there; then the section's
        # `export WXOPS_DB=...`; else the demo's store
        fresh = "fresh store" in block.prose
        m = re.findall(r"export WXOPS_DB=([^\s`]+)", block.prose)
        if m and not fresh:
            self.section_store = (block.section, m[-1])
        if fresh:
            self.fresh += 1
            db = f"fresh-{self.fresh}.duckdb"
            for cmd in block.commands:
                for site in re.findall(r"--site\s+(\S+)", cmd.text):
                    if site not in self.demo_sites:
                        self.site_store[site] = db
            return db
        for cmd in block.commands:
            # the site a command names: `wxops CMD SITE`, or `--site SITE` (an ingest)
            names = re.findall(r"--site\s+(\S+)", cmd.text)
            m2 = re.match(r"wxops\s+[a-z-]+\s+(\S+)", cmd.text)
            for name in [*names, *([m2.group(1)] if m2 else [])]:
                if name in self.site_store:
                    return self.site_store[name]
        if self.section_store and self.section_store[0] == block.section:
            return self.section_store[1]
        return DEMO_DB

    def run(self, cmd: Command, db: str | None) -> None:
        # no terminal size from the caller's shell: output is a pipe, as the README's was
        env = {k: v for k, v in os.environ.items() if k not in ("WXOPS_DB", "COLUMNS", "LINES")}
        env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
        if db and not cmd.text.startswith(NO_STORE_COMMANDS) and cmd.text != "wxops demo":
            env["WXOPS_DB"] = db
        t0 = time.perf_counter()
        try:
            p = subprocess.run(
                ["bash", "-c", cmd.text + " 2>&1"],
                cwd=self.workdir,
                env=env,
                stdout=subprocess.PIPE,
                stdin=subprocess.DEVNULL,
                timeout=self.timeout,
            )
        except subprocess.TimeoutExpired:
            cmd.problem = f"timed out after {self.timeout:.0f} s"
            cmd.real = []
            return
        cmd.rc = p.returncode
        real = p.stdout.decode("utf-8", "replace").replace("\r\n", "\n").split("\n")
        while real and not real[-1].strip():
            real.pop()
        if cmd.shown and _EXIT_NOTE.match(cmd.shown[-1].strip()):
            real.append(f"(exit status {p.returncode})")
        elif p.returncode != 0 and not any(s.startswith(("error:", "Error:")) for s in cmd.shown):
            cmd.problem = f"exit status {p.returncode} where the README shows no error"
        cmd.real = real
        if self.verbose:
            print(f"  {time.perf_counter() - t0:6.1f} s  $ {cmd.text}", file=sys.stderr)

    def run_all(self, blocks: list[Block]) -> None:
        for block in blocks:
            db = self.store_for(block)
            for cmd in block.commands:
                self.run(cmd, db)
                if cmd.text == "wxops demo" and cmd.rc == 0:
                    self.demo_sites = set(self._sites(DEMO_DB))

    def _sites(self, db: str) -> list[str]:
        env = dict(os.environ, WXOPS_DB=db)
        env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
        p = subprocess.run(
            ["bash", "-c", "wxops sites --format csv"],
            cwd=self.workdir,
            env=env,
            capture_output=True,
            text=True,
        )
        rows = p.stdout.strip().split("\n")[1:]
        return [r.split(",")[0] for r in rows if r]


def image_signature(path: Path) -> tuple[tuple[int, int], str | None]:
    """(width, height) and the words of an image (``None`` when its file holds none)."""
    from PIL import Image

    with Image.open(path) as im:
        return im.size, getattr(im, "text", {}).get("Description")


def image_drift(workdir: Path, repo_img: Path = REPO / "docs" / "img") -> list[tuple[Path, str]]:
    """(tour image, why) for each image the tour wrote that differs from the committed one."""
    out = []
    for made in sorted((workdir / "docs" / "img").glob("*.png")):
        committed = repo_img / made.name
        if not committed.is_file():
            out.append((made, "not committed"))
            continue
        (size_m, words_m), (size_c, words_c) = image_signature(made), image_signature(committed)
        if size_m != size_c:
            out.append(
                (made, f"size {size_c[0]}x{size_c[1]} committed, {size_m[0]}x{size_m[1]} drawn")
            )
        elif words_m is not None and words_m != words_c:
            out.append((made, f"words {words_c!r} committed, {words_m!r} drawn"))
    return out


def compare(block: Block, workdir: str) -> tuple[list[str], list[str], list[str]]:
    """(shown, real projected, problems) of a block, both sides normalised, commands included."""
    shown_all: list[str] = []
    real_all: list[str] = []
    problems: list[str] = []
    for cmd in block.commands:
        shown_all.append("$ " + cmd.text)
        real_all.append("$ " + cmd.text)
        if cmd.problem:
            problems.append(f"$ {cmd.text}: {cmd.problem}")
        shown = normalise(cmd.shown)
        real = normalise(cmd.real or [], workdir)
        if [s.strip() for s in shown] == [ELISION]:
            shown_all += shown
            real_all += shown
            continue
        proj = project(shown, real)
        if isinstance(proj, str):
            problems.append(f"$ {cmd.text}: {proj}")
            proj = real
        shown_all += shown
        real_all += proj
    return shown_all, real_all, problems


def merged_output(cmd: Command, workdir: str) -> list[str] | None:
    """The output to write under a command: shown lines kept where they normalise equal."""
    shown_n = normalise(cmd.shown)
    real_n = normalise(cmd.real or [], workdir)
    if [s.strip() for s in shown_n] == [ELISION]:
        return cmd.shown
    proj = project(shown_n, real_n)
    if isinstance(proj, str):
        return None
    # the real lines with their workdir path and progress removed, but timings as printed
    raw = [ln.rstrip() for ln in cmd.real or [] if not _PROGRESS.search(ln)]
    raw = [ln.replace(workdir + "/", "").replace(workdir, ".") for ln in raw]
    raw_proj = project([ln.rstrip() for ln in cmd.shown], raw)
    if isinstance(raw_proj, str) or len(raw_proj) != len(proj):
        raw_proj = proj
    shown_raw = [ln.rstrip() for ln in cmd.shown]
    out: list[str] = []
    sm = difflib.SequenceMatcher(a=shown_n, b=proj, autojunk=False)
    for tag, a0, a1, b0, b1 in sm.get_opcodes():
        if tag == "equal":
            out += shown_raw[a0:a1]
        else:
            out += raw_proj[b0:b1]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help="compare (default)")
    mode.add_argument("--update", action="store_true", help="rewrite the shown output text")
    ap.add_argument("--readme", type=Path, default=README, help="the README linking the tour")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per command")
    ap.add_argument("--keep", type=Path, help="run in this (new) folder and keep it")
    ap.add_argument(
        "--only",
        metavar="PAGE",
        action="append",
        help="run only the README's demo block and this tour page (docs/tour/PAGE.md; "
        "repeatable): for checking or updating the pages one changed",
    )
    ap.add_argument("-v", "--verbose", action="store_true", help="time each command")
    args = ap.parse_args(argv)

    files = tour_files(args.readme)
    if args.only:
        want = {TOUR_DIR / (p.removesuffix(".md").split("/")[-1] + ".md") for p in args.only}
        unknown = want - set(files)
        if unknown:
            ap.error(f"--only: not a tour page the README links: {sorted(map(str, unknown))}")
        files = [files[0], *(f for f in files[1:] if f in want)]
    texts = {path: path.read_text(encoding="utf-8") for path in files}
    blocks = [b for path, text in texts.items() for b in parse(text, path)]
    if args.only:  # the README's demo builds the store the pages use; its other blocks are skipped
        blocks = [b for b in blocks if b.path != files[0] or b.commands[0].text == "wxops demo"]
    if args.keep:
        args.keep.mkdir(parents=True)
        workdir = args.keep.resolve()
    else:
        workdir = Path(tempfile.mkdtemp(prefix="readme-tour-")).resolve()
    t0 = time.perf_counter()
    try:
        Runner(workdir, args.timeout, args.verbose).run_all(blocks)
        wd = str(workdir)
        n_diff = 0
        problems: list[str] = []
        replacements: dict[Path, list[tuple[int, int, list[str]]]] = {}
        for block in blocks:
            where = f"{_shown_name(block.path)} line {block.start + 1}"
            shown, real, probs = compare(block, wd)
            problems += [f"{where}: {p}" for p in probs]
            if shown != real:
                n_diff += 1
                print(
                    "".join(
                        difflib.unified_diff(
                            [s + "\n" for s in shown],
                            [r + "\n" for r in real],
                            f"{where} (shown)",
                            "real output",
                        )
                    )
                )
                if args.update and not probs:
                    new: list[str] = []
                    for cmd in block.commands:
                        out = merged_output(cmd, wd)
                        new.append("$ " + cmd.text)
                        new += out if out is not None else cmd.shown
                        new += [""] * cmd.trailing_blank
                    replacements.setdefault(block.path, []).append(
                        (block.start + 1, block.end, new)
                    )
        for made, why in image_drift(workdir):
            if args.update:
                shutil.copyfile(made, REPO / "docs" / "img" / made.name)
                print(f"updated docs/img/{made.name} ({why})")
            else:
                problems.append(f"docs/img/{made.name}: {why} (run --update to redraw it)")
        for path, reps in replacements.items():
            lines = texts[path].split("\n")
            for a, b, new in reversed(reps):
                lines[a:b] = new
            path.write_text("\n".join(lines), encoding="utf-8")
        n_cmd = sum(len(b.commands) for b in blocks)
        n_rep = sum(len(r) for r in replacements.values())
        print(
            f"{len(texts)} files, {len(blocks)} blocks, {n_cmd} commands, {n_diff} block(s) differ"
            + (f", {n_rep} rewritten" if args.update else "")
            + f"; {time.perf_counter() - t0:.0f} s",
        )
        for p in problems:
            print("problem: " + p)
        if args.update:
            return 1 if problems else 0
        return 1 if (n_diff or problems) else 0
    finally:
        if not args.keep:
            shutil.rmtree(workdir, ignore_errors=True)


def _shown_name(path: Path) -> str:
    try:
        return path.relative_to(REPO).as_posix()
    except ValueError:
        return str(path)


if __name__ == "__main__":
    sys.exit(main())
