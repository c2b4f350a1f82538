"""File safety for the unattended service: what it reads, what it writes, what it repeats.

The service runs as a long-lived user process on folders other people (and other programs)
can write into, so each file operation here assumes the folder is hostile:

* :func:`write_replace` creates its temporary file exclusively (a random name opened with
  ``O_CREAT | O_EXCL | O_NOFOLLOW``, which never follows a symlink, even a dangling one) in
  the target's own folder, opened once without following a symlink, then renames it over
  the target (``rename`` replaces a symlink at the target, it does not write through it).
* :func:`output_path` confines every report to the job's ``output_dir`` (resolved once, at
  config load) and refuses an operation name that is not a safe file name.
* :func:`regular_files` lists the files of an ingest glob that are regular files (``lstat``:
  symlinks, FIFOs, devices and folders are skipped, never opened).
* :func:`settled` tells whether a file has stopped changing (size and mtime stable for the
  settle time), so a forecast still being written is not ingested half-way.
* :func:`redact` removes from an error message every word that also occurs in the file it is
  about, so a run history never stores lines of a file that is not ours (``ingest.glob =
  "/etc/*"`` must not record lines of ``/etc/shadow``).
"""

from __future__ import annotations

import glob as globmod
import os
import re
import stat
import time
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "write_replace",
    "output_path",
    "name_problem",
    "file_stem",
    "regular_files",
    "Candidate",
    "settled",
    "redact",
    "MAX_NAME_CHARS",
    "REDACT_READ_BYTES",
]

#: longest operation name (a report file stem) accepted [characters]
MAX_NAME_CHARS = 120
#: how much of a failing file :func:`redact` compares the message against [bytes]
REDACT_READ_BYTES = 1 << 20

_SLUG = re.compile(r"[^A-Za-z0-9._-]+")


def name_problem(name: str) -> str | None:
    """Why ``name`` cannot name a report file (``None`` when it can).

    Refused: empty, ``.`` or ``..``, a leading dot (hidden files, and the
    service's own temporary files start with one), a path separator, a control
    character, more than :data:`MAX_NAME_CHARS` characters, and a name whose report file would be
    the service's own ``index.html``.
    """
    if not name or not name.strip():
        return "is empty"
    if name.strip() in (".", ".."):
        return f"{name.strip()!r} is not a file name"
    if "/" in name or "\\" in name:
        return "contains a path separator (/ or \\)"
    if name.startswith("."):
        return "starts with a dot"
    if any(not ch.isprintable() for ch in name):
        return "contains a control character"
    if len(name) > MAX_NAME_CHARS:
        return f"is longer than {MAX_NAME_CHARS} characters"
    if file_stem(name).lower() == "index":
        return "would overwrite the service's index page (index.html)"
    return None


def file_stem(name: str) -> str:
    """The report file stem of an operation name: runs of other characters become ``_``."""
    return _SLUG.sub("_", name).strip("_") or "operation"


def output_path(out_dir: Path, name: str, suffix: str) -> Path:
    """``out_dir / <stem of name><suffix>``, refused unless it is a plain file inside ``out_dir``.

    ``out_dir`` is the job's resolved output folder (resolved once, at config load).
    """
    from wxops.weather.errors import ConfigError

    why = name_problem(name)
    if why:
        raise ConfigError(
            f"operation name {name[:MAX_NAME_CHARS]!r} {why}: it cannot name a report file"
        )
    target = out_dir / f"{file_stem(name)}{suffix}"
    if target.parent != out_dir or target.name in (".", ".."):
        raise ConfigError(f"operation name {name!r}: its report would not be inside {out_dir}")
    return target


def write_replace(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically, through an exclusively created temporary file.

    The one writer of the CLI and the service, :func:`wxops.files.write_file`: the folder is
    opened once (``O_DIRECTORY | O_NOFOLLOW``: a folder swapped for a symlink is refused) and
    everything happens relative to that handle: the temporary file gets a random name and is
    created with ``O_CREAT | O_EXCL | O_NOFOLLOW`` (a file or symlink planted at any name cannot
    be written through), fsynced, then renamed over ``path`` (a symlink at ``path`` is replaced,
    not followed). On any failure the temporary file is removed; an OS error is an
    :class:`~wxops.weather.errors.InputError` naming ``path``.
    """
    from wxops.files import write_file

    write_file(path, text)


@dataclass(frozen=True)
class Candidate:
    """A regular file matched by an ingest glob, with the ``lstat`` taken when it was listed."""

    path: Path
    size: int
    mtime_ns: int


def regular_files(pattern: str) -> tuple[list[Candidate], list[Path]]:
    """``(regular files, skipped paths)`` matching ``pattern``, sorted by path.

    Only regular files count (``lstat``, so a symlink is skipped, not followed, and a FIFO
    or device is never opened); everything else the glob matches is returned as skipped.
    """
    files, skipped = [], []
    for f in sorted(globmod.glob(pattern)):
        p = Path(f)
        try:
            st = os.lstat(p)
        except OSError:  # vanished between the glob and the stat
            continue
        if stat.S_ISREG(st.st_mode):
            files.append(Candidate(p.parent.resolve() / p.name, st.st_size, st.st_mtime_ns))
        elif not stat.S_ISDIR(st.st_mode):
            skipped.append(p)
    return files, skipped


def settled(c: Candidate, settle_s: float, now_s: float | None = None) -> bool:
    """Whether ``c`` has not changed for ``settle_s`` seconds.

    Stable means: its last modification is at least ``settle_s`` old, and a fresh
    ``lstat`` still shows the size and mtime it was listed with (any write moves the mtime,
    so a file still being written is never stable). A file modified in the future (clock
    skew) waits until the clock passes its mtime by ``settle_s``.
    """
    try:
        st = os.lstat(c.path)
    except OSError:
        return False
    if (st.st_size, st.st_mtime_ns) != (c.size, c.mtime_ns) or not stat.S_ISREG(st.st_mode):
        return False
    now = time.time() if now_s is None else now_s
    return now - st.st_mtime_ns / 1e9 >= settle_s


_WORD = re.compile(r"[^\s'\"`:,;=()\[\]{}<>|]+")


def redact(message: str, path: Path) -> str:
    """``message`` with every word of 3+ characters that occurs in ``path``'s content replaced by ``[...]``.

    The file's own path is kept (it names the file; it is not its content). Words are
    compared against the first :data:`REDACT_READ_BYTES` bytes of the file; a file that
    cannot be read any more leaves the message with its quoted values removed instead.
    """
    try:
        with open(path, "rb") as f:
            content = f.read(REDACT_READ_BYTES)
    except OSError:
        content = None
    keep = {str(path), path.name}
    out, pos = [], 0
    for m in _WORD.finditer(message):
        word = m.group(0)
        out.append(message[pos : m.start()])
        pos = m.end()
        if word in keep or word.rstrip(".") in keep or len(word) < 3:
            out.append(word)
        elif content is None:
            out.append(word if word.isalpha() else "[...]")
        else:
            hit = (
                word.encode("utf-8", "surrogateescape") in content
                or word.rstrip(".").encode("utf-8", "surrogateescape") in content
            )
            out.append("[...]" if hit else word)
    out.append(message[pos:])
    text = "".join(out)
    # a quoted piece of the file with something redacted in it goes whole (its short words too)
    text = re.sub(r"'[^']*\[\.\.\.\][^']*'", "'[...]'", text)
    text = re.sub(r'"[^"]*\[\.\.\.\][^"]*"', '"[...]"', text)
    # never more than one line, and a bounded one, in a log line or the run history
    text = " ".join(text.split())
    return text if len(text) <= 500 else text[:497] + "..."
