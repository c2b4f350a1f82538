"""Text-file plumbing shared by the CSV and NDBC readers.

Bytes in (gzip undone, BOM removed), the first lines for layout analysis,
byte offsets of lines, 1-based file line numbers of data rows (for messages),
the truncated-last-line check and split date columns (``YEAR M D H [mm]``).
"""

from __future__ import annotations

import csv as _csv
import gzip
import io
import zlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from wxops.weather.errors import InputError

__all__ = [
    "load_bytes",
    "head_lines",
    "line_offset",
    "stream_from",
    "LineMap",
    "split_fields",
    "check_last_line",
    "split_date_times",
    "year_parts",
    "encoding_of",
    "is_comment",
    "check_field_counts",
    "line_number_of",
    "check_line_lengths",
    "MAX_TEXT_BYTES",
    "MAX_LINE_BYTES",
    "MAX_LINES",
]

_GZIP = b"\x1f\x8b"

#: most bytes a text input may hold once decompressed (bounds memory for a small gzip that inflates)
MAX_TEXT_BYTES = 128 * 2**20
#: most lines a text input may hold: peak memory of an ingest grows with rows, so that 2 million
#: rows (38 years at 10 minutes) stay well under 1 GB: measured at the limit (benchmarks/memory.py),
#: ~470 MB for a CSV (~150 B a row over the ~160 MB of a bare ingest process) and ~620 MB for
#: whitespace-separated text (pandas' parser); tests/test_ingest_memory.py holds them under 700
#: and 850 MB
MAX_LINES = 2_000_000
#: longest line a text input may have [bytes] (a field cannot be longer than its line)
MAX_LINE_BYTES = 64 * 2**10


def load_bytes(path: Path) -> bytes:
    """The file's bytes, gunzipped when gzip-compressed (by magic, not extension), BOM removed.

    Bounded: a file (or what a gzip file inflates to) over :data:`MAX_TEXT_BYTES`, or a line
    over :data:`MAX_LINE_BYTES`, is an InputError naming the limit. UTF-16 text (with a BOM)
    is re-encoded as UTF-8; invalid UTF-16 is an InputError.
    """
    source = str(path)
    try:
        with open(path, "rb") as f:
            magic = f.read(2)
            f.seek(0)
            if magic == _GZIP:
                raw = _gunzip(source, f)
            else:
                raw = f.read(MAX_TEXT_BYTES + 1)
                if len(raw) > MAX_TEXT_BYTES:
                    raise InputError(
                        f"{source}: larger than the limit of {MAX_TEXT_BYTES // 2**20} MiB for a "
                        f"text file; split it"
                    )
    except FileNotFoundError:
        raise InputError(f"{source}: no such file") from None
    except IsADirectoryError:
        raise InputError(f"{source}: is a directory, not a file") from None
    except OSError as exc:
        raise InputError(f"{source}: cannot read: {exc.strerror or type(exc).__name__}") from None
    if raw[:3] == b"\xef\xbb\xbf":
        raw = raw[3:]
    elif raw[:2] in (b"\xff\xfe", b"\xfe\xff"):  # UTF-16 text ("Unicode text" exports)
        try:
            raw = raw.decode("utf-16").encode("utf-8")
        except UnicodeDecodeError as exc:
            why = "an odd number of bytes" if len(raw) % 2 else "invalid UTF-16"
            raise InputError(
                f"{source}: not valid UTF-16 text ({why}, at byte {exc.start}); save it as UTF-8"
            ) from None
    n_lines = raw.count(b"\n")
    if n_lines > MAX_LINES:
        raise InputError(
            f"{source}: {n_lines} lines, over the limit of {MAX_LINES} for a text input; split it in time"
        )
    check_line_lengths(source, raw)
    return raw


def _gunzip(source: str, f) -> bytes:
    """Inflate a gzip stream, reading at most :data:`MAX_TEXT_BYTES` + 1 bytes (bounded memory)."""
    try:
        with gzip.GzipFile(fileobj=f) as z:
            raw = z.read(MAX_TEXT_BYTES + 1)
    except (OSError, EOFError, zlib.error) as exc:
        raise InputError(
            f"{source}: corrupt or truncated gzip file ({type(exc).__name__})"
        ) from None
    if len(raw) > MAX_TEXT_BYTES:
        raise InputError(
            f"{source}: inflates to more than {MAX_TEXT_BYTES // 2**20} MiB, the limit for a text "
            f"input; decompress and split it"
        )
    return raw


def check_line_lengths(source: str, raw: bytes) -> None:
    """InputError naming the first line longer than :data:`MAX_LINE_BYTES` (vectorised over the bytes)."""
    if len(raw) <= MAX_LINE_BYTES:
        return
    a = np.frombuffer(raw, dtype=np.uint8)
    ends = np.r_[np.flatnonzero(a == 10), a.size]
    lengths = np.diff(np.r_[-1, ends]) - 1
    long = np.flatnonzero(lengths > MAX_LINE_BYTES)
    if long.size:
        i = int(long[0])
        raise InputError(
            f"{source}: line {i + 1}: {int(lengths[i])} bytes long, over the limit of "
            f"{MAX_LINE_BYTES // 2**10} KiB per line"
        )


def encoding_of(raw: bytes) -> str:
    """``utf-8`` when the start of the file decodes as UTF-8, else ``latin-1``."""
    try:
        raw[:65536].decode("utf-8")
    except UnicodeDecodeError as exc:
        if exc.start < 65536 - 4:  # not just a character cut at the sample's end
            return "latin-1"
    return "utf-8"


def head_lines(raw: bytes, encoding: str, n: int = 400) -> list[str]:
    """The first ``n`` lines (without line endings)."""
    pos, out = 0, []
    while len(out) < n and pos < len(raw):
        end = raw.find(b"\n", pos)
        end = len(raw) if end < 0 else end
        out.append(raw[pos:end].decode(encoding, errors="replace").rstrip("\r"))
        pos = end + 1
    return out


def line_offset(raw: bytes, k: int) -> int:
    """Byte offset of 0-based line ``k``."""
    pos = 0
    for _ in range(k):
        nl = raw.find(b"\n", pos)
        if nl < 0:
            return len(raw)
        pos = nl + 1
    return pos


def stream_from(raw: bytes, offset: int) -> io.BytesIO:
    """A binary stream of ``raw`` from byte ``offset`` on, for a parser: not a copy of the text.

    ``BytesIO`` shares a ``bytes`` object until written to, where ``raw[offset:]`` copies it
    (128 MiB at the text limit).
    """
    stream = io.BytesIO(raw)
    stream.seek(offset)
    return stream


def is_comment(line: str) -> bool:
    return line.lstrip().startswith("#")


class LineMap:
    """1-based file line of the i-th data row (rows as pandas counts them: blank and comment lines skipped).

    Computed lazily, on error only: a plain scan of the lines.
    """

    def __init__(self, raw: bytes, first_line: int, offset: int, *, skip_comments: bool = True):
        self.raw, self.first_line, self.offset, self.skip_comments = (
            raw,
            first_line,
            offset,
            skip_comments,
        )

    def __call__(self, row: int) -> int:
        pos, line, seen = self.offset, self.first_line, -1
        raw = self.raw
        while pos < len(raw):
            end = raw.find(b"\n", pos)
            end = len(raw) if end < 0 else end
            text = raw[pos:end].strip()
            if text and not (self.skip_comments and text.startswith(b"#")):
                seen += 1
                if seen == row:
                    return line
            line += 1
            pos = end + 1
        return line


def split_fields(line: str, sep: str | None) -> list[str]:
    """Fields of one line: whitespace-separated when ``sep`` is None, else CSV-quoted."""
    if sep is None:
        return line.split()
    try:
        return [
            f.strip() for f in next(_csv.reader([line], delimiter=sep, skipinitialspace=True), [])
        ]
    except _csv.Error:  # a stray carriage return or quote: split plainly; the parser names the line
        return [f.strip() for f in line.split(sep)]


def check_last_line(source: str, raw: bytes, encoding: str, sep: str | None, n_fields: int) -> None:
    """InputError when the last data line may be incomplete (a file cut mid-line, or still being written).

    Refused: a last data line with fewer fields than the header, and a last data line without its
    line end, unless the file is fixed-width and that line has exactly the length of the data line
    before it (NORA10 files end so: every column is complete). A file cut inside its last number
    keeps its field count, so the line end is the only evidence that the line is whole.
    """
    _check_line_end(source, raw, sep)
    end = len(raw)
    while True:
        body = raw[:end].rstrip(b"\r\n")
        if not body.strip():
            return
        start = body.rfind(b"\n") + 1
        line = body[start:].decode(encoding, errors="replace")
        if line.strip() and not line.lstrip().startswith("#"):
            break
        end = start
    fields = split_fields(line, sep)
    if len(fields) < n_fields:
        lineno = body.count(b"\n") + 1
        raise InputError(
            f"{source}: line {lineno}: truncated last line ({len(fields)} of {n_fields} "
            f"fields); the file ends half-way through a line"
        )


def _check_line_end(source: str, raw: bytes, sep: str | None) -> None:
    if not raw or raw.endswith(b"\n"):
        return
    start = raw.rfind(b"\n") + 1
    last = raw[start:].rstrip(b"\r")
    if not last.strip() or last.lstrip().startswith(b"#"):
        return  # no data after the last line end
    lineno = raw.count(b"\n") + 1
    if start:
        prev_end = start - 1
        prev_start = raw.rfind(b"\n", 0, prev_end) + 1
        prev = raw[prev_start:prev_end].rstrip(b"\r")
        if sep is None and len(prev) == len(last) and _same_layout(prev, last):
            return  # fixed-width: the last line is as long as the one before it
    raise InputError(
        f"{source}: line {lineno}: the last line has no line end, so it may be cut short (a file "
        f"truncated or still being written); if the file is complete, end it with a newline"
    )


def _same_layout(a: bytes, b: bytes) -> bool:
    """Blanks at the same positions: the two lines share one fixed-width layout."""
    x = np.frombuffer(a, dtype=np.uint8) == 32
    y = np.frombuffer(b, dtype=np.uint8) == 32
    # fields right-aligned in fixed columns: the last character of every field is in the same place
    return bool(x.any() and np.array_equal(x[1:] & ~x[:-1], y[1:] & ~y[:-1]) and x[-1] == y[-1])


def line_number_of(raw: bytes, pos: int) -> int:
    """1-based line number of byte position ``pos``."""
    return raw.count(b"\n", 0, pos) + 1


def check_field_counts(
    source: str, raw: bytes, offset: int, sep: str | None, n_fields: int
) -> None:
    """InputError naming the first data line (from byte ``offset``) with other than ``n_fields`` fields.

    Vectorised (numpy over the bytes): separators (or whitespace-separated
    tokens) are counted per line; blank and ``#`` lines are skipped. Files with
    quotes are left to the parser (a quoted field may hold the delimiter).
    """
    a = np.frombuffer(raw, dtype=np.uint8, offset=offset)
    if a.size == 0 or (sep is not None and b'"' in raw[offset:]):
        return
    nl = np.flatnonzero(a == 10)
    space = (a == 32) | (a == 9) | (a == 13) | (a == 10)
    if sep is None:
        marks = np.flatnonzero(~space & np.r_[True, space[:-1]])
    else:
        marks = np.flatnonzero(a == ord(sep))
    # marks per line: how many lie before each line end (cheap: one lookup per line)
    counts = np.diff(np.r_[0, np.searchsorted(marks, nl), marks.size])
    if sep is not None:
        counts = counts + 1
    starts = np.r_[0, nl + 1]
    if starts[-1] == a.size:  # the file ends with a newline: no last line after it
        starts, counts = starts[:-1], counts[:-1]
    filled = np.logical_or.reduceat(~space, starts)  # each segment holds its line's '\n' (a space)
    bad = np.flatnonzero(filled & (counts != n_fields))
    for i in bad:
        line = raw[offset + starts[i] : offset + (nl[i] if i < nl.size else a.size)]
        if line.lstrip().startswith(b"#"):
            continue
        raise InputError(
            f"{source}: line {line_number_of(raw, offset + starts[i])}: {counts[i]} fields, "
            f"the header has {n_fields}"
        )


def _int_part(source: str, df: pd.DataFrame, col: str, line_of) -> np.ndarray:
    s = df[col]
    v = pd.to_numeric(s, errors="coerce").to_numpy(dtype=np.float64)
    bad = np.isnan(v) | (v != np.round(v))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(
            f"{source}: line {line_of(i)}: column {col!r}: time part is not a whole number"
        )
    if (np.abs(v) > 1e6).any():
        i = int(np.flatnonzero(np.abs(v) > 1e6)[0])
        raise InputError(f"{source}: line {line_of(i)}: column {col!r}: time part out of range")
    return v.astype(np.int64)


#: valid range of each split date part (no rollover: hour 25 is an error, not the next day)
_PART_RANGE = {
    "month": (1, 12),
    "day": (1, 31),
    "hour": (0, 23),
    "minute": (0, 59),
    "second": (0, 59),
}


def split_date_times(
    source: str, df: pd.DataFrame, parts: dict[str, str], line_of, *, century: str = "pivot"
) -> pd.DatetimeIndex:
    """Naive times from split columns ``parts`` = {"year": col, "month": col, "day": col[, "hour", "minute"]}.

    Two-digit years: ``century="pivot"`` reads 69-99 as 19xx and 00-68 as 20xx
    (POSIX); ``"1900"`` adds 1900 (NDBC files before 1999).
    """
    values = {k: _int_part(source, df, c, line_of) for k, c in parts.items()}
    y = values["year"]
    if len(y) and y.max() < 100:
        values["year"] = y + 1900 if century == "1900" else np.where(y >= 69, y + 1900, y + 2000)
    from wxops.weather.readers.common import YEAR_RANGE

    ranges = {"year": YEAR_RANGE, **_PART_RANGE}
    for k, v in values.items():
        lo, hi = ranges[k]
        out = (v < lo) | (v > hi)
        if out.any():
            i = int(np.flatnonzero(out)[0])
            raise InputError(
                f"{source}: line {line_of(i)}: column {parts[k]!r}: {k} {int(v[i])} out of range "
                f"({lo}-{hi})"
            )
    times = pd.to_datetime(pd.DataFrame(values), errors="coerce")
    bad = times.isna().to_numpy()
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        shown = " ".join(f"{parts[k]}={values[k][i]}" for k in values)
        raise InputError(f"{source}: line {line_of(i)}: invalid date/time ({shown})")
    return pd.DatetimeIndex(times)


def year_parts(names: Sequence[str]) -> dict[str, str] | None:
    """Split date columns among ``names``: year, month, day [, hour, minute], or None.

    Case matters for ``MM`` (month) versus ``mm`` (minute), as NDBC writes them.
    """

    def find(pred) -> str | None:
        return next((n for n in names if pred(n.lstrip("#").strip())), None)

    year = find(lambda n: n.lower() in {"year", "yyyy", "yy", "yr"})
    month = find(lambda n: n in {"M", "MM", "Mo", "MO", "mo"} or n.lower() in {"month", "mon"})
    day = find(lambda n: n.lower() in {"d", "dd", "day", "dy"})
    if not (year and month and day):
        return None
    parts = {"year": year, "month": month, "day": day}
    hour = find(lambda n: n.lower() in {"h", "hh", "hour", "hr"})
    minute = find(lambda n: n == "mm" or n.lower() in {"mn", "min", "minute", "mi"})
    if hour:
        parts["hour"] = hour
        if minute:
            parts["minute"] = minute
    return parts
