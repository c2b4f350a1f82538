"""Weather windows: probability, waiting time, number of windows (docs/methods.md 2.5).

For a criterion and a window length ``d`` (``n = ceil(d/dt)`` steps):

- a **segment** is a maximal run of steps where the criterion is known, after
  filling gaps up to ``max_gap_h`` (docs/methods.md 1.3);
- a window **begins** at step ``t`` when ``t .. t+n-1`` lie in the same
  segment and the criterion holds at all of them;
- ``p_window`` = among the period's steps ``t`` with ``t+n-1`` in the same
  segment as ``t`` (*eligible* steps), the fraction where a window begins;
- ``wait(t)`` = ``k dt`` for the smallest ``k >= 0`` such that a window begins
  at ``t+k`` in ``t``'s segment; when the segment ends first the wait is
  *censored* (counted in ``censored``, not averaged);
- ``wait_mean_h``, ``wait_p50_h``, ``wait_p90_h`` over the period's uncensored
  waits (numpy's default linear percentiles);
- ``n_windows`` = calm runs (within segments, censored runs included) with at
  least ``n`` steps whose first step lies in the period;
- ``p_year_with_window`` = fraction of the period-years with data in the
  period in which at least one window begins in it (period-years: see
  :mod:`wxops.weather.seasons`); ``p_window_p10/p50/p90`` the spread of the per-year
  ``p_window`` over the years with at least one eligible step.

Vectorised: "next non-calm step" and "next unknown step" and "next window
start" are reverse running minima of index arrays (``np.minimum.accumulate``
on the reversed array), so the remaining calm run at ``t`` is
``next_noncalm[t] - t``. No loop over time steps.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np
import pandas as pd

from wxops.weather.analysis import MAX_HOURS, parse_numbers
from wxops.weather.criteria import Criterion
from wxops.weather.events import Prepared, prepare
from wxops.weather.kernels import next_index, run_remaining, runs
from wxops.weather.periods import (
    BASIS_KEYS,
    PeriodCells,
    by_list,
    criteria_list,
    period_cells,
    year_groups,
)
from wxops.weather.seasons import Calendar, Period, spread

__all__ = ["window_table", "window_arrays", "MAIN_COLUMNS", "HEADERS"]

#: the main columns of a :func:`window_table` (the CLI's table, the report's waiting tables);
#: every column is in the CLI's CSV and JSON and in ``wxops.Site.windows().table``
MAIN_COLUMNS: tuple[str, ...] = (
    "criterion",
    "period",
    "duration_h",
    "p_window",
    "wait_mean_h",
    "wait_p50_h",
    "wait_p90_h",
    "n_windows",
    "censored",
    "p_year_with_window",
    "p_window_p10",
    "p_window_p90",
    "note",
)
#: headers of the tables people read: ``censored`` counts waits running past the data, not
#: windows (the key stays ``censored`` in CSV, JSON and ``.table``)
HEADERS: dict[str, str] = {"censored": "censored_waits"}


def window_arrays(prep: Prepared, n_steps: int, base: dict | None = None) -> dict[str, np.ndarray]:
    """Per-step arrays for windows of ``n_steps`` steps.

    Returns ``begins`` (a window begins at t), ``eligible`` (t+n-1 in t's
    segment), ``wait_steps`` (-1 where unknown or censored), ``censored``
    (known step whose wait runs past its segment's end). ``base`` caches the
    duration-independent arrays across durations.
    """
    holds, known = prep.holds, prep.known
    if base is None or "seg_end" not in base:
        base = {} if base is None else base
        t = np.arange(holds.size, dtype=np.int32 if holds.size < 2**31 - 1 else np.int64)
        base["t"] = t
        base["seg_end"] = next_index(~known)  # first unknown step at or after t
        base["remaining"] = run_remaining(holds)  # calm run left at t (0 when not calm)
    t, seg_end, remaining = base["t"], base["seg_end"], base["remaining"]
    begins = remaining >= n_steps
    eligible = known & (t + n_steps <= seg_end)
    nb = next_index(begins)
    ok = known & (nb < seg_end)
    wait = nb - t
    wait[~ok] = -1
    return {"begins": begins, "eligible": eligible, "wait_steps": wait, "censored": known & ~ok}


_HIST_MAX = 20_000_000  # cells x wait values above which the histogram is not worth it


def _wait_histogram(cal: Calendar, wait: np.ndarray, per_cell: bool) -> np.ndarray | None:
    """Counts of each wait (in steps) per atom, shape (n_atoms, max_wait + 1).

    Atoms are the calendar months of the year (12) unless a period needs single
    years (``per_cell``: calendar cells, year x month). Waits are whole numbers
    of steps, so a period's mean and numpy-linear percentiles follow exactly from
    the sum of its atoms' rows; this replaces a selection and a partial sort of
    the waits per period. None when the table would be too large.
    """
    ok = wait >= 0
    n_atoms = cal.n_cells if per_cell else 12
    if not ok.any():
        return np.zeros((n_atoms, 1), dtype=np.int64)
    width = int(wait.max()) + 1
    if width * n_atoms > _HIST_MAX:
        return None
    size = n_atoms * width
    atom = cal.cell32 if per_cell else cal.month32 - 1
    # no selection: steps without a wait go to one extra bin, dropped after counting
    code = np.where(ok, atom * width + wait, size)
    return np.bincount(code, minlength=size + 1)[:size].reshape(n_atoms, width)


def _hist_stats(h: np.ndarray) -> tuple[int, float, float, float]:
    """``(n, mean, p50, p90)`` of integer values given their counts ``h`` (numpy-linear)."""
    n = int(h.sum())
    if n == 0:
        return 0, np.nan, np.nan, np.nan
    vals = np.arange(h.size)
    cum = np.cumsum(h)
    out = []
    for q in (50.0, 90.0):
        pos = (n - 1) * q / 100.0
        lo = int(np.floor(pos))
        a = np.searchsorted(cum, [lo, min(lo + 1, n - 1)], side="right")  # order statistics
        out.append(a[0] + (pos - lo) * (a[1] - a[0]))
    return n, float(np.dot(h, vals) / n), out[0], out[1]


def _period_rows(
    prep: Prepared,
    arrs: dict,
    n_steps: int,
    d_h: float,
    pc: PeriodCells,
    run_cell: np.ndarray,
    run_len: np.ndarray,
) -> list[dict]:
    cal = pc.cal
    dt = prep.dt_h
    begins, elig = arrs["begins"], arrs["eligible"]
    wait, cens = arrs["wait_steps"], arrs["censored"]
    bc = cal.sum_by_cell(begins)
    ec = cal.sum_by_cell(elig)
    cc = cal.sum_by_cell(cens)
    long_cell = run_cell[run_len >= n_steps]
    per_cell = "year" in pc.breakdown
    hist = _wait_histogram(cal, wait, per_cell)
    rows = []
    for p, cm in pc.periods:
        ne, nb = int(ec[cm].sum()), int(bc[cm].sum())
        if hist is not None:
            am = cm if per_cell else np.isin(np.arange(1, 13), p.months)
            n_w, mean_s, p50, p90 = _hist_stats(hist[am].sum(axis=0))
        else:  # very long waits: select the period's waits instead
            w = wait[p.steps(cal)]
            w = w[w >= 0]
            n_w = w.size
            mean_s = w.mean() if n_w else np.nan
            p50, p90 = np.percentile(w, [50, 90]) if n_w else (np.nan, np.nan)
        # per period-year: years with eligible steps, and with at least one window start
        # per period-year (years with data in the period, docs/methods.md 2.5): any window start?
        years, code = year_groups(pc, p, cm, pc.known_cells)
        ok = code >= 0
        ny = years.size
        n_el = np.bincount(code[ok], weights=ec[ok], minlength=ny)
        n_b = np.bincount(code[ok], weights=bc[ok], minlength=ny)
        # per-year p_window: over the years where a window could begin at all
        with np.errstate(invalid="ignore", divide="ignore"):
            q10, q50, q90 = spread(np.where(n_el > 0, n_b / n_el, np.nan))
        notes = []
        if ne == 0:
            notes.append(f"no step of the period has {d_h:g} h of data ahead")
        if n_w == 0:
            notes.append("no uncensored wait in period")
        rows.append(
            {
                "criterion": prep.criterion.text,
                "period": p.name,
                "duration_h": d_h,
                "n_steps": n_steps,
                "p_window": nb / ne if ne else np.nan,
                "wait_mean_h": float(mean_s * dt),
                "wait_p50_h": float(p50 * dt),
                "wait_p90_h": float(p90 * dt),
                "n_windows": int(cm[long_cell].sum()),
                "censored": int(cc[cm].sum()),
                "n_eligible": ne,
                "n_waits": int(n_w),
                "p_year_with_window": float((n_b > 0).mean()) if ny else np.nan,
                "n_years": int(ny),
                "p_window_p10": q10,
                "p_window_p50": q50,
                "p_window_p90": q90,
                "note": "; ".join(notes),
            }
        )
    return rows


def window_table(
    df: pd.DataFrame,
    criteria: str | Criterion | Iterable[str | Criterion],
    durations_h: str | Iterable[float],
    *,
    by: str | Sequence[str] = "all",
    seasons: Sequence[Period | str] | None = None,
    max_gap_h: float = 6.0,
) -> pd.DataFrame:
    """Weather-window statistics, one row per criterion x duration x period (docs/methods.md 2.5).

    Parameters
    ----------
    df : regular UTC series, canonical columns, NaN = missing.
    criteria : criterion text (``"hs < 2"``) or parsed, or several.
    durations_h : window lengths d [h] (list or ``"6,12,24"``); ``n = ceil(d/dt)`` steps.
    by, seasons : periods (see :func:`wxops.weather.seasons.periods_for`); ``by`` may be a
        sequence of breakdowns, as in :func:`wxops.weather.persistence.persistence_table`.
    max_gap_h : gaps up to this many hours are filled (docs/methods.md 1.3).

    Returns
    -------
    DataFrame with ``criterion, period, duration_h, n_steps, p_window,
    wait_mean_h, wait_p50_h, wait_p90_h, n_windows, censored, n_eligible,
    n_waits, p_year_with_window, n_years, p_window_p10/p50/p90``, the basis
    columns and ``note``. Waits in hours.
    """
    durs = parse_numbers(
        durations_h, name="durations_h", lo=0, hi=MAX_HOURS, lo_open=True, unit="h"
    )
    crits = criteria_list(df, criteria)
    bys = by_list(by, seasons)
    cache: dict = {}
    cal = None
    rows = []
    for crit in crits:
        prep = prepare(df, crit, max_gap_h=max_gap_h, cache=cache)
        cal = cal or Calendar.from_index(prep.index)
        pc = period_cells(prep, bys, seasons, cal, cache)
        s, ln, v = runs(prep.holds)
        run_cell, run_len = cal.cell[s[v]], ln[v]
        basis = {k: prep.basis[k] for k in BASIS_KEYS}
        base: dict = {}
        for d in durs:
            n_steps = max(1, math.ceil(d / prep.dt_h - 1e-9))
            arrs = window_arrays(prep, n_steps, base)
            rows += [r | basis for r in _period_rows(prep, arrs, n_steps, d, pc, run_cell, run_len)]
    out = pd.DataFrame(rows)
    out = out[[c for c in out.columns if c != "note"] + ["note"]]
    out.attrs["by"] = by
    return out
