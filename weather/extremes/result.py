"""The result of :func:`wxops.weather.extremes.analysis.fit_extremes`: its table's columns and methods.

:class:`ExtremesResult` (the table, the fits per group, the warnings, curves and plotting
positions), :data:`MAIN_COLUMNS` (the table's main columns per method), the text of its
``method`` column and its rows (:func:`_year_rows`, :func:`_shown_rows`, :func:`_table`).
Built by :mod:`wxops.weather.extremes.analysis`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from wxops.weather.errors import InputError
from wxops.weather.extremes.groups import GroupFit, _combined, _values
from wxops.weather.extremes.periods import _Group
from wxops.weather.extremes.quantile import quantile
from wxops.weather.extremes.record import years_text

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["MAIN_COLUMNS", "ExtremesResult"]

#: the main columns of a :attr:`ExtremesResult.table` per method (the CLI's table, the report's
#: detail table); every column is in the CLI's CSV and JSON and in ``wxops.Site.extremes().table``
MAIN_COLUMNS: dict[str, list[str]] = {
    "pot": [
        "period",
        "return_period_y",
        "value",
        "ci_low",
        "ci_high",
        "threshold",
        "n_peaks",
        "rate_per_year",
        "shape",
        "scale",
        "p50",
        "p99",
        "max",
        "note",
    ],
    "gev": [
        "period",
        "return_period_y",
        "value",
        "ci_low",
        "ci_high",
        "n_blocks",
        "blocks_left_out",
        "shape",
        "location",
        "scale",
        "max",
        "note",
    ],
    "weibull3": [
        "period",
        "return_period_y",
        "value",
        "ci_low",
        "ci_high",
        "shape",
        "location",
        "scale",
        "n_sea_states_per_year",
        "p99",
        "max",
        "note",
    ],
}


@dataclass
class ExtremesResult:
    """Return values with their fits: ``table`` (one row per period x T), ``fits`` per group,
    ``year`` (the year's fit, or None when derived), ``warnings`` (texts), ``diagnostics``."""

    table: pd.DataFrame
    _fits: dict
    year_from: str
    warnings: list
    diagnostics: pd.DataFrame | None
    lam_year: Callable
    record_years: float
    _later: Callable[[], dict] | None = field(default=None, repr=False, compare=False)

    @property
    def fits(self) -> dict:
        """The fit of each group by name (:class:`GroupFit`; ``all``: the year's own fit)."""
        if self._later is not None:
            later, self._later = self._later, None
            self._fits = later()
        return self._fits

    def fit_later(self, fits: Callable[[], dict]) -> None:
        """``fits`` (all the fits) made on the first read of :attr:`fits`: a fit no row
        needs (a derived year's own) costs nothing when only the table is read."""
        self._later = fits

    def __repr__(self) -> str:
        t = self.table
        year = t[t.period == "all"][["return_period_y", "value", "ci_low", "ci_high"]]
        lines = [
            f"ExtremesResult: {t.attrs.get('method', '?')}, {years_text(self.record_years)}"
            f" of data, year {'fitted' if self.year_from == 'fit' else 'from ' + self.year_from}"
            f", {t.period.nunique()} period(s), {len(self.warnings)} warning(s)",
            year.to_string(index=False),
        ]
        lines += [f"warning: {w[:100]}" for w in self.warnings]
        return "\n".join(lines)

    def curve(
        self, period: str = "all", return_periods: ArrayLike | None = None, *, ci: float = 0.90
    ) -> pd.DataFrame:
        """Return-level curve of a period: ``return_period_y, value, ci_low, ci_high``.

        ``period = "all"``: the year as in the table (derived or fitted); else a
        group's own fit. Default T: 60 values from 0.5 (1 for GEV) to 1000 years.
        """
        if return_periods is None:
            return_periods = np.logspace(np.log10(0.5), 3, 60)
        rps = np.asarray(return_periods, dtype=float)
        if period == "all" and "all" not in self.fits:
            lam, fl = self.lam_year, list(self.fits.values())
        elif period in self.fits:
            lam, fl = _combined([self.fits[period]]), [self.fits[period]]
        else:
            raise InputError(f"no fit for period {period!r}; have {', '.join(self.fits)}")
        lo = min(f.lower() for f in fl)
        hi = max(float(np.max(f.sample)) for f in fl if f.sample.size) + 1.0
        nb = min((len(next(iter(f.boot.values()))) for f in fl if f.boot), default=0)
        v, a, b = _values(
            lam, lo, hi, rps, nb if all(f.boot or not f.fitted for f in fl) else 0, ci
        )
        return pd.DataFrame({"return_period_y": rps, "value": v, "ci_low": a, "ci_high": b})

    def empirical(self, period: str = "all") -> pd.DataFrame:
        """Plotting positions of the fitted sample(s): ``value`` and ``return_period_y``
        (``1/Lambda_emp``; for a derived year, the groups' samples pooled by rate)."""
        if period in self.fits:
            v, lam = self.fits[period].empirical()
        else:
            fl = list(self.fits.values())
            v = np.sort(np.concatenate([f.sample for f in fl]))
            rank = np.arange(v.size, 0, -1)
            if fl[0].method == "weibull3":  # sea states above x per year
                per_year = sum(f.params.get("n_per_year", 0.0) for f in fl)
                lam = (rank - 0.5) * per_year / v.size
            else:  # peaks / maxima above x per year of record
                lam = rank / max(self.record_years, 1e-9)
        with np.errstate(divide="ignore"):
            return pd.DataFrame({"value": v, "return_period_y": 1.0 / lam})


def _method_text(
    method: str,
    q: float | None,
    min_sep: float,
    sea_state_h: float,
    ci: float,
    n_boot: int,
    what: str,
) -> str:
    ci_t = f", bootstrap {ci:.0%} CI" if n_boot else ""
    if method == "pot":
        qt = "q0.99 scaled to the period" if q is None else f"q{q:g}"
        return f"POT/GPD (u={qt}, {min_sep:g} h declustering, MLE{ci_t})"
    if method == "gev":
        return f"GEV of {what} maxima (blocks with >= 90 % of steps), MLE{ci_t}"
    return (
        f"Weibull-3P of all {sea_state_h:g}-h sea states (DNV-RP-C205), MLE"
        f"{', bootstrap over years ' + format(ci, '.0%') + ' CI' if n_boot else ''}"
    )


@dataclass(frozen=True)
class _Rows:
    """What every row of the table shares: the analysis' options and the levels' range."""

    method: str  # pot | gev | weibull3
    q: float | None  # the POT threshold quantile asked for (None: 0.99 scaled to the group)
    min_sep: float  # POT declustering separation [h]
    sea_state_h: float  # weibull3 sea-state duration [h]
    ci: float  # bootstrap interval level (0..1)
    n_boot: int  # bootstrap resamples
    rps: np.ndarray  # return periods T [years]
    lo: float  # a level at or below every group's modelled range [variable's units]
    hi: float  # the bisection's first upper bound [variable's units]
    total_years: float  # years of covered record

    def text(self, what: str) -> str:
        """The ``method`` column for blocks of ``what`` (``period-year``, ...)."""
        return _method_text(
            self.method, self.q, self.min_sep, self.sea_state_h, self.ci, self.n_boot, what
        )


def _distribution(v: np.ndarray) -> dict[str, float]:
    """The period's values ``v`` [variable's units]: mean, p50, p90, p99, max (NaN if none)."""
    if not v.size:
        return {k: np.nan for k in ("mean", "p50", "p90", "p99", "max")}
    # np.percentile(v, [50, 90, 99])'s numbers (quantile: 5-10x quicker on a long record)
    return {
        "mean": float(v.mean()),
        "p50": quantile(v, 0.5),
        "p90": quantile(v, 0.9),
        "p99": quantile(v, 0.99),
        "max": float(v.max()),
    }


def _period_rows(
    r: _Rows,
    name: str,
    fits: Sequence[GroupFit],
    lam: Callable[..., np.ndarray],
    method_text: str,
    extra: dict[str, Any],
    note: str,
    values: np.ndarray,
    years: float,
) -> list[dict[str, Any]]:
    """One period's rows, one per return period.

    Parameters
    ----------
    r : the options and range shared by the table's rows.
    name : the period (``all`` for the year).
    fits : the fits behind ``lam`` (the interval only when each fitted one has its bootstrap).
    lam : ``Lambda(x)`` [1/year] of the period (:func:`~wxops.weather.extremes.groups._combined`).
    method_text, extra, note : the ``method`` column, the fit's columns, the fit's note.
    values : the period's valid values [variable's units] (its distribution columns).
    years : years of data behind the period (the ``years`` column).

    Returns
    -------
    Rows ``period, return_period_y, value, ci_low, ci_high, method, method_id, years``, then
    ``extra``, the distribution and ``note`` (the fit's note, a value below the modelled range,
    a T beyond 3 times the record).
    """
    nb = r.n_boot if all(f.boot or not f.fitted for f in fits) else 0
    val, clo, chi = _values(lam, r.lo, r.hi, r.rps, nb, r.ci)
    dist = _distribution(values)
    rows = []
    for i, T in enumerate(r.rps):
        n = [note] if note else []
        if not np.isfinite(val[i]):
            n.append(f"{T:g}-year value below the modelled range")
        if 3 * r.total_years < T:
            n.append(f"T = {T:g} y > 3x the record ({r.total_years:.1f} y): extrapolation")
        rows.append(
            {
                "period": name,
                "return_period_y": float(T),
                "value": float(val[i]),
                "ci_low": float(clo[i]),
                "ci_high": float(chi[i]),
                "method": method_text,
                "method_id": r.method,
                "years": years,
            }
            | extra
            | dist
            | {"note": "; ".join(n)}
        )
    return rows


def _year_rows(
    r: _Rows,
    year_fit: GroupFit | None,
    used: Sequence[GroupFit],
    lam_year: Callable[..., np.ndarray],
    year_from: str,
    empty: Sequence[str],
    parts: Sequence[_Group],
    values: np.ndarray,
) -> list[dict[str, Any]]:
    """The year's rows (``period = "all"``): fitted on its own, or derived from its parts.

    Parameters
    ----------
    r : the options and range shared by the table's rows.
    year_fit : the year's own fit (``annual="fit"``), or None for the derived year.
    used : the fits of the parts with data; ``lam_year`` the year's ``Lambda`` [1/year].
    year_from : what the derived year is from (the ``method`` column).
    empty, parts : the groups without data, the year's parts (the note when a part is empty).
    values : every valid value of the record [variable's units].
    """
    if year_fit is not None:
        text = _method_text(
            r.method,
            r.q if r.q is not None else 0.99,
            r.min_sep,
            r.sea_state_h,
            r.ci,
            r.n_boot,
            "calendar-year",
        )
        return _period_rows(
            r,
            "all",
            [year_fit],
            lam_year,
            text + "; year fitted on its own",
            year_fit.extra,
            year_fit.note,
            values,
            year_fit.years,
        )
    extra: dict[str, Any] = {}
    if r.method == "pot":
        extra = {
            "n_peaks": int(sum(f.extra["n_peaks"] for f in used)),
            "rate_per_year": float(sum(f.extra["rate_per_year"] for f in used)),
        }
    note = (
        f"no data in {', '.join(empty)}: the year holds only the others"
        if [e for e in empty if e in [g.name for g in parts]]
        else ""
    )
    return _period_rows(
        r,
        "all",
        used,
        lam_year,
        r.text("period-year") + f"; year from {year_from}: F_year = prod F",
        extra,
        note,
        values,
        r.total_years,
    )


def _shown_rows(
    r: _Rows, shown: Sequence[_Group], fits: dict[str, GroupFit], x: np.ndarray
) -> list[dict[str, Any]]:
    """The rows of the groups shown (seasons, months, sectors), each from its own fit.

    Parameters
    ----------
    r : the options and range shared by the table's rows.
    shown : the groups, in the table's order; ``fits`` their fits by name (a group without
        data has none: NaN rows noted ``no data in this period``).
    x : the variable at every step [its units], NaN = missing.
    """
    valid = ~np.isnan(x)
    rows: list[dict[str, Any]] = []
    for g in shown:
        if g.name not in fits:
            rows += [
                {
                    "period": g.name,
                    "return_period_y": float(T),
                    "value": np.nan,
                    "ci_low": np.nan,
                    "ci_high": np.nan,
                    "method": r.text("season-year"),
                    "method_id": r.method,
                    "note": "no data in this period",
                }
                for T in r.rps
            ]
            continue
        f = fits[g.name]
        rows += _period_rows(
            r,
            g.name,
            [f],
            _combined([f]),
            r.text("period-year"),
            f.extra,
            f.note,
            x[g.mask & valid],
            f.years,
        )
    return rows


def _table(
    rows: list[dict[str, Any]], variable: str, record_years: float, method: str, year_from: str
) -> pd.DataFrame:
    """The rows as the result's table, main columns first, with its ``attrs``.

    ``attrs``: ``variable``, ``record_years`` [years], ``method`` and ``year_from`` (``fit``
    for a year fitted on its own).
    """
    # the columns in their final order, built once: pd.DataFrame(rows) then a reorder by
    # column names costs 4x (the names' index built and searched); the same frame (a key
    # missing from a row is NaN, as the list-of-dicts constructor fills it)
    cols = dict.fromkeys(["period", "return_period_y", "value", "ci_low", "ci_high", "method"])
    for row in rows:
        cols.update(dict.fromkeys(row))
    out = pd.DataFrame({c: [row.get(c, np.nan) for row in rows] for c in cols})
    out.attrs["variable"] = variable
    out.attrs["record_years"] = record_years
    out.attrs["method"] = method
    out.attrs["year_from"] = year_from
    return out
