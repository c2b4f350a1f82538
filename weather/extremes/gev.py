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
    """GEV MLE ``(shape xi, location mu, scale sigma)`` of block maxima (``xi = -c`` of scipy).

    ``F(x) = exp(-(1 + xi (x-mu)/sigma)^(-1/xi))``; xi > 0 heavy tail. Newton on the negative
    log-likelihood in ``(mu, ln sigma, xi)`` with its analytic gradient and Hessian
    (:func:`_gev_newton`) from the probability-weighted-moment estimate (Hosking, Wallis &
    Wood 1985), a few steps from the optimum. Where that start fails or ends anywhere but at a
    regular interior optimum (:func:`_gev_regular`: xi <= -0.5, a boundary), also from the
    Gumbel moments with ``xi = +-0.1``, by this Newton and by the former fit (the vectorised
    Levenberg-Marquardt of :func:`_gev_fit_rows`); the most likely of the optima. Tested
    against ``scipy.stats.genextreme.fit`` and the former fit (at least their likelihood).
    """
    m = np.asarray(maxima, dtype=float)
    best: tuple[float, np.ndarray] | None = None
    pwm = _gev_pwm(m)
    if pwm is not None:
        th, f = _gev_newton(m, np.asarray(pwm, dtype=float))
        if np.isfinite(f):
            best = (f, th)
            if _gev_regular(m, th):
                return float(th[2]), float(th[0]), float(np.exp(th[1]))
    sd = float(m.std()) or 1.0
    s0 = sd * np.sqrt(6) / np.pi  # Gumbel moments: sigma = sd sqrt(6)/pi, mu = mean - 0.5772 sigma
    for xi0 in (0.1, -0.1):
        th0 = np.array([float(m.mean()) - 0.5772 * s0, np.log(s0), xi0])
        th, f = _gev_newton(m, th0)
        # and the vectorised Levenberg-Marquardt of the bootstrap (the former fit) from the
        # same start: an irregular likelihood (xi <= -0.5) has several optima
        r = _gev_fit_rows(m[None, :], th0, 200)[0]
        th_lm = np.array([r[1], np.log(r[2]), r[0]])
        f_lm = float(_gev_nll(m[None, :], th_lm[None, :])[0])
        for cand, fc in ((th, f), (th_lm, f_lm)):
            if best is None or fc < best[0]:
                best = (fc, cand)
    assert best is not None  # for mypy: the Gumbel starts set it
    mu, ls, xi = best[1]
    return float(xi), float(mu), float(np.exp(ls))


def _gev_pwm(m: np.ndarray) -> tuple[float, float, float] | None:
    """The probability-weighted-moment GEV ``(mu, ln sigma, xi)`` (Hosking et al. 1985), or
    None where it is undefined or outside the sample's support (a maximum beyond its bound)."""
    from math import gamma, log

    x = np.sort(m)
    n = x.size
    if n < 3 or x[-1] == x[0]:
        return None
    i = np.arange(n)
    b0 = float(x.mean())
    b1 = float((i * x).sum() / (n * (n - 1)))
    b2 = float((i * (i - 1) * x).sum() / (n * (n - 1) * (n - 2)))
    c = (2 * b1 - b0) / (3 * b2 - b0) - log(2) / log(3)
    k = 7.8590 * c + 2.9554 * c * c  # Hosking's k = -xi
    if not np.isfinite(k) or not -0.99 < k < 5 or abs(k) < 1e-6:
        return None
    g = gamma(1 + k)
    sig = (2 * b1 - b0) * k / (g * (1 - 2.0**-k))
    if not sig > 0:
        return None
    mu = b0 + sig * (g - 1) / k
    th = (mu, log(sig), -k)
    return th if np.isfinite(_gev_nll(m[None, :], np.array([th]))[0]) else None


def _gev_derivs(m: np.ndarray, th: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """GEV negative log-likelihood, gradient and Hessian in ``th = (mu, ln sigma, xi)``.

    With ``z = (x-mu)/sigma``, ``t = 1 + xi z``, ``u = 1/t``, ``L = ln t``, ``w = t^(-1/xi)``
    and ``A = w - 1 - xi``, per value ``n = ln sigma + (1 + 1/xi) L + w`` and
    ``n_mu = A u/sigma``, ``n_lnsigma = 1 + A z u``, ``n_xi = -(1-w) L/xi^2 - A z u/xi``;
    the second derivatives by the chain rule through ``u``, ``w`` and ``A`` (checked
    against differences in the tests). ``|xi| < 1e-6``: the Gumbel limit, xi's derivatives
    the mean of those at ``xi = +-1e-4``. ``inf`` outside the support.
    """
    mu, ls, xi = float(th[0]), float(th[1]), float(th[2])
    s = np.exp(ls)
    z = (m - mu) / s
    n = m.size
    if abs(xi) < 1e-6:  # the Gumbel limit; xi's derivatives from xi = +-1e-4 (centred)
        e = np.exp(-z)
        q = 1.0 - e
        f = float(n * ls + (z + e).sum())
        hp = _gev_derivs(m, np.array([mu, ls, 1e-4]))
        hm = _gev_derivs(m, np.array([mu, ls, -1e-4]))
        g = np.array([-q.sum() / s, n - (z * q).sum(), 0.5 * (hp[1][2] + hm[1][2])])
        H = 0.5 * (hp[2] + hm[2])
        H[0, 0] = e.sum() / s**2
        H[0, 1] = H[1, 0] = (z * e + q).sum() / s
        H[1, 1] = (z * q + z * z * e).sum()
        return f, g, H
    t = 1.0 + xi * z
    if not (t > 0).all():
        return np.inf, np.zeros(3), np.eye(3)
    u = 1.0 / t
    L = np.log(t)
    w = np.exp(-L / xi)
    A = w - 1.0 - xi
    zu = z * u
    wx = w * (L / xi**2 - zu / xi)  # dw/dxi
    c = u * u * (w + xi * A)
    # the per-value terms as rows of one array, summed at once (few numpy calls: a short
    # sample's cost is the calls, not the arithmetic)
    T = np.empty((11, n))
    T[0] = (1.0 + 1.0 / xi) * L + w
    T[1] = A * u
    T[2] = A * zu
    T[3] = (1.0 - w) * L
    T[4] = c
    T[5] = z * c
    T[6] = (wx - 1.0) * u
    T[7] = T[1] * z * u  # A z u^2
    T[8] = T[7] * z  # A z^2 u^2
    T[9] = (wx - 1.0) * zu
    T[10] = wx * L - (1.0 - w) * zu
    S = T.sum(axis=1)
    f = n * ls + S[0]
    g = np.array([S[1] / s, n + S[2], -S[3] / xi**2 - S[2] / xi])
    h02 = (S[6] - S[7]) / s
    h12 = S[9] - S[8]
    h22 = S[10] / xi**2 + 2.0 * S[3] / xi**3 - S[9] / xi + S[8] / xi + S[2] / xi**2
    h01 = (S[5] - S[1]) / s
    H = np.array([[S[4] / s**2, h01, h02], [h01, (z * z * c).sum() - S[2], h12], [h02, h12, h22]])
    return float(f), g, H


def _gev_nll1(m: np.ndarray, th: np.ndarray) -> float:
    """The GEV negative log-likelihood of one sample at ``th = (mu, ln sigma, xi)``; inf
    outside the support (the line search of :func:`_gev_newton`; the Gumbel limit for
    ``|xi| < 1e-7`` as :func:`_gev_nll`)."""
    mu, ls, xi = float(th[0]), float(th[1]), float(th[2])
    z = (m - mu) / np.exp(ls)
    if abs(xi) < 1e-7:
        return float(m.size * ls + (z + np.exp(-z)).sum())
    t = 1.0 + xi * z
    if not (t > 0).all():
        return np.inf
    L = np.log(t)
    f = float(m.size * ls + ((1.0 + 1.0 / xi) * L + np.exp(-L / xi)).sum())
    return f if np.isfinite(f) else np.inf


def _gev_newton(m: np.ndarray, th: np.ndarray, iters: int = 100) -> tuple[np.ndarray, float]:
    """Newton from ``th`` on the analytic gradient and Hessian (:func:`_gev_derivs`), damped
    (Levenberg-Marquardt) where the Hessian is not positive definite or a step does not lower
    the nll; steps clipped to 0.5 as in :func:`_gev_fit_rows`. Returns ``(th, nll)``."""
    f, g, H = _gev_derivs(m, th)
    if not np.isfinite(f):
        return th, np.inf
    eye = np.eye(3)
    lam = 0.0
    for _ in range(iters):
        scale = max(float(np.abs(np.diag(H)).max()), 1e-12)
        accepted = False
        for _ in range(40):  # damping until the step lowers the nll
            try:
                np.linalg.cholesky(H + lam * scale * eye)
                step = -np.linalg.solve(H + lam * scale * eye, g)
            except np.linalg.LinAlgError:
                lam = max(4 * lam, 1e-6)
                continue
            step = np.clip(step, -0.5, 0.5)
            fn = _gev_nll1(m, th + step)
            if fn <= f:
                accepted = True
                break
            lam = max(4 * lam, 1e-6)
            if lam > 1e12:
                break
        if not accepted:
            break
        th = th + step
        gain = f - fn
        f, g, H = _gev_derivs(m, th)
        lam = lam / 10 if lam > 1e-6 else 0.0
        if float(np.abs(step).max()) < 1e-10 or gain <= 1e-14 * max(1.0, abs(f)):
            break
    return th, f


def _gev_regular(m: np.ndarray, th: np.ndarray) -> bool:
    """Whether ``th`` is a regular interior optimum: ``xi > -0.5`` (Smith 1985: the MLE's
    usual properties), the gradient ~ 0 and the Hessian positive definite."""
    f, g, H = _gev_derivs(m, th)
    if not np.isfinite(f) or th[2] <= -0.5 or np.abs(g).max() > 1e-6 * max(1.0, abs(f)):
        return False
    try:
        np.linalg.cholesky(H)
    except np.linalg.LinAlgError:
        return False
    return True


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
