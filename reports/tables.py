"""Every report table as CSV text and as one Excel workbook (openpyxl).

Planners paste into spreadsheets, so numbers stay numbers (full precision,
not the rounded display text), NaN becomes an empty cell, times are naive
UTC datetimes. One sheet per table, named ``<section>_<table>`` (Excel's
31-character limit, long words shortened, made unique); an ``index`` sheet lists
every sheet with its section, title and note, each name linked to its sheet.
"""

from __future__ import annotations

import io

import pandas as pd
from openpyxl import Workbook
from openpyxl.styles import Font, PatternFill
from openpyxl.utils import get_column_letter
from openpyxl.worksheet.hyperlink import Hyperlink

from wxops.reports.cells import excel_value
from wxops.reports.labels import header_label
from wxops.reports.model import Report, slug

__all__ = ["csv_texts", "excel_bytes", "sheet_name", "table_names"]

_BAD_SHEET = set("[]:*?/\\")
_FILL = PatternFill("solid", fgColor="CFE8CF")


#: short words for sheet names (Excel allows 31 characters; the index sheet has the full titles)
_SHORT = [
    (r"wind_speed", "ws"),
    (r"operability", "oper"),
    (r"statistics", "stats"),
    (r"exceedance", "exc"),
    (r"percentiles", "pct"),
    (r"waiting", "wait"),
    (r"median_start", "median"),
    (r"campaign", "camp"),
    (r"foundation", "fdn"),
    (r"monopiles", "mp"),
    (r"_and_", "+"),
    (r"_by_month", "_month"),
    (r"p_window", "pwin"),
    (r"return", "ret"),
    (r"persistence", "pers"),
    (r"_detail", "_det"),
]
_SECTION_SHORT = {
    "summary": "sum",
    "data": "data",
    "climate": "clim",
    "scatter": "scat",
    "persistence": "pers",
    "campaign": "camp",
    "gonogo": "gng",
    "config": "cfg",
}


def sheet_name(section: str, table: str, limit: int = 31) -> str:
    """A readable sheet name of at most ``limit`` characters (Excel's 31).

    A short section prefix, then the table name with long words shortened:
    ``persistence`` / ``waiting_hs < 2.5 and wind_speed < 15`` -> ``pers_wait_hs2.5+ws15``.
    A name still too long keeps its first and last words whole (the last one says which
    table of a network it is: ``month``, ``ranking``, ``exc``, ``schedule``) and shortens
    the words between them, then cuts them: ``campaign`` / ``array cable campaign
    (12 cables)_by_month`` -> ``camp_array_cabl_camp_12_cabl_month``, not a truncation that
    leaves four sheets ``..._2`` to ``..._5`` apart.
    """
    import re

    t = table.lower()
    t = re.sub(
        r"\s*(<=|>=|<|>|=)\s*", "", t
    )  # "hs < 2.5" -> "hs2.5" (a threshold reads as one word)
    t = re.sub(r"[^a-z0-9.+]+", "_", t).strip("_")
    for a, b in _SHORT:
        t = re.sub(a, b, t)
    t = re.sub(r"_?\+_?", "+", t).replace("(", "").replace(")", "")
    prefix = _SECTION_SHORT.get(section, slug(section)[:5])
    words = [w for w in t.split("_") if w]
    name = "_".join([prefix, *words])
    if len(name) <= limit or len(words) < 3:
        return name[:limit]
    first, mid, last = words[0], words[1:-1], words[-1]
    # the room of the middle words does not depend on the last word (up to 8 characters):
    # the tables of one network share the same shortened network name
    room = limit - len(prefix) - len(first) - max(len(last), 8) - 3
    for width in (5, 4, 3):
        if len("_".join(mid)) <= room:
            break
        mid = [w[:width] for w in mid]
    middle = "_".join(mid)[: max(room, 0)].strip("_")
    return "_".join(x for x in (prefix, first, middle, last) if x)[:limit]


def table_names(report: Report, *, limit: int | None = None) -> list[str]:
    """Unique sheet/file names for every table (truncated to ``limit`` characters)."""
    names, seen = [], set()
    for s, t in report.tables():
        base = sheet_name(s.key, t.name, limit) if limit else f"{slug(s.key)}_{slug(t.name)}"
        base = "".join(c for c in base if c not in _BAD_SHEET)
        name = base[:limit] if limit else base
        k = 2
        while name.lower() in seen:
            suffix = f"_{k}"
            name = (base[: limit - len(suffix)] if limit else base) + suffix
            k += 1
        seen.add(name.lower())
        names.append(name)
    return names


def _export_frame(frame: pd.DataFrame, show_index: bool) -> pd.DataFrame:
    out = frame.reset_index() if show_index else frame.copy()
    out.columns = [str(c) for c in out.columns]
    # Nested values (dicts of fit parameters) become JSON text in the CSV.
    for c in out.columns:
        if out[c].dtype == object and out[c].map(lambda v: isinstance(v, (dict, list))).any():
            out[c] = out[c].map(excel_value)
    return out


def csv_texts(report: Report) -> dict[str, str]:
    """``{"section_table.csv": csv text}`` for every table of the report."""
    out = {}
    for name, (_, t) in zip(table_names(report), report.tables()):
        out[f"{name}.csv"] = _export_frame(t.display_frame(), t.show_index()).to_csv(
            index=False, lineterminator="\n"
        )
    return out


def excel_bytes(report: Report) -> bytes:
    """One workbook (xlsx bytes): an index sheet, then one sheet per table (shaded cells kept)."""
    wb = Workbook()
    index = wb.active
    index.title = "index"
    index.append(["sheet", "section", "table", "note"])
    for c in index[1]:
        c.font = Font(bold=True)
    index.append(["", "report", report.title, report.caption])
    bold = Font(bold=True)
    for name, (s, t) in zip(table_names(report, limit=31), report.tables()):
        index.append([name, s.title, t.title, t.note])
        cell = index.cell(row=index.max_row, column=1)
        cell.hyperlink = Hyperlink(ref=cell.coordinate, location=f"'{name}'!A1")  # in-book link
        ws = wb.create_sheet(name)
        show_index = t.show_index()
        frame = _export_frame(t.display_frame(), show_index)
        ws.append([header_label(c) for c in frame.columns])  # the CSV keeps the field names
        for c in ws[1]:
            c.font = bold
        for row in frame.itertuples(index=False, name=None):
            ws.append([excel_value(v) for v in row])
        if t.shade is not None:
            shade = t.shade.reindex_like(t.display_frame()).fillna(False).to_numpy(dtype=bool)
            off = 1 if show_index else 0
            for i, j in zip(*shade.nonzero()):
                ws.cell(row=i + 2, column=j + 1 + off).fill = _FILL
        for j, col in enumerate(frame.columns, 1):
            ws.column_dimensions[get_column_letter(j)].width = max(
                8, min(40, len(header_label(col)) + 2)
            )
        ws.freeze_panes = "B2" if show_index else "A2"
    buf = io.BytesIO()
    wb.save(buf)
    return buf.getvalue()
