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
    if x.shape[0] == 1:  # one sample: Brent's method in the bracket (a few profiles)
        theta = np.array([_brent_theta(x, float(a[0]), float(b[0]))])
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
