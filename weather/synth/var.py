"""The vector autoregression on the normal scores (docs/methods.md 14): fit, order, simulation.

``z_t = c + A_1 z_{t-1} + ... + A_p z_{t-p} + e_t``, ``e_t`` with covariance ``Sigma``. Fitted
by least squares (statsmodels' ``VAR`` on one stretch; the same normal equations pooled over
several gap-free stretches), the order by BIC up to a stated maximum on a common sample (as
``VAR.select_order``). Simulation diagonalises the companion matrix, so that each of its ``k p``
modes is a first-order recursion run by :func:`scipy.signal.lfilter` (compiled code, no Python
loop over time steps), carried from block to block by its state.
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

    ``BIC = ln det Sigma_mle + ln(n) / n * p k^2`` (statsmodels' ``VAR.select_order``). The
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
        out[p] = float(logdet + np.log(n) / n * p * k * k)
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
    """Runs a VAR from innovations, block after block, through its companion matrix's modes.

    ``s_t = C s_{t-1} + B e_t`` with ``C = V diag(lambda) V^-1``: the modes
    ``w = V^-1 s`` follow ``w_t = lambda w_{t-1} + (V^-1 B) e_t``, one
    :func:`scipy.signal.lfilter` each, and ``z_t = mean + (V w_t)[:k]``.
    """

    def __init__(self, fit: VarFit):
        c = fit.companion()
        lam, v = np.linalg.eig(c)
        if np.any(np.abs(lam) >= 1.0):
            raise DataError(
                f"the fitted VAR({fit.order}) is not stable (largest root {np.abs(lam).max():.4f})"
            )
        self.k = fit.k
        self.lam = lam
        self.v_top = v[: fit.k, :]  # (k, kp)
        self.b_in = np.linalg.inv(v)[:, : fit.k]  # (kp, k)
        self.mean = fit.mean()
        self.state = np.zeros(lam.shape[0], dtype=complex)

    def run(self, e: np.ndarray) -> np.ndarray:
        """The next ``len(e)`` steps driven by innovations ``e`` (``(n, k)``)."""
        from scipy.signal import lfilter

        u = e @ self.b_in.T  # (n, kp) complex
        w = np.empty_like(u)
        for i, lam in enumerate(self.lam):  # a loop over the k p modes, not over time steps
            w[:, i], _ = lfilter([1.0], [1.0, -lam], u[:, i], zi=[lam * self.state[i]])
        self.state = w[-1].copy()
        return np.asarray((w @ self.v_top.T).real + self.mean)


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
