"""A group's fitted extreme-value model and its return levels (docs/methods.md 10).

:class:`GroupFit` holds one group's model as ``Lambda(x)``, the mean number of exceedances of
``x`` per year (see :mod:`wxops.weather.extremes.analysis`), and its inverse in
closed form. :func:`_values` turns a ``Lambda`` (one group's, or the sum of several groups' from
:func:`_combined`: the derived year) into return levels with their bootstrap interval, by
bisection (:func:`_solve`) where no closed form exists.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["GroupFit"]


@dataclass
class GroupFit:
    """One group's (season, month, sector, year) extreme-value model.

    ``lam(x)`` is ``Lambda(x)``, the mean number of exceedances of ``x`` per year
    (see the module doc); ``sample`` the values fitted (declustered peaks, block
    maxima, or sea states), for goodness-of-fit plots. ``boot`` holds the
    bootstrap parameter arrays (empty when ``n_boot = 0`` or not fitted).
    """

    name: str
    method: str  # pot | gev | weibull3
    years: float  # years of data behind the group
    sample: np.ndarray
    params: dict = field(default_factory=dict)
    boot: dict = field(default_factory=dict)
    fitted: bool = True
    note: str = ""
    extra: dict = field(default_factory=dict)

    def _p(self, key: str, boot: bool) -> Any:
        if boot and self.boot:
            return np.asarray(self.boot[key], dtype=float)[:, None]
        return self.params[key]

    def lam(self, x: ArrayLike, *, boot: bool = False) -> np.ndarray:
        """``Lambda(x)`` [1/year]; with ``boot`` one row per bootstrap resample (x (B, K))."""
        x = np.asarray(x, dtype=float)
        if not self.fitted:
            s = np.sort(self.sample)
            lam = (s.size - np.searchsorted(s, x, side="right")) / self.years
            if self.method == "pot":
                lam = np.where(x <= self.params["threshold"], self.params["rate"], lam)
            return lam
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            if self.method == "pot":
                u, rate = self.params["threshold"], self.params["rate"]
                xi, sig = self._p("shape", boot), self._p("scale", boot)
                z = np.maximum(x - u, 0.0) / sig
                t = 1.0 + xi * z
                # (1 + xi z)^(-1/xi) through log1p: exact to rounding for small xi too
                s = np.where(
                    np.abs(xi) < 1e-9,
                    np.exp(-z),
                    np.where(t > 0, np.exp(-np.log1p(xi * z) / np.where(xi == 0, 1, xi)), 0.0),
                )
                return rate * s
            if self.method == "gev":
                from scipy import stats  # only GEV needs it (scipy.stats costs 0.6 s to import)

                c = -self._p("shape", boot)  # scipy's c = -xi
                loc, scale = self._p("location", boot), self._p("scale", boot)
                # |xi| ~ 0: the Gumbel limit, -ln F = exp(-(x - mu)/sigma) (scipy's cdf rounds
                # x to a multiple of 1/c's reciprocal when c is denormal)
                tiny = np.abs(c) < 1e-9
                F = stats.genextreme.cdf(x, np.where(tiny, 0.5, c), loc=loc, scale=scale)
                return np.where(tiny, np.exp(-(x - loc) / scale), -np.log(F))
            b, g, a = (self._p(k, boot) for k in ("shape", "location", "scale"))
            return self.params["n_per_year"] * np.exp(-((np.maximum(x - g, 0.0) / a) ** b))

    def level(self, target: ArrayLike, *, boot: bool = False) -> np.ndarray:
        """The level ``x`` with ``Lambda(x) = target`` [1/year], in closed form (fitted groups).

        The inverse of :meth:`lam` for one fitted model, so that a group's return levels
        need no bisection: POT ``x = u + sigma ((t/rate)^-xi - 1)/xi`` (``-sigma ln(t/rate)``
        at ``xi = 0``), GEV ``x = F^-1(exp(-t))``, Weibull-3P
        ``x = gamma + alpha ln(n/t)^(1/beta)``. NaN where ``target`` exceeds ``Lambda``'s
        largest value (a level below the modelled range).
        """
        tgt = np.asarray(target, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            if self.method == "pot":
                u, rate = self.params["threshold"], self.params["rate"]
                xi, sig = self._p("shape", boot), self._p("scale", boot)
                r = tgt / rate
                z = np.where(  # expm1: no cancellation for small xi
                    np.abs(xi) < 1e-9,
                    -np.log(r),
                    np.expm1(-xi * np.log(r)) / np.where(xi == 0, 1, xi),
                )
                return np.where(r <= 1.0, u + sig * z, np.nan)
            if self.method == "gev":
                from scipy import stats

                c = -self._p("shape", boot)
                loc, scale = self._p("location", boot), self._p("scale", boot)
                # |xi| ~ 0: the Gumbel limit, as in lam (scipy's ppf and cdf lose their digits
                # for a denormal c)
                gumbel = loc - scale * np.log(tgt)
                tiny = np.abs(c) < 1e-9
                general = stats.genextreme.ppf(
                    np.exp(-tgt), np.where(tiny, 0.5, c), loc=loc, scale=scale
                )
                return np.where(tiny, gumbel, general)
            b, g, a = (self._p(k, boot) for k in ("shape", "location", "scale"))
            n = self.params["n_per_year"]
            return np.where(tgt <= n, g + a * np.log(n / tgt) ** (1.0 / b), np.nan)

    def lower(self) -> float:
        """A level at or below which ``Lambda`` is at its largest (the bisection's start)."""
        if self.method == "pot":
            return float(self.params["threshold"])
        if self.method == "weibull3" and self.fitted:
            return float(self.params["location"])
        lo = float(np.min(self.sample)) if self.sample.size else 0.0
        return lo - 5.0 * float(self.params.get("scale", 1.0) or 1.0)

    def empirical(self) -> tuple[np.ndarray, np.ndarray]:
        """(sorted sample values, their empirical ``Lambda``) for a return-level plot."""
        s = np.sort(self.sample)
        n = s.size
        rank_from_top = np.arange(n, 0, -1)
        if self.method == "gev":
            lam = -np.log(1.0 - rank_from_top / (n + 1.0))
        elif self.method == "weibull3":
            lam = self.params["n_per_year"] * (rank_from_top - 0.5) / n
        else:
            lam = rank_from_top / self.years
        return s, lam


def _solve(
    lam: Callable[[np.ndarray], np.ndarray], lo: float, hi0: float, target: np.ndarray
) -> np.ndarray:
    """Level ``x`` with ``lam(x) = target`` by bisection (lam non-increasing), vectorised.

    ``target`` has the output's shape. NaN where even ``lam(lo) < target``
    (the value lies below the modelled range, e.g. ``lambda T <= 1`` for POT).
    """
    a = np.full(target.shape, lo, dtype=float)
    ok = lam(a) >= target
    hi = max(hi0, lo + 1e-6)
    b = np.full(target.shape, hi, dtype=float)
    for _ in range(60):  # widen until every cell is bracketed (heavy tails)
        above = lam(b) > target
        if not above.any():
            break
        b = np.where(above, lo + 2.0 * (b - lo), b)
    for _ in range(64):  # bisection: all cells at once (64 halvings: below 1e-15 of the bracket)
        m = 0.5 * (a + b)
        up = lam(m) > target
        a = np.where(up, m, a)
        b = np.where(up, b, m)
    return np.where(ok & np.isfinite(b), 0.5 * (a + b), np.nan)


def _combined(groups: Sequence[GroupFit]) -> Callable:
    def lam(x, boot=False):
        return sum(g.lam(x, boot=boot) for g in groups)

    if len(groups) == 1 and groups[0].fitted:  # one model: its levels in closed form
        lam.level = groups[0].level  # type: ignore[attr-defined]
    return lam


def _values(
    lam: Callable[..., np.ndarray], lo: float, hi: float, rps: np.ndarray, n_boot: int, ci: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Point values and percentile CI at the return periods for a Lambda function.

    A sum of several groups' ``Lambda`` is inverted by bisection (:func:`_solve`); one
    fitted group by its closed form (``lam.level``), the same levels to rounding.
    """
    level = getattr(lam, "level", None)

    def solve(boot: bool, target: np.ndarray) -> np.ndarray:
        if level is None:
            return _solve(lambda x: lam(x, boot), lo, hi, target)
        # the bisection's range too: NaN where even lam(lo) < target (below the modelled range)
        ok = lam(np.full(target.shape, lo), boot) >= target
        return np.where(ok, level(target, boot=boot), np.nan)

    point = solve(False, (1.0 / rps)[None, :])[0]
    if not n_boot:
        nan = np.full(rps.size, np.nan)
        return point, nan, nan
    tgt = np.broadcast_to(1.0 / rps, (n_boot, rps.size))
    boot = solve(True, np.ascontiguousarray(tgt))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        lo_ci = np.nanpercentile(boot, 100 * (1 - ci) / 2, axis=0)
        hi_ci = np.nanpercentile(boot, 100 * (1 + ci) / 2, axis=0)
    return point, lo_ci, hi_ci
