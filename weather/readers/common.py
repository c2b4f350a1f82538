"""What every reader shares: :class:`ReadResult`, column mapping, units, time parsing, finishing.

Column mapping
--------------
A source column maps to a canonical variable (:data:`wxops.weather.variables.VARIABLES`)
through, in order:

1. ``mapping`` (``--map canonical=column``): the column named exactly, else the
   only column whose name matches case-insensitively without its bracketed units.
   Besides the canonical names, the keys ``time``, ``issued``, ``wind_u``,
   ``wind_v``, ``current_u`` and ``current_v`` name those columns.
2. :func:`wxops.weather.variables.canonical_name` of the column name (the CF standard
   name too for NetCDF). The FIRST column that maps to a variable wins; later
   columns meaning the same variable are ignored (reported in ``ignored``).

Repeated column names (NORA10 has ``HS``, ``TP`` and ``DIRP`` three times:
total sea, wind sea, swell) are renamed as pandas does: ``HS``, ``HS.1``,
``HS.2``. Only the first maps by alias; ``--map wind_sea_hs=HS.1`` takes another.

Vector components
-----------------
Wind components (ERA5 ``u10``/``v10``, CF ``eastward_wind``/``northward_wind``)
become ``wind_speed`` and ``wind_dir`` (direction the wind comes FROM:
``atan2(-u, -v)``); current components (CMEMS ``uo``/``vo``, CF
``eastward_sea_water_velocity``) become ``current_speed`` and ``current_dir``
(direction the current flows TOWARDS: ``atan2(u, v)``), both clockwise from
north in degrees [0, 360). A directly given speed or direction column wins over
the components.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import timedelta, timezone
from functools import lru_cache
from typing import Any

import numpy as np
import pandas as pd

from wxops.weather.errors import InputError, header_summary
from wxops.weather.variables import VARIABLES, canonical_name, normalise_header, unit_factor

__all__ = [
    "ReadResult",
    "MISSING_TOKENS",
    "COMPONENTS",
    "EXTRA_KEYS",
    "Resolved",
    "resolve_columns",
    "dedupe_names",
    "convert",
    "uv_to_speed_dir",
    "parse_times",
    "localize",
    "finish",
    "first_bad",
    "tzinfo_of",
    "check_time_range",
    "round_times",
    "safe_name",
    "list_names",
    "TIME_MIN",
    "TIME_MAX",
    "YEAR_RANGE",
]


def safe_name(name: Any, limit: int = 40) -> str:
    """A column or variable name fit for a message: printable, at most ``limit`` characters.

    Names identify fields; they are shown, sanitised, while values and lines never are.
    """
    text = "".join(ch if ch.isprintable() else "?" for ch in str(name))
    return text if len(text) <= limit else text[: limit - 3] + "..."


def list_names(names: Sequence[Any], limit: int = 30) -> str:
    """``a, b, c`` of sanitised names (:func:`safe_name`), at most ``limit`` of them."""
    shown = [safe_name(n) for n in list(names)[:limit]]
    more = len(names) - len(shown)
    return ", ".join(shown) + (f", ... ({more} more)" if more > 0 else "")


_DIRECTIONS = ("wave_dir", "wind_dir", "current_dir")

#: text fields read as missing in delimited files (numeric sentinels such as -999 are not)
MISSING_TOKENS = ["", "MM", "-", "--", "N/A", "n/a", "NA", "NaN", "nan", "null", "NULL"]

#: vector component keys -> source aliases (after :func:`normalise_header`)
COMPONENTS: dict[str, tuple[str, ...]] = {
    "wind_u": ("u10", "10u", "u10n", "uas", "eastward_wind", "wind_u", "u_wind", "uwnd"),
    "wind_v": ("v10", "10v", "v10n", "vas", "northward_wind", "wind_v", "v_wind", "vwnd"),
    "current_u": ("uo", "eastward_sea_water_velocity", "current_u", "ucur", "water_u"),
    "current_v": ("vo", "northward_sea_water_velocity", "current_v", "vcur", "water_v"),
}
_COMPONENT_ALIASES = {a: k for k, names in COMPONENTS.items() for a in names}

#: mapping keys that are not canonical variables
EXTRA_KEYS = ("time", "issued", *COMPONENTS)


@dataclass
class ReadResult:
    """One series read from a file (a whole file, or one grid point of it).

    Attributes
    ----------
    frame : UTC DatetimeIndex named ``time`` (ascending), canonical float64
        columns in canonical units, NaN where the source marks a value missing.
    variables : canonical -> ``{"source": column, "units": units stated or None}``.
    ignored : source columns not mapped to any variable.
    issued : forecast issue time(s): a Series aligned with ``frame``, one
        Timestamp, or None when the file states none.
    point : ``{"name", "lat", "lon"}`` of a grid point, else None.
    lat, lon, depth_m : position [deg] and water depth [m] when the file states them.
    format : ``csv``, ``ndbc`` or ``netcdf``.
    source : the path read.
    n_records : data rows (time steps) read, before duplicates were dropped.
    member : ensemble member number of a forecast (None: deterministic).
    """

    frame: pd.DataFrame
    variables: dict[str, dict[str, Any]]
    ignored: list[str] = field(default_factory=list)
    issued: pd.Series | pd.Timestamp | None = None
    point: dict[str, Any] | None = None
    lat: float | None = None
    lon: float | None = None
    depth_m: float | None = None
    format: str = ""
    source: str = ""
    n_records: int = 0
    member: int | None = None


@dataclass
class Resolved:
    """Outcome of :func:`resolve_columns`: which source column is what."""

    variables: dict[str, str]  # canonical -> column
    components: dict[str, str]  # wind_u/... -> column
    time: str | None
    issued: str | None
    ignored: list[str]


def dedupe_names(names: Sequence[str]) -> list[str]:
    """Rename repeated names as pandas does: ``HS, HS, HS`` -> ``HS, HS.1, HS.2``."""
    seen: dict[str, int] = {}
    out = []
    taken = set(names)
    for n in names:
        if n in seen:
            k = seen[n]
            while f"{n}.{k}" in taken:
                k += 1
            seen[n] = k + 1
            new = f"{n}.{k}"
            taken.add(new)
            out.append(new)
        else:
            seen[n] = 1
            out.append(n)
    return out


def _find_column(source: str, columns: Sequence[str], wanted: str, key: str) -> str:
    if wanted in columns:
        return wanted
    norm = normalise_header(wanted)
    hits = [c for c in columns if normalise_header(c) == norm]
    if len(hits) == 1:
        return hits[0]
    raise InputError(
        f"{source}: --map {key}={safe_name(wanted)}: no such column ({header_summary(columns)})"
    )


def resolve_columns(
    source: str,
    columns: Sequence[str],
    mapping: dict[str, str] | None,
    *,
    time_candidates: Sequence[str] = (),
    issued_candidates: Sequence[str] = (),
    exclude: Sequence[str] = (),
    alt_names: dict[str, str] | None = None,
) -> Resolved:
    """Assign source columns to canonical variables, components, time and issue time.

    Parameters
    ----------
    source : file name for messages.
    columns : source column (or NetCDF variable) names, in file order.
    mapping : canonical (or :data:`EXTRA_KEYS`) -> column; wins over aliases.
    time_candidates, issued_candidates : columns the caller recognised as time /
        issue time (used unless ``mapping`` names others).
    exclude : columns that are neither data nor ignored (split date parts, lat/lon).
    alt_names : column -> another name to try as alias (NetCDF ``standard_name``).
    """
    mapping = dict(mapping or {})
    alt_names = alt_names or {}
    variables: dict[str, str] = {}
    components: dict[str, str] = {}
    used: set[str] = set()
    for key, wanted in mapping.items():
        if key not in VARIABLES and key not in EXTRA_KEYS:
            raise InputError(
                f"{source}: --map {key}={wanted}: unknown variable {key!r}; one of "
                f"{', '.join([*VARIABLES, *EXTRA_KEYS])}"
            )
        col = _find_column(source, columns, str(wanted), key)
        if key in VARIABLES:
            variables[key] = col
        elif key in COMPONENTS:
            components[key] = col
        used.add(col)
    time = mapping.get("time")
    time = (
        _find_column(source, columns, time, "time")
        if time
        else (time_candidates[0] if time_candidates else None)
    )
    issued = mapping.get("issued")
    issued = (
        _find_column(source, columns, issued, "issued")
        if issued
        else next((c for c in issued_candidates if c not in used), None)
    )
    used.update(c for c in (time, issued) if c)
    used.update(exclude)
    ignored: list[str] = []
    for col in columns:
        if col in used:
            continue
        names = [col, alt_names.get(col)]
        canon = next((c for c in (canonical_name(n) for n in names if n) if c), None)
        comp = next(
            (
                _COMPONENT_ALIASES[normalise_header(n)]
                for n in names
                if n and normalise_header(n) in _COMPONENT_ALIASES
            ),
            None,
        )
        if canon and canon not in variables:
            variables[canon] = col
        elif comp and comp not in components and not canon:
            components[comp] = col
        else:
            ignored.append(col)
    # Components are only used in pairs and only for what no direct column gives.
    for kind in ("wind", "current"):
        u, v = components.get(f"{kind}_u"), components.get(f"{kind}_v")
        if u is None or v is None or (f"{kind}_speed" in variables and f"{kind}_dir" in variables):
            for k in (f"{kind}_u", f"{kind}_v"):
                if k in components and k not in mapping:
                    ignored.append(components.pop(k))
    ordered = {k: variables[k] for k in VARIABLES if k in variables}
    return Resolved(ordered, components, time, issued, ignored)


def convert(
    source: str, var: str, values: np.ndarray, units: str | None, column: str
) -> np.ndarray:
    """``values`` in ``units`` -> canonical units of ``var`` (float64); InputError when not convertible."""
    try:
        factor = unit_factor(var, units)
    except KeyError:
        raise InputError(
            f"{source}: column {column!r}: cannot convert units {units!r} to "
            f"{VARIABLES[var].units!r} for {var}"
        ) from None
    out = np.asarray(values, dtype=np.float64)
    return out * factor if factor != 1.0 else out


def uv_to_speed_dir(
    u: np.ndarray, v: np.ndarray, *, towards: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Speed and direction [deg, clockwise from north] of a vector from its east/north components.

    ``towards=False`` (wind): the direction the flow comes FROM, ``atan2(-u, -v)``;
    ``towards=True`` (current): the direction it goes TO, ``atan2(u, v)``.
    A calm vector (u = v = 0) gets direction 0.
    """
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    speed = np.hypot(u, v)
    # + 0.0 turns -0.0 into 0.0 so that calm gives atan2(0, 0) = 0, not 180.
    a, b = (u + 0.0, v + 0.0) if towards else (-u + 0.0, -v + 0.0)
    direction = np.mod(np.degrees(np.arctan2(a, b)), 360.0)
    return speed, np.where(direction >= 360.0, 0.0, direction)


#: the widest UTC offsets in use (UTC-12:00 .. UTC+14:00)
_MAX_OFFSET = (timedelta(hours=-12), timedelta(hours=14))


def tzinfo_of(source: str, tz: str | None) -> Any:
    """A time zone option (``UTC``, ``+01:00``, ``Europe/Oslo``) as a tzinfo; InputError when unknown.

    Offsets must lie in UTC-12:00 .. UTC+14:00 with minutes below 60 (``+25:00`` is refused).
    """
    if tz is None:
        return "UTC"
    text = str(tz).strip()
    m = re.fullmatch(r"(?:UTC|GMT)?\s*([+-])(\d{1,2}):?(\d{2})?", text)
    if m:
        sign = 1 if m.group(1) == "+" else -1
        hours, minutes = int(m.group(2)), int(m.group(3) or 0)
        offset = sign * timedelta(hours=hours, minutes=minutes)
        if minutes >= 60 or not (_MAX_OFFSET[0] <= offset <= _MAX_OFFSET[1]):
            raise InputError(
                f"{source}: time zone offset {text!r} out of range (UTC-12:00 .. UTC+14:00)"
            )
        return timezone(offset)
    if len(text) > 64 or not re.fullmatch(r"[A-Za-z0-9_+\-/]+", text):
        raise InputError(f"{source}: unknown time zone (e.g. UTC, +01:00, Europe/Oslo)")
    try:
        pd.Timestamp("2000-01-01").tz_localize(text)
    except Exception:
        raise InputError(
            f"{source}: unknown time zone {text!r} (e.g. UTC, +01:00, Europe/Oslo)"
        ) from None
    return text


_tzinfo = tzinfo_of


def localize(source: str, times: pd.DatetimeIndex, tz: str | None) -> pd.DatetimeIndex:
    """Naive times in ``tz`` (default UTC) -> UTC; aware times -> UTC (their own offsets win)."""
    times = pd.DatetimeIndex(times)
    if times.tz is None:
        zone = _tzinfo(source, tz)
        try:
            # a repeated hour at the end of summer time is resolved from the order of the rows
            times = times.tz_localize(zone, ambiguous="infer", nonexistent="raise")
        except Exception as exc:  # DST gaps, or repeats that the order cannot resolve
            raise InputError(
                f"{source}: times in {tz} are ambiguous or do not exist ({exc}); "
                f"give the file's times in UTC or with offsets"
            ) from None
    check_time_range(source, times)
    return times.tz_convert("UTC")


#: the span of times the store and pandas hold (nanosecond timestamps: 1677-09-21 .. 2262-04-11)
TIME_MIN = pd.Timestamp("1678-01-01", tz="UTC")
TIME_MAX = pd.Timestamp("2261-12-31 23:59:59", tz="UTC")
YEAR_RANGE = (1678, 2261)


def check_time_range(source: str, times: pd.DatetimeIndex) -> None:
    """InputError when a time is missing (NaT) or outside :data:`YEAR_RANGE` (what the store holds)."""
    times = pd.DatetimeIndex(times)
    if not len(times):
        return
    bad = np.asarray(times.isna())
    if bad.any():
        raise InputError(f"{source}: time #{first_bad(bad) + 1}: missing time (NaT/NaN)")
    lo, hi = times.min(), times.max()
    lo_, hi_ = (
        (TIME_MIN, TIME_MAX)
        if times.tz is not None
        else (TIME_MIN.tz_localize(None), TIME_MAX.tz_localize(None))
    )
    if lo < lo_ or hi > hi_:
        i = first_bad(np.asarray((times < lo_) | (times > hi_)))
        raise InputError(
            f"{source}: time #{i + 1}: year {times[i].year} outside what the store holds "
            f"({YEAR_RANGE[0]}-{YEAR_RANGE[1]})"
        )


#: resolution of stored times (the store keeps whole seconds)
TIME_RESOLUTION = pd.Timedelta(seconds=1)


def round_times(source: str, times: pd.DatetimeIndex, issued: Any = None) -> pd.DatetimeIndex:
    """Times rounded to :data:`TIME_RESOLUTION` (1 s); InputError when rounding makes distinct times equal."""
    i8 = times.asi8
    step = TIME_RESOLUTION.value
    if not (i8 % step).any():
        return times
    rounded = times.round(TIME_RESOLUTION)
    before = len(np.unique(i8)) if issued is None else None
    if before is not None and len(np.unique(rounded.asi8)) < before:
        order = np.argsort(rounded.asi8, kind="stable")
        r, o = rounded.asi8[order], i8[order]
        clash = np.flatnonzero((r[1:] == r[:-1]) & (o[1:] != o[:-1]))
        k = int(order[clash[0] + 1])
        raise InputError(
            f"{source}: time #{k + 1}: distinct times fall on the same second "
            f"({rounded[k].isoformat()}); the store keeps times to 1 s"
        )
    return rounded


_OFFSET = re.compile(r"(Z|[+-]\d{2}:?\d{2})$")
# Formats tried when ISO 8601 does not parse (first value decides).
_FORMATS = (
    "%Y-%m-%d-%H",
    "%Y%m%d%H%M",
    "%Y%m%d%H",
    "%Y%m%d %H%M",
    "%Y%m%d %H:%M",
    "%Y-%m-%dT%H%M",
    "%d.%m.%Y %H:%M",
    "%d.%m.%Y %H:%M:%S",
    "%d/%m/%Y %H:%M",
    "%d/%m/%Y %H:%M:%S",
    "%Y/%m/%d %H:%M",
    "%Y/%m/%d %H:%M:%S",
    "%d-%m-%Y %H:%M",
    "%Y%m%d",
    "%Y-%m-%d",
)


def first_bad(mask: np.ndarray) -> int:
    """Index of the first True in a boolean array."""
    return int(np.flatnonzero(mask)[0])


def parse_times(
    source: str,
    values: pd.Series,
    *,
    time_format: str | None,
    tz: str | None,
    line_of: Any,
    column: str,
) -> pd.DatetimeIndex:
    """Parse a column of time strings (vectorised) into a UTC DatetimeIndex.

    ``line_of(row)`` gives the 1-based file line of a data row, for messages.
    Without ``time_format``: ISO 8601 (offsets honoured), then a few common
    explicit formats chosen by the first value.
    """
    s = values.astype("str").str.strip()
    blank = values.isna().to_numpy() | (s == "").to_numpy()
    if blank.any():
        i = first_bad(blank)
        raise InputError(f"{source}: line {line_of(i)}: column {column!r}: empty time")
    column = safe_name(column)
    first = s.iloc[0] if len(s) else ""
    aware = bool(_OFFSET.search(first))
    formats = [time_format] if time_format else ["ISO8601", *_FORMATS]
    parsed, best = None, -1
    probe = s.iloc[: min(len(s), 50)]
    for fmt in formats:
        # choose the format on the first rows (the one parsing most of them), then parse all
        try:
            good = int(pd.to_datetime(probe, format=fmt, utc=aware, errors="coerce").notna().sum())
        except (ValueError, TypeError):
            continue
        if good > best:
            parsed, best = fmt, good
        if good == len(probe):
            break
    if parsed is not None:
        parsed = pd.to_datetime(s, format=parsed, utc=aware, errors="coerce")
    if parsed is None:
        raise InputError(f"{source}: column {column!r}: bad time format {time_format!r}")
    bad = parsed.isna().to_numpy()
    if bad.any():
        i = first_bad(bad)
        hint = (
            f"format {time_format!r}" if time_format else "give --time-format, e.g. %Y-%m-%d %H:%M"
        )
        year = re.match(r"\s*(\d{4,})", s.iloc[i])
        if year and not (YEAR_RANGE[0] <= int(year.group(1)) <= YEAR_RANGE[1]):
            raise InputError(
                f"{source}: line {line_of(i)}: column {column!r}: year {int(year.group(1))} outside "
                f"what the store holds ({YEAR_RANGE[0]}-{YEAR_RANGE[1]})"
            )
        # the value itself is not quoted: error messages never echo a file's content
        raise InputError(
            f"{source}: line {line_of(i)}: column {column!r}: cannot parse the time "
            f"({len(s.iloc[i])} characters; {hint})"
        )
    idx = pd.DatetimeIndex(parsed)
    lo, hi = (
        (TIME_MIN, TIME_MAX)
        if idx.tz is not None
        else (TIME_MIN.tz_localize(None), TIME_MAX.tz_localize(None))
    )
    outside = np.asarray((idx < lo) | (idx > hi))
    if outside.any():
        i = first_bad(outside)
        raise InputError(
            f"{source}: line {line_of(i)}: column {column!r}: year {idx[i].year} outside what the "
            f"store holds ({YEAR_RANGE[0]}-{YEAR_RANGE[1]})"
        )
    return localize(source, pd.DatetimeIndex(parsed), tz)


@lru_cache(maxsize=64)
def _columns(names: tuple[str, ...]) -> pd.Index:
    # one Index object per column set: building it is most of a small frame's cost (a grid has thousands)
    return pd.Index(names)


def finish(
    source: str,
    index: pd.DatetimeIndex,
    data: dict[str, np.ndarray],
    issued: pd.Series | pd.Timestamp | None,
) -> tuple[pd.DataFrame, pd.Series | pd.Timestamp | None]:
    """Build the canonical frame: sorted UTC index, 360 -> 0, identical duplicates dropped.

    Duplicate times with different values raise InputError naming the first
    timestamps (rows of different forecast issues are not duplicates).
    """
    index = pd.DatetimeIndex(index)
    check_time_range(source, index)
    if index.unit != "ns":
        index = index.as_unit("ns")
    index = round_times(source, index, issued if isinstance(issued, pd.Series) else None)
    if index.name != "time":
        index = index.rename("time")
    cols = {k: np.asarray(data[k], dtype=np.float64) for k in VARIABLES if k in data}
    for k in _DIRECTIONS:
        if k in cols:
            cols[k] = np.where(cols[k] == 360.0, 0.0, cols[k])
    names = tuple(cols)
    values = np.column_stack([cols[k] for k in names]) if names else np.empty((len(index), 0))
    frame = pd.DataFrame(values, index=index, columns=_columns(names), copy=False)
    iss = None
    if not isinstance(issued, pd.Series):
        i8 = index.asi8
        if i8.size < 2 or bool(
            (i8[1:] > i8[:-1]).all()
        ):  # already sorted, no repeats: the usual case
            return frame, issued
    if isinstance(issued, pd.Series):
        iss = pd.DatetimeIndex(issued).as_unit("ns")
        order = np.lexsort((iss.asi8, index.asi8))
    else:
        order = np.argsort(index.asi8, kind="stable")
    if not (np.diff(order) == 1).all():
        frame = frame.iloc[order]
        if iss is not None:
            iss = iss[order]
    key = frame.index if iss is None else pd.MultiIndex.from_arrays([frame.index, iss])
    if key.has_duplicates:
        probe = frame.reset_index()
        if iss is not None:
            probe["__issued"] = iss
        same = probe.duplicated().to_numpy()
        frame = frame[~same]
        if iss is not None:
            iss = iss[~same]
            key = pd.MultiIndex.from_arrays([frame.index, iss])
        else:
            key = frame.index
        if key.has_duplicates:
            dup = key.duplicated(keep=False)
            first = pd.unique(frame.index[dup])[:3]
            raise InputError(
                f"{source}: duplicate times with different values at "
                f"{', '.join(t.isoformat() for t in first)}"
                f"{' ...' if len(pd.unique(frame.index[dup])) > 3 else ''}"
            )
    out_issued: pd.Series | pd.Timestamp | None
    if iss is not None:
        out_issued = pd.Series(
            iss.tz_convert("UTC") if iss.tz is not None else iss.tz_localize("UTC"),
            index=frame.index,
            name="issued",
        )
    else:
        out_issued = issued
    return frame, out_issued
