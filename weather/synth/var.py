"""The vector autoregression on the normal scores (docs/methods.md 14): fit, order, simulation.

``z_t = c + A_1 z_{t-1} + ... + A_p z_{t-p} + e_t``, ``e_t`` with covariance ``Sigma``. Fitted
by least squares (statsmodels' ``VAR`` on one stretch; the same normal equations pooled over
several gap-free stretches), the order by BIC up to a stated maximum on a common sample (as
``VAR.select_order``). Simulation sums the process's moving average by FFT convolution
(compiled code, no Python loop over time steps), carried from block to block by the last
innovations.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from wxops.weather.errors import DataError

__all__ = ["VarFit", "fit_var", "select_order", "VarSimulator", "simulate_loop"]


@dataclass(frozen=True)
class VarFit:
    """A fitted VAR(p).

    Attributes
    ----------
    intercept : ``c``, shape ``(k,)``.
    coefs : ``A_1..A_p``, shape ``(p, k, k)``.
    sigma : innovation covariance (least-squares, divided by ``n - k p - 1``), ``(k, k)``.
    stderr : standard errors of ``coefs``, shape ``(p, k, k)``.
    nobs : equations the fit used (steps with ``p`` predecessors in their stretch).
    bic : BIC per tried order (common sample), ``{order: value}``.
    residuals : the fit's residuals, shape ``(nobs, k)`` (resampled innovations).
    """

    intercept: np.ndarray
    coefs: np.ndarray
    sigma: np.ndarray
    stderr: np.ndarray
    nobs: int
    bic: dict[int, float]
    residuals: np.ndarray

    @property
    def order(self) -> int:
        return int(self.coefs.shape[0])

    @property
    def k(self) -> int:
        return int(self.intercept.shape[0])

    def companion(self) -> np.ndarray:
        """The ``k p x k p`` companion matrix."""
        k, p = self.k, self.order
        c = np.zeros((k * p, k * p))
        c[:k, :] = np.concatenate(list(self.coefs), axis=1)
        if p > 1:
            c[k:, :-k] = np.eye(k * (p - 1))
        return c

    def is_stable(self) -> bool:
        return bool(np.all(np.abs(np.linalg.eigvals(self.companion())) < 1.0))

    def mean(self) -> np.ndarray:
        """The process mean ``(I - sum A_i)^-1 c``."""
        return np.asarray(np.linalg.solve(np.eye(self.k) - self.coefs.sum(axis=0), self.intercept))

    def to_dict(self) -> dict[str, Any]:
        return {
            "order": self.order,
            "intercept": self.intercept.tolist(),
            "coefs": self.coefs.tolist(),
            "sigma": self.sigma.tolist(),
            "stderr": self.stderr.tolist(),
            "nobs": self.nobs,
            "bic": {str(p): v for p, v in self.bic.items()},
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any], residuals: np.ndarray | None = None) -> VarFit:
        k = len(d["intercept"])
        return cls(
            intercept=np.asarray(d["intercept"], dtype=float),
            coefs=np.asarray(d["coefs"], dtype=float).reshape(int(d["order"]), k, k),
            sigma=np.asarray(d["sigma"], dtype=float),
            stderr=np.asarray(d["stderr"], dtype=float).reshape(int(d["order"]), k, k),
            nobs=int(d["nobs"]),
            bic={int(p): float(v) for p, v in d["bic"].items()},
            residuals=np.zeros((0, k)) if residuals is None else residuals,
        )


def _design(stretches: Sequence[np.ndarray], p: int, skip: int) -> tuple[np.ndarray, np.ndarray]:
    """Stacked ``Y`` (rows t >= skip of each stretch) and ``Z = [1, z_{t-1}, ..., z_{t-p}]``."""
    ys, zs = [], []
    for s in stretches:
        n = s.shape[0]
        if n <= skip:
            continue
        ys.append(s[skip:])
        lags = [s[skip - j : n - j] for j in range(1, p + 1)]
        zs.append(np.column_stack([np.ones(n - skip), *lags]))
    if not ys:
        raise DataError("no gap-free stretch is long enough to fit the VAR")
    return np.concatenate(ys), np.concatenate(zs)


def _ols(y: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    zz = z.T @ z
    b = np.linalg.solve(zz, z.T @ y)  # (1 + k p, k)
    resid = y - z @ b
    return b, resid, zz


def select_order(stretches: Sequence[np.ndarray], max_order: int) -> dict[int, float]:
    """BIC of VAR(p), p = 1..max_order, on the common sample (each stretch from step max_order).

    ``BIC = ln det Sigma_mle + ln(n) / n * (p k^2 + k)`` (statsmodels' ``VAR.select_order``). The
    normal equations of every order are the leading blocks of the largest order's, formed once.
    """
    out: dict[int, float] = {}
    k = stretches[0].shape[1]
    y, z = _design(stretches, max_order, max_order)
    n = y.shape[0]
    zz, zy, yy = z.T @ z, z.T @ y, y.T @ y
    for p in range(1, max_order + 1):
        m = 1 + k * p
        b = np.linalg.solve(zz[:m, :m], zy[:m])
        _, logdet = np.linalg.slogdet((yy - zy[:m].T @ b) / n)
        out[p] = float(logdet + np.log(n) / n * (p * k * k + k))
    return out


def fit_var(stretches: Sequence[np.ndarray], max_order: int, order: int | None = None) -> VarFit:
    """Fit the VAR on gap-free stretches of scores (each ``(n_i, k)``), order by BIC.

    One stretch is fitted by statsmodels' ``VAR`` itself; several by the same least-squares
    equations stacked over the stretches (each stretch's first ``p`` steps are its initial
    values).
    """
    bic = select_order(stretches, max_order)
    p = order if order is not None else min(bic, key=lambda q: bic[q])
    k = stretches[0].shape[1]
    if len(stretches) == 1:
        from statsmodels.tsa.vector_ar.var_model import VAR  # = statsmodels.tsa.api.VAR

        res = VAR(stretches[0]).fit(p, trend="c")
        intercept = np.asarray(res.intercept, dtype=float)
        coefs = np.asarray(res.coefs, dtype=float)
        sigma = np.asarray(res.sigma_u, dtype=float)
        # statsmodels' stderr (sqrt of the diagonal of inv(Z'Z) kron Sigma), without forming the
        # Kronecker product
        z = np.asarray(res.endog_lagged, dtype=float)
        var_b = np.outer(np.diag(np.linalg.inv(z.T @ z)), np.diag(sigma))
        stderr = np.sqrt(var_b[1:]).reshape(p, k, k).transpose(0, 2, 1)
        resid = np.asarray(res.resid, dtype=float)
        nobs = int(res.nobs)
    else:
        y, z = _design(stretches, p, p)
        b, resid, zz = _ols(y, z)
        nobs = y.shape[0]
        dof = nobs - z.shape[1]
        sigma = resid.T @ resid / dof
        intercept = b[0]
        coefs = b[1:].reshape(p, k, k).transpose(0, 2, 1)  # A_j[i, l]: effect of z_l on z_i
        var_b = np.outer(np.diag(np.linalg.inv(zz)), np.diag(sigma))  # (1 + k p, k)
        stderr = np.sqrt(var_b[1:]).reshape(p, k, k).transpose(0, 2, 1)
    return VarFit(intercept, coefs, sigma, stderr, nobs, bic, resid)


class VarSimulator:
    """Runs a VAR from innovations, block after block, as its moving average (an FFT convolution).

    ``z_t = mean + sum_j Psi_j e_{t-j}`` with ``Psi_0 = I``, ``Psi_j = sum_i A_i Psi_{j-i}``
    (Lutkepohl 2005, 2.1.2), summed up to the lag ``J`` where the largest root's power
    ``|lambda|^J`` is below ``1e-13`` (so the truncation is below rounding). Each block is one
    real FFT per variable and one product per pair of variables (no Python loop over time
    steps); the last ``J - 1`` innovations carry the process into the next block, so blocks join
    into one continuous realisation. Starts from zero deviations (the process mean), as
    :func:`simulate_loop`.
    """

    def __init__(self, fit: VarFit, *, tol: float = 1e-13, max_lags: int = 400_000):
        lam = np.linalg.eigvals(fit.companion())
        rho = float(np.abs(lam).max()) if lam.size else 0.0
        if rho >= 1.0:
            raise DataError(f"the fitted VAR({fit.order}) is not stable (largest root {rho:.4f})")
        lags = int(np.ceil(np.log(tol) / np.log(max(rho, 1e-3)))) + fit.order + 1
        if lags > max_lags:
            raise DataError(
                f"the fitted VAR({fit.order}) has a root of {rho:.6f}: its memory ({lags} steps) "
                f"is too long to simulate (at most {max_lags})"
            )
        self.k = fit.k
        self.mean = fit.mean()
        self.psi = _ma_coefficients(fit.coefs, lags)  # (J, k, k)
        self.history = np.zeros((lags - 1, fit.k))
        self._fft: dict[int, np.ndarray] = {}

    @property
    def lags(self) -> int:
        return int(self.psi.shape[0])

    def _psi_fft(self, nfft: int) -> np.ndarray:
        if nfft not in self._fft:
            from scipy import fft

            self._fft = {nfft: fft.rfft(self.psi, n=nfft, axis=0)}  # (nfft/2+1, k, k)
        return self._fft[nfft]

    def run(self, e: np.ndarray) -> np.ndarray:
        """The next ``len(e)`` steps driven by innovations ``e`` (``(n, k)``)."""
        from scipy import fft

        m = e.shape[0]
        ext = np.concatenate([self.history, e])  # (J - 1 + m, k)
        nfft = fft.next_fast_len(ext.shape[0], real=True)
        ef = fft.rfft(ext, n=nfft, axis=0)  # (f, k)
        zf = np.einsum("fil,fl->fi", self._psi_fft(nfft), ef)
        z = fft.irfft(zf, n=nfft, axis=0)[self.lags - 1 : self.lags - 1 + m]
        self.history = ext[ext.shape[0] - (self.lags - 1) :].copy()
        return np.asarray(z + self.mean)


def _ma_coefficients(coefs: np.ndarray, lags: int) -> np.ndarray:
    """``Psi_0 .. Psi_{lags-1}`` of a VAR: the companion matrix's powers, top-left block.

    ``Psi_j = J C^j J'`` (Lutkepohl 2005, 2.1.2), computed by doubling: the powers ``C^1 .. C^L``
    are filled in blocks ``C^{L+1..2L} = C^{1..L} C^L`` (about ``log2(lags)`` matrix products of
    the stack), never a Python loop over the lags.
    """
    p, k, _ = coefs.shape
    c = np.zeros((k * p, k * p))
    c[:k, :] = np.concatenate(list(coefs), axis=1)
    if p > 1:
        c[k:, :-k] = np.eye(k * (p - 1))
    top = np.zeros((lags, k, k * p))  # J C^j
    top[0, :, :k] = np.eye(k)
    have = 1
    power = c.copy()  # C^have
    while have < lags:
        n = min(have, lags - have)
        top[have : have + n] = top[:n] @ power
        power = power @ power
        have += n
    return np.ascontiguousarray(top[:, :, :k])


def simulate_loop(fit: VarFit, e: np.ndarray) -> np.ndarray:
    """Plain step-by-step VAR recursion from zero deviations (the tests' reference)."""
    n, k = e.shape
    p = fit.order
    mean = fit.mean()
    dev = np.zeros((n + p, k))
    for t in range(n):
        x = e[t].copy()
        for j in range(p):
            x += fit.coefs[j] @ dev[p + t - 1 - j]
        dev[p + t] = x
    return dev[p:] + mean
