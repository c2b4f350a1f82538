"""Reading and validating limiting-Hs tables (CSV and TOML).

CSV layout (long form, one limit per row)::

    # name: crane tip 1.0 m          <- optional "# key: value" metadata lines
    # extrapolate: false             <- keys: name, extrapolate, direction_method, symmetric
    direction_deg,tz,hs_max          <- direction column optional
    0,4,1.8
    0,5,2.1
    ...

* period column: ``tz`` or ``tp`` (also ``tz_s``/``tp_s``), exactly one;
* ``hs_max`` (also ``hs_max_m``) [m], >= 0, not missing;
* optional direction column ``direction_deg`` (also ``direction``, ``dir``,
  ``rel_dir_deg``) [deg, relative to the heading, 0 = head seas]; every
  direction must list the same, strictly increasing periods.

Wide form is also accepted for directional tables: the period column, then
one column per direction named by its number (``tz,0,45,90,...``).

TOML (a file, or an inline mapping such as an activity's ``limit`` table)::

    name = "crane tip"
    period = "tz"                  # or "tp"
    periods_s = [4, 5, 6, 7]       # alias: the period name itself, tz = [...]
    hs_max_m = [1.8, 2.1, 2.3, 2.4]  # alias hs_max; 2-D (per direction) with directions_deg
    directions_deg = [0, 90, 180]  # optional
    extrapolate = false            # optional; also direction_method, symmetric
    # or: file = "table.csv" (relative to the TOML file)

Every problem is collected and raised at once in one :class:`ConfigError`
naming the file and the line (CSV) or dotted key (TOML).
"""

from __future__ import annotations

import csv
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from wxops.weather.errors import ConfigError
from wxops.weather.tomlfile import read_toml

__all__ = [
    "validate_arrays",
    "read_csv_table",
    "read_toml_table",
    "table_from_mapping",
    "PERIOD_COLUMNS",
    "HS_COLUMNS",
    "DIRECTION_COLUMNS",
    "format_csv",
]

PERIOD_COLUMNS = {"tz": "tz", "tz_s": "tz", "tp": "tp", "tp_s": "tp"}
HS_COLUMNS = ("hs_max", "hs_max_m", "hsmax")
DIRECTION_COLUMNS = ("direction_deg", "direction", "dir", "rel_dir_deg", "dir_deg")
_KNOWN_OTHER_PERIODS = ("t1", "tm01", "tm02", "t02", "te", "tm", "period", "t", "tpeak", "t_s")
_META_KEYS = ("name", "extrapolate", "direction_method", "symmetric")


def _bool(value: Any, where: str, problems: list[str]) -> bool:
    if isinstance(value, bool):
        return value
    s = str(value).strip().lower()
    if s in ("true", "yes", "1"):
        return True
    if s in ("false", "no", "0"):
        return False
    problems.append(f"{where}: expected true/false, got {value!r}")
    return False


def validate_arrays(t: Any) -> None:
    """Check a :class:`~wxops.operability.limits.LimitTable`'s arrays (called by its constructor)."""
    where = t.source or f"limit table {t.name!r}"
    problems: list[str] = []
    if t.period_variable not in ("tz", "tp"):
        problems.append(f"period variable must be 'tz' or 'tp', got {t.period_variable!r}")
    p = np.asarray(t.periods_s, dtype=float)
    h = np.asarray(t.hs_max_m, dtype=float)
    object.__setattr__(t, "periods_s", p)
    object.__setattr__(t, "hs_max_m", h)
    if p.ndim != 1 or p.size == 0:
        problems.append("periods must be a non-empty list")
    else:
        if np.any(~np.isfinite(p)) or np.any(p <= 0):
            problems.append("periods must be finite and > 0 s")
        if p.size > 1 and np.any(np.diff(p) <= 0):
            problems.append(f"periods must be strictly increasing, got {p.tolist()}")
    if t.directions_deg is not None:
        d = np.asarray(t.directions_deg, dtype=float).ravel()
        object.__setattr__(t, "directions_deg", d)
        if np.any(~np.isfinite(d)) or np.any((d < 0) | (d >= 360)):
            problems.append("directions must be in [0, 360) deg")
        if d.size > 1 and np.any(np.diff(d) <= 0):
            problems.append(f"directions must be strictly increasing, got {d.tolist()}")
        expect = (d.size, p.size)
    else:
        expect = (p.size,)
    if h.shape != expect:
        problems.append(f"hs_max has shape {h.shape}, expected {expect}")
    elif np.any(np.isnan(h)):
        problems.append("hs_max has missing values")
    elif np.any(np.isinf(h)):  # inf would silently mean "no limit": say so instead
        problems.append(
            "hs_max must be finite (an infinite Hs_max would mean no limit; leave the period out)"
        )
    elif np.any(h < 0):
        problems.append(f"hs_max must be >= 0 m, got {h[h < 0].tolist()}")
    if t.direction_method not in ("nearest", "interpolate"):
        problems.append(
            f"direction_method must be 'nearest' or 'interpolate', got {t.direction_method!r}"
        )
    if problems:
        raise ConfigError(f"{where}: invalid limit table: " + "; ".join(problems))


def _num(text: str) -> float | None:
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v


def read_csv_table(
    path: str | Path, *, name: str | None = None, value_columns: tuple[str, ...] = HS_COLUMNS
):
    """Parse a CSV limiting-Hs table (long or wide form, see module docstring).

    ``value_columns`` names the accepted value column (default ``hs_max``);
    :mod:`wxops.operability.response` reads response-per-unit-Hs tables with it.
    """
    from wxops.operability.limits import LimitTable

    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8-sig").splitlines()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read limit table: {exc}") from exc
    meta: dict[str, str] = {}
    rows: list[tuple[int, list[str]]] = []
    for lineno, line in enumerate(lines, start=1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            body = s.lstrip("#").strip()
            for sep in (":", "="):
                if sep in body:
                    k, v = body.split(sep, 1)
                    if k.strip().lower() in _META_KEYS:
                        meta[k.strip().lower()] = v.strip()
                    break
            continue
        rows.append((lineno, next(csv.reader([line]))))
    if not rows:
        raise ConfigError(f"{path}: empty limit table (no header)")
    header_line, header = rows[0]
    cols = [c.strip().lower() for c in header]
    problems: list[str] = []
    pcols = [c for c in cols if c in PERIOD_COLUMNS]
    if len(pcols) != 1:
        others = [c for c in cols if c in _KNOWN_OTHER_PERIODS]
        if not pcols and others:
            what = f"unknown period column {others[0]!r}"
        elif pcols:
            what = f"several period columns {pcols}"
        else:
            what = "no period column"
        raise ConfigError(
            f"{path}, line {header_line}: {what}: the table needs exactly one of "
            f"'tz' or 'tp' [s] (columns: {cols})"
        )
    pcol = pcols[0]
    pvar = PERIOD_COLUMNS[pcol]
    ip = cols.index(pcol)
    hcol = next((c for c in cols if c in value_columns), None)
    dcol = next((c for c in cols if c in DIRECTION_COLUMNS), None)
    wide = [c for c in cols if c != pcol and _num(c) is not None]
    if hcol is None and not wide:
        raise ConfigError(
            f"{path}, line {header_line}: no {value_columns[0]!r} column (columns: {cols})"
        )
    data: dict[float, list[tuple[int, float, float]]] = {}
    for lineno, rec in rows[1:]:
        rec = [r.strip() for r in rec]
        if len(rec) != len(cols):
            problems.append(f"line {lineno}: {len(rec)} fields, header has {len(cols)}")
            continue
        per = _num(rec[ip])
        if per is None or not np.isfinite(per):
            problems.append(f"line {lineno}: {pcol} {rec[ip]!r} is not a number")
            continue
        if hcol is not None:
            dirs = [(_num(rec[cols.index(dcol)]) if dcol else None, rec[cols.index(hcol)], hcol)]
        else:
            dirs = [(float(c), rec[cols.index(c)], c) for c in wide]
        for d, htext, hname in dirs:
            if dcol and d is None:
                problems.append(f"line {lineno}: {dcol} {rec[cols.index(dcol)]!r} is not a number")
                continue
            hv = _num(htext)
            if htext == "" or hv is None or np.isnan(hv):
                problems.append(f"line {lineno}: {hname} is missing or not a number ({htext!r})")
                continue
            if hv < 0:
                problems.append(f"line {lineno}: {hname} = {hv:g} is negative")
                continue
            key = -1.0 if d is None else d
            data.setdefault(key, []).append((lineno, per, hv))
    directions = sorted(data) if (dcol or wide) else None
    periods_ref: list[float] | None = None
    for key in sorted(data):
        recs = data[key]
        per = [r[1] for r in recs]
        for a, b in zip(recs[:-1], recs[1:]):
            if b[1] <= a[1]:
                problems.append(
                    f"line {b[0]}: {pcol} {b[1]:g} does not increase (previous {a[1]:g}"
                    f"{'' if key < 0 else f', direction {key:g}'}); periods must be "
                    "strictly increasing"
                )
        if periods_ref is None:
            periods_ref = per
        elif per != periods_ref:
            problems.append(
                f"direction {key:g} lists periods {per}, direction {directions[0]:g} "
                f"lists {periods_ref}: every direction needs the same periods"
            )
    if directions is not None:
        bad = [d for d in directions if not 0 <= d < 360]
        if bad:
            problems.append(f"directions {bad} outside [0, 360) deg")
    if not data and not problems:
        problems.append("no data rows")
    extrapolate = _bool(meta.get("extrapolate", False), "extrapolate", problems)
    symmetric = _bool(meta.get("symmetric", False), "symmetric", problems)
    if problems:
        raise ConfigError(f"{path}: invalid limit table: " + "; ".join(problems))
    hs = np.array([[r[2] for r in data[k]] for k in sorted(data)])
    return LimitTable(
        name=name or meta.get("name") or path.stem,
        period_variable=pvar,
        periods_s=np.array(periods_ref),
        hs_max_m=hs if directions is not None else hs[0],
        directions_deg=None if directions is None else np.array(directions, dtype=float),
        extrapolate=extrapolate,
        symmetric=symmetric,
        direction_method=meta.get("direction_method", "nearest"),
        source=str(path),
    )


def read_toml_table(
    source: str | Path | Mapping[str, Any], *, name: str | None = None, where: str | None = None
):
    """Parse a TOML limiting-Hs table from a file, or from an already-parsed mapping."""
    if isinstance(source, Mapping):
        return table_from_mapping(source, where=where or "limit table", name=name)
    path = Path(source)
    doc = read_toml(path, "limit table")
    body = doc.get("limit", doc) if isinstance(doc.get("limit"), Mapping) else doc
    return table_from_mapping(body, where=str(path), name=name or path.stem, base_dir=path.parent)


def table_from_mapping(
    m: Mapping[str, Any],
    *,
    where: str = "limit table",
    name: str | None = None,
    base_dir: Path | None = None,
):
    """Build a table from a mapping; ``where`` prefixes messages (file or dotted path)."""
    from wxops.operability.limits import LimitTable

    if "file" in m:
        f = Path(str(m["file"]))
        if base_dir is not None and not f.is_absolute():
            f = base_dir / f
        if not f.is_file():
            raise ConfigError(f"{where}.file: limit table file {f} not found")
        t = (
            read_csv_table(f, name=m.get("name") or name)
            if f.suffix.lower() != ".toml"
            else read_toml_table(f, name=m.get("name") or name)
        )
        return t
    problems: list[str] = []
    pvar = m.get("period")
    pkey = (
        "periods_s"
        if "periods_s" in m
        else next((k for k in ("tz", "tp", "tz_s", "tp_s") if k in m), None)
    )
    if pvar is None and pkey in PERIOD_COLUMNS:
        pvar = PERIOD_COLUMNS[pkey]
    if pvar is None:
        problems.append(f"{where}.period: missing ('tz' or 'tp')")
    elif pvar not in ("tz", "tp"):
        problems.append(f"{where}.period: unknown period {pvar!r} (use 'tz' or 'tp')")
    if pkey is None:
        problems.append(f"{where}.periods_s: missing")
    hkey = next((k for k in ("hs_max_m", "hs_max") if k in m), None)
    if hkey is None:
        problems.append(f"{where}.hs_max_m: missing")
    unknown = set(m) - {
        "name",
        "period",
        "periods_s",
        "tz",
        "tp",
        "tz_s",
        "tp_s",
        "hs_max_m",
        "hs_max",
        "directions_deg",
        "extrapolate",
        "direction_method",
        "symmetric",
        "description",
    }
    for k in sorted(unknown):
        problems.append(f"{where}.{k}: unknown key")
    extrapolate = _bool(m.get("extrapolate", False), f"{where}.extrapolate", problems)
    symmetric = _bool(m.get("symmetric", False), f"{where}.symmetric", problems)
    arrays = {}
    for key in (pkey, hkey, "directions_deg"):
        if key is None or key not in m:
            continue
        try:
            arrays[key] = np.asarray(m[key], dtype=float)
        except (TypeError, ValueError):
            problems.append(f"{where}.{key}: not a list of numbers ({m[key]!r})")
    if problems:
        # the value checks LimitTable would make, so that every problem is listed at once
        per = arrays.get(pkey) if pkey is not None else None
        if per is not None and per.ndim == 1 and per.size > 1 and np.any(np.diff(per) <= 0):
            problems.append(f"{where}.{pkey}: periods must be strictly increasing")
        hs = arrays.get(hkey) if hkey is not None else None
        if hs is not None and (np.any(~np.isfinite(hs)) or np.any(hs < 0)):
            problems.append(f"{where}.{hkey}: values must be numbers >= 0 m")
        raise ConfigError("; ".join(problems))
    return LimitTable(
        name=str(m.get("name") or name or "limit"),
        period_variable=pvar,
        periods_s=arrays[pkey],
        hs_max_m=arrays[hkey],
        directions_deg=arrays.get("directions_deg"),
        extrapolate=extrapolate,
        symmetric=symmetric,
        direction_method=str(m.get("direction_method", "nearest")),
        source=where,
    )


def format_csv(table) -> str:
    """The table as CSV text in the long form :func:`read_csv_table` reads back."""
    lines = [f"# name: {table.name}", f"# extrapolate: {str(table.extrapolate).lower()}"]
    if table.directional:
        lines.append(f"# direction_method: {table.direction_method}")
        if table.symmetric:
            lines.append("# symmetric: true")
    df = table.to_frame()
    lines.append(",".join(df.columns))
    for rec in df.itertuples(index=False):
        lines.append(",".join(f"{v:.6g}" for v in rec))
    return "\n".join(lines) + "\n"
