"""The 3-parameter Weibull of all sea states (the ``weibull3`` method, DNV-RP-C205's Hs model).

:func:`fit_weibull3` by maximum likelihood on the values rounded to ``_W3_RESOLUTION`` with
their counts (a profile likelihood in the location, Newton in the shape); :func:`_w3_boot` the
bootstrap over whole years, all resamples fitted at once. docs/methods.md 10; re-exported by
:mod:`wxops.weather.extremes`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from wxops.weather.errors import DataError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["fit_weibull3"]

_W3_RESOLUTION = 0.01  # values rounded to this for the 3-p Weibull fit [units of the variable]


def _w3_profile(
    v: np.ndarray, W: np.ndarray, gamma: np.ndarray, beta0: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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


def _fit_w3_rows(v: np.ndarray, W: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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


def fit_weibull3(values: ArrayLike) -> tuple[float, float, float]:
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


def _w3_boot(
    vals: np.ndarray, year_of: np.ndarray, n_boot: int, rng: np.random.Generator
) -> dict[str, np.ndarray]:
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
