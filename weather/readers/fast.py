"""Fast path for plain delimited files: pyarrow's multi-threaded CSV parser and strptime.

Used when the delimiter is one character, numbers use a decimal point and the
data part holds no ``#``. A row with the wrong number of fields is an
InputError naming its line. Anything else pyarrow rejects (a non-numeric value,
a time that does not parse or that Arrow would roll over, such as 2000-02-30)
returns None, and the caller falls back to the pandas C parser and pandas time
parsing, which find the line, column and value for the error message. Both
paths give the same values (tested).
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.csv as pacsv

from wxops.weather.errors import InputError
from wxops.weather.readers.common import MISSING_TOKENS, YEAR_RANGE
from wxops.weather.readers.text import line_number_of

__all__ = ["fast_table", "fast_times", "release_arrow_memory"]

# ISO-like shapes of the first value -> strptime format (offset appended as %z).
_SHAPES = [
    (re.compile(r"\d{4}-\d{2}-\d{2}[ ]\d{2}:\d{2}:\d{2}"), "%Y-%m-%d %H:%M:%S"),
    (re.compile(r"\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}"), "%Y-%m-%dT%H:%M:%S"),
    (re.compile(r"\d{4}-\d{2}-\d{2}[ ]\d{2}:\d{2}"), "%Y-%m-%d %H:%M"),
    (re.compile(r"\d{4}-\d{2}-\d{2}T\d{2}:\d{2}"), "%Y-%m-%dT%H:%M"),
]
_OFFSET = re.compile(r"[+-]\d{2}:?\d{2}")


def release_arrow_memory() -> None:
    """Hand the memory Arrow's allocator keeps after a read back to the system.

    Arrow's pool (mimalloc) holds on to freed blocks: after parsing 2 million rows it kept
    ~200 MB that nothing used while the store (DuckDB, its own allocator) inserted the rows.
    """
    pa.default_memory_pool().release_unused()


def fast_table(
    source: str,
    raw: bytes,
    offset: int,
    names: list[str],
    usecols: list[str],
    str_cols: set[str],
    sep: str,
) -> pa.Table | None:
    """The data part of ``raw`` (from byte ``offset``) as an Arrow table, or None when pyarrow rejects it.

    A row with the wrong number of fields is an InputError naming its line.
    """
    types = {c: (pa.string() if c in str_cols else pa.float64()) for c in usecols}
    invalid: list[tuple[int, str]] = []

    def on_invalid(row) -> str:
        invalid.append((row.actual_columns, row.text))
        return "skip"

    try:
        table = pacsv.read_csv(
            pa.py_buffer(memoryview(raw)[offset:]),
            read_options=pacsv.ReadOptions(column_names=names),
            parse_options=pacsv.ParseOptions(delimiter=sep, invalid_row_handler=on_invalid),
            convert_options=pacsv.ConvertOptions(
                include_columns=usecols,
                column_types=types,
                null_values=MISSING_TOKENS,
                strings_can_be_null=True,
            ),
        )
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError, pa.ArrowTypeError):
        return None
    if invalid:
        n, text = invalid[0]
        pos = raw.find(text.encode("utf-8"), offset)
        where = f"line {line_number_of(raw, pos)}" if pos >= 0 else "a line"
        raise InputError(f"{source}: {where}: {n} fields, the header has {len(names)}")
    return table


def _guess(first: str) -> str | None:
    for pat, fmt in _SHAPES:
        m = pat.match(first)
        if m:
            rest = first[m.end() :]
            if not rest:
                return fmt
            if _OFFSET.fullmatch(rest):
                return fmt + "%z"
            return None
    return None


def fast_times(column: pa.ChunkedArray, fmt: str | None) -> pd.DatetimeIndex | None:
    """Times of a string column with ``fmt`` (or an ISO shape guessed from the first value), or None.

    Parsed one chunk (CSV block) at a time into one array of seconds: the whole-column
    temporaries (trimmed strings, day strings, day numbers) cost ~100 MB at 2 million rows.
    """
    if column.null_count or len(column) == 0:
        return None
    fmt = fmt or _guess(pc.utf8_trim_whitespace(column.slice(0, 1))[0].as_py())
    # Only formats that start with the date at fixed positions, so the day can be
    # checked: Arrow's strptime rolls 2000-02-30 over to 2000-03-01 where pandas refuses.
    if fmt is None or not fmt.startswith("%Y-%m-%d") or "%f" in fmt:
        return None
    out = np.empty(len(column), dtype="datetime64[s]")
    pos, tz = 0, None
    for chunk in column.chunks:
        parsed = _chunk_seconds(chunk, fmt)
        if parsed is None:
            return None
        seconds, tz = parsed
        out[pos : pos + len(seconds)] = seconds
        pos += len(seconds)
    lo = np.datetime64(f"{YEAR_RANGE[0]:04d}-01-01")
    hi = np.datetime64(f"{YEAR_RANGE[1] + 1:04d}-01-01")
    if out.min() < lo or out.max() >= hi:
        return None  # the slow path names the line
    times = pd.DatetimeIndex(out)
    return times.tz_localize(tz) if tz else times  # ``%z``: Arrow gives UTC


def _chunk_seconds(chunk: pa.Array, fmt: str) -> tuple[np.ndarray, str | None] | None:
    """One chunk's times (``datetime64[s]``, their zone), or None when one does not parse or rolls over."""
    stripped = pc.utf8_trim_whitespace(chunk)
    try:
        ts = pc.strptime(stripped, format=fmt, unit="s", error_is_null=True)
        if ts.null_count:
            return None
        day = pc.cast(pc.utf8_slice_codeunits(stripped, 8, 10), pa.int64())
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
        return None
    if not pc.all(pc.equal(day, pc.day(ts))).as_py():
        return None
    return ts.to_numpy(zero_copy_only=False), ts.type.tz
