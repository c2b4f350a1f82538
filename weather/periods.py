"""Periods of a prepared series: months, seasons and years as masks over calendar cells.

The machinery persistence (:mod:`wxops.weather.persistence`), windows
(:mod:`wxops.weather.windows`) and the planner tables share for "which steps and events belong
to which period" (docs/methods.md 3): a period's statistics use the events that start in it;
calendar breakdowns list the periods with data; a season the user named that has no data is a
:class:`~wxops.weather.errors.DataError`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from wxops.weather.criteria import Criterion, as_criterion
from wxops.weather.errors import DataError, InputError
from wxops.weather.events import Prepared
from wxops.weather.seasons import Calendar, Period, periods_for

__all__ = ["BASIS_KEYS", "criteria_list", "by_list", "PeriodCells", "period_cells", "year_groups"]

BASIS_KEYS = (
    "start",
    "end",
    "step_h",
    "n_samples",
    "missing_pct",
    "n_segments",
    "record_years",
    "data_years",
)


def criteria_list(df: pd.DataFrame, criteria) -> list[Criterion]:
    """One or several criteria (text or parsed) as parsed criteria on ``df``'s columns."""
    if isinstance(criteria, (str, Criterion)):
        criteria = [criteria]
    cols = [str(c) for c in df.columns]
    out = [as_criterion(c, cols) for c in criteria]
    if not out:
        raise DataError("no criterion given")
    return out


@dataclass
class PeriodCells:
    """The calendar of a prepared series: known/calm steps per cell and the periods asked for.

    ``periods`` holds ``(period, boolean mask over cells)`` for every breakdown
    asked for, in order; ``breakdown[i]`` says which ``by`` period ``i`` belongs to.
    """

    cal: Calendar
    known_cells: np.ndarray
    calm_cells: np.ndarray
    periods: list[tuple[Period, np.ndarray]]
    breakdown: list[str]


def period_cells(
    prep: Prepared,
    by: str | Sequence[str],
    seasons,
    cal: Calendar | None = None,
    cache: dict | None = None,
) -> PeriodCells:
    """Periods with their cell masks, for one or several breakdowns.

    Calendar breakdowns (months, default seasons, years) list the periods that
    have data; a season the user named that has no data, or a record without
    any data, is a :class:`DataError` (an empty period). ``cache`` (the one
    given to :func:`prepare`) shares the known-steps part across criteria.
    """
    cal = cal or Calendar.from_index(prep.index)
    cache = {} if cache is None else cache
    bys = [by] if isinstance(by, str) else list(by)
    key = ("_periods", prep.criterion.variables, tuple(bys), tuple(map(str, seasons or ())))
    if key not in cache:
        kc = cal.sum_by_cell(prep.known)  # depends on the variables only
        periods, breakdown = [], []
        for b in bys:
            for p in periods_for(
                b, None, seasons if b == "season" else None, years=cal.cell_year[kc > 0]
            ):
                cm = p.cell_mask(cal)
                if not kc[cm].any():
                    if seasons and b == "season":
                        raise DataError(
                            f"season {p.name!r} has no data for "
                            f"{prep.criterion.text!r} ({_span(prep)})"
                        )
                    continue
                periods.append((p, cm))
                breakdown.append(b)
        if not periods:
            raise DataError(f"no data for {prep.criterion.text!r} ({_span(prep)})")
        cache[key] = (kc, periods, breakdown)
    kc, periods, breakdown = cache[key]
    return PeriodCells(cal, kc, cal.sum_by_cell(prep.holds), periods, breakdown)


def _span(prep: Prepared) -> str:
    idx = prep.index
    # "missing" alone misleads when QC flagged the values (Hs in cm under a plain 'hs' header)
    qc = "".join(
        f"; {n} {v} values flagged by QC (outside its range), read as missing"
        for v, n in prep.qc_flagged.items()
    )
    return (
        f"record {idx[0]:%Y-%m-%d} to {idx[-1]:%Y-%m-%d}, "
        f"{prep.basis['missing_pct']:.1f} % missing{qc}"
    )


def year_groups(pc: PeriodCells, p: Period, cm: np.ndarray, weights: np.ndarray):
    """Period-years of the period's cells with ``weights > 0``: ``(years, code per cell)``.

    ``code`` is -1 for cells outside the period or without weight.
    """
    cal = pc.cal
    py = p.period_year(cal.cell_month, cal.cell_year)
    sel = cm & (weights > 0)
    years, inv = np.unique(py[sel], return_inverse=True)
    code = np.full(cal.n_cells, -1, dtype=np.int64)
    code[sel] = inv
    return years, code


def by_list(by: str | Sequence[str], seasons) -> list[str]:
    """``by`` as a list of breakdowns (a sequence gives e.g. the year and the months at once)."""
    bys = [by] if isinstance(by, str) else list(by)
    if not bys:
        raise InputError("no period breakdown given (by)")
    if seasons and "season" not in bys:
        raise InputError("--season is only used with --by season")
    return bys
