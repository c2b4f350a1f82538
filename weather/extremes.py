"""Return-period values of Hs (or another variable) per season, month, sector and for the year.

docs/methods.md 3 and 10, RP-H103 8.3.4.2, 8.5.1.1, 8.5.4.1.

**One definition for every method.** Each group ``g`` (a season, a month, a
direction sector) gets ``Lambda_g(x)``, the mean number of independent
exceedances of the level ``x`` per year (within the group). The T-year value
``x_T`` solves ``Lambda(x_T) = 1/T``: the level exceeded on average once in T
years. With Poisson exceedances the group's annual-maximum distribution is
``F_g(x) = exp(-Lambda_g(x))``, so ``x_T`` is also ``F^-1(exp(-1/T))``
(``~ 1 - 1/T`` for T >= 5; it keeps the 1-year value 8.3.4.2 asks for defined).

**The year from its parts (default, ``annual="derived"``).** The annual
maximum is the largest of the groups' maxima: ``F_year = prod_g F_g``, i.e.
``Lambda_year = sum_g Lambda_g``. Then ``x_T(year) >= x_T(g)`` for every g and
T by construction (the issue #14 inconsistency cannot occur). The year is
derived from the seasons (default DJF, MAM, JJA, SON, or the user's seasons
when they cover each month once), from the months for ``by="month"``, from
the sectors for ``sectors=N``. ``annual="fit"`` fits the year on its own and
flags every ``x_T(year) < x_T(g)`` (warning starting ``inconsistent``).

Methods (``method``):

- ``pot``: peaks over threshold, GPD. Threshold ``u`` = a quantile of the
  group's values (default 0.99 for the year, ``1 - 0.01/f`` for a group
  holding a fraction ``f`` of the time: the same exceedance time per year);
  runs declustering (``min_separation_h``); GPD by maximum likelihood
  (:func:`fit_gpd`); ``Lambda(x) = lambda (1 + xi (x-u)/sigma)^(-1/xi)`` with
  ``lambda`` = peaks per year of data. A group with fewer than 10 peaks keeps
  its empirical rate (counted, noted). Bootstrap: peaks resampled.
- ``gev``: block maxima with a GEV (MLE, scipy): calendar years (or the
  season's months of each season-year; DJF counts to the year of its
  January) with at least 90 % of their steps present; the others are left
  out and counted (docs/methods.md 10). ``Lambda = -ln F_GEV``. Bootstrap: maxima
  resampled.
- ``weibull3``: the 3-parameter Weibull of all sea states (DNV-RP-C205's
  long-term Hs model), ``F(h) = 1 - exp(-((h-gamma)/alpha)^beta)`` by MLE
  (:func:`fit_weibull3`); ``Lambda(x) = n (1 - F(x))`` with ``n`` sea states
  of ``sea_state_h`` (default 3 h) per year. Sea states are not independent;
  this is the C205 convention, not a declustered estimate. Bootstrap: whole
  years resampled (keeps the dependence within a year).

Warnings (``ExtremesWarning``; the CLI prints them and lists them in JSON):

- ``record maximum ...``: the record's maximum is above the estimate for the
  record length ``x_N`` AND the fitted model gives a maximum that high in N
  years a probability below 5 % (``1 - exp(-N Lambda(max))``). A plain
  ``max > x_N`` would fire in about 63 % of records from a correct model.
- ``second population ...``: the largest storms (the N largest declustered
  peaks, at least 10) fall in one 3-month window far more often than the
  storms above the threshold do (binomial test, Bonferroni over 12 windows,
  p < 0.01, and at least half of them there): e.g. tropical cyclones on top of
  winter storms. A single-population fit is not what an engineer should sign.
- Record length (8.3.4.1): :class:`RecordLengthWarning` below 20 years, loud
  below 5.

Diagnostics (:func:`threshold_diagnostics`): mean residual life (mean excess
of the declustered peaks over ``u``, with a 95 % band) and parameter
stability (GPD shape and the modified scale ``sigma* = sigma - xi u``) over a
range of thresholds.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import stats

from wxops.weather.choices import ANNUAL_METHODS, EXTREMES_METHODS, SEASONAL_BY, check_choice
from wxops.weather.errors import (
    DataError,
    InputError,
    RecordLengthWarning,
    WxopsWarning,
)
from wxops.weather.events import HOURS_PER_YEAR, _check_frame
from wxops.weather.gaps import fill_short_gaps
from wxops.weather.seasons import DEFAULT_SEASONS, MONTHS, Period, periods_for

__all__ = [
    "DEFAULT_RETURN_PERIODS",
    "MAX_BOOT",
    "MAIN_COLUMNS",
    "METHOD_CHOICES",
    "ExtremesResult",
    "ExtremesWarning",
    "GroupFit",
    "auto_quantile",
    "block_maxima",
    "check_n_boot",
    "decluster_peaks",
    "fit_extremes",
    "fit_gev",
    "fit_gpd",
    "fit_weibull3",
    "gpd_return_level",
    "record_length_warning",
    "return_levels",
    "sector_names",
    "threshold_diagnostics",
    "years_text",
]

METHOD_CHOICES = EXTREMES_METHODS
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

MAX_BOOT = 10_000  # bootstrap resamples accepted (the CLI and hservice bound it too)
MIN_BLOCK_COVERAGE = (
    0.90  # a block (year, season-year) needs 90 % of its steps (docs/methods.md 10)
)
_W3_RESOLUTION = 0.01  # values rounded to this for the 3-p Weibull fit [units of the variable]


class ExtremesWarning(WxopsWarning):
    """A finding about an extreme-value analysis an engineer must see (record maximum,
    second population, inconsistent year and seasons)."""


DEFAULT_RETURN_PERIODS = (1.0, 3.0, 5.0, 10.0, 25.0)
_COVER_GAP_H = 6.0  # gaps up to this long count as covered time (the docs/methods.md 1.3 default)
_DAYS_IN_MONTH = np.array([31, 28.2425, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31])


def years_text(years: float) -> str:
    """``12.3 years``; below a year also the days (``0.08 years (31 days)``), never ``0.0``."""
    if years < 1:
        return f"{years:.2f} years ({years * 365.2425:.0f} days)"
    return f"{years:.1f} years"


def record_length_warning(years: float, what: str = "record") -> None:
    """Warn below 20 years, loudly below 5 (RP-H103 8.3.4.1, docs/methods.md 3)."""
    if years < 5:
        warnings.warn(
            f"{what.upper()} COVERS ONLY {years_text(years).upper()} OF DATA (< 5): RP-H103 "
            "asks for at least 5-10 years for planning and 20+ for climatic variability; "
            "these return values are extrapolation and must not be used for planning",
            RecordLengthWarning,
            stacklevel=3,
        )
    elif years < 20:
        warnings.warn(
            f"{what} covers {years_text(years)} of data (< 20): RP-H103 8.3.4 asks for at least "
            "20 (preferably 30+) years to cover climatic variability; return values are "
            "uncertain",
            RecordLengthWarning,
            stacklevel=3,
        )


def decluster_peaks(
    values: np.ndarray, times_h: np.ndarray, threshold: float, min_separation_h: float
) -> np.ndarray:
    """Cluster peaks of ``values > threshold`` (runs declustering; clusters > separation apart).

    ``times_h`` are the sample times [h]; NaN values are ignored. Returns the
    peak value of each cluster.
    """
    v = np.asarray(values, dtype=float)
    ok = ~np.isnan(v) & (v > threshold)
    x, t = v[ok], np.asarray(times_h, dtype=float)[ok]
    if x.size == 0:
        return x
    new = np.concatenate(([True], np.diff(t) > min_separation_h))
    return np.maximum.reduceat(x, np.flatnonzero(new))


def gpd_return_level(
    threshold: float, shape: float, scale: float, rate_per_year: float, return_period_y
) -> np.ndarray:
    """``x_T = u + sigma/xi ((lambda T)^xi - 1)``; NaN where ``lambda T <= 1``."""
    m = rate_per_year * np.asarray(return_period_y, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        if abs(shape) < 1e-9:
            z = scale * np.log(m)
        else:
            z = scale / shape * (m**shape - 1.0)
    return np.where(m > 1, threshold + z, np.nan)


_PHI = np.concatenate((-1.0 + np.logspace(-8, 0, 80)[:-1], [0.0], np.logspace(-4, 4, 120)))


def _profile_ll(x: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """GPD profile log-likelihood in ``theta = xi/sigma`` (Grimshaw 1993), rows of ``x``.

    ``xi(theta) = mean ln(1 + theta x)``, ``sigma = xi/theta`` and
    ``l(theta) = -n ln(xi/theta) - n (1 + xi)``; at ``theta = 0`` the exponential limit.
    """
    n = x.shape[-1]
    th = theta[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        xi = np.log1p(th * x).mean(axis=-1)
        ll = -n * np.log(xi / theta) - n * (1.0 + xi)
    exp_ll = -n * np.log(x.mean(axis=-1)) - n
    return np.where(theta == 0, exp_ll, np.where(np.isfinite(ll), ll, -np.inf))  # broadcasts


def fit_gpd(excess: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """MLE ``(shape xi, scale sigma)`` of a GPD (loc 0) for each row of ``excess`` (vectorised).

    The profile likelihood in ``theta`` is scanned on a grid of
    ``phi = theta max(x)`` in ``(-1, 1e4]`` for all rows at once, then refined by
    golden-section search between the grid neighbours of the best point. The
    same local maximum as ``scipy.stats.genpareto.fit(x, floc=0)`` where the
    MLE is regular (xi > -1).
    """
    x = np.atleast_2d(np.asarray(excess, dtype=float))
    xmax = x.max(axis=1)
    grid = _PHI[None, :] / xmax[:, None]  # (B, G)
    # the grid in chunks of columns (B x chunk x n at a time: bounded memory, few numpy calls)
    chunk = max(1, min(grid.shape[1], 4_000_000 // max(x.size, 1)))
    ll = np.concatenate(
        [
            _profile_ll(x[:, None, :], grid[:, g : g + chunk])
            for g in range(0, grid.shape[1], chunk)
        ],
        axis=1,
    )
    k = np.argmax(ll, axis=1)
    rows = np.arange(x.shape[0])
    a = grid[rows, np.maximum(k - 1, 0)]
    b = grid[rows, np.minimum(k + 1, grid.shape[1] - 1)]
    gr = (np.sqrt(5) - 1) / 2
    c, d = b - gr * (b - a), a + gr * (b - a)
    fc, fd = _profile_ll(x, c), _profile_ll(x, d)
    for _ in range(60):  # iterations of the search, each over all rows at once
        left = fc > fd
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        c, d = b - gr * (b - a), a + gr * (b - a)
        fc, fd = _profile_ll(x, c), _profile_ll(x, d)
    theta = (a + b) / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        xi = np.log1p(theta[:, None] * x).mean(axis=1)
        sigma = np.where(theta == 0, x.mean(axis=1), xi / theta)
    small = np.abs(theta) * xmax < 1e-12
    sigma = np.where(small, x.mean(axis=1), sigma)
    xi = np.where(small, 0.0, xi)
    return xi, sigma


def _fit_gpd(excess: np.ndarray) -> tuple[float, float]:
    xi, sigma = fit_gpd(excess)
    return float(xi[0]), float(sigma[0])


def check_n_boot(n_boot: int) -> int:
    """``n_boot`` as an int in ``[0, MAX_BOOT]``; InputError otherwise (absurd values refused)."""
    try:
        n = int(n_boot)
    except (TypeError, ValueError):
        raise InputError(f"n_boot {n_boot!r} must be a whole number of resamples") from None
    if n != n_boot or not 0 <= n <= MAX_BOOT:
        raise InputError(f"n_boot {n_boot!r} must be a whole number between 0 and {MAX_BOOT}")
    return n


# ------------------------------------------------------------------ fitted groups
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

    def _p(self, key: str, boot: bool):
        if boot and self.boot:
            return np.asarray(self.boot[key], dtype=float)[:, None]
        return self.params[key]

    def lam(self, x, *, boot: bool = False) -> np.ndarray:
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
                c = -self._p("shape", boot)  # scipy's c = -xi
                loc, scale = self._p("location", boot), self._p("scale", boot)
                # |xi| ~ 0: the Gumbel limit, -ln F = exp(-(x - mu)/sigma) (scipy's cdf rounds
                # x to a multiple of 1/c's reciprocal when c is denormal)
                tiny = np.abs(c) < 1e-9
                F = stats.genextreme.cdf(x, np.where(tiny, 0.5, c), loc=loc, scale=scale)
                return np.where(tiny, np.exp(-(x - loc) / scale), -np.log(F))
            b, g, a = (self._p(k, boot) for k in ("shape", "location", "scale"))
            return self.params["n_per_year"] * np.exp(-((np.maximum(x - g, 0.0) / a) ** b))

    def level(self, target, *, boot: bool = False) -> np.ndarray:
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


def _values(lam, lo: float, hi: float, rps: np.ndarray, n_boot: int, ci: float):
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


# ------------------------------------------------------------------ the three fits
def fit_gev(maxima) -> tuple[float, float, float]:
    """GEV MLE ``(shape xi, location mu, scale sigma)`` of block maxima (scipy; ``xi = -c``).

    ``F(x) = exp(-(1 + xi (x-mu)/sigma)^(-1/xi))``; xi > 0 heavy tail.
    """
    m = np.asarray(maxima, dtype=float)
    sd = float(m.std()) or 1.0
    # Gumbel moments as the start (sigma = sd sqrt(6)/pi, mu = mean - 0.5772 sigma), then the
    # vectorised Levenberg-Marquardt below (tested against scipy.stats.genextreme.fit)
    s0 = sd * np.sqrt(6) / np.pi
    best = None
    for xi0 in (0.1, -0.1):
        r = _gev_fit_rows(m[None, :], (float(m.mean()) - 0.5772 * s0, np.log(s0), xi0), 200)[0]
        f = _gev_nll(m[None, :], np.array([[r[1], np.log(r[2]), r[0]]]))[0]
        if best is None or f < best[0]:
            best = (f, r)
    xi, mu, sig = best[1]
    return float(xi), float(mu), float(sig)


def _gev_nll(M: np.ndarray, th: np.ndarray) -> np.ndarray:
    """GEV negative log-likelihood per row of M for th = (mu, ln sigma, xi) rows; inf outside."""
    mu, ls, xi = th[:, 0:1], th[:, 1:2], th[:, 2:3]
    s = np.exp(ls)
    z = (M - mu) / s
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        small = np.abs(xi) < 1e-7
        t = 1.0 + xi * z
        lt = np.log(np.where(t > 0, t, np.nan))
        ll_g = -ls - (1.0 + 1.0 / xi) * lt - np.exp(-lt / xi)
        ll_0 = -ls - z - np.exp(-z)
        ll = np.where(small, ll_0, ll_g)
    out = -ll.sum(axis=1)
    return np.where(np.isfinite(out), out, np.inf)


def _gev_derivatives(M, th, f, h, eye):
    """Central-difference gradient and Hessian of the GEV nll per row."""
    B = th.shape[0]
    g = np.zeros((B, 3))
    H = np.zeros((B, 3, 3))
    fp = {}
    for i in range(3):
        for sgn in (1, -1):
            fp[(i, sgn)] = _gev_nll(M, th + sgn * h[i] * eye[i])
        g[:, i] = (fp[(i, 1)] - fp[(i, -1)]) / (2 * h[i])
        H[:, i, i] = (fp[(i, 1)] - 2 * f + fp[(i, -1)]) / h[i] ** 2
    for i in range(3):
        for j in range(i + 1, 3):
            fpp = _gev_nll(M, th + h[i] * eye[i] + h[j] * eye[j])
            fmm = _gev_nll(M, th - h[i] * eye[i] - h[j] * eye[j])
            H[:, i, j] = H[:, j, i] = (
                fpp - fp[(i, 1)] - fp[(j, 1)] + 2 * f - fp[(i, -1)] - fp[(j, -1)] + fmm
            ) / (2 * h[i] * h[j])
    return g, H


def _gev_fit_rows(M: np.ndarray, th0: np.ndarray, iters: int = 60) -> np.ndarray:
    """Vectorised Levenberg-Marquardt MLE of the GEV for each row of M (numerical derivatives).

    Starts from ``th0`` (the point estimate; a bootstrap resample is near it).
    Returns rows of (xi, mu, sigma).
    """
    B = M.shape[0]
    th = np.repeat(np.asarray(th0, float)[None, :], B, axis=0)
    f = _gev_nll(M, th)
    lam = np.full(B, 1e-3)
    h = np.array([1e-4, 1e-4, 1e-4])
    eye = np.eye(3)
    for _ in range(iters):  # iterations, all resamples at once
        with np.errstate(invalid="ignore"):  # inf - inf at the support's edge: row not "good"
            g, H = _gev_derivatives(M, th, f, h, eye)
        good = np.isfinite(g).all(axis=1) & np.isfinite(H).all(axis=(1, 2))
        H = np.where(good[:, None, None], H, eye[None])
        g = np.where(good[:, None], g, 0.0)
        A = (
            H
            + lam[:, None, None]
            * np.abs(np.diagonal(H, axis1=1, axis2=2)).max(axis=1)[:, None, None]
            * eye[None]
            + 1e-12 * eye[None]
        )
        try:
            step = -np.linalg.solve(A, g[..., None])[..., 0]
        except np.linalg.LinAlgError:
            break
        step = np.clip(step, -0.5, 0.5)
        new = th + step
        fn = _gev_nll(M, new)
        better = fn < f
        th = np.where(better[:, None], new, th)
        conv = better & (f - fn < 1e-10 * np.maximum(1.0, np.abs(f)))
        f = np.where(better, fn, f)
        lam = np.where(better, lam / 3, lam * 4)
        if (conv | (lam > 1e8)).all():
            break
    return np.column_stack([th[:, 2], th[:, 0], np.exp(th[:, 1])])


def _w3_profile(v: np.ndarray, W: np.ndarray, gamma: np.ndarray, beta0=None):
    """Weighted 2-p Weibull MLE of ``v - gamma`` per row (rows of W, gamma (R,)).

    Newton on the profile equation ``1/b + S(ln y)/S - S(y^b ln y)/S(y^b) = 0``
    (S: weighted sums), y scaled by its maximum. Returns (beta, alpha, loglik).
    """
    y = v[None, :] - gamma[:, None]
    ymax = y.max(axis=1, keepdims=True)
    ly = np.log(y / ymax)
    wsum = W.sum(axis=1)
    m1 = (W * ly).sum(axis=1) / wsum
    if beta0 is None:
        var = (W * ly * ly).sum(axis=1) / wsum - m1**2
        b = 1.2825 / np.sqrt(np.maximum(var, 1e-12))
    else:
        b = beta0.copy()
    for _ in range(40):  # Newton iterations, all rows at once
        e = np.exp(b[:, None] * ly) * W
        s0, s1, s2 = e.sum(axis=1), (e * ly).sum(axis=1), (e * ly * ly).sum(axis=1)
        g = 1.0 / b + m1 - s1 / s0
        dg = -1.0 / b**2 - (s2 * s0 - s1 * s1) / s0**2
        nb = b - g / dg
        nb = np.where(np.isfinite(nb) & (nb > 0), nb, b * np.where(g > 0, 2.0, 0.5))
        done = np.abs(nb - b) <= 1e-10 * b
        b = nb
        if done.all():
            break
    e = np.exp(b[:, None] * ly) * W
    alpha_s = (e.sum(axis=1) / wsum) ** (1.0 / b)  # scale of y / ymax
    alpha = alpha_s * ymax[:, 0]
    lyr = ly + np.log(ymax)  # ln y
    ll = wsum * (np.log(b) - b * np.log(alpha)) + (b - 1) * (W * lyr).sum(axis=1) - wsum
    return b, alpha, ll


def _fit_w3_rows(v: np.ndarray, W: np.ndarray):
    """3-p Weibull MLE for each weight row: profile in gamma on [0, min v) (grid + golden)."""
    R = W.shape[0]
    vmin = float(v.min())
    gmax = vmin - 0.1 * _W3_RESOLUTION
    if gmax <= 0:
        b, a, _ = _w3_profile(v, W, np.zeros(R))
        return b, np.zeros(R), a
    grid = np.linspace(0.0, gmax, 17)
    lls = np.stack([_w3_profile(v, W, np.full(R, g))[2] for g in grid], axis=1)
    k = np.argmax(lls, axis=1)
    lo = grid[np.maximum(k - 1, 0)]
    hi = grid[np.minimum(k + 1, grid.size - 1)]
    gr = (np.sqrt(5) - 1) / 2
    c, d = hi - gr * (hi - lo), lo + gr * (hi - lo)
    fc, fd = _w3_profile(v, W, c)[2], _w3_profile(v, W, d)[2]
    for _ in range(30):  # golden-section iterations, all rows at once
        left = fc > fd
        hi, lo = np.where(left, d, hi), np.where(left, lo, c)
        c, d = hi - gr * (hi - lo), lo + gr * (hi - lo)
        fc, fd = _w3_profile(v, W, c)[2], _w3_profile(v, W, d)[2]
    g = 0.5 * (lo + hi)
    b, a, _ = _w3_profile(v, W, g)
    return b, g, a


def fit_weibull3(values) -> tuple[float, float, float]:
    """3-parameter Weibull MLE ``(shape beta, location gamma, scale alpha)`` (DNV-RP-C205 Hs model).

    ``F(h) = 1 - exp(-((h - gamma)/alpha)^beta)``, ``0 <= gamma < min(h)``.
    Values are rounded to 0.01 (units of the variable) and fitted with their
    counts (exact weighted MLE of the rounded data; a profile likelihood in
    gamma, Newton in beta). Compare ``scipy.stats.weibull_min.fit``.
    """
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x) & (x > 0)]
    if x.size < 10:
        raise DataError(f"a 3-parameter Weibull fit needs at least 10 values, got {x.size}")
    k = np.rint(x / _W3_RESOLUTION).astype(np.int64)
    u, cnt = np.unique(np.maximum(k, 1), return_counts=True)
    if u.size < 3:
        raise DataError("a 3-parameter Weibull fit needs values that are not (nearly) all equal")
    b, g, a = _fit_w3_rows(u * _W3_RESOLUTION, cnt[None, :].astype(float))
    return float(b[0]), float(g[0]), float(a[0])


# ------------------------------------------------------------------ groups
@dataclass(frozen=True)
class _Group:
    name: str
    period: Period  # months (for blocks and the period-year)
    mask: np.ndarray  # steps of the group (months and direction sector)
    frac: float  # share of the year's time (threshold quantile, POT)
    per_record_year: bool  # rates per year of the whole record (sectors), else per period-year


def sector_names(n: int) -> list[str]:
    """Sector names: compass points for 4, 8 and 16 sectors, else the centre in degrees."""
    names = {
        4: "N E S W",
        8: "N NE E SE S SW W NW",
        16: "N NNE NE ENE E ESE SE SSE S SSW SW WSW W WNW NW NNW",
    }
    if n in names:
        return names[n].split()
    return [f"{k * 360 / n:05.1f}" for k in range(n)]


def _is_partition(periods: Sequence[Period]) -> bool:
    months = sorted(m for p in periods for m in p.months)
    return months == list(range(1, 13))


def _year_fraction(p: Period) -> float:
    if len(p.months) == 12:
        return 1.0
    return float(_DAYS_IN_MONTH[np.asarray(p.months) - 1].sum() / 365.2425)


def auto_quantile(p: Period | float, annual: float = 0.99) -> float:
    """Threshold quantile of a group holding fraction ``f`` of the time: ``1 - (1 - q)/f``."""
    f = p if isinstance(p, float) else _year_fraction(p)
    return max(0.5, 1.0 - (1.0 - annual) / f)


def block_maxima(
    x: np.ndarray,
    cover: np.ndarray,
    idx: pd.DatetimeIndex,
    dt_h: float,
    period: Period,
    value_mask: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Maxima of the blocks (calendar years, or a season's months per season-year).

    A block counts when the steps covered by data (``cover``) make up at least
    90 % of its calendar hours (docs/methods.md 10). ``value_mask`` restricts the values
    (a direction sector) but not the coverage. Returns ``(maxima, block years,
    number of blocks left out)``.
    """
    month, year = idx.month.to_numpy(), idx.year.to_numpy()
    inp = period.mask(month, year)
    py = period.period_year(month, year)
    keys = np.unique(py[inp])
    if keys.size == 0:
        return np.array([]), np.array([], dtype=int), 0
    k0 = int(keys[0])
    pos = py - k0
    nb = int(keys[-1]) - k0 + 1
    covered = np.bincount(pos[inp & cover], minlength=nb) * dt_h
    vm = inp & ~np.isnan(x) if value_mask is None else inp & ~np.isnan(x) & value_mask
    mx = np.full(nb, -np.inf)
    np.maximum.at(mx, pos[vm], x[vm])
    wraps = len(period.months) < 12 and period.months[-1] < period.months[0]
    hours = np.zeros(nb)
    for b in range(nb):  # blocks (years), not time steps
        y = k0 + b
        for m in period.months:
            yy = y - 1 if wraps and m >= period.start_month else y
            hours[b] += pd.Timestamp(year=yy, month=m, day=1).days_in_month * 24.0
    use = (covered >= MIN_BLOCK_COVERAGE * hours) & np.isfinite(mx)
    present = np.isin(np.arange(nb) + k0, keys)
    return mx[use], (np.arange(nb) + k0)[use], int((present & ~use).sum())


def _fit_group(
    g: _Group,
    method: str,
    x: np.ndarray,
    cover: np.ndarray,
    idx,
    dt_h: float,
    t_h: np.ndarray,
    total_years: float,
    *,
    q: float | None,
    min_sep: float,
    sea_state_h: float,
    n_boot: int,
    rng,
) -> GroupFit:
    m = g.mask & ~np.isnan(x)
    years = (
        total_years
        if g.per_record_year
        else float(
            (g.period.mask(idx.month.to_numpy(), idx.year.to_numpy()) & cover).sum()
            * dt_h
            / (HOURS_PER_YEAR * _year_fraction(g.period))
        )
    )
    vals = x[m]
    if method == "pot":
        qq = auto_quantile(g.frac) if q is None else float(q)
        u = float(np.quantile(vals, qq))
        peaks = decluster_peaks(np.where(m, x, np.nan), t_h, u, min_sep)
        rate = peaks.size / years
        p = {"threshold": u, "threshold_quantile": qq, "rate": rate}
        extra = {
            "n_peaks": int(peaks.size),
            "threshold": u,
            "threshold_quantile": qq,
            "rate_per_year": rate,
        }
        if peaks.size < 10:
            return GroupFit(
                g.name,
                method,
                years,
                peaks,
                p,
                fitted=False,
                extra=extra,
                note=f"only {peaks.size} peak(s) above the threshold: no fit "
                "(10 needed); empirical rate used",
            )
        xi, sig = _fit_gpd(peaks - u)
        boot = {}
        if n_boot:
            cb, sb = fit_gpd(rng.choice(peaks, size=(n_boot, peaks.size)) - u)
            boot = {"shape": cb, "scale": sb}
        note = (
            f"GPD shape {xi:.2f} < -0.5: irregular MLE, try another threshold" if xi < -0.5 else ""
        )
        return GroupFit(
            g.name,
            method,
            years,
            peaks,
            p | {"shape": xi, "scale": sig},
            boot,
            note=note,
            extra=extra | {"shape": xi, "scale": sig},
        )
    if method == "gev":
        mx, _, left = block_maxima(
            x, cover, idx, dt_h, g.period, None if not g.per_record_year else g.mask
        )
        extra = {"n_blocks": int(mx.size), "blocks_left_out": left}
        years_b = float(mx.size)
        if mx.size < 5 or np.ptp(mx) == 0:
            return GroupFit(
                g.name,
                method,
                max(years_b, 1e-9),
                mx,
                {},
                fitted=False,
                extra=extra,
                note=f"{mx.size} complete block(s) (>= 90 % of steps): no GEV fit (5 needed)",
            )
        xi, mu, sig = fit_gev(mx)
        boot = {}
        if n_boot:
            res = _gev_fit_rows(rng.choice(mx, size=(n_boot, mx.size)), (mu, np.log(sig), xi))
            boot = {"shape": res[:, 0], "location": res[:, 1], "scale": res[:, 2]}
        note = f"{left} block(s) with < 90 % of steps left out" if left else ""
        return GroupFit(
            g.name,
            method,
            years_b,
            mx,
            {"shape": xi, "location": mu, "scale": sig},
            boot,
            note=note,
            extra=extra | {"shape": xi, "location": mu, "scale": sig},
        )
    # weibull3: all sea states of the group
    n_per_year = float((m & cover).sum() * dt_h / years / sea_state_h) if years > 0 else 0.0
    extra = {"n_sea_states_per_year": n_per_year}
    try:
        b, gam, a = fit_weibull3(vals)
    except DataError as e:
        return GroupFit(
            g.name,
            method,
            years,
            vals,
            {"n_per_year": n_per_year},
            fitted=False,
            extra=extra,
            note=str(e),
        )
    boot = {}
    if n_boot:
        boot = _w3_boot(
            vals, g.period.period_year(idx.month.to_numpy(), idx.year.to_numpy())[m], n_boot, rng
        )
    p = {"shape": b, "location": gam, "scale": a, "n_per_year": n_per_year}
    return GroupFit(
        g.name,
        method,
        years,
        vals,
        p,
        boot,
        extra=extra | {"shape": b, "location": gam, "scale": a},
    )


def _w3_boot(vals: np.ndarray, year_of: np.ndarray, n_boot: int, rng) -> dict:
    """Bootstrap over whole years: resampled years' value counts, all fits at once."""
    k = np.maximum(np.rint(vals / _W3_RESOLUTION).astype(np.int64), 1)
    u, inv = np.unique(k, return_inverse=True)
    yk, yinv = np.unique(year_of, return_inverse=True)
    counts = np.zeros((yk.size, u.size))
    np.add.at(counts, (yinv, inv), 1.0)
    pick = rng.integers(0, yk.size, size=(n_boot, yk.size))
    M = np.stack([np.bincount(r, minlength=yk.size) for r in pick]).astype(float)
    W = M @ counts
    keep = W.sum(axis=0) > 0
    b, g, a = _fit_w3_rows(u[keep] * _W3_RESOLUTION, W[:, keep])
    return {"shape": b, "location": g, "scale": a}


# ------------------------------------------------------------------ warnings
def _second_population(
    x: np.ndarray, t_h: np.ndarray, month: np.ndarray, years: float, min_sep: float
) -> str | None:
    """The largest storms concentrated in one 3-month window (binomial, Bonferroni x12)."""
    ok = ~np.isnan(x)
    if ok.sum() < 100:
        return None
    u = float(np.quantile(x[ok], 0.99))
    xv = np.where(ok, x, np.nan)
    over = ok & (xv > u)
    if not over.any():
        return None
    t = t_h[over]
    new = np.concatenate(([True], np.diff(t) > min_sep))
    starts = np.flatnonzero(new)
    vals = xv[over]
    peaks = np.maximum.reduceat(vals, starts)
    # month of each storm's peak
    pos = np.flatnonzero(over)
    arg = np.array(
        [s + int(np.argmax(vals[s:e])) for s, e in zip(starts, np.append(starts[1:], vals.size))]
    )  # storms, not steps
    pm = month[pos[arg]]
    n_top = int(max(10, round(years)))
    if peaks.size < 2 * n_top:
        return None
    top = pm[np.argsort(peaks)[::-1][:n_top]]
    best = None
    for m0 in range(1, 13):  # the 12 windows of 3 consecutive months
        w = [(m0 - 1 + k) % 12 + 1 for k in range(3)]
        k_top = int(np.isin(top, w).sum())
        p_all = float(np.isin(pm, w).mean())
        pval = min(1.0, 12 * float(stats.binom.sf(k_top - 1, n_top, p_all)))
        if best is None or pval < best[0]:
            best = (pval, w, k_top, p_all)
    pval, w, k_top, p_all = best
    if pval < 0.01 and k_top >= n_top / 2:
        name = f"{MONTHS[w[0] - 1]}-{MONTHS[w[-1] - 1]}"
        return (
            f"second population: {k_top} of the {n_top} largest storms fell in {name}, "
            f"which holds {p_all:.0%} of the {peaks.size} storms above the q0.99 threshold "
            f"(binomial p = {pval:.1g}); the largest events may come from another "
            "population (e.g. tropical cyclones): fit them apart (--by season) before "
            "signing a single-population value"
        )
    return None


def _record_max_warning(
    lam, lo: float, hi: float, x: np.ndarray, idx, years: float, units: str
) -> str | None:
    ok = ~np.isnan(x)
    i = int(np.argmax(np.where(ok, x, -np.inf)))
    xmax = float(x[i])
    if years < 1:
        return None
    x_n = float(_solve(lambda v: lam(v, False), lo, hi, np.array([[1.0 / years]]))[0, 0])
    p = float(1.0 - np.exp(-years * lam(np.array([[xmax]]), False)[0, 0]))
    u = f" {units}" if units else ""
    if np.isfinite(x_n) and xmax > x_n and p < 0.05:
        return (
            f"record maximum {xmax:.2f}{u} ({idx[i]:%Y-%m-%d %H:%M}) is above the "
            f"{years:.0f}-year estimate for the record length ({x_n:.2f}{u}); the fit "
            f"gives such a maximum in {years:.0f} years a probability of {p:.1%} (< 5 %): "
            "a second population (e.g. tropical cyclones) or a poor fit; check before use"
        )
    return None


# ------------------------------------------------------------------ diagnostics
def threshold_diagnostics(
    df: pd.DataFrame,
    variable: str = "hs",
    *,
    quantiles: Sequence[float] | None = None,
    min_separation_h: float = 48.0,
) -> pd.DataFrame:
    """Mean residual life and GPD parameter stability over thresholds (POT diagnostics).

    For each threshold ``u`` (quantiles of the whole record, default 0.90 to
    0.995): ``n_peaks`` declustered peaks, ``mean_excess`` = mean(peak - u) [units]
    with a 95 % normal band, the GPD ``shape`` and ``modified_scale`` =
    ``sigma - xi u``. Above a threshold where the GPD holds, the mean excess is
    linear in u and shape and modified scale are constant: choose the lowest
    such threshold.
    """
    if variable not in df.columns:
        raise DataError(f"variable {variable!r} is not in the series")
    idx, _ = _check_frame(df)
    x = df[variable].to_numpy(dtype=float)
    ok = ~np.isnan(x)
    t_h = (idx.as_unit("ns").asi8 - idx.as_unit("ns").asi8[0]) / 3.6e12
    qs = np.linspace(0.90, 0.995, 20) if quantiles is None else np.asarray(quantiles, float)
    rows = []
    for q in qs:  # thresholds, a few dozen
        u = float(np.quantile(x[ok], q))
        pk = decluster_peaks(x, t_h, u, min_separation_h)
        ex = pk - u
        n = int(pk.size)
        me = float(ex.mean()) if n else np.nan
        half = 1.96 * float(ex.std(ddof=1)) / np.sqrt(n) if n > 1 else np.nan
        if n >= 10:
            xi, sig = _fit_gpd(ex)
        else:
            xi = sig = np.nan
        rows.append(
            {
                "threshold_quantile": float(q),
                "threshold": u,
                "n_peaks": n,
                "mean_excess": me,
                "mean_excess_low": me - half,
                "mean_excess_high": me + half,
                "shape": xi,
                "scale": sig,
                "modified_scale": sig - xi * u,
            }
        )
    return pd.DataFrame(rows)


# ------------------------------------------------------------------ the analysis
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

    def curve(self, period: str = "all", return_periods=None, *, ci: float = 0.90) -> pd.DataFrame:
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
    method: str, q, min_sep: float, sea_state_h: float, ci: float, n_boot: int, what: str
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


def fit_extremes(
    df: pd.DataFrame,
    variable: str = "hs",
    *,
    by: str = "all",
    seasons: Sequence[Period | str] | None = None,
    sectors: int | None = None,
    direction: str | None = None,
    method: str = "pot",
    annual: str = "derived",
    return_periods: Iterable[float] = DEFAULT_RETURN_PERIODS,
    threshold_quantile: float | None = None,
    min_separation_h: float = 48.0,
    sea_state_h: float = 3.0,
    n_boot: int = 200,
    ci: float = 0.90,
    seed: int = 0,
    diagnostics: bool = False,
) -> ExtremesResult:
    """Return values for the year and per season / month / direction sector (see module doc).

    Parameters
    ----------
    df : regular UTC series, NaN = missing.
    variable : canonical column, default ``hs`` [m].
    by : ``all`` | ``season`` | ``month``.
    seasons : seasons for ``by="season"`` (default DJF, MAM, JJA, SON).
    sectors : number of equal direction sectors (``by="all"`` only); the
        direction column is ``direction`` (default ``wave_dir`` for hs,
        ``wind_dir`` for wind_speed), "coming from", sector 0 centred on north.
    method : ``pot`` | ``gev`` | ``weibull3``.
    annual : ``derived`` (``F_year = prod F_group``, default) or ``fit`` (the
        year fitted on its own; violations of ``x_T(year) >= x_T(group)`` flagged).
    return_periods : T [years].
    threshold_quantile : POT threshold quantile for every group; None: 0.99 scaled.
    min_separation_h : POT declustering separation [h].
    sea_state_h : sea-state duration for ``weibull3`` [h] (C205: 3 h).
    n_boot, ci, seed : bootstrap resamples (0..10000), interval level, RNG seed.
    diagnostics : also compute :func:`threshold_diagnostics` (whole record).

    Returns
    -------
    ExtremesResult; ``table`` rows: the year first (``period = "all"``) then the
    groups, each with ``period, return_period_y, value, ci_low, ci_high, method,
    method_id`` and the fit's parameters, the period's distribution and ``note``.
    """
    if method not in METHOD_CHOICES:
        raise InputError(f"method {method!r}: choose one of {', '.join(METHOD_CHOICES)}")
    check_choice("annual", annual, ANNUAL_METHODS)
    if by == "year":
        raise InputError(
            "extremes per single year are not meaningful; use --by all, month or season"
        )
    check_choice("--by", by, SEASONAL_BY)
    if variable not in df.columns:
        raise DataError(
            f"variable {variable!r} is not in the series; available variables: "
            f"{', '.join(map(str, df.columns))}"
        )
    rps = np.array([float(x) for x in return_periods])
    if not rps.size or any(not np.isfinite(x) or x <= 0 for x in rps):
        raise InputError(f"return periods {rps.tolist()} must be positive numbers of years")
    if threshold_quantile is not None and not 0.5 <= threshold_quantile < 1:
        raise InputError(f"threshold quantile {threshold_quantile} must be in [0.5, 1)")
    n_boot = check_n_boot(n_boot)
    if not 0 < ci < 1:
        raise InputError(f"ci {ci} must be between 0 and 1")
    if not np.isfinite(sea_state_h) or sea_state_h <= 0:
        raise InputError(f"sea-state duration {sea_state_h} h must be positive")
    if sectors is not None:
        if by != "all":
            raise InputError("--sectors works with --by all (sectors of the whole year)")
        if not isinstance(sectors, (int, np.integer)) or not 2 <= sectors <= 36:
            raise InputError(f"--sectors {sectors!r} must be a whole number from 2 to 36")
    idx, dt_h = _check_frame(df)
    x = df[variable].to_numpy(dtype=float)
    valid = ~np.isnan(x)
    if not valid.any():
        raise DataError(f"variable {variable!r} has no valid values")
    cover = ~np.isnan(fill_short_gaps(x, int(np.floor(_COVER_GAP_H / dt_h + 1e-9)))[0])
    total_years = cover.sum() * dt_h / HOURS_PER_YEAR
    caught: list[str] = []
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always", RecordLengthWarning)
        record_length_warning(total_years)
    caught += [str(w.message) for w in rec]
    t_h = (idx.as_unit("ns").asi8 - idx.as_unit("ns").asi8[0]) / 3.6e12
    month, year = idx.month.to_numpy(), idx.year.to_numpy()
    rng = np.random.default_rng(seed)

    # the groups the year is made of, and the ones shown
    shown: list[_Group]
    if sectors is not None:
        dcol = direction or {"hs": "wave_dir", "wind_speed": "wind_dir"}.get(variable)
        if dcol is None or dcol not in df.columns:
            raise DataError(
                f"--sectors needs a direction column ({dcol or 'direction'!s}) "
                f"in the series; available: {', '.join(map(str, df.columns))}"
            )
        d = df[dcol].to_numpy(dtype=float)
        width = 360.0 / sectors
        sec = np.floor(((d + width / 2) % 360.0) / width)
        parts = []
        for k, name in enumerate(sector_names(sectors)):
            mk = sec == k
            frac = float((mk & valid).sum() / max(valid.sum(), 1))
            parts.append(_Group(name, Period("all"), mk, max(frac, 1e-9), True))
        year_from = f"{sectors} direction sectors ({dcol})"
        shown = parts
    else:
        plist = periods_for(by, idx[valid], seasons if by == "season" else None)
        shown = [_Group(p.name, p, p.mask(month, year), _year_fraction(p), False) for p in plist]
        if by == "month" or (by == "season" and _is_partition(plist)):
            parts = shown
        else:
            parts = [
                _Group(p.name, p, p.mask(month, year), _year_fraction(p), False)
                for p in DEFAULT_SEASONS
            ]
        year_from = ", ".join(p.name for p in parts)
    kw = {
        "q": threshold_quantile,
        "min_sep": min_separation_h,
        "sea_state_h": sea_state_h,
        "n_boot": n_boot,
        "rng": rng,
    }
    fits: dict[str, GroupFit] = {}
    empty = []
    for g in {id(g): g for g in parts + shown}.values():  # each group once
        if not (g.mask & valid).any():
            empty.append(g.name)
            continue
        fits[g.name] = _fit_group(g, method, x, cover, idx, dt_h, t_h, total_years, **kw)
    used = [fits[g.name] for g in parts if g.name in fits]
    if not used:
        raise DataError(f"no {variable} data in any of {year_from}")
    lam_parts = _combined(used)
    year_fit = None
    if annual == "fit":
        yg = _Group("all", Period("all"), np.ones(x.size, bool), 1.0, False)
        year_fit = _fit_group(yg, method, x, cover, idx, dt_h, t_h, total_years, **kw)
        lam_year = _combined([year_fit])
    else:
        lam_year = lam_parts
    lo = min(f.lower() for f in used + ([year_fit] if year_fit else []))
    hi = float(np.nanmax(x)) + 1.0

    units = (df.attrs.get("units") or {}).get(variable, "")
    rows = []

    def dist(mask):
        v = x[mask & valid]
        if not v.size:
            return {k: np.nan for k in ("mean", "p50", "p90", "p99", "max")}
        return {
            "mean": float(v.mean()),
            "p50": float(np.percentile(v, 50)),
            "p90": float(np.percentile(v, 90)),
            "p99": float(np.percentile(v, 99)),
            "max": float(v.max()),
        }

    def add(name, fitobj_list, lam, method_text, extra, note, mask, years_g):
        val, clo, chi = _values(
            lam, lo, hi, rps, n_boot if all(f.boot or not f.fitted for f in fitobj_list) else 0, ci
        )
        for i, T in enumerate(rps):
            n = [note] if note else []
            if not np.isfinite(val[i]):
                n.append(f"{T:g}-year value below the modelled range")
            if 3 * total_years < T:
                n.append(f"T = {T:g} y > 3x the record ({total_years:.1f} y): extrapolation")
            rows.append(
                {
                    "period": name,
                    "return_period_y": float(T),
                    "value": float(val[i]),
                    "ci_low": float(clo[i]),
                    "ci_high": float(chi[i]),
                    "method": method_text,
                    "method_id": method,
                    "years": years_g,
                }
                | extra
                | dist(mask)
                | {"note": "; ".join(n)}
            )

    if year_fit is not None:
        add(
            "all",
            [year_fit],
            lam_year,
            _method_text(
                method,
                threshold_quantile if threshold_quantile is not None else 0.99,
                min_separation_h,
                sea_state_h,
                ci,
                n_boot,
                "calendar-year",
            )
            + "; year fitted on its own",
            year_fit.extra,
            year_fit.note,
            np.ones(x.size, bool),
            year_fit.years,
        )
    else:
        extra = {}
        if method == "pot":
            extra = {
                "n_peaks": int(sum(f.extra["n_peaks"] for f in used)),
                "rate_per_year": float(sum(f.extra["rate_per_year"] for f in used)),
            }
        note = (
            f"no data in {', '.join(empty)}: the year holds only the others"
            if [e for e in empty if e in [g.name for g in parts]]
            else ""
        )
        add(
            "all",
            used,
            lam_year,
            _method_text(
                method, threshold_quantile, min_separation_h, sea_state_h, ci, n_boot, "period-year"
            )
            + f"; year from {year_from}: F_year = prod F",
            extra,
            note,
            np.ones(x.size, bool),
            total_years,
        )
    if by != "all" or sectors is not None:
        for g in shown:
            if g.name not in fits:
                rows += [
                    {
                        "period": g.name,
                        "return_period_y": float(T),
                        "value": np.nan,
                        "ci_low": np.nan,
                        "ci_high": np.nan,
                        "method": method_text_g,
                        "method_id": method,
                        "note": "no data in this period",
                    }
                    for T in rps
                    for method_text_g in [
                        _method_text(
                            method,
                            threshold_quantile,
                            min_separation_h,
                            sea_state_h,
                            ci,
                            n_boot,
                            "season-year",
                        )
                    ]
                ]
                continue
            f = fits[g.name]
            add(
                g.name,
                [f],
                _combined([f]),
                _method_text(
                    method,
                    threshold_quantile,
                    min_separation_h,
                    sea_state_h,
                    ci,
                    n_boot,
                    "period-year",
                ),
                f.extra,
                f.note,
                g.mask,
                f.years,
            )
    out = pd.DataFrame(rows)
    first = ["period", "return_period_y", "value", "ci_low", "ci_high", "method"]
    out = out[first + [c for c in out.columns if c not in first]]
    out.attrs["variable"] = variable
    out.attrs["record_years"] = total_years
    out.attrs["method"] = method
    out.attrs["year_from"] = "fit" if year_fit is not None else year_from

    # consistency (always true when derived; flagged when the year is fitted on its own)
    yr = out[out.period == "all"].set_index("return_period_y")["value"]
    listed = by != "all" or sectors is not None
    for name in [g.name for g in shown] if listed else [g.name for g in parts]:
        if name not in fits:
            continue
        if listed:  # the group's own rows hold its values
            gv = out[out.period == name]["value"].to_numpy()
        else:
            gv = _values(_combined([fits[name]]), lo, hi, rps, 0, ci)[0]
        bad = [
            f"{T:g} y ({gv[i]:.2f} > {yr.loc[T]:.2f})"
            for i, T in enumerate(rps)
            if np.isfinite(gv[i]) and np.isfinite(yr.loc[T]) and gv[i] > yr.loc[T] + 1e-9
        ]
        if bad:
            caught.append(
                f"inconsistent: {name} exceeds the year at {', '.join(bad)}; the "
                "annual maximum is the largest of the seasonal ones (use the "
                "derived year, the default)"
            )
    finds = [
        _record_max_warning(lam_year, lo, hi, x, idx, total_years, units),
        _second_population(x, t_h, month, total_years, min_separation_h),
    ]
    caught += [w for w in finds if w]
    for w in caught[len(rec) :]:
        warnings.warn(w, ExtremesWarning, stacklevel=2)
    for w in rec:
        warnings.warn(w.message, w.category, stacklevel=2)
    diag = (
        threshold_diagnostics(df, variable, min_separation_h=min_separation_h)
        if diagnostics
        else None
    )
    all_fits = dict(fits)
    if year_fit is not None:
        all_fits["all"] = year_fit
    return ExtremesResult(
        out, all_fits, out.attrs["year_from"], caught, diag, lam_year, total_years
    )


def return_levels(
    df: pd.DataFrame,
    variable: str = "hs",
    *,
    by: str = "all",
    seasons: Sequence[Period | str] | None = None,
    return_periods: Iterable[float] = DEFAULT_RETURN_PERIODS,
    threshold_quantile: float | None = None,
    min_separation_h: float = 48.0,
    n_boot: int = 200,
    ci: float = 0.90,
    seed: int = 0,
    method: str = "pot",
    annual: str = "derived",
    sectors: int | None = None,
    sea_state_h: float = 3.0,
) -> pd.DataFrame:
    """Return-period values of the requested periods (the table of :func:`fit_extremes`).

    ``by="all"``: the year's rows (derived from DJF, MAM, JJA, SON by default);
    ``by="season"`` / ``"month"``: the periods' rows only (concatenate with
    ``by="all"`` for both; with the default seasons the year is the one derived
    from them). ``sectors``: the sectors' rows. Warnings are issued as Python
    warnings (:class:`RecordLengthWarning`, :class:`ExtremesWarning`).
    """
    r = fit_extremes(
        df,
        variable,
        by=by,
        seasons=seasons,
        return_periods=return_periods,
        threshold_quantile=threshold_quantile,
        min_separation_h=min_separation_h,
        n_boot=n_boot,
        ci=ci,
        seed=seed,
        method=method,
        annual=annual,
        sectors=sectors,
        sea_state_h=sea_state_h,
    )
    t = r.table
    keep = t["period"] == "all" if by == "all" and sectors is None else t["period"] != "all"
    out = t[keep].reset_index(drop=True)
    out.attrs = dict(t.attrs)
    return out
