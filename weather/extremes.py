"""Return-period values of Hs (or another variable) per season and for the year.

METHODS 3, RP-H103 8.3.4.2.

Method (stated in every row's ``method``): **peaks over threshold with a
generalised Pareto distribution** (POT/GPD).

1. Threshold ``u`` = a quantile of the period's valid values (a season's own
   climate sets its threshold). Default: 0.99 for the whole year and, for a
   season or month covering a fraction ``f`` of the year, ``1 - 0.01/f``
   (0.96 for a 3-month season, 0.88 for a month): the same exceedance time per
   year as the annual analysis. A fixed 0.99 in a month leaves about one storm
   a year, and the GPD fits degenerate (shape < -1, return values stuck at the
   month's maximum). A given ``threshold_quantile`` is used for every period.
2. Declustering by runs: exceedances closer than ``min_separation_h``
   (default 48 h) belong to one storm; each storm contributes its peak.
   Only steps of the period count (other months are masked out).
3. GPD fitted to the excesses ``peak - u`` by maximum likelihood, location 0
   (:func:`fit_gpd`: profile likelihood, vectorised over bootstrap resamples;
   tested against ``scipy.stats.genpareto.fit(floc=0)`` and pyextremes).
4. With ``lambda`` = peaks per year of data in the period (years covered by
   valid samples, gaps up to 6 h counting as covered), the T-year value
   is ``x_T = u + sigma/xi ((lambda T)^xi - 1)`` (``u + sigma ln(lambda T)``
   for ``xi = 0``): the level exceeded on average once in T years (within the
   period, for a season or month). Undefined (NaN, noted) when ``lambda T <= 1``.
5. Confidence interval: non-parametric bootstrap of the peaks (``n_boot``
   resamples with replacement, refit, percentile interval at level ``ci``).

POT is used rather than a GEV on annual maxima because the 1-year value
(asked for by 8.3.4.2) is degenerate for annual maxima (``F = 0``) and
20-30 years give only 20-30 maxima.

Record length (8.3.4.1, METHODS 3): below 20 years a
:class:`RecordLengthWarning` is issued; below 5 years the warning is loud
(upper case, says the values must not be used for planning).
"""

from __future__ import annotations

import warnings
from typing import Iterable, Sequence

import numpy as np
import pandas as pd

from wxops.weather.errors import DataError, InputError, RecordLengthWarning
from wxops.weather.events import HOURS_PER_YEAR, _check_frame, fill_short_gaps
from wxops.weather.seasons import Period, periods_for

__all__ = ["return_levels", "decluster_peaks", "gpd_return_level", "fit_gpd",
           "record_length_warning", "years_text", "auto_quantile",
           "DEFAULT_RETURN_PERIODS"]

DEFAULT_RETURN_PERIODS = (1.0, 3.0, 5.0, 10.0, 25.0)
_COVER_GAP_H = 6.0  # gaps up to this long count as covered time (the METHODS 1.3 default)
_DAYS_IN_MONTH = np.array([31, 28.2425, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31])


def years_text(years: float) -> str:
    """``12.3 years``; below a year also the days (``0.08 years (31 days)``), never ``0.0``."""
    if years < 1:
        return f"{years:.2f} years ({years * 365.2425:.0f} days)"
    return f"{years:.1f} years"


def record_length_warning(years: float, what: str = "record") -> None:
    """Warn below 20 years, loudly below 5 (RP-H103 8.3.4.1, METHODS 3)."""
    if years < 5:
        warnings.warn(
            f"{what.upper()} COVERS ONLY {years_text(years).upper()} OF DATA (< 5): RP-H103 "
            "asks for at least 5-10 years for planning and 20+ for climatic variability; "
            "these return values are extrapolation and must not be used for planning",
            RecordLengthWarning,
            stacklevel=3)
    elif years < 20:
        warnings.warn(
            f"{what} covers {years_text(years)} of data (< 20): RP-H103 8.3.4 asks for at least "
            "20 (preferably 30+) years to cover climatic variability; return values are "
            "uncertain", RecordLengthWarning, stacklevel=3)


def decluster_peaks(values: np.ndarray, times_h: np.ndarray, threshold: float,
                    min_separation_h: float) -> np.ndarray:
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


def gpd_return_level(threshold: float, shape: float, scale: float, rate_per_year: float,
                     return_period_y) -> np.ndarray:
    """``x_T = u + sigma/xi ((lambda T)^xi - 1)``; NaN where ``lambda T <= 1``."""
    m = rate_per_year * np.asarray(return_period_y, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        if abs(shape) < 1e-9:
            z = scale * np.log(m)
        else:
            z = scale / shape * (m ** shape - 1.0)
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
    return np.where(theta == 0, exp_ll, np.where(np.isfinite(ll), ll, -np.inf))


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
    grid = _PHI[None, :] / xmax[:, None]                    # (B, G)
    ll = np.stack([_profile_ll(x, grid[:, g]) for g in range(grid.shape[1])], axis=1)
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


def _year_fraction(p: Period) -> float:
    if len(p.months) == 12:
        return 1.0
    return float(_DAYS_IN_MONTH[np.asarray(p.months) - 1].sum() / 365.2425)


def auto_quantile(p: Period, annual: float = 0.99) -> float:
    """Threshold quantile of a period with the annual exceedance time: ``1 - (1 - q)/f``."""
    return max(0.5, 1.0 - (1.0 - annual) / _year_fraction(p))


def _period_years(p: Period, n_valid: int, dt_h: float) -> float:
    """Years of data in a period: valid hours / hours of that period in a mean year."""
    return n_valid * dt_h / (HOURS_PER_YEAR * _year_fraction(p))


def return_levels(df: pd.DataFrame, variable: str = "hs", *, by: str = "all",
                  seasons: Sequence[Period | str] | None = None,
                  return_periods: Iterable[float] = DEFAULT_RETURN_PERIODS,
                  threshold_quantile: float | None = None, min_separation_h: float = 48.0,
                  n_boot: int = 200, ci: float = 0.90, seed: int = 0) -> pd.DataFrame:
    """Return-period values per period by POT/GPD with bootstrap CIs (see module doc).

    Parameters
    ----------
    df : regular UTC series, NaN = missing.
    variable : canonical column, default ``hs`` [m].
    by : ``all`` | ``month`` | ``season`` (``year`` is refused: one year has no return period).
    return_periods : T [years].
    threshold_quantile : POT threshold as a quantile of the period's values; None
        (default): 0.99 scaled to the period (see the module doc, ``auto_quantile``).
    min_separation_h : declustering separation [h].
    n_boot, ci, seed : bootstrap resamples, interval level, RNG seed.

    Returns
    -------
    DataFrame, one row per period x return period: ``period, return_period_y,
    value, ci_low, ci_high`` (units of the variable), ``method, threshold,
    n_peaks, rate_per_year, shape, scale, years, mean, p50, p90, p99, max``
    (the period's distribution) and ``note``.

    Warns
    -----
    RecordLengthWarning : record shorter than 20 years (loud below 5).
    """
    if by == "year":
        raise InputError("extremes per single year are not meaningful; use --by all, month "
                         "or season")
    if variable not in df.columns:
        raise DataError(f"variable {variable!r} is not in the series; available variables: "
                        f"{', '.join(map(str, df.columns))}")
    rps = [float(x) for x in return_periods]
    if not rps or any(not np.isfinite(x) or x <= 0 for x in rps):
        raise InputError(f"return periods {rps} must be positive numbers of years")
    if threshold_quantile is not None and not 0.5 <= threshold_quantile < 1:
        raise InputError(f"threshold quantile {threshold_quantile} must be in [0.5, 1)")
    idx, dt_h = _check_frame(df)
    x = df[variable].to_numpy(dtype=float)
    valid = ~np.isnan(x)
    if not valid.any():
        raise DataError(f"variable {variable!r} has no valid values")
    # time covered by data: valid steps plus gaps up to _COVER_GAP_H (METHODS 1.3), so that
    # hourly waves on a 10-min grid count 1 h each, not 10 min (else the rate is 6x too high)
    cover = ~np.isnan(fill_short_gaps(x, int(np.floor(_COVER_GAP_H / dt_h + 1e-9)))[0])
    total_years = cover.sum() * dt_h / HOURS_PER_YEAR
    record_length_warning(total_years)
    t_h = (idx.as_unit("ns").asi8 - idx.as_unit("ns").asi8[0]) / 3.6e12
    month, year = idx.month.to_numpy(), idx.year.to_numpy()
    rng = np.random.default_rng(seed)
    lo_q, hi_q = 100 * (1 - ci) / 2, 100 * (1 + ci) / 2
    rows = []
    for p in periods_for(by, idx[valid], seasons):
        m = p.mask(month, year) & valid
        if not m.any():
            raise DataError(f"period {p.name!r} has no {variable} data")
        xp = np.where(m, x, np.nan)
        vals = x[m]
        q = auto_quantile(p) if threshold_quantile is None else float(threshold_quantile)
        u = float(np.quantile(vals, q))
        peaks = decluster_peaks(xp, t_h, u, min_separation_h)
        years = _period_years(p, int((p.mask(month, year) & cover).sum()), dt_h)
        rate = peaks.size / years
        dist = {"mean": float(vals.mean()), "p50": float(np.percentile(vals, 50)),
                "p90": float(np.percentile(vals, 90)), "p99": float(np.percentile(vals, 99)),
                "max": float(vals.max())}
        base = {"period": p.name, "method": f"POT/GPD (u=q{q:.4g}, "
                f"{min_separation_h:g} h declustering, MLE, bootstrap {ci:.0%} CI)",
                "threshold": u, "threshold_quantile": q, "n_peaks": int(peaks.size),
                "rate_per_year": rate,
                "years": years}
        if peaks.size < 10:
            for T in rps:
                rows.append(base | {"return_period_y": T, "value": np.nan, "ci_low": np.nan,
                                    "ci_high": np.nan, "shape": np.nan, "scale": np.nan}
                            | dist | {"note": f"only {peaks.size} peak(s) above the "
                                               "threshold: no fit (10 needed)"})
            continue
        shape, scale = _fit_gpd(peaks - u)
        value = gpd_return_level(u, shape, scale, rate, rps)
        boot = np.full((n_boot, len(rps)), np.nan)
        if n_boot:
            samples = rng.choice(peaks, size=(n_boot, peaks.size), replace=True)
            cb, sb = fit_gpd(samples - u)  # all resamples fitted at once
            for i, T in enumerate(rps):
                boot[:, i] = [gpd_return_level(u, c_, s_, rate, T) for c_, s_ in zip(cb, sb)]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            lo = np.nanpercentile(boot, lo_q, axis=0) if n_boot else np.full(len(rps), np.nan)
            hi = np.nanpercentile(boot, hi_q, axis=0) if n_boot else np.full(len(rps), np.nan)
        for i, T in enumerate(rps):
            note = []
            if not np.isfinite(value[i]):
                note.append(f"{rate:.2f} peaks/year: {T:g}-year value is below the threshold")
            if shape < -0.5:
                note.append(f"GPD shape {shape:.2f} < -0.5: irregular MLE, try another "
                            "threshold")
            if T > 3 * total_years:
                note.append(f"T = {T:g} y > 3x the record ({total_years:.1f} y): extrapolation")
            rows.append(base | {"return_period_y": T, "value": float(value[i]),
                                "ci_low": float(lo[i]), "ci_high": float(hi[i]),
                                "shape": shape, "scale": scale} | dist
                        | {"note": "; ".join(note)})
    out = pd.DataFrame(rows)
    first = ["period", "return_period_y", "value", "ci_low", "ci_high"]
    out = out[first + [c for c in out.columns if c not in first]]
    out.attrs["variable"] = variable
    out.attrs["record_years"] = total_years
    return out
