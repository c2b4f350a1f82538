"""The 3-parameter Weibull of all sea states (the ``weibull3`` method, DNV-RP-C205's Hs model).

:func:`fit_weibull3` by maximum likelihood on the values as given (their distinct values with
counts): a profile likelihood in the location ``gamma``, searched in ``ln(min(x) - gamma)`` so
that the boundary ``gamma -> min(x)`` is reached explicitly, Newton in the shape;
:func:`fit_weibull3_full` gives the log-likelihood and whether the optimum lies on a boundary.
:func:`_w3_boot` the bootstrap over whole years on the values rounded to ``_W3_RESOLUTION``
(all resamples fitted at once). docs/methods.md 10; used by
:mod:`wxops.weather.extremes.analysis`.
"""

from __future__ import annotations

from collections.abc import Callable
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
    wl = W * ly
    wl2 = wl * ly
    m1 = wl.sum(axis=1) / wsum
    if beta0 is None:
        var = wl2.sum(axis=1) / wsum - m1**2
        b = 1.2825 / np.sqrt(np.maximum(var, 1e-12))
    else:
        b = beta0.copy()
    for _ in range(60):  # Newton iterations, all rows at once
        e = np.exp(b[:, None] * ly)
        s0 = np.einsum("ij,ij->i", e, W)
        s1 = np.einsum("ij,ij->i", e, wl)
        s2 = np.einsum("ij,ij->i", e, wl2)
        g = 1.0 / b + m1 - s1 / s0
        dg = -1.0 / b**2 - (s2 * s0 - s1 * s1) / s0**2
        nb = b - g / dg
        nb = np.where(np.isfinite(nb) & (nb > 0), nb, b * np.where(g > 0, 2.0, 0.5))
        done = np.abs(nb - b) <= 1e-11 * b
        b = nb
        if done.all():
            break
    s0 = np.einsum("ij,ij->i", np.exp(b[:, None] * ly), W)
    alpha_s = (s0 / wsum) ** (1.0 / b)  # scale of y / ymax
    alpha = alpha_s * ymax[:, 0]
    # sum W ln y = sum W ly + wsum ln ymax
    ll = (
        wsum * (np.log(b) - b * np.log(alpha))
        + (b - 1) * (wl.sum(axis=1) + wsum * np.log(ymax[:, 0]))
        - wsum
    )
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


def _distinct(x: np.ndarray, resolution: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Distinct values of ``x`` (> 0) and their counts; ``resolution``: rounded down to it
    first (never above the smallest value), at least one ``resolution``."""
    if resolution is not None:
        k = np.maximum(np.floor(x / resolution + 1e-9).astype(np.int64), 1)
        c = np.bincount(k - k.min())
        nz = np.flatnonzero(c)
        return (nz + k.min()) * resolution, c[nz].astype(float)
    grid = _decimal_grid(x)
    if grid is not None:  # values on a decimal grid: counted per grid step (no sort)
        k, scale = grid
        k0 = int(k.min())
        c = np.bincount(k - k0)
        nz = np.flatnonzero(c)
        return (nz + k0) / scale, c[nz].astype(float)
    u, cnt = np.unique(x, return_counts=True)
    return u, cnt.astype(float)


def _rounded(u: np.ndarray, cnt: np.ndarray, resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_distinct` ``(x, resolution)`` from the exact distinct values ``u`` and their
    counts (the same rounding per value, the counts summed: a pass over the distinct values,
    not over every one)."""
    k = np.maximum(np.floor(u / resolution + 1e-9).astype(np.int64), 1)
    c = np.bincount(k - k.min(), weights=cnt)
    nz = np.flatnonzero(c)
    return (nz + k.min()) * resolution, c[nz]


def _decimal_grid(x: np.ndarray) -> tuple[np.ndarray, float] | None:
    """``(k, 10^d)`` with ``x == k / 10^d`` exactly for the fewest decimals ``d <= 6`` (records
    are stored to a few decimals), or None (then :func:`numpy.unique`). The grid's span is
    bounded (``4e6`` steps) so that counting per step stays cheaper than a sort."""
    head = x[:64]
    span = float(x.max() - x.min())
    for d in range(7):
        scale = 10.0**d
        if span * scale > 4e6:
            return None
        if not np.array_equal(np.rint(head * scale) / scale, head):
            continue
        k = np.rint(x * scale)
        if np.array_equal(k / scale, x):
            return k.astype(np.int64), scale
    return None


def _refine(
    v: np.ndarray, w: np.ndarray, g_lo: float, g_hi: float, beta0: float
) -> tuple[float, float, float, float, float]:
    """The profile's maximum in gamma on ``[g_lo, g_hi]`` (Brent in ``ln(min v - gamma)``).

    Returns (beta, gamma, alpha, loglik, s) with ``s = ln(min v - gamma)``.
    """
    from scipy import optimize

    vmin = float(v.min())
    W = w[None, :]
    s_lo = np.log(max(vmin - g_hi, _W3_D_MIN * float(v.max())))
    s_hi = max(np.log(max(vmin - max(g_lo, 0.0), 0.0) or np.nextafter(0, 1)), s_lo + 1e-9)
    b0 = np.array([beta0])

    def nll(s: float) -> float:
        b, _, ll = _w3_profile(v, W, np.array([vmin - np.exp(s)]), b0)
        b0[:] = b
        return -float(ll[0]) if np.isfinite(ll[0]) else np.inf

    r = optimize.minimize_scalar(
        nll, bounds=(s_lo, s_hi), method="bounded", options={"xatol": 1e-6}
    )
    s = float(r.x)
    for end in (s_lo, s_hi):  # Brent never evaluates the ends: compare them
        if nll(end) <= nll(s):
            s = end
    g = 0.0 if s >= np.log(vmin) else vmin - np.exp(s)
    b, a, ll = _w3_profile(v, W, np.array([g]), b0)
    return float(b[0]), g, float(a[0]), float(ll[0]), s


def _w3_derivs(
    v: np.ndarray, w: np.ndarray, th: np.ndarray
) -> tuple[float, np.ndarray, np.ndarray]:
    """Weighted 3-p Weibull log-likelihood, gradient and Hessian in ``th = (gamma, beta, alpha)``.

    With ``y = v - gamma``, ``r = y/alpha``, ``p = r^beta`` and ``W = sum w``:
    ``l = W ln beta - W beta ln alpha + (beta-1) S(ln y) - S(p)``, ``l_beta = W/beta + S(ln r)
    - S(p ln r)``, ``l_alpha = beta/alpha (S(p) - W)``, ``l_gamma = beta S(p/y) - (beta-1)
    S(1/y)`` (S: weighted sums); the Hessian likewise (checked against differences in the
    tests). The sums as one product of the per-value terms with ``w``. ``-inf`` where
    ``gamma >= min v`` or a parameter is not positive.
    """
    gam, b, a = float(th[0]), float(th[1]), float(th[2])
    y = v - gam
    if not (b > 0 and a > 0 and y[0] > 0):
        return -np.inf, np.zeros(3), -np.eye(3)
    ly = np.log(y)
    lr = ly - np.log(a)
    p = np.exp(b * lr)
    iy = 1.0 / y
    T = np.empty((9, v.size))
    T[0] = ly
    T[1] = p
    T[2] = p * lr
    T[3] = T[2] * lr
    T[4] = iy
    T[5] = p * iy
    T[6] = T[2] * iy
    T[7] = iy * iy
    T[8] = T[5] * iy
    S = np.einsum("ij,j->i", T, w)  # not BLAS: its threads stall on a busy machine
    W = float(w.sum())
    s_lr = S[0] - W * np.log(a)
    ll = W * np.log(b) - W * b * np.log(a) + (b - 1.0) * S[0] - S[1]
    g = np.array([b * S[5] - (b - 1.0) * S[4], W / b + s_lr - S[2], b / a * (S[1] - W)])
    h_bg = S[5] - S[4] + b * S[6]
    h_ag = -(b * b / a) * S[5]
    h_ba = (S[1] - W + b * S[2]) / a
    H = np.array(
        [
            [(b - b * b) * S[8] - (b - 1.0) * S[7], h_bg, h_ag],
            [h_bg, -W / b**2 - S[3], h_ba],
            [h_ag, h_ba, -(b / a**2) * (S[1] - W) - (b * b / a**2) * S[1]],
        ]
    )
    return float(ll), g, H


def _w3_ll(v: np.ndarray, w: np.ndarray, th: np.ndarray) -> float:
    """The weighted 3-p Weibull log-likelihood at ``th = (gamma, beta, alpha)`` (-inf outside)."""
    gam, b, a = float(th[0]), float(th[1]), float(th[2])
    y = v - gam
    if not (b > 0 and a > 0 and y[0] > 0):
        return -np.inf
    ly = np.log(y)
    W = float(w.sum())
    s_ly, s_p = np.einsum("ij,j->i", np.stack((ly, np.exp(b * (ly - np.log(a))))), w)
    ll = W * np.log(b) - W * b * np.log(a) + (b - 1.0) * s_ly - s_p
    return float(ll) if np.isfinite(ll) else -np.inf


def _w3_newton(
    v: np.ndarray, w: np.ndarray, th: np.ndarray, s_lo: float, s_hi: float, iters: int = 60
) -> tuple[np.ndarray, float] | None:
    """Newton on the exact weighted likelihood from ``th = (gamma, beta, alpha)``.

    In ``(s, beta, alpha)`` with ``s = ln(min v - gamma)`` (as the profile search: an optimum a
    hair below the smallest value is a few steps away, not many), damped where the Hessian is
    not negative definite or a step does not raise the likelihood, ``s`` kept in
    ``[s_lo, s_hi]``. Returns the optimum ``(th, loglik)``, or None where it is not a
    maximum inside that bracket (a step out of it, no convergence): then Brent on the profile.
    """
    vmin = float(v[0])

    def at(q: np.ndarray) -> np.ndarray:
        return np.array([vmin - np.exp(q[0]), q[1], q[2]])

    def derivs(q: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        ll, g, H = _w3_derivs(v, w, at(q))
        d = np.exp(q[0])  # d gamma / d s = -d
        J = np.array([-d, 1.0, 1.0])
        Hs = H * J[:, None] * J[None, :]
        Hs[0, 0] -= d * g[0]  # + g_gamma d2gamma/ds2, d2gamma/ds2 = -d
        return ll, g * J, Hs

    if not vmin - th[0] > 0:
        return None
    q = np.array([np.log(vmin - th[0]), th[1], th[2]])
    ll, g, H = derivs(q)
    if not np.isfinite(ll):
        return None
    lam = 0.0
    for _ in range(iters):
        try:  # the Newton decrement: the gain a full step would bring (converged if ~0)
            if float(g @ np.linalg.solve(-H, g)) < 1e-15 * abs(ll):
                np.linalg.cholesky(-H)  # and a maximum (negative definite)
                return at(q), ll
        except np.linalg.LinAlgError:
            pass
        stepped = _w3_damped_step(q, ll, g, H, lam, lambda z: _w3_ll(v, w, at(z)), s_lo, s_hi)
        if stepped is None:
            return None
        q, lam = stepped
        ll, g, H = derivs(q)
        lam = lam / 10 if lam > 1e-6 else 0.0
    return None


def _w3_damped_step(
    q: np.ndarray,
    ll: float,
    g: np.ndarray,
    H: np.ndarray,
    lam: float,
    loglik: Callable[[np.ndarray], float],
    s_lo: float,
    s_hi: float,
) -> tuple[np.ndarray, float] | None:
    """One Levenberg-Marquardt step of :func:`_w3_newton`: the damping raised until the step
    stays in ``[s_lo, s_hi]`` (its first coordinate) and raises ``loglik``; ``(q, lam)``
    after it, or None (no such step)."""
    D = np.diag(np.abs(np.diag(H)) + 1e-300)
    for _ in range(40):
        A = lam * D - H
        try:
            np.linalg.cholesky(A)
            new = q + np.linalg.solve(A, g)
        except np.linalg.LinAlgError:
            lam = max(4 * lam, 1e-6)
            continue
        if s_lo <= new[0] <= s_hi and (ln := loglik(new)) >= ll:
            # a full Newton step far from a quadratic optimum (an optimum a hair below the
            # smallest value: ln(min v - gamma) moves by ~1 per step): doubled while it gains
            step = new - q
            while lam == 0.0 and abs(step[0]) > 0.5:
                far = new + step
                if not s_lo <= far[0] <= s_hi or (lf := loglik(far)) <= ln:
                    break
                new, ln, step = far, lf, 2.0 * step
            return new, lam
        lam = max(4 * lam, 1e-6)  # out of the bracket or no gain: a shorter step
    return None


def _w3_interior(
    u: np.ndarray,
    cnt: np.ndarray,
    cu: np.ndarray,
    cc: np.ndarray,
    coarse: bool,
    grid: np.ndarray,
    k: int,
    beta: float,
    g_lo: float,
    g_hi: float,
) -> tuple[float, float, float, float, float] | None:
    """The interior optimum by :func:`_w3_newton` from the scan's best point ``grid[k]``.

    On the rounded values ``cu, cc`` first (few distinct ones: cheap steps to their optimum, a
    few 1e-3 from the exact one) when ``coarse``, then on the exact values ``u, cnt``
    (quadratic convergence: a few steps); the brackets are the scan's, ``[g_lo, g_hi]`` in
    gamma for the exact values. Returns ``(beta, gamma, alpha, loglik, s)`` as
    :func:`_refine`, or None (Brent on the profile then).
    """
    cmin, vmin, vmax = float(cu[0]), float(u[0]), float(u[-1])
    g0 = cmin - np.exp(grid[k])
    a0 = float(_w3_profile(cu, cc[None, :], np.array([g0]), np.array([beta]))[1][0])
    th = np.array([g0, beta, a0])
    first = _w3_newton(cu, cc, th, grid[k - 1], grid[k + 1]) if coarse else None
    e_lo = np.log(max(vmin - g_hi, _W3_D_MIN * vmax))
    e_hi = np.log(max(vmin - g_lo, np.nextafter(0, 1)))
    done = _w3_newton(u, cnt, first[0] if first else th, e_lo, e_hi)
    if done is None or not 0.0 < done[0][0] < vmin:
        return None
    gam = float(done[0][0])
    return float(done[0][1]), gam, float(done[0][2]), done[1], float(np.log(vmin - gam))


def fit_weibull3_full(values: ArrayLike) -> Weibull3Fit:
    """3-parameter Weibull MLE with its log-likelihood and boundary flag (:class:`Weibull3Fit`).

    ``F(h) = 1 - exp(-((h - gamma)/alpha)^beta)``, ``0 <= gamma < min(h)``, fitted to the
    values as given (each distinct value with its count: the exact likelihood of the data).
    The profile likelihood in gamma is searched in ``s = ln(min(h) - gamma)`` down to
    ``1e-9 max(h)``, so an optimum a hair below the smallest value (common: Hs records
    whose smallest values are few) is found, and one on a boundary is reported: the scan
    (25 points of ``s``) runs on the values rounded to 0.01 when they hold many distinct
    values, then Brent's method on the exact values between the scan's neighbours of its
    best point (the whole range again when the optimum lands on an end of that bracket).
    Compare ``scipy.stats.weibull_min.fit`` (docs/methods.md 10).
    """
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x) & (x > 0)]
    if x.size < 10:
        raise DataError(f"a 3-parameter Weibull fit needs at least 10 values, got {x.size}")
    u, cnt = _distinct(x, None)
    if u.size < 3:
        raise DataError("a 3-parameter Weibull fit needs values that are not (nearly) all equal")
    vmin, vmax = float(u[0]), float(u[-1])
    coarse = u.size > 4000 and vmax > 100 * _W3_RESOLUTION
    cu, cc = _rounded(u, cnt, _W3_RESOLUTION) if coarse else (u, cnt)
    cmin = float(cu[0])
    s_lo, s_hi = np.log(_W3_D_MIN * float(cu[-1])), np.log(cmin)
    if s_lo >= s_hi:  # min is tiny: no room for a location
        b, a, ll = _w3_profile(u, cnt[None, :], np.zeros(1))
        return Weibull3Fit(float(b[0]), 0.0, float(a[0]), float(ll[0]), "zero", int(x.size))
    grid = np.linspace(s_lo, s_hi, _W3_GRID)
    b, _, ll = _w3_profile(cu, np.broadcast_to(cc, (grid.size, cc.size)), cmin - np.exp(grid))
    ll = np.where(np.isfinite(ll), ll, -np.inf)
    k = int(np.argmax(ll))
    # the bracket in gamma between the scan's neighbours of its best point
    g_lo = 0.0 if k == grid.size - 1 else cmin - np.exp(grid[k + 1])
    g_hi = vmin if k == 0 else cmin - np.exp(grid[k - 1])
    if coarse and g_hi > vmin - _W3_RESOLUTION:  # within the rounding of the minimum
        g_hi = vmin
    fit = None
    if 0 < k < grid.size - 1:  # an interior optimum: Newton in all three parameters
        fit = _w3_interior(u, cnt, cu, cc, coarse, grid, k, float(b[k]), g_lo, g_hi)
    if fit is None:  # a boundary, or Newton left the bracket: Brent on the profile
        fit = _refine(u, cnt, g_lo, g_hi, float(b[k]))
        inner = (g_lo > 0 and abs(fit[1] - g_lo) < 1e-9 * vmax) or (
            g_hi < vmin and abs(fit[1] - g_hi) < 1e-9 * vmax
        )
        if inner:  # landed on a bracket end that is not a boundary: search the whole range
            fit = _refine(u, cnt, 0.0, vmin, fit[0])
    where = ""
    if fit[4] <= np.log(_W3_D_MIN * vmax) + 1e-6:
        where = "min"
    elif fit[1] == 0.0:
        where = "zero"
    return Weibull3Fit(fit[0], fit[1], fit[2], fit[3], where, int(x.size))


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
