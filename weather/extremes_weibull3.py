"""The 3-parameter Weibull of all sea states (the ``weibull3`` method, DNV-RP-C205's Hs model).

:func:`fit_weibull3` by maximum likelihood on the values as given (their distinct values with
counts): a profile likelihood in the location ``gamma``, searched in ``ln(min(x) - gamma)`` so
that the boundary ``gamma -> min(x)`` is reached explicitly, Newton in the shape;
:func:`fit_weibull3_full` gives the log-likelihood and whether the optimum lies on a boundary.
:func:`_w3_boot` the bootstrap over whole years on the values rounded to ``_W3_RESOLUTION``
(all resamples fitted at once). docs/methods.md 10; re-exported by
:mod:`wxops.weather.extremes`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from wxops.weather.errors import DataError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["Weibull3Fit", "fit_weibull3", "fit_weibull3_full"]

_W3_RESOLUTION = 0.01  # bootstrap values rounded to this [units of the variable]
_W3_GRID = 25  # points of the profile's first scan in ln(min(x) - gamma)
_W3_D_MIN = 1e-9  # the smallest min(x) - gamma searched, relative to max(x) (the boundary)


class Weibull3Fit(NamedTuple):
    """A 3-parameter Weibull MLE (:func:`fit_weibull3_full`).

    ``shape`` beta, ``location`` gamma and ``scale`` alpha [units of the data];
    ``loglik`` the log-likelihood of the data at the optimum; ``boundary``: ``""`` for an
    interior optimum, ``"min"`` when the profile likelihood still rises as gamma approaches
    min(x) (beta < 1 there: the likelihood is unbounded, gamma is min(x) less
    ``1e-9 max(x)``), ``"zero"`` when the optimum is at the constraint gamma = 0; ``n`` the
    number of values.
    """

    shape: float
    location: float
    scale: float
    loglik: float
    boundary: str
    n: int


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
    for _ in range(60):  # Newton iterations, all rows at once
        e = np.exp(b[:, None] * ly) * W
        s0, s1, s2 = e.sum(axis=1), (e * ly).sum(axis=1), (e * ly * ly).sum(axis=1)
        g = 1.0 / b + m1 - s1 / s0
        dg = -1.0 / b**2 - (s2 * s0 - s1 * s1) / s0**2
        nb = b - g / dg
        nb = np.where(np.isfinite(nb) & (nb > 0), nb, b * np.where(g > 0, 2.0, 0.5))
        done = np.abs(nb - b) <= 1e-12 * b
        b = nb
        if done.all():
            break
    e = np.exp(b[:, None] * ly) * W
    alpha_s = (e.sum(axis=1) / wsum) ** (1.0 / b)  # scale of y / ymax
    alpha = alpha_s * ymax[:, 0]
    lyr = ly + np.log(ymax)  # ln y
    ll = wsum * (np.log(b) - b * np.log(alpha)) + (b - 1) * (W * lyr).sum(axis=1) - wsum
    return b, alpha, ll


def _fit_w3_rows(
    v: np.ndarray, W: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """3-p Weibull MLE for each weight row: the profile in gamma over ``[0, min v)``.

    The profile log-likelihood is scanned on ``_W3_GRID`` points of ``s = ln(min v - gamma)``
    from ``ln(min v)`` (gamma = 0) to ``ln(1e-9 max v)`` (the boundary gamma -> min v), then
    refined by golden-section search between the best point's neighbours (one new profile per
    row and iteration, Newton warm-started from the best shape). Returns (beta, gamma, alpha,
    loglik, side) with ``side`` -1 at the boundary gamma -> min v, +1 at gamma = 0, else 0.
    """
    R = W.shape[0]
    vmin = float(v.min())
    s_hi = np.log(vmin)  # gamma = 0
    s_lo = np.log(_W3_D_MIN * float(v.max()))
    if s_lo >= s_hi:  # min v is tiny: no room for a location
        b, a, ll = _w3_profile(v, W, np.zeros(R))
        return b, np.zeros(R), a, ll, np.ones(R)
    grid = np.linspace(s_lo, s_hi, _W3_GRID)
    scan = [_w3_profile(v, W, np.full(R, vmin - np.exp(s))) for s in grid]
    lls = np.stack([p[2] for p in scan], axis=1)
    k = np.argmax(np.where(np.isfinite(lls), lls, -np.inf), axis=1)
    rows = np.arange(R)
    beta = np.stack([p[0] for p in scan], axis=1)[rows, k]
    lo = grid[np.maximum(k - 1, 0)]
    hi = grid[np.minimum(k + 1, grid.size - 1)]
    gr = (np.sqrt(5) - 1) / 2

    def prof(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        b_, _, ll_ = _w3_profile(v, W, vmin - np.exp(s), beta)
        return np.where(np.isfinite(ll_), ll_, -np.inf), b_

    c, d = hi - gr * (hi - lo), lo + gr * (hi - lo)
    fc, _ = prof(c)
    fd, _ = prof(d)
    for _ in range(40):  # golden-section iterations, one new profile per row, all rows at once
        left = fc > fd  # the maximum lies in [lo, d]
        hi = np.where(left, d, hi)
        lo = np.where(left, lo, c)
        new = np.where(left, hi - gr * (hi - lo), lo + gr * (hi - lo))
        fn, _ = prof(new)
        c, fc, d, fd = (
            np.where(left, new, d),
            np.where(left, fn, fd),
            np.where(left, c, new),
            np.where(left, fc, fn),
        )
    s = 0.5 * (lo + hi)
    # the scan's end points themselves (the boundary) when the search ended beside them
    s = np.where(k == 0, np.where(prof(grid[:1].repeat(R))[0] >= prof(s)[0], s_lo, s), s)
    s = np.where(k == grid.size - 1, np.where(prof(np.full(R, s_hi))[0] >= prof(s)[0], s_hi, s), s)
    g = np.where(s >= s_hi, 0.0, vmin - np.exp(s))
    b, a, ll = _w3_profile(v, W, g, beta)
    side = np.where(s <= s_lo, -1.0, np.where(s >= s_hi, 1.0, 0.0))
    return b, g, a, ll, side


def fit_weibull3_full(values: ArrayLike) -> Weibull3Fit:
    """3-parameter Weibull MLE with its log-likelihood and boundary flag (:class:`Weibull3Fit`).

    ``F(h) = 1 - exp(-((h - gamma)/alpha)^beta)``, ``0 <= gamma < min(h)``, fitted to the
    values as given (each distinct value with its count: the exact likelihood of the data).
    The profile likelihood in gamma is searched in ``ln(min(h) - gamma)`` down to
    ``1e-9 max(h)``, so an optimum a hair below the smallest value (common: Hs records
    whose smallest values are few) is found, and one on a boundary is reported. Compare
    ``scipy.stats.weibull_min.fit`` (docs/methods.md 10).
    """
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x) & (x > 0)]
    if x.size < 10:
        raise DataError(f"a 3-parameter Weibull fit needs at least 10 values, got {x.size}")
    u, cnt = np.unique(x, return_counts=True)
    if u.size < 3:
        raise DataError("a 3-parameter Weibull fit needs values that are not (nearly) all equal")
    b, g, a, ll, side = _fit_w3_rows(u, cnt[None, :].astype(float))
    where = {-1.0: "min", 1.0: "zero"}.get(float(side[0]), "")
    return Weibull3Fit(float(b[0]), float(g[0]), float(a[0]), float(ll[0]), where, int(x.size))


def fit_weibull3(values: ArrayLike) -> tuple[float, float, float]:
    """3-parameter Weibull MLE ``(shape beta, location gamma, scale alpha)`` (DNV-RP-C205 Hs model).

    See :func:`fit_weibull3_full` (which also gives the log-likelihood and the boundary).
    """
    f = fit_weibull3_full(values)
    return f.shape, f.location, f.scale


def _w3_boot(
    vals: np.ndarray, year_of: np.ndarray, n_boot: int, rng: np.random.Generator
) -> dict[str, np.ndarray]:
    """Bootstrap over whole years: resampled years' value counts, all fits at once.

    The values are rounded to ``_W3_RESOLUTION`` (0.01) so that every resample shares one
    short list of distinct values (its counts differ); the interval, not the point fit.
    """
    k = np.maximum(np.rint(vals / _W3_RESOLUTION).astype(np.int64), 1)
    u, inv = np.unique(k, return_inverse=True)
    yk, yinv = np.unique(year_of, return_inverse=True)
    counts = np.zeros((yk.size, u.size))
    np.add.at(counts, (yinv, inv), 1.0)
    pick = rng.integers(0, yk.size, size=(n_boot, yk.size))
    M = np.stack([np.bincount(r, minlength=yk.size) for r in pick]).astype(float)
    W = M @ counts
    keep = W.sum(axis=0) > 0
    b, g, a, _, _ = _fit_w3_rows(u[keep] * _W3_RESOLUTION, W[:, keep])
    return {"shape": b, "location": g, "scale": a}
