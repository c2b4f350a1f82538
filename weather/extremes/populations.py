"""Populations of storms named by the user from an event list (docs/methods.md 10).

A second population (tropical cyclones on top of winter storms) is fitted apart when the user
says which storms belong to it: an event list, a CSV with one storm period per line and its type
(``start,end,type``, e.g. ``tropical`` / ``extratropical``). Each step of the series falls in
the population of the event that covers it, the steps outside every event in ``other``; each
population is fitted on its own (a group with its rates per year of record, as the direction
sectors are) and the year combines them as the seasons are, ``F_year = prod F_i``
(``Lambda_year = sum Lambda_i``), so ``x_T(year) >= x_T(population)`` for every population.

:func:`read_event_list` reads and checks the file (every problem named by line and field);
:func:`population_masks` assigns the steps (vectorised: searchsorted and a cumulative sum).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pandas as pd

from wxops.weather.errors import DataError, InputError

__all__ = ["OTHER", "apart_advice", "checked_populations", "population_masks", "read_event_list"]

OTHER = "other"  # the population of the steps outside every listed event
_COLUMNS = ("start", "end", "type")


def read_event_list(path: str | Path) -> pd.DataFrame:
    """An event list: columns ``start``, ``end`` (UTC timestamps, inclusive) and ``type``.

    The file is a CSV with a header naming ``start``, ``end`` and ``type`` (other columns are
    ignored); times are ISO 8601 (``2005-08-28 12:00``; a zone other than UTC is converted,
    none is UTC). Raises InputError naming the file, the line and the field of each problem.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")
    except OSError as e:
        raise InputError(f"{p}: cannot read the event list ({e.strerror})") from None
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        raise InputError(f"{p}: the event list is empty (a header start,end,type is needed)")
    head = [h.strip().lower() for h in rows[0]]
    missing = [c for c in _COLUMNS if c not in head]
    if missing:
        raise InputError(
            f"{p} line 1: the header needs the columns start, end and type; "
            f"missing: {', '.join(missing)}"
        )
    col = {c: head.index(c) for c in _COLUMNS}
    problems: list[str] = []
    out: list[tuple[pd.Timestamp, pd.Timestamp, str, int]] = []
    for n, r in enumerate(rows[1:], start=2):
        if not any(x.strip() for x in r):
            continue
        if len(r) <= max(col.values()):
            problems.append(f"line {n}: {len(r)} fields, the header has {len(head)}")
            continue
        t = []
        for c in ("start", "end"):
            try:
                ts = pd.Timestamp(r[col[c]].strip())
                if pd.isna(ts):
                    raise ValueError
                t.append(ts.tz_localize("UTC") if ts.tzinfo is None else ts.tz_convert("UTC"))
            except (ValueError, TypeError):
                problems.append(f"line {n}, {c}: not a date and time (ISO 8601 expected)")
        kind = r[col["type"]].strip()
        if not kind:
            problems.append(f"line {n}, type: empty (name the population, e.g. tropical)")
        elif kind == OTHER:
            problems.append(f"line {n}, type: {OTHER!r} is the name of the unlisted steps")
        if len(t) == 2 and kind and kind != OTHER:
            if t[1] < t[0]:
                problems.append(f"line {n}, end: before its start")
            else:
                out.append((t[0], t[1], kind, n))
    if problems:
        raise InputError(
            f"{len(problems)} problem(s) in the event list {p}:\n" + "\n".join(problems)
        )
    if not out:
        raise InputError(f"{p}: the event list has no events")
    ev = pd.DataFrame(out, columns=["start", "end", "type", "line"])
    ev.attrs["file"] = str(p)
    return ev


def population_masks(idx: pd.DatetimeIndex, events: pd.DataFrame) -> dict[str, np.ndarray]:
    """The steps of each population: ``{type: bool mask}`` in the order of first appearance,
    then ``other`` (the steps outside every event).

    Raises DataError when events of two types overlap (a step cannot belong to both) or when a
    population has no step in the series.
    """
    t = idx.as_unit("ns").asi8
    types = list(dict.fromkeys(events["type"]))
    src = events.attrs.get("file", "the event list")
    s = pd.DatetimeIndex(events["start"]).as_unit("ns").asi8
    e = pd.DatetimeIndex(events["end"]).as_unit("ns").asi8
    lo = np.searchsorted(t, s, side="left")  # first step at or after the start
    hi = np.searchsorted(t, e, side="right")  # one past the last step at or before the end
    masks: dict[str, np.ndarray] = {}
    count = np.zeros(t.size, np.int64)
    for k in types:
        sel = (events["type"] == k).to_numpy()
        d = np.zeros(t.size + 1, np.int64)
        np.add.at(d, lo[sel], 1)
        np.add.at(d, hi[sel], -1)
        m = np.cumsum(d)[:-1] > 0
        count += m
        masks[k] = m
    if (count > 1).any():
        i = int(np.argmax(count > 1))
        raise DataError(
            f"{src}: events of different types overlap at {idx[i]:%Y-%m-%d %H:%M} "
            "(a step belongs to one population)"
        )
    for k, m in masks.items():
        if not m.any():
            raise DataError(f"{src}: no step of the series falls in a {k!r} event")
    masks[OTHER] = count == 0
    return masks


def checked_populations(
    populations: pd.DataFrame | str | Path | None, by: str, sectors: int | None
) -> pd.DataFrame | None:
    """The event list of ``fit_extremes(populations=...)``: read when a path (InputError
    when combined with ``by`` other than ``all`` or with sectors)."""
    if populations is None:
        return None
    if by != "all" or sectors is not None:
        raise InputError("--populations works with --by all and without --sectors")
    if isinstance(populations, pd.DataFrame):
        return populations
    return read_event_list(populations)


def apart_advice(by: str, year_from: str) -> str:
    """How to fit a second population apart, given what the user already did."""
    if year_from.startswith("populations"):
        return (
            f"they are fitted apart here as the {year_from} and combined, F = prod F_i; "
            "check that the list holds every storm of the other population"
        )
    if by == "season":
        return (
            "seasons alone do not separate them: name the storms of each population in an "
            "event list (--populations FILE, a CSV of start,end,type) to fit them apart and "
            "combine them, F = prod F_i,"
        )
    return (
        "fit them apart: name the storms of each population in an event list (--populations "
        "FILE, a CSV of start,end,type; they are combined as seasons are, F = prod F_i), or "
        "at least by season (--by season),"
    )
