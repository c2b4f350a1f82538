"""Turning table cells into display text, the same way in HTML and PDF."""

from __future__ import annotations

import json
import math
import re
from datetime import date, datetime
from typing import Any

import numpy as np
import pandas as pd

__all__ = ["cell_text", "column_format", "count_text", "excel_value", "frame_rows", "latlon_text"]

_DASH = "\u2013"


def count_text(n: int | float, noun: str, plural: str | None = None) -> str:
    """``n`` and the noun that agrees with it: ``1 run``, ``2 runs``, ``0 runs``, ``1,234 steps``.

    ``plural``: the plural when it is not ``noun + "s"`` (``count_text(2, "year with a window",
    "years with a window")``).
    """
    k = int(n)
    return f"{k:,} {noun if k == 1 else (plural or noun + 's')}"


def latlon_text(lat: float | None, lon: float | None, fmt: str = ".3f") -> str:
    """A position as a reader writes it: ``44.567 N 124.229 W`` (hemisphere letters, no signs).

    Either coordinate may be None (left out).
    """
    parts = []
    if lat is not None:
        parts.append(f"{abs(float(lat)):{fmt}} {'N' if float(lat) >= 0 else 'S'}")
    if lon is not None:
        parts.append(f"{abs(float(lon)):{fmt}} {'E' if float(lon) >= 0 else 'W'}")
    return " ".join(parts)


def cell_text(v: Any, floatfmt: str = "{:.4g}") -> str:
    """Display text of one cell: floats by ``floatfmt``, NaN/None as a dash, times in ISO UTC."""
    if v is None or v is pd.NaT:
        return _DASH
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return f"{int(v):,}" if "{:," in floatfmt else str(int(v))
    if isinstance(v, (float, np.floating)):
        f = float(v)
        if math.isnan(f):
            return _DASH
        if math.isinf(f):
            return "\u221e" if f > 0 else "-\u221e"
        if abs(f) >= 1e4 and "g}" in floatfmt:
            return f"{f:.0f}"  # no exponent for counts of hours and steps
        return floatfmt.format(f)
    if isinstance(v, (pd.Timestamp, datetime)):
        ts = pd.Timestamp(v)
        if ts.tzinfo is not None:
            ts = ts.tz_convert("UTC").tz_localize(None)
        return ts.strftime("%Y-%m-%d %H:%M")  # always with the hour: 00:00 is a time too
    if isinstance(v, date):
        return v.isoformat()
    if isinstance(v, pd.Timedelta):
        return f"{v.total_seconds() / 3600.0:g} h"
    if isinstance(v, (dict, list, tuple)):
        return json.dumps(v, default=str, separators=(", ", ": "))
    try:
        if pd.isna(v):
            return _DASH
    except (TypeError, ValueError):
        pass
    return str(v)


def column_format(values: Any, floatfmt: str) -> str:
    """One fixed-point format for a whole float column, from a ``{:.Ng}`` significant-digits one.

    ``g`` formats mix styles within a column (``8.29e+03`` beside ``12.5``); a table
    column reads better in one style: the decimals that give N significant digits to
    the column's small values (10th percentile of the non-zero magnitudes), 0 to 4
    decimals, no exponent, no thousands separators. Columns of whole numbers get no
    decimals. Fixed formats (``{:.2f}``) are kept as given.
    """
    m = re.fullmatch(r"\{:\.(\d+)g\}", floatfmt)
    if not m:
        return floatfmt
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not v.size or np.all(v == np.round(v)):
        return "{:.0f}"
    nz = np.abs(v[v != 0])
    ref = float(np.percentile(nz, 10)) if nz.size else 1.0
    dec = int(np.clip(int(m.group(1)) - 1 - math.floor(math.log10(ref)), 0, 4))
    return f"{{:.{dec}f}}"


def frame_rows(
    frame: pd.DataFrame,
    floatfmt: str,
    show_index: bool,
    formats: dict[str, str] | None = None,
    zero_blank: bool = False,
) -> tuple[list[str], list[list[str]]]:
    """Header and body text of a DataFrame for display (``formats``: per-column float formats).

    The header is the columns' labels (:func:`wxops.reports.labels.header_label`: words and
    units, ``Wait P90 [h]``), not their field names; money columns
    (:func:`wxops.reports.labels.is_money`) get thousands separators.
    ``zero_blank``: exact zeros become empty cells (a value that rounds to zero still shows).
    """
    from wxops.reports.labels import header_label, is_money

    cols = [header_label(c) for c in frame.columns]
    idx_name = [header_label(frame.index.name or "")] if show_index else []
    header = idx_name + cols
    body = []
    fmts = []
    for c in frame.columns:
        f = (formats or {}).get(str(c), floatfmt)
        if frame[c].dtype.kind == "f":
            f = column_format(frame[c].to_numpy(), f)
        if is_money(c) and frame[c].dtype.kind in "fiu":
            f = f.replace("{:.", "{:,.").replace("{:g", "{:,g")  # 26,800,000 EUR
        fmts.append(f)
    values = frame.to_numpy(dtype=object)
    for i, label in enumerate(frame.index):
        row = [cell_text(label, floatfmt)] if show_index else []
        row += [
            ""
            if zero_blank
            and isinstance(v, (int, float, np.number))
            and not isinstance(v, bool)
            and v == 0
            else cell_text(v, f)
            for v, f in zip(values[i], fmts)
        ]
        body.append(row)
    return header, body


def excel_value(v: Any) -> Any:
    """A cell value openpyxl can store: numbers stay numbers, NaN empty, times naive UTC."""
    if v is None or v is pd.NaT:
        return None
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        f = float(v)
        return None if (math.isnan(f) or math.isinf(f)) else f
    if isinstance(v, (pd.Timestamp, datetime)):
        ts = pd.Timestamp(v)
        if ts.tzinfo is not None:
            ts = ts.tz_convert("UTC").tz_localize(None)
        return ts.to_pydatetime()
    if isinstance(v, pd.Timedelta):
        return v.total_seconds() / 3600.0
    if isinstance(v, (dict, list, tuple)):
        return json.dumps(v, default=str)
    try:
        if pd.isna(v):
            return None
    except (TypeError, ValueError):
        pass
    return str(v)
