"""The GEV of block maxima by maximum likelihood (the ``gev`` method, docs/methods.md 10).

:func:`fit_gev` for one sample; :func:`_gev_fit_rows` fits many rows at once (the bootstrap
resamples) by a vectorised Levenberg-Marquardt on the negative log-likelihood. Used by
:mod:`wxops.weather.extremes.analysis`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

__all__ = ["fit_gev"]


def fit_gev(maxima: ArrayLike) -> tuple[float, float, float]:
    """GEV MLE ``(shape xi, location mu, scale sigma)`` of block maxima (scipy; ``xi = -c``).

    ``F(x) = exp(-(1 + xi (x-mu)/sigma)^(-1/xi))``; xi > 0 heavy tail.
    """
    m = np.asarray(maxima, dtype=float)
    sd = float(m.std()) or 1.0
    # Gumbel moments as the start (sigma = sd sqrt(6)/pi, mu = mean - 0.5772 sigma), then the
    # vectorised Levenberg-Marquardt below (tested against scipy.stats.genextreme.fit)
    s0 = sd * np.sqrt(6) / np.pi
    best: tuple[float, np.ndarray] | None = None
    for xi0 in (0.1, -0.1):
        r = _gev_fit_rows(m[None, :], (float(m.mean()) - 0.5772 * s0, np.log(s0), xi0), 200)[0]
        f = _gev_nll(m[None, :], np.array([[r[1], np.log(r[2]), r[0]]]))[0]
        if best is None or f < best[0]:
            best = (f, r)
    assert best is not None  # for mypy: the loop above sets it on its first pass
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


def _gev_fit_rows(M: np.ndarray, th0: ArrayLike, iters: int = 60) -> np.ndarray:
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
    done = np.zeros(B, bool)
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
        # a row is done once a step gains less than 1e-10 of its likelihood with the damping
        # at or below its start (a small gain under heavy damping is not convergence)
        done |= conv & (lam <= 1e-3)
        if (done | conv | (lam > 1e8)).all():
            break
    return np.column_stack([th[:, 2], th[:, 0], np.exp(th[:, 1])])
