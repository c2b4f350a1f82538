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

_EPS = float(np.finfo(float).eps)  # the root-finder's tolerance unit (np.finfo per call is slow)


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
                xi = self._p("shape", boot)
                loc, scale = self._p("location", boot), self._p("scale", boot)
                # -ln F = (1 + xi z)^(-1/xi) in closed form (scipy.stats.genextreme's cdf
                # costs ~40x more per call and rounds -ln F near F = 1): through log1p, exact
                # to rounding for small xi; outside the support F = 0 below (xi > 0, inf) and
                # F = 1 above (xi < 0, 0); |xi| ~ 0: the Gumbel limit exp(-(x - mu)/sigma)
                z = (x - loc) / scale
                tiny = np.abs(xi) < 1e-9
                gen = np.where(
                    1.0 + xi * z > 0,
                    np.exp(-np.log1p(xi * z) / np.where(tiny, 1.0, xi)),
                    np.where(xi > 0, np.inf, 0.0),
                )
                return np.where(tiny, np.exp(-z), gen)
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
                xi = self._p("shape", boot)
                loc, scale = self._p("location", boot), self._p("scale", boot)
                # x = mu + sigma (t^-xi - 1)/xi, the inverse of lam in closed form (expm1: no
                # cancellation for small xi); |xi| ~ 0: the Gumbel limit, as in lam
                gumbel = loc - scale * np.log(tgt)
                tiny = np.abs(xi) < 1e-9
                general = loc + scale * np.expm1(-xi * np.log(tgt)) / np.where(tiny, 1.0, xi)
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
    """Level ``x`` with ``lam(x) = target`` (lam non-increasing), vectorised over cells.

    ``target`` has the output's shape. NaN where even ``lam(lo) < target``
    (the value lies below the modelled range, e.g. ``lambda T <= 1`` for POT).

    The bracket ``[lo, hi]`` (widened until every cell is bracketed), then the Illinois
    variant of regula falsi on ``ln lam(x) - ln target`` (nearly linear in x for every
    model's tail: about 8 evaluations instead of bisection's 64), the midpoint wherever the
    secant is undefined (``lam`` 0 or infinite outside a support). The bracket always holds
    the root, so the result is bisection's to rounding (stops when the bracket is 4 ulp
    wide or ``lam(x)`` equals the target to 1e-15 relative).
    """
    a = np.full(target.shape, lo, dtype=float)
    la = lam(a)
    ok = la >= target
    hi = max(hi0, lo + 1e-6)
    b = np.full(target.shape, hi, dtype=float)
    for _ in range(60):  # widen until every cell is bracketed (heavy tails)
        lb = lam(b)
        above = lb > target
        if not above.any():
            break
        b = np.where(above, lo + 2.0 * (b - lo), b)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        lt = np.log(target)
        fa, fb = np.log(la) - lt, np.log(lb) - lt  # > 0 at a (where ok), <= 0 at b
        side = np.zeros(target.shape, dtype=np.int8)  # the end moved last: +1 a, -1 b
        for _ in range(200):  # Illinois iterations, all cells at once
            m = a - fa * (b - a) / (fb - fa)
            mid = ~np.isfinite(m) | (m <= a) | (m >= b)
            m = np.where(mid, 0.5 * (a + b), m)
            lm = lam(m)
            up = lm > target
            fm = np.log(lm) - lt
            # Illinois: an end kept twice in a row has its value halved (no one-sided stall)
            fa = np.where(up, fm, np.where(side == -1, 0.5 * fa, fa))
            fb = np.where(up, np.where(side == 1, 0.5 * fb, fb), fm)
            a, b = np.where(up, m, a), np.where(up, b, m)
            side = np.where(up, 1, -1).astype(np.int8)
            hit = np.abs(fm) <= 1e-15  # lam(m) is the target to rounding: the root
            a, b = np.where(hit, m, a), np.where(hit, m, b)
            width = b - a
            tol = 4 * _EPS * np.maximum(np.abs(a), np.abs(b))
            if not ((width > tol) & ok).any():
                break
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
