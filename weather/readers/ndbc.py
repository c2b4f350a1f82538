"""NDBC standard meteorological (stdmet) text files: historical, QC and realtime2.

Layouts accepted
----------------
- Since 2007: two header lines, ``#YY MM DD hh mm WDIR WSPD ...`` (names) and
  ``#yr mo dy hr mn degT m/s ...`` (units, used for conversion).
- Before 2007: one header line without ``#`` (``YYYY MM DD hh [mm] WD WSPD ...``;
  before 1999 ``YY`` two-digit years, read as 19xx); files simplified by
  their users (``buoy_44005_2012.dat``) likewise.
- Realtime2 (45-day) files: newest row first (sorted here), ``MM`` for missing.

Missing-value markers (set to NaN): ``99.0``/``99.00`` in WVHT, DPD, APD, WSPD,
GST, VIS, TIDE; ``999`` in WDIR/WD, MWD; ``999.0`` in ATMP, WTMP, DEWP;
``9999.0`` in PRES/BAR; ``MM`` anywhere.

Mapping (through :mod:`wxops.weather.variables` aliases): WVHT -> hs, DPD -> tp,
APD -> tz, MWD -> wave_dir, WSPD -> wind_speed, WDIR/WD -> wind_dir, TIDE -> water_level
(NDBC: "the water level in feet above or below Mean Lower Low Water", datum MLLW); the rest
(GST, PRES, ATMP, ...) is reported as ignored. NDBC WSPD is the wind speed at
the buoy's anemometer height (about 4-5 m on 3 m discus buoys), NOT at 10 m:
it is kept as the source states it ("wind speed"); adjust to 10 m downstream
if needed. Times are UTC.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from wxops.weather.errors import InputError
from wxops.weather.readers.common import (
    ReadResult,
    dedupe_names,
    finish,
    header_summary,
    localize,
    resolve_columns,
)
from wxops.weather.readers.csv_reader import build_data, numeric_column
from wxops.weather.readers.text import (
    LineMap,
    check_field_counts,
    check_last_line,
    encoding_of,
    head_lines,
    line_offset,
    split_date_times,
    stream_from,
)

__all__ = ["read_ndbc_file", "is_ndbc_header", "MARKERS"]

#: missing-value markers per NDBC column
MARKERS: dict[str, float] = {
    **{c: 99.0 for c in ("WVHT", "DPD", "APD", "WSPD", "GST", "VIS", "TIDE")},
    **{c: 999.0 for c in ("WDIR", "WD", "MWD", "DEWP", "ATMP", "WTMP")},
    **{c: 9999.0 for c in ("PRES", "BAR")},
}
_UNITS_DEFAULT = {
    "WVHT": "m",
    "DPD": "s",
    "APD": "s",
    "WSPD": "m/s",
    "GST": "m/s",
    "WDIR": "degT",
    "WD": "degT",
    "MWD": "degT",
}
_HEADER = re.compile(r"^\s*#?\s*(YY|YYYY|YR)\s+MM\s+DD\s+hh\b")


def is_ndbc_header(line: str) -> bool:
    """True for an NDBC stdmet header line (``#YY  MM DD hh ...`` or ``YYYY MM DD hh ...``)."""
    return bool(_HEADER.match(line))


def read_ndbc_file(
    path: Path, raw: bytes, *, mapping: dict[str, str] | None = None, tz: str | None = None
) -> ReadResult:
    """Read an NDBC stdmet file (see the module docstring)."""
    source = str(path)
    enc = encoding_of(raw)
    head = head_lines(raw, enc, 3)
    if not head or not is_ndbc_header(head[0]):
        raise InputError(
            f"{source}: line 1: not an NDBC stdmet header (expected '#YY  MM DD hh ...')"
        )
    # a repeated name is renamed as in CSV files (WDIR, WDIR.1): pandas refuses duplicates
    names = dedupe_names(head[0].lstrip().lstrip("#").split())
    n_header = 2 if len(head) > 1 and head[1].lstrip().startswith("#") else 1
    units = dict(_UNITS_DEFAULT)
    if n_header == 2:
        unit_row = head[1].lstrip().lstrip("#").split()
        if len(unit_row) == len(names):
            units.update(zip(names, unit_row))
    units = {n: units.get(n) for n in names}
    parts = {"year": names[0], "month": names[1], "day": names[2], "hour": names[3]}
    if len(names) > 4 and names[4] == "mm":
        parts["minute"] = "mm"
    if "TIDE" in names and "TIDE" not in (mapping or {}).values():  # a level, not the tide
        mapping = {"water_level": "TIDE", **(mapping or {})}
    res = resolve_columns(source, names, mapping, exclude=list(parts.values()))
    if not res.variables and not res.components:
        raise InputError(
            f"{source}: no column maps to a known variable (WVHT, DPD, APD, MWD, WSPD, ...; "
            f"{header_summary(names)}); use --map canonical=column"
        )
    check_last_line(source, raw, enc, None, len(names))
    offset = line_offset(raw, n_header)
    line_of = LineMap(raw, n_header + 1, offset)
    check_field_counts(source, raw, offset, None, len(names))
    wanted = {*parts.values(), *res.variables.values(), *res.components.values()}
    try:
        df = pd.read_csv(
            stream_from(raw, offset),
            sep=r"\s+",
            header=None,
            names=names,
            usecols=[n for n in names if n in wanted],
            na_values=["MM"],
            comment="#",
            encoding=enc,
            encoding_errors="replace",
            engine="c",
        )
    except pd.errors.ParserError as exc:
        m = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", str(exc))
        where = (
            f"line {n_header + int(m.group(2))}: {m.group(3)} fields, the header has {m.group(1)}"
            if m
            else "cannot parse the data lines as a table"
        )
        raise InputError(f"{source}: {where}") from None
    if df.empty:
        raise InputError(f"{source}: no data rows")
    times = localize(source, split_date_times(source, df, parts, line_of, century="1900"), tz)

    def numeric(src: str, frame: pd.DataFrame, col: str, lines) -> np.ndarray:
        v = numeric_column(src, frame, col, lines)
        marker = MARKERS.get(col.split(".")[0])
        return np.where(v == marker, np.nan, v) if marker is not None else v

    data, info = build_data(source, df, res, units, line_of, numeric=numeric)
    if info.get("water_level", {}).get("source") == "TIDE":
        info["water_level"]["datum"] = "MLLW"
    frame, _ = finish(source, times, data, None)
    return ReadResult(
        frame=frame,
        variables=info,
        ignored=list(res.ignored),
        format="ndbc",
        source=source,
        n_records=len(df),
    )
