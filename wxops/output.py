"""Render analysis results as ``table``, ``json`` or ``csv`` on stdout.

Every analysis command takes ``--format table|json|csv`` through
:data:`format_option` and prints with :func:`emit`; a table written to a file (``--per-start``,
``--issues``, ``--candidates``, ...) goes through :func:`write_table`.

Precision: CSV output, printed or written, keeps every float exactly: the shortest decimal
text that reads back to the same binary64 value (Python's ``repr``; ``1444166.6666666667``,
never ``1.44417e+06``); Parquet keeps the binary values. Only ``table`` rounds, for people.
"""

from __future__ import annotations

import csv
import io
import json
import math
from datetime import date, datetime
from typing import Any

import click

# numpy, pandas and tabulate load when something is printed, not when the CLI starts
# (`wxops --help` and `--version` stay under 0.3 s of CPU; benchmarks/startup.py).

__all__ = [
    "format_option",
    "apply_options",
    "emit",
    "to_jsonable",
    "write_table",
    "snap_zeros",
    "FORMATS",
    "TABLE_SUFFIXES",
]

FORMATS = ("table", "json", "csv")

#: A value at most this share of its column's (or expression's) largest magnitude is floating
#: noise around 0 -- a fit stopped at its bound of 0 (the contour's ``sigma = 1.58e-21 + ...``),
#: a difference of equal sums -- and prints as 0 for people. 1e-9 is far above binary64's
#: rounding (1e-16 relative) and optimiser tolerances (1e-8 of the parameter, seen 1e-21),
#: and far below anything a 4-5 significant-digit table can show beside the column's scale.
ZERO_REL = 1e-9

#: the file kinds :func:`write_table` writes, by suffix
TABLE_SUFFIXES = (".csv", ".parquet")

format_option = click.option(
    "--format",
    "fmt",
    type=click.Choice(FORMATS),
    default="table",
    show_default=True,
    help="Output format: an aligned table, JSON, or CSV.",
)


def apply_options(options: list[Any]):
    """Decorate a command with a shared list of click options (in the listed order)."""

    def deco(f):
        for opt in reversed(options):
            f = opt(f)
        return f

    return deco


def to_jsonable(obj: Any) -> Any:
    """Convert numpy/pandas scalars, timestamps and NaN into plain JSON values (NaN -> null)."""
    import numpy as np
    import pandas as pd

    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [to_jsonable(v) for v in obj.tolist()]
    if isinstance(obj, pd.DataFrame):
        return [to_jsonable(r) for r in obj.to_dict(orient="records")]
    if isinstance(obj, pd.Series):
        return to_jsonable(obj.to_dict())
    if isinstance(obj, (pd.Timestamp, datetime)):
        if pd.isna(obj):
            return None
        ts = pd.Timestamp(obj)
        if ts.tzinfo is None:
            ts = ts.tz_localize("UTC")
        return ts.tz_convert("UTC").strftime("%Y-%m-%dT%H:%M:%SZ")
    if isinstance(obj, date):
        return obj.isoformat()
    if isinstance(obj, pd.Timedelta):
        return obj.total_seconds() / 3600.0
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return None if math.isnan(f) or math.isinf(f) else f
    if obj is pd.NaT or obj is None:
        return None
    try:
        if pd.isna(obj):
            return None
    except (TypeError, ValueError):
        pass
    return obj


def _rows(data: Any) -> tuple[list[str], list[list[Any]]]:
    import pandas as pd

    if isinstance(data, pd.DataFrame):
        df = data.reset_index() if not isinstance(data.index, pd.RangeIndex) else data
        rows = to_jsonable(df)
    elif isinstance(data, dict):
        rows = [to_jsonable(data)]
    else:
        rows = to_jsonable(list(data))
    headers: list[str] = []
    for r in rows:
        for k in r:
            if k not in headers:
                headers.append(k)
    flat = [[_cell(r.get(h)) for h in headers] for r in rows]
    return headers, flat


def _cell(v: Any) -> Any:
    if isinstance(v, (dict, list)):
        return json.dumps(v, separators=(",", ":"))
    return "" if v is None else v


def snap_zeros(values: Any, rel: float = ZERO_REL) -> list[Any]:
    """``values`` with every float within ``rel`` of 0 relative to their largest magnitude set to 0.0.

    For display only (``table`` output, titles): CSV and JSON keep the exact values. Non-float
    items (text, ints, None) pass unchanged and do not count towards the scale; NaN and inf
    are kept and ignored for the scale. A column of only tiny values (all of one size) is kept:
    its scale is its own.
    """
    vals = list(values)
    floats = [
        abs(v)
        for v in vals
        if isinstance(v, float) and not isinstance(v, bool) and math.isfinite(v)
    ]
    scale = max(floats, default=0.0)
    if scale == 0.0:
        return vals
    return [
        0.0 if isinstance(v, float) and math.isfinite(v) and 0 < abs(v) <= rel * scale else v
        for v in vals
    ]


def _human(v: Any) -> tuple[Any, bool]:
    """A table cell for people: 5 significant digits, whole numbers without decimals; (text, is_number)."""
    if isinstance(v, bool) or v is None or v == "":
        return ("" if v is None else v), False
    if isinstance(v, int):
        return str(v), True
    if isinstance(v, float):
        if math.isnan(v):
            return "", True
        if v == int(v) and abs(v) < 1e15:
            return str(int(v)), True
        return (f"{v:.1f}" if abs(v) >= 1e4 else f"{v:.5g}"), True
    return v, False


def emit(data: Any, fmt: str, *, title: str | None = None) -> None:
    from tabulate import tabulate

    """Print ``data`` (DataFrame, dict, or list of dicts) in format ``fmt``.

    For ``json`` the data are printed as they are (a dict stays an object, a
    list stays a list); ``table`` and ``csv`` flatten nested values to JSON text.
    """
    if fmt == "json":
        click.echo(json.dumps(to_jsonable(data), indent=2))
        return
    headers, rows = _rows(data)
    if fmt == "csv":
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(headers)
        w.writerows(rows)
        click.echo(buf.getvalue(), nl=False)
        return
    if title:
        click.echo(title)
    # per column: floating noise around 0 beside the column's scale prints 0 (ZERO_REL)
    cols = [snap_zeros([row[i] for row in rows]) for i in range(len(headers))]
    rows = [[col[k] for col in cols] for k in range(len(rows))]
    cells = [[_human(v) for v in row] for row in rows]
    numeric = [
        bool(cells) and all(c[i][1] or c[i][0] == "" for c in cells) for i in range(len(headers))
    ]
    text = [[c[0] for c in row] for row in cells]
    click.echo(
        tabulate(
            text,
            headers=headers,
            disable_numparse=True,
            colalign=["right" if n else "left" for n in numeric] or None,
        )
    )


def write_table(df: Any, path: Any, *, time_cols: Any = ()) -> None:
    """Write a DataFrame as CSV or Parquet by ``path``'s suffix (:data:`TABLE_SUFFIXES`), exactly.

    CSV: the index is not written, ``time_cols`` as ISO 8601 UTC text (empty when missing),
    floats in the shortest text that reads back to the same value (module docstring), missing
    values empty. Parquet: the values as they are (UTC timestamps). The file is written through
    a temporary file beside it and renamed when complete, so a failed write (a full disk) leaves
    no partial file; errors name the file.

    Raises
    ------
    InputError : another suffix (nothing is written in a format the name does not say), or
        the file cannot be written.
    """
    from pathlib import Path

    import pandas as pd

    from wxops.weather.errors import InputError

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in TABLE_SUFFIXES:
        raise InputError(
            f"{path}: a table is written as {' or '.join(TABLE_SUFFIXES)} (got {suffix or 'no'} "
            "suffix): other kinds of file are refused, not written as CSV"
        )
    out = df.copy()
    for c in time_cols:
        t = pd.DatetimeIndex(out[c])
        t = t.tz_localize("UTC") if t.tz is None else t.tz_convert("UTC")
        if suffix == ".csv":
            out[c] = pd.Series(t.strftime("%Y-%m-%dT%H:%M:%SZ"), index=out.index).fillna("")
        else:
            out[c] = t
    from wxops.files import write_with

    def write(tmp: Path) -> None:
        if suffix == ".parquet":
            out.to_parquet(tmp, index=False)
        else:
            # pandas writes a float as numpy's shortest round-trip repr when no float_format is set
            out.to_csv(tmp, index=False, float_format=None, na_rep="", lineterminator="\n")

    write_with(path, write)  # atomic: a failed write leaves the previous file; errors name it
