"""Delimited and fixed-width text series (CSV, ``;``, ``; ``, tab, whitespace), gzip or not.

Layout found from the file itself
---------------------------------
- ``#`` lines are comments; ``LATITUDE:x`` / ``LONGITUDE:y`` in comments or
  preamble lines give the position (NORA3, ERA5 point exports, NORA10).
- The header is the last non-comment line before the first run of data lines
  (lines starting with a digit), so multi-line preambles (NORA10: title,
  position, group labels, names) need no option.
- The delimiter is the first of tab, ``;``, ``,``, ``|`` that splits the header
  and the first data lines into the same number of fields, else whitespace.
  Spaces after a delimiter are skipped; ``;``/tab files with ``1,5`` numbers
  use a decimal comma.
- Units in brackets at the end of a header (``significant wave height (m)``)
  are converted (cm, ft, knots, km/h, ...); an ERA5-style comment table
  ``#name,standard_name,long_name,units`` gives units too.
- Time: a column named ``time``/``date``/``datetime``/``timestamp``/``time_index``/
  ``valid_time`` (ISO 8601; offsets converted to UTC; ``time (YYYY-MM-DD-HH)``
  implies that format; ``time_format`` overrides), else split columns
  ``YEAR M D H [mm]`` / ``YY MM DD hh mm`` (two-digit years: 69-99 -> 19xx,
  00-68 -> 20xx), else separate ``date`` and ``time`` (``HH:MM``) columns, else
  a first column that parses as ISO times. Naive times are in ``tz``, else in
  the zone the time header states (``time (UTC+01:00)``), else UTC.
- Missing values: empty fields and ``NA``, ``NaN``, ``null``, ``MM``, ``-``, ``--``, ``N/A``.
  Numeric sentinels such as ``-999`` are NOT treated as missing (they would be
  flagged by QC): map them away before ingesting, or use the NDBC reader.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from wxops.weather.errors import InputError
from wxops.weather.readers.common import (
    MISSING_TOKENS,
    ReadResult,
    Resolved,
    convert,
    dedupe_names,
    finish,
    first_bad,
    header_summary,
    localize,
    parse_times,
    resolve_columns,
    safe_name,
    uv_to_speed_dir,
)
from wxops.weather.readers.fast import fast_table, fast_times, release_arrow_memory
from wxops.weather.readers.forecast_archive import MAX_SERIES
from wxops.weather.readers.text import (
    LineMap,
    check_field_counts,
    check_last_line,
    encoding_of,
    head_lines,
    is_comment,
    line_offset,
    split_date_times,
    split_fields,
    stream_from,
    year_parts,
)
from wxops.weather.variables import header_units, normalise_header

__all__ = ["read_csv_file", "NA_VALUES", "build_data", "numeric_column", "MAX_COLUMNS"]

#: most columns a text file may have (a bound on what a small file can make us allocate)
MAX_COLUMNS = 1000

NA_VALUES = MISSING_TOKENS
_TIME_NAMES = {
    "time",
    "date",
    "datetime",
    "date_time",
    "date/time",
    "timestamp",
    "time_index",
    "valid_time",
    "time_utc",
    "datetime_utc",
    "utc",
}
_ISSUED_NAMES = {
    "issued",
    "issue_time",
    "forecast_reference_time",
    "issue",
    "issuetime",
    "analysis_time",
    "reference_time",
    "run_time",
    "forecast_time_issued",
}
_LAT, _LON, _DEPTH = (
    {"lat", "latitude"},
    {"lon", "longitude", "long"},
    {"water_depth", "depth_m", "water depth"},
)
_DATA_START = re.compile(r'^\s*"?[+-]?\.?\d')
_SEPS = ("\t", ";", ",", "|")


def _find_header(source: str, head: list[str]) -> tuple[int, int]:
    """(header line index, first data line index), 0-based."""
    content = [i for i, line in enumerate(head) if line.strip() and not is_comment(line)]
    if not content:
        raise InputError(f"{source}: empty file (no header or data lines)")

    def shape(line: str) -> tuple[int, ...]:
        counts = (line.count(","), line.count(";"), line.count("\t"), line.count("|"))
        return counts if any(counts) else (len(line.split()),)

    for k, i in enumerate(content):
        if not _DATA_START.match(head[i]):
            continue
        # A data line starts a run of lines that mostly look like it (a bad value or a
        # truncated last line does not move the header; a preamble line "3-hourly" does not start data).
        after = [head[j] for j in content[k + 1 : k + 6]]
        datalike = [a for a in after if _DATA_START.match(a)]
        if not after or (
            2 * len(datalike) >= len(after) and any(shape(d) == shape(head[i]) for d in datalike)
        ):
            if k == 0:
                raise InputError(
                    f"{source}: line {i + 1}: no header line with column names before the data"
                )
            return content[k - 1], i
    if len(head) < 400:
        raise InputError(
            f"{source}: no data rows (no run of lines starting with a number after a header line)"
        )
    raise InputError(f"{source}: cannot find where the data start in the first 400 lines")


_DATE = re.compile(r"\d{4}-\d{2}-\d{2}|\d{4}/\d{2}/\d{2}|\d{2}[./-]\d{2}[./-]\d{4}|\d{8}")
_CLOCK = re.compile(r"\d{1,2}:\d{2}(:\d{2}(\.\d+)?)?")


def _sniff(
    source: str, head: list[str], header: int, data: int
) -> tuple[str | None, str, str | None]:
    """(delimiter or None for whitespace, decimal mark, layout quirk).

    Quirks: ``"trailing"`` (data lines end with a delimiter the header lacks),
    ``"clock"`` (whitespace-separated, the time ``2000-01-01 00:00`` splits in two).
    """
    sample = [line for line in head[data : data + 30] if line.strip() and not is_comment(line)]
    hline = head[header]

    def fits(counts: list[int], n: int) -> bool:
        # the first data line and most others (one bad line is reported later, with its number)
        return n > 1 and counts[0] == n and 2 * sum(c == n for c in counts) >= len(counts)

    for sep in _SEPS:
        if sep not in hline and sep not in sample[0]:
            continue
        n = len(split_fields(hline, sep))
        fields = [split_fields(line, sep) for line in sample]
        quirk = None
        if not fits([len(f) for f in fields], n):
            if not (
                fits([len(f) for f in fields], n + 1)
                and all(f[-1] == "" for f in fields if len(f) == n + 1)
            ):
                continue
            quirk = "trailing"
        decimal = "."
        if sep != "," and any(re.fullmatch(r"[+-]?\d+,\d+", f) for f in fields[0]):
            decimal = ","
        return sep, decimal, quirk
    counts, n = [len(line.split()) for line in sample], len(hline.split())
    if fits(counts, n):
        return None, ".", None
    first = sample[0].split()
    if fits(counts, n + 1) and _DATE.fullmatch(first[0]) and _CLOCK.fullmatch(first[1]):
        return None, ".", "clock"
    raise InputError(
        f"{source}: line {header + 1}: cannot find the delimiter: the header and the data lines "
        f"after it do not split into the same number of fields with tab, ';', ',', '|' or spaces"
    )


def _implied_format(units: str | None) -> str | None:
    """``YYYY-MM-DD-HH`` -> ``%Y-%m-%d-%H``; None when ``units`` is not such a pattern."""
    if not units or "YY" not in units.upper():
        return None
    out, prev = [], ""
    for tok in re.findall(r"YYYY|YY|MM|DD|HH|hh|mm|MI|SS|ss|.", units):
        code = {
            "YYYY": "%Y",
            "YY": "%y",
            "DD": "%d",
            "HH": "%H",
            "hh": "%H",
            "mm": "%M",
            "MI": "%M",
            "SS": "%S",
            "ss": "%S",
        }.get(tok)
        if tok == "MM":
            code = "%M" if prev in ("HH", "hh") else "%m"
        out.append(code or tok.replace("%", "%%"))
        if code:
            prev = tok
    return "".join(out)


def _comment_info(
    lines: list[str], names: list[str]
) -> tuple[float | None, float | None, dict[str, str]]:
    """Position from ``LATITUDE:``/``LONGITUDE:`` and units from a ``#name,...,units`` table."""
    lat = lon = None
    units: dict[str, str] = {}
    for line in lines:
        if lat is None and (m := re.search(r"LATITUDE\s*[:=]\s*([+-]?\d+(?:\.\d*)?)", line, re.I)):
            lat = float(m.group(1))
        if lon is None and (m := re.search(r"LONGITUDE\s*[:=]\s*([+-]?\d+(?:\.\d*)?)", line, re.I)):
            lon = float(m.group(1))
        if is_comment(line) and "," in line:
            parts = [p.strip() for p in line.lstrip().lstrip("#").split(",")]
            if len(parts) >= 2 and parts[0] in names and parts[-1] not in ("", "-"):
                units[parts[0]] = parts[-1]
    return lat, lon, units


def _time_column(names: list[str], issued: set[str]) -> str | None:
    for n in names:
        norm = normalise_header(n)
        if n not in issued and (norm in _TIME_NAMES or norm.startswith(("time_", "time "))):
            return n
    return None


def _clock_column(names: list[str], first_row: list[str]) -> tuple[str, str] | None:
    """(date column, clock column) when the date and the time of day are separate columns."""
    norm = [normalise_header(n) for n in names]
    date = next((n for n, m in zip(names, norm) if m in {"date", "dato", "day", "yyyymmdd"}), None)
    clock = next(
        (n for n, m in zip(names, norm) if m in {"time", "hour", "clock", "time_of_day", "hhmm"}),
        None,
    )
    if not (date and clock):
        return None
    value = first_row[names.index(clock)] if names.index(clock) < len(first_row) else ""
    return (
        (date, clock) if re.fullmatch(r"\d{1,2}:\d{2}(:\d{2})?", value.strip().strip('"')) else None
    )


def _header_tz(units: str | None) -> str | None:
    """A time zone written in the time column's header: ``time (UTC)``, ``time (UTC+01:00)``."""
    if not units:
        return None
    u = units.strip()
    if u.upper() in {"UTC", "GMT", "Z"}:
        return "UTC"
    if re.fullmatch(r"(?:UTC|GMT)?\s*[+-]\d{1,2}(?::?\d{2})?", u, re.I) or re.fullmatch(
        r"[A-Za-z]+/[A-Za-z_]+", u
    ):
        return u
    return None


def numeric_column(source: str, df: pd.DataFrame, col: str, line_of) -> np.ndarray:
    s = df[col]
    if pd.api.types.is_numeric_dtype(s.dtype):
        return s.to_numpy(dtype=np.float64, na_value=np.nan)
    stripped = s.str.strip()
    v = pd.to_numeric(stripped.where(~stripped.isin(NA_VALUES)), errors="coerce")
    bad = (v.isna() & stripped.notna() & ~stripped.isin(NA_VALUES)).to_numpy()
    if bad.any():
        i = first_bad(bad)
        raise InputError(
            f"{source}: line {line_of(i)}: column {safe_name(col)!r}: not a number "
            f"({len(str(s.iloc[i]))} characters)"
        )
    return v.to_numpy(dtype=np.float64, na_value=np.nan)


def build_data(
    source: str,
    df: pd.DataFrame,
    res: Resolved,
    units: dict[str, str | None],
    line_of,
    numeric=numeric_column,
) -> tuple[dict[str, np.ndarray], dict[str, dict]]:
    """Canonical arrays (converted) and the ``variables`` provenance for a parsed table."""
    data, info = {}, {}
    for var, col in res.variables.items():
        data[var] = convert(source, var, numeric(source, df, col, line_of), units.get(col), col)
        info[var] = {"source": col, "units": units.get(col)}
    for kind, towards in (("wind", False), ("current", True)):
        u, v = res.components.get(f"{kind}_u"), res.components.get(f"{kind}_v")
        if u is None or v is None:
            continue
        uu = convert(source, f"{kind}_speed", numeric(source, df, u, line_of), units.get(u), u)
        vv = convert(source, f"{kind}_speed", numeric(source, df, v, line_of), units.get(v), v)
        speed, direction = uv_to_speed_dir(uu, vv, towards=towards)
        for var, values in ((f"{kind}_speed", speed), (f"{kind}_dir", direction)):
            if var not in data:
                data[var] = values
                info[var] = {"source": f"{u},{v}", "units": units.get(u)}
    return data, info


def _no_variables(source: str, names: list[str]) -> InputError:
    return InputError(
        f"{source}: no column maps to a known variable (hs, tp, tz, wave_dir, wind_speed, ... "
        f"or an alias of one; {header_summary(names)}); use --map canonical=column "
        f"(e.g. --map hs=COLUMN)"
    )


@dataclass
class _Layout:
    """What the first lines say: where the data start, how to split them, which column is what."""

    first: int  # 0-based index of the first data line
    sep: str | None  # None: whitespace
    decimal: str
    names: list[str]
    units: dict[str, str | None]
    lat: float | None
    lon: float | None
    res: Resolved
    parts: dict[str, str] | None  # split date columns
    clock: str | None  # time-of-day column beside a date column
    pos_cols: dict[str, str | None]  # lat / lon / depth columns

    @property
    def wanted(self) -> list[str]:
        r = self.res
        keep = {
            *(self.parts.values() if self.parts else ()),
            *(c for c in (r.time, r.issued, self.clock) if c),
            *r.variables.values(),
            *r.components.values(),
            *(c for c in self.pos_cols.values() if c),
        }
        return [n for n in self.names if n in keep]


def _layout(source: str, head: list[str], mapping: dict[str, str] | None) -> _Layout:
    header, first = _find_header(source, head)
    sep, decimal, quirk = _sniff(source, head, header, first)
    header_names = split_fields(head[header], sep)
    if len(header_names) > MAX_COLUMNS:
        raise InputError(
            f"{source}: line {header + 1}: {len(header_names)} columns, over the limit of "
            f"{MAX_COLUMNS}"
        )
    if quirk == "trailing":
        header_names.append("")  # the empty field after the last delimiter
    elif quirk == "clock":
        header_names.insert(1, f"{header_names[0]}.clock")
    names = dedupe_names([n or f"column{i + 1}" for i, n in enumerate(header_names)])
    lat, lon, table_units = _comment_info(head[:first], names)
    units = {n: table_units.get(n) or header_units(n) for n in names}
    issued_cands = [n for n in names if normalise_header(n) in _ISSUED_NAMES]
    mapped_time = bool(mapping and "time" in mapping)
    tcol = _time_column(names, set(issued_cands))
    clock = None
    if quirk == "clock":
        tcol, clock = names[0], names[1]
    elif (both := _clock_column(names, split_fields(head[first], sep))) is not None:
        tcol, clock = both
    parts = None if tcol or mapped_time else year_parts(names)
    by_norm = {n: normalise_header(n) for n in names}
    pos_cols = {
        k: next((n for n in names if by_norm[n] in s), None)
        for k, s in (("lat", _LAT), ("lon", _LON), ("depth", _DEPTH))
    }
    excl = [
        *(parts.values() if parts else ()),
        *(c for c in pos_cols.values() if c),
        *([clock] if clock else []),
        *([names[-1]] if quirk == "trailing" else []),
    ]
    if tcol is None and parts is None and not mapped_time:
        value = pd.Series(split_fields(head[first], sep)[:1])
        if pd.to_datetime(value, format="ISO8601", errors="coerce").notna()[0]:
            tcol = names[0]  # an unnamed index column of times (pandas' to_csv)
    res = resolve_columns(
        source,
        names,
        mapping,
        time_candidates=[tcol] if tcol else [],
        issued_candidates=issued_cands,
        exclude=excl,
    )
    if res.time is None and parts is None:
        raise InputError(
            f"{source}: no time column found (a column named time, date or datetime, or "
            f"year/month/day/hour columns; {header_summary(names)}); use --map time=COLUMN "
            f"(and --time-format)"
        )
    if not res.variables and not res.components:
        raise _no_variables(source, names)
    return _Layout(first, sep, decimal, names, units, lat, lon, res, parts, clock, pos_cols)


def _time_format(
    lay: _Layout, time_format: str | None, tz: str | None
) -> tuple[str | None, str | None]:
    """(strftime format, zone) of the time column: the options, else what its header states."""
    units = header_units(lay.res.time)
    return time_format or _implied_format(units), tz or _header_tz(units)


def _arrow_times(
    source: str, lay: _Layout, table, time_format: str | None, tz: str | None
) -> pd.DatetimeIndex | None:
    """The times of a one-column time parsed by Arrow (fast path), or None: pandas parses them."""
    if lay.parts is not None or lay.clock:
        return None
    fmt, tz = _time_format(lay, time_format, tz)
    times = fast_times(table.column(lay.res.time), fmt)
    return None if times is None else localize(source, times, tz)


def _times(
    source: str,
    lay: _Layout,
    df: pd.DataFrame,
    time_format: str | None,
    tz: str | None,
    line_of,
) -> pd.DatetimeIndex:
    """The times parsed in pandas (split date columns, date and clock columns, any format)."""
    res = lay.res
    if lay.parts is not None:
        return localize(source, split_date_times(source, df, lay.parts, line_of), tz)
    fmt, tz = _time_format(lay, time_format, tz)
    if lay.clock:  # separate date and clock columns
        values = df[res.time].str.strip() + " " + df[lay.clock].str.strip()
        return parse_times(
            source,
            values,
            time_format=fmt,
            tz=tz,
            line_of=line_of,
            column=f"{res.time} {lay.clock}",
        )
    return parse_times(
        source, df[res.time], time_format=fmt, tz=tz, line_of=line_of, column=res.time
    )


def read_csv_file(
    path: Path,
    raw: bytes,
    *,
    mapping: dict[str, str] | None = None,
    time_format: str | None = None,
    tz: str | None = None,
) -> ReadResult:
    """Read a delimited or fixed-width text series (see the module docstring for the rules)."""
    source = str(path)
    enc = encoding_of(raw)
    lay = _layout(source, head_lines(raw, enc), mapping)
    res, names = lay.res, lay.names
    check_last_line(source, raw, enc, lay.sep, len(names))
    offset = line_offset(raw, lay.first)
    line_of = LineMap(raw, lay.first + 1, offset)
    str_cols = {c: "str" for c in (res.time, res.issued, lay.clock) if c}
    table = None
    if lay.sep is not None and lay.decimal == "." and enc == "utf-8" and raw.find(b"#", offset) < 0:
        table = fast_table(source, raw, offset, names, lay.wanted, set(str_cols), lay.sep)
    times = None
    if table is None:
        check_field_counts(
            source, raw, offset, lay.sep, len(names)
        )  # pandas fills short rows silently
        df = _parse(
            source, raw, offset, lay.first, names, lay.wanted, str_cols, lay.sep, lay.decimal, enc
        )
    else:
        times = _arrow_times(source, lay, table, time_format, tz)  # None for an empty table
        # Times Arrow parsed leave their strings out of the frame (pandas copies them: 30 MB at
        # 2 million rows); the Arrow table goes once converted (its memory is handed back below).
        df = (table if times is None else table.drop_columns([res.time])).to_pandas()
        del table
    if df.empty:
        raise InputError(f"{source}: no data rows")
    if times is None:
        times = _times(source, lay, df, time_format, tz, line_of)
    data, info = build_data(source, df, res, lay.units, line_of)
    issued = None
    if res.issued:
        iss = parse_times(
            source, df[res.issued], time_format=None, tz=tz, line_of=line_of, column=res.issued
        )
        n_issues = int(pd.unique(np.asarray(iss)).size)
        if n_issues > MAX_SERIES:  # each issue is a dataset of the store, as in an archive
            raise InputError(
                f"{source}: column {safe_name(res.issued)!r}: {n_issues} issue times = "
                f"{n_issues} forecast series, over the limit of {MAX_SERIES} series for one "
                f"file; split the file by issue time"
            )
        issued = iss[0] if (iss == iss[0]).all() else pd.Series(iss)
    frame, issued = finish(source, times, data, issued)
    ignored = list(res.ignored)
    meta: dict[str, float | None] = {"lat": lay.lat, "lon": lay.lon, "depth": None}
    for k, col in lay.pos_cols.items():
        if col:
            v = numeric_column(source, df, col, line_of)
            if np.all(v == v[0]):  # a constant position column states the site
                meta[k] = float(v[0])
            else:
                ignored.append(col)
    n_records = len(df)
    del df
    release_arrow_memory()
    return ReadResult(
        frame=frame,
        variables=info,
        ignored=ignored,
        issued=issued,
        lat=meta["lat"],
        lon=meta["lon"],
        depth_m=meta["depth"],
        format="csv",
        source=source,
        n_records=n_records,
    )


def _parse(
    source: str,
    raw: bytes,
    offset: int,
    first: int,
    names: list[str],
    usecols: list[str],
    dtype: dict[str, str],
    sep: str | None,
    decimal: str,
    enc: str,
) -> pd.DataFrame:
    try:
        return pd.read_csv(
            stream_from(raw, offset),
            sep=sep or r"\s+",
            header=None,
            names=names,
            usecols=usecols,
            dtype=dtype,
            comment="#",
            skipinitialspace=True,
            na_values=NA_VALUES,
            keep_default_na=True,
            decimal=decimal,
            encoding=enc,
            encoding_errors="replace",
            engine="c",
            low_memory=False,
        )
    except pd.errors.ParserError as exc:
        m = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", str(exc))
        if m:
            raise InputError(
                f"{source}: line {first + int(m.group(2))}: {m.group(3)} fields, "
                f"the header has {m.group(1)}"
            ) from None
        raise InputError(
            f"{source}: cannot parse the data lines as a table ({type(exc).__name__})"
        ) from None
