"""Peaks over threshold: runs declustering and the GPD by profile likelihood (docs/methods.md 10).

The ``pot`` method of :mod:`wxops.weather.extremes.analysis`: the
cluster peaks above a threshold (:func:`decluster_peaks`), the GPD of their excesses by maximum
likelihood (:func:`fit_gpd`, Grimshaw's profile likelihood, vectorised over bootstrap rows) and
the closed-form return level (:func:`gpd_return_level`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["decluster_peaks", "fit_gpd", "gpd_return_level"]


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
    threshold: float, shape: float, scale: float, rate_per_year: float, return_period_y: ArrayLike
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
    if x.shape[0] == 1:  # one sample: Newton in the bracket (Brent's method if it fails)
        t = _newton_theta(x[0], float(grid[0, k[0]]), float(a[0]), float(b[0]))
        theta = np.array([_brent_theta(x, float(a[0]), float(b[0])) if t is None else t])
    else:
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


def _newton_theta(x: np.ndarray, t: float, a: float, b: float) -> float | None:
    """The profile likelihood's maximum in ``theta`` on ``[a, b]`` by safeguarded Newton.

    With ``q = x/(1 + theta x)``, ``xi = mean ln(1 + theta x)``: ``l'/n = 1/theta - xi'/xi -
    xi'`` and ``l''/n = -1/theta^2 - (xi'' xi - xi'^2)/xi^2 - xi''`` (``xi' = mean q``,
    ``xi'' = -mean q^2``); the root of ``l'`` kept inside the bracket (a bisection step where
    Newton leaves it), to 1e-15 relative. None where the bracket holds no sign change of
    ``l'`` or theta is ~0 (the exponential limit, where these terms cancel): Brent then.
    """

    def d(th: float) -> tuple[float, float]:
        q = x / (1.0 + th * x)
        xi = float(np.log1p(th * x).mean())
        x1 = float(q.mean())
        x2 = -float((q * q).mean())
        return 1.0 / th - x1 / xi - x1, -1.0 / th**2 - (x2 * xi - x1 * x1) / xi**2 - x2

    xmax = float(x.max())
    if not b > a or min(abs(a), abs(b), abs(t)) * xmax < 1e-6 or a < 0 < b:
        return None
    lo, hi = a, b
    try:
        g_lo, g_hi = d(lo)[0], d(hi)[0]
    except (FloatingPointError, ZeroDivisionError):
        return None
    if not (np.isfinite(g_lo) and np.isfinite(g_hi)) or not g_lo > 0 > g_hi:
        return None
    for _ in range(60):
        g, h = d(t)
        if not np.isfinite(g):
            return None
        if g > 0:
            lo = t
        else:
            hi = t
        new = t - g / h if h < 0 else 0.5 * (lo + hi)
        if not lo < new < hi:
            new = 0.5 * (lo + hi)
        if abs(new - t) <= 1e-15 * abs(t) or hi - lo <= 1e-15 * abs(t):
            return new
        t = new
    return None


def _brent_theta(x: np.ndarray, a: float, b: float) -> float:
    """The profile likelihood's maximum in ``theta`` on ``[a, b]`` for one sample (row of x)."""
    from scipy import optimize

    if not b > a:
        return 0.5 * (a + b)

    def nll(t: float) -> float:
        v = float(_profile_ll(x, np.array([t]))[0])
        return -v if np.isfinite(v) else np.inf

    r = optimize.minimize_scalar(
        nll, bounds=(a, b), method="bounded", options={"xatol": 1e-13 * (b - a) + 1e-300}
    )
    t = float(r.x)
    for end in (a, b):  # the ends themselves (Brent never evaluates them)
        if nll(end) < nll(t):
            t = end
    return t


def _fit_gpd(excess: np.ndarray) -> tuple[float, float]:
    xi, sigma = fit_gpd(excess)
    return float(xi[0]), float(sigma[0])
