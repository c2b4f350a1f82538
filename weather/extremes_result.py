"""The result of :func:`wxops.weather.extremes.fit_extremes`: its table's columns and methods.

:class:`ExtremesResult` (the table, the fits per group, the warnings, curves and plotting
positions), :data:`MAIN_COLUMNS` (the table's main columns per method) and the text of its
``method`` column. Re-exported by :mod:`wxops.weather.extremes`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from wxops.weather.errors import InputError
from wxops.weather.extremes_groups import _combined, _values
from wxops.weather.extremes_record import years_text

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
    fits: dict
    year_from: str
    warnings: list
    diagnostics: pd.DataFrame | None
    lam_year: Callable
    record_years: float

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
