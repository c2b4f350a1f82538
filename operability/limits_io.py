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
from typing import TYPE_CHECKING, Annotated, Any, Literal

import numpy as np
from pydantic import AfterValidator, BeforeValidator

from wxops.weather.choices import PERIOD_VARIABLES
from wxops.weather.errors import ConfigError, header_summary
from wxops.weather.tomlfile import read_text, read_toml
from wxops.weather.validation import FiniteFloat, Problems, Schema, show, validate

if TYPE_CHECKING:  # limits imports this module when a table is built
    from wxops.operability.limits import DirectionMethod, LimitTable, PeriodVar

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

WHAT = "limit table"  # the file kind in "N problems in limit table FILE:"
PERIOD_COLUMNS: dict[str, PeriodVar] = {"tz": "tz", "tz_s": "tz", "tp": "tp", "tp_s": "tp"}
HS_COLUMNS = ("hs_max", "hs_max_m", "hsmax")
DIRECTION_COLUMNS = ("direction_deg", "direction", "dir", "rel_dir_deg", "dir_deg")
_KNOWN_OTHER_PERIODS = ("t1", "tm01", "tm02", "t02", "te", "tm", "period", "t", "tpeak", "t_s")
_META_KEYS = ("name", "extrapolate", "direction_method", "symmetric")
_TRUE, _FALSE = ("true", "yes", "1"), ("false", "no", "0")


def _described(text: str) -> str:
    """A bad value of a file by its length, never its text (messages never quote a file's
    content, docs/reliability.md): ``a value of 7 characters``; an empty one is said so."""
    n = len(text)
    return f"a value of {n} character{'s' if n != 1 else ''}" if n else "an empty value"


def _flag(value: Any) -> Any:
    """``true``/``yes``/``1`` and ``false``/``no``/``0`` (CSV metadata and TOML alike)."""
    if isinstance(value, bool):
        return value
    s = str(value).strip().lower()
    if s in _TRUE:
        return True
    if s in _FALSE:
        return False
    raise ValueError(f"expected true/false (got {show(value)})")


def _period(value: str) -> str:
    if value not in PERIOD_VARIABLES:
        raise ValueError(
            f"unknown period {show(value)} (use {' or '.join(map(repr, PERIOD_VARIABLES))})"
        )
    return value


Flag = Annotated[bool, BeforeValidator(_flag)]


class TomlLimitTable(Schema):
    """A TOML limit table (a file, or an inline ``limit`` mapping); see the module docstring.

    The period list may be given under ``periods_s`` or the period's own name (``tz = [...]``),
    Hs_max under ``hs_max_m`` or ``hs_max``; which one is present is checked in
    :func:`table_from_mapping`. Hs_max may be 2-D (per direction), so its values are checked
    there too, with their index in the dotted path.
    """

    name: str | None = None
    description: str | None = None
    file: str | None = None
    period: Annotated[str, AfterValidator(_period)] | None = None
    periods_s: list[FiniteFloat] | None = None
    tz: list[FiniteFloat] | None = None
    tp: list[FiniteFloat] | None = None
    tz_s: list[FiniteFloat] | None = None
    tp_s: list[FiniteFloat] | None = None
    hs_max_m: list[Any] | None = None
    hs_max: list[Any] | None = None
    directions_deg: list[FiniteFloat] | None = None
    extrapolate: Flag = False
    symmetric: Flag = False
    direction_method: Literal["nearest", "interpolate"] = "nearest"


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def _check_arrays(
    probs: Problems,
    prefix: str,
    pvar: Any,
    p: np.ndarray,
    h: np.ndarray,
    d: np.ndarray | None,
    method: Any,
    pkey: str = "periods_s",
    hkey: str = "hs_max_m",
) -> None:
    """Every value check of a limit table, added to ``probs`` (shared by TOML and the constructor)."""
    if pvar not in PERIOD_VARIABLES:
        probs.add(
            _join(prefix, "period"),
            f"must be {' or '.join(map(repr, PERIOD_VARIABLES))} (got {show(pvar)})",
        )
    if p.ndim != 1 or p.size == 0:
        probs.add(_join(prefix, pkey), "must be a non-empty list of periods [s]")
    else:
        if np.any(~np.isfinite(p)) or np.any(p <= 0):
            probs.add(_join(prefix, pkey), "periods must be finite and > 0 s")
        if p.size > 1 and np.any(np.diff(p) <= 0):
            probs.add(
                _join(prefix, pkey), f"periods must be strictly increasing (got {show(p.tolist())})"
            )
    if d is not None:
        if np.any(~np.isfinite(d)) or np.any((d < 0) | (d >= 360)):
            probs.add(_join(prefix, "directions_deg"), "directions must be in [0, 360) deg")
        if d.size > 1 and np.any(np.diff(d) <= 0):
            probs.add(
                _join(prefix, "directions_deg"),
                f"directions must be strictly increasing (got {show(d.tolist())})",
            )
        expect: tuple[int, ...] = (d.size, p.size)
    else:
        expect = (p.size,)
    if h.shape != expect:
        probs.add(_join(prefix, hkey), f"has shape {h.shape}, expected {expect}")
    elif np.any(np.isnan(h)):
        probs.add(_join(prefix, hkey), "has missing values")
    elif np.any(np.isinf(h)):  # inf would silently mean "no limit": say so instead
        probs.add(
            _join(prefix, hkey),
            "must be finite (an infinite Hs_max would mean no limit; leave the period out)",
        )
    elif np.any(h < 0):
        probs.add(
            _join(prefix, hkey), f"values must be numbers >= 0 m (got {show(h[h < 0].tolist())})"
        )
    if method not in ("nearest", "interpolate"):
        probs.add(
            _join(prefix, "direction_method"),
            f"must be 'nearest' or 'interpolate' (got {show(method)})",
        )


def validate_arrays(t: Any) -> None:
    """Check a :class:`~wxops.operability.limits.LimitTable`'s arrays (called by its constructor)."""
    probs = Problems(WHAT, t.source or repr(t.name))
    p = np.asarray(t.periods_s, dtype=float)
    h = np.asarray(t.hs_max_m, dtype=float)
    object.__setattr__(t, "periods_s", p)
    object.__setattr__(t, "hs_max_m", h)
    d = None
    if t.directions_deg is not None:
        d = np.asarray(t.directions_deg, dtype=float).ravel()
        object.__setattr__(t, "directions_deg", d)
    _check_arrays(probs, "", t.period_variable, p, h, d, t.direction_method)
    probs.raise_if_any()


def _line_order(problem: str) -> int:
    """Sort key of a CSV problem: its line number (problems without one go last)."""
    head = problem.split(",", 1)[0].split(":", 1)[0]
    return int(head[5:]) if head.startswith("line ") and head[5:].isdigit() else 1 << 30


def _num(text: str) -> float | None:
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v


def read_csv_table(
    path: str | Path, *, name: str | None = None, value_columns: tuple[str, ...] = HS_COLUMNS
) -> LimitTable:
    """Parse a CSV limiting-Hs table (long or wide form, see module docstring).

    ``value_columns`` names the accepted value column (default ``hs_max``);
    :mod:`wxops.operability.response` reads response-per-unit-Hs tables with it.

    Raises
    ------
    ConfigError : "N problems in limit table FILE:" then one ``line N, column: message`` per
        problem, all at once; or one line naming the file when it is not UTF-8 text.
    """
    from wxops.operability.limits import LimitTable

    path = Path(path)
    lines = read_text(path, WHAT, encoding="utf-8-sig").splitlines()
    probs = Problems(WHAT, path)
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
        probs.add("", "empty limit table (no header)")
        probs.raise_if_any()
    header_line, header = rows[0]
    cols = [c.strip().lower() for c in header]
    shown_cols = header_summary(cols)  # the names of a table not recognised are its content
    pcols = [c for c in cols if c in PERIOD_COLUMNS]
    if len(pcols) != 1:
        others = [c for c in cols if c in _KNOWN_OTHER_PERIODS]
        if not pcols and others:
            what = f"unknown period column {others[0]!r}"
        elif pcols:
            what = f"several period columns {pcols}"
        else:
            what = "no period column"
        probs.add(
            f"line {header_line}",
            f"{what}: the table needs exactly one of 'tz' or 'tp' [s] ({shown_cols})",
        )
        probs.raise_if_any()
    pcol = pcols[0]
    pvar = PERIOD_COLUMNS[pcol]
    ip = cols.index(pcol)
    hcol = next((c for c in cols if c in value_columns), None)
    dcol = next((c for c in cols if c in DIRECTION_COLUMNS), None)
    wide = [c for c in cols if c != pcol and _num(c) is not None]
    if hcol is None and not wide:
        probs.add(f"line {header_line}", f"no {value_columns[0]!r} column ({shown_cols})")
        probs.raise_if_any()
    data: dict[float, list[tuple[int, float, float]]] = {}
    for lineno, rec in rows[1:]:
        rec = [r.strip() for r in rec]
        if len(rec) != len(cols):
            probs.add(f"line {lineno}", f"{len(rec)} fields, header has {len(cols)}")
            continue
        per = _num(rec[ip])
        if per is None or not np.isfinite(per):
            probs.add(f"line {lineno}, {pcol}", f"{_described(rec[ip])} is not a finite number")
            continue
        if hcol is not None:
            dirs = [(_num(rec[cols.index(dcol)]) if dcol else None, rec[cols.index(hcol)], hcol)]
        else:
            dirs = [(float(c), rec[cols.index(c)], c) for c in wide]
        for d, htext, hname in dirs:
            if dcol and d is None:
                probs.add(
                    f"line {lineno}, {dcol}", f"{_described(rec[cols.index(dcol)])} is not a number"
                )
                continue
            hv = _num(htext)
            if htext == "" or hv is None or np.isnan(hv):
                probs.add(
                    f"line {lineno}, {hname}", f"missing or not a number (got {_described(htext)})"
                )
                continue
            if np.isinf(hv):  # inf would silently mean "no limit"
                probs.add(f"line {lineno}, {hname}", f"must be a finite number (got {hv})")
                continue
            if hv < 0:
                probs.add(f"line {lineno}, {hname}", f"{hv:g} is negative")
                continue
            key = -1.0 if d is None else d
            data.setdefault(key, []).append((lineno, per, hv))
    directions = sorted(data) if (dcol or wide) else None
    periods_ref: list[float] | None = None
    for key in sorted(data):
        recs = data[key]
        pers = [r[1] for r in recs]
        for a, b in zip(recs[:-1], recs[1:]):
            if b[1] <= a[1]:
                probs.add(
                    f"line {b[0]}, {pcol}",
                    f"{b[1]:g} does not increase (previous {a[1]:g}"
                    f"{'' if key < 0 else f', direction {key:g}'}); periods must be "
                    "strictly increasing",
                )
        if periods_ref is None:
            periods_ref = pers
        elif directions is not None and pers != periods_ref:
            probs.add(
                f"direction {key:g}",
                f"lists periods {show(pers, 60)}, direction "
                f"{directions[0]:g} lists {show(periods_ref, 60)}: every direction needs "
                "the same periods",
            )
    if directions is not None:
        bad = [d for d in directions if not 0 <= d < 360]
        if bad:
            probs.add(dcol or "directions", f"directions {show(bad)} outside [0, 360) deg")
    if not data and not probs:
        probs.add("", "no data rows")
    flags: dict[str, bool] = {}
    for flag in ("extrapolate", "symmetric"):
        try:
            flags[flag] = _flag(meta.get(flag, "false"))
        except ValueError as exc:
            probs.add(f"# {flag}", str(exc))
    method = _direction_method(probs, meta.get("direction_method", "nearest"))
    probs.items.sort(key=_line_order)  # read top to bottom, whichever check found them
    probs.raise_if_any()
    hs = np.array([[r[2] for r in data[k]] for k in sorted(data)])
    return LimitTable(
        name=name or meta.get("name") or path.stem,
        period_variable=pvar,
        periods_s=np.array(periods_ref),
        hs_max_m=hs if directions is not None else hs[0],
        directions_deg=None if directions is None else np.array(directions, dtype=float),
        extrapolate=flags["extrapolate"],
        symmetric=flags["symmetric"],
        direction_method=method,
        source=str(path),
    )


def _direction_method(probs: Problems, raw: str) -> DirectionMethod:
    """A CSV's ``# direction_method``; anything else than the two is a problem in ``probs``."""
    if raw not in ("nearest", "interpolate"):
        probs.add("# direction_method", f"must be 'nearest' or 'interpolate' (got {show(raw)})")
    return "interpolate" if raw == "interpolate" else "nearest"


def read_toml_table(
    source: str | Path | Mapping[str, Any], *, name: str | None = None, where: str | None = None
) -> LimitTable:
    """Parse a TOML limiting-Hs table from a file, or from an already-parsed mapping.

    For a mapping, ``where`` is its dotted place in the file that holds it and prefixes every
    problem's path (``network.activity.limit.period``); for a file, paths start at its top
    (``limit.period`` when the table sits under ``[limit]``).
    """
    if isinstance(source, Mapping):
        return table_from_mapping(source, where=where or "(inline)", name=name, prefix=where or "")
    path = Path(source)
    doc = read_toml(path, WHAT)
    nested = isinstance(doc.get("limit"), Mapping)
    body = doc["limit"] if nested else doc
    return table_from_mapping(
        body,
        where=str(path),
        name=name or path.stem,
        base_dir=path.parent,
        prefix="limit" if nested else "",
    )


def _hs_problems(probs: Problems, path: str, values: list[Any]) -> None:
    """Element checks of a 1-D or 2-D Hs_max list, each with its index in the path."""
    for i, v in enumerate(values):
        if isinstance(v, list):
            _hs_problems(probs, f"{path}[{i}]", v)
        elif isinstance(v, bool) or not isinstance(v, (int, float)):
            probs.add(f"{path}[{i}]", f"must be a number (got {show(v)})")
        elif not np.isfinite(v):  # inf would silently mean "no limit"
            probs.add(f"{path}[{i}]", f"must be a finite number (got {v})")
        elif v < 0:
            probs.add(f"{path}[{i}]", f"values must be numbers >= 0 m (got {v:g})")


def table_from_mapping(
    m: Mapping[str, Any],
    *,
    where: str = "limit table",
    name: str | None = None,
    base_dir: Path | None = None,
    prefix: str | None = None,
) -> LimitTable:
    """Build a table from a mapping, listing every problem at once.

    Parameters
    ----------
    where : the file (or label) for the summary line "N problems in limit table WHERE:".
    prefix : dotted path of the mapping, prepended to each problem's path (default ``where``).
    """
    from wxops.operability.limits import LimitTable

    pre = where if prefix is None else prefix
    if "file" in m:
        f = Path(str(m["file"]))
        if base_dir is not None and not f.is_absolute():
            f = base_dir / f
        if not f.is_file():
            raise ConfigError(
                f"{_join(pre, 'file')}: limit table file {show(str(f), 200)} not found"
            )
        t = (
            read_csv_table(f, name=m.get("name") or name)
            if f.suffix.lower() != ".toml"
            else read_toml_table(f, name=m.get("name") or name)
        )
        return t
    probs = Problems(WHAT, where)
    spec = validate(
        TomlLimitTable,
        dict(m),
        what=WHAT,
        where=where,
        problems=probs,
        prefix=tuple(p for p in pre.split(".") if p),
    )
    keys = [k for k in ("periods_s", "tz", "tp", "tz_s", "tp_s") if k in m]
    pkey = keys[0] if keys else None
    pvar = m.get("period")
    if pvar is None and pkey in PERIOD_COLUMNS:
        pvar = PERIOD_COLUMNS[pkey]
    if pvar is None:
        probs.add(_join(pre, "period"), "missing ('tz' or 'tp')")
    if pkey is None:
        probs.add(_join(pre, "periods_s"), "missing")
    hkey = next((k for k in ("hs_max_m", "hs_max") if k in m), None)
    if hkey is None:
        probs.add(_join(pre, "hs_max_m"), "missing")
    elif isinstance(m[hkey], list):
        _hs_problems(probs, _join(pre, hkey), m[hkey])
    if spec is None or probs:
        # the value checks LimitTable would make, so that every problem is listed at once
        try:
            per = np.asarray(m[pkey], dtype=float) if pkey is not None else None
        except (TypeError, ValueError):
            per = None
        if (
            pkey is not None
            and per is not None
            and per.ndim == 1
            and per.size > 1
            and np.any(np.diff(per) <= 0)
        ):
            probs.add(_join(pre, pkey), "periods must be strictly increasing")
        probs.raise_if_any()
    assert spec is not None and pkey is not None and hkey is not None and pvar is not None
    p = np.asarray(m[pkey], dtype=float)
    h = np.asarray(m[hkey], dtype=float)
    d = None if spec.directions_deg is None else np.asarray(spec.directions_deg, dtype=float)
    _check_arrays(probs, pre, pvar, p, h, d, spec.direction_method, pkey, hkey)
    probs.raise_if_any()
    return LimitTable(
        name=str(spec.name or name or "limit"),
        period_variable=PERIOD_COLUMNS[pvar],  # _check_arrays let only "tz" or "tp" through
        periods_s=p,
        hs_max_m=h,
        directions_deg=d,
        extrapolate=spec.extrapolate,
        symmetric=spec.symmetric,
        direction_method=spec.direction_method,
        source=where,
    )


def format_csv(table: LimitTable) -> str:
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
