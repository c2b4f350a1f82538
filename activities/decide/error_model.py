"""The forecast error model of docs/methods.md 13 and its fit on an archive.

For an issue ``i`` and a lead of ``l`` steps a synthetic forecast is
``F(i, l) = X(i + l) * exp(b(l) + e(i, l))``: ``X`` the truth, ``b`` the bias (one
number here, the same at every lead) and ``e(i, .)`` a Gaussian AR(1) process in
lead, independent between issues::

    e(i, 0) = s(0) z_0
    e(i, l) = rho e(i, l - 1) + sqrt(1 - rho^2) s(l) z_l
    s(l)    = s0 + s1 * l * dt / 24 h

(``z`` standard normal). The errors are relative (log ratio): ``s0 = 0.15`` is
about 15 % of the value at lead 0. :func:`fit_errors` inverts the model on paired
forecasts and truths (``verify --fit-errors``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from wxops.weather.errors import DataError, InputError

__all__ = ["ErrorModel", "ErrorFit", "parse_error", "draw_errors", "fit_errors", "ERROR_KEYS"]

ERROR_KEYS = ("s0", "s1", "rho", "bias")


@dataclass(frozen=True)
class ErrorModel:
    """Parameters of the log-error model (docs/methods.md 13).

    Attributes
    ----------
    s0 : standard deviation of the log error at lead 0 [-].
    s1 : its growth per day of lead [1/day].
    rho : lag-one (one step) correlation of the error in lead, ``0 <= rho < 1``.
    bias : ``b``, mean log error [-] (``exp(b) - 1`` is the relative bias).
    """

    s0: float = 0.0
    s1: float = 0.0
    rho: float = 0.0
    bias: float = 0.0

    @property
    def zero(self) -> bool:
        """No error at all: the forecast is the truth."""
        return self.s0 == 0 and self.s1 == 0 and self.bias == 0

    def sd(self, leads: np.ndarray, step_h: float) -> np.ndarray:
        """``s(l) = s0 + s1 l dt / 24 h`` at leads ``l`` [steps]."""
        return self.s0 + self.s1 * np.asarray(leads, dtype=float) * step_h / 24.0

    def describe(self) -> str:
        return f"s0={self.s0:g},s1={self.s1:g},rho={self.rho:g},bias={self.bias:g}"

    def as_dict(self) -> dict[str, float]:
        return {k: float(v) for k, v in asdict(self).items()}


def parse_error(text: str, *, option: str = "--error") -> ErrorModel:
    """``"s0=0.15,s1=0.05,rho=0.8,bias=0"`` -> :class:`ErrorModel` (keys may be left out: 0).

    Raises
    ------
    InputError : an unknown key, a value that is not a finite number, ``s0``/``s1`` below 0
        or ``rho`` outside ``[0, 1)``.
    """
    vals: dict[str, float] = {}
    for part in text.split(","):
        if not part.strip():
            continue
        key, eq, num = part.partition("=")
        key = key.strip().lower()
        if key not in ERROR_KEYS or not eq:
            raise InputError(
                f"{option} {text!r}: {part.strip()!r} is not one of "
                f"{', '.join(k + '=NUMBER' for k in ERROR_KEYS)}"
            )
        try:
            v = float(num)
        except ValueError:
            raise InputError(f"{option} {text!r}: {key} must be a number") from None
        if not math.isfinite(v):
            raise InputError(f"{option} {text!r}: {key} must be finite")
        vals[key] = v
    if vals.get("s0", 0.0) < 0 or vals.get("s1", 0.0) < 0:
        raise InputError(f"{option} {text!r}: s0 and s1 must be >= 0")
    if not 0.0 <= vals.get("rho", 0.0) < 1.0:
        raise InputError(f"{option} {text!r}: rho must be in [0, 1)")
    return ErrorModel(**vals)


def draw_errors(
    rng: np.random.Generator, shape: tuple[int, ...], model: ErrorModel, step_h: float
) -> np.ndarray:
    """``e(i, l)`` of the model (without the bias), last axis the lead [steps].

    The AR(1) recursion runs along the last axis as one linear filter
    (``scipy.signal.lfilter``), vectorised over every other axis.
    """
    from scipy.signal import lfilter

    n_lead = shape[-1]
    z = rng.standard_normal(shape)
    if model.s0 == 0 and model.s1 == 0:
        return np.zeros(shape)
    u = z * model.sd(np.arange(n_lead), step_h)
    u[..., 1:] *= math.sqrt(1.0 - model.rho**2)
    if model.rho == 0:
        return u
    return np.asarray(lfilter([1.0], [1.0, -model.rho], u, axis=-1))


@dataclass(frozen=True)
class ErrorFit:
    """A fitted :class:`ErrorModel` with the standard errors of its parameters.

    Attributes
    ----------
    model : the fitted parameters.
    se : their standard errors (``s0``, ``s1`` from the weighted line through ``s(l)``,
        ``rho`` and ``bias`` from their sampling distributions).
    n_pairs : forecast-truth pairs used (both finite and positive).
    n_issues : issues with at least one pair.
    sd_by_lead : the per-lead ``s(l)`` the line was fitted to (NaN where too few pairs).
    """

    model: ErrorModel
    se: dict[str, float]
    n_pairs: int
    n_issues: int
    sd_by_lead: np.ndarray

    def as_dict(self) -> dict[str, object]:
        return {
            **self.model.as_dict(),
            **{f"{k}_se": float(v) for k, v in self.se.items()},
            "n_pairs": self.n_pairs,
            "n_issues": self.n_issues,
        }


def fit_errors(forecast: np.ndarray, truth: np.ndarray, step_h: float) -> ErrorFit:
    """Fit ``(s0, s1, rho, bias)`` to forecasts ``F[i, l]`` and truths ``X[i, l]`` (same shape).

    ``r = ln(F / X)``: ``bias`` is its mean over every pair; ``rho`` the least-squares
    slope of ``r(l + 1) - bias`` on ``r(l) - bias`` (pairs of one issue, the AR(1) coefficient);
    the per-lead variance ``v(l)`` then gives ``s(l)`` by inverting the recursion
    (``s(0)^2 = v(0)``, ``s(l)^2 = (v(l) - rho^2 v(l - 1)) / (1 - rho^2)``) and ``s0``,
    ``s1`` are the least-squares line of ``s(l)`` on ``l dt / 24 h``, weighted by the
    pairs per lead. Rows are issues, columns leads [steps]; NaN marks a missing pair.

    Raises
    ------
    DataError : fewer than 3 leads or 30 pairs to fit on.
    """
    f = np.asarray(forecast, dtype=float)
    x = np.asarray(truth, dtype=float)
    if f.shape != x.shape or f.ndim != 2:
        raise DataError(
            "fit_errors: forecast and truth must be arrays of the same (issue, lead) shape"
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.log(f / x)
    ok = np.isfinite(r)
    n_pairs = int(ok.sum())
    n_lead = f.shape[1]
    if n_pairs < 30 or n_lead < 3:
        raise DataError(
            f"fit_errors: {n_pairs} usable forecast-truth pairs over {n_lead} leads "
            "(need at least 30 pairs and 3 leads, forecast and truth both > 0)"
        )
    bias = float(r[ok].mean())
    d = np.where(ok, r - bias, np.nan)
    both = ok[:, 1:] & ok[:, :-1]
    a, b = d[:, :-1][both], d[:, 1:][both]
    # the AR(1) slope: e(l + 1) = rho e(l) + innovation, whatever s(l) does
    rho_hat = float(np.sum(a * b) / np.sum(a * a))
    rho = float(np.clip(rho_hat, 0.0, 0.999))
    resid_ar = b - rho_hat * a
    rho_se = float(np.sqrt(np.sum(resid_ar**2) / max(a.size - 1, 1) / np.sum(a * a)))
    cnt = ok.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        v = np.nansum(d * d, axis=0) / cnt
    v = np.where(cnt >= 2, v, np.nan)
    s2 = np.empty(n_lead)
    s2[0] = v[0]
    s2[1:] = (v[1:] - rho**2 * v[:-1]) / (1.0 - rho**2)
    s = np.sqrt(np.clip(s2, 0.0, None))
    lx = np.arange(n_lead) * step_h / 24.0
    good = np.isfinite(s)
    w = cnt[good].astype(float)
    A = np.column_stack([np.ones(good.sum()), lx[good]])
    W = np.sqrt(w)[:, None]
    coef, *_ = np.linalg.lstsq(A * W, s[good] * W[:, 0], rcond=None)
    s0, s1 = float(coef[0]), float(coef[1])
    resid = s[good] - A @ coef
    dof = max(int(good.sum()) - 2, 1)
    sig2 = float(np.sum(w * resid**2) / dof) if good.sum() > 2 else 0.0
    # each s(l) estimate has sampling variance ~ s^2 / (2 n_l): a floor for the line's errors
    sig2 = max(sig2, float(np.sum(w * (s[good] ** 2 / (2 * w))) / dof))
    cov = sig2 * np.linalg.pinv((A * W).T @ (A * W))
    n_iss = int(ok.any(axis=1).sum())
    var0 = float(np.nanmean(v))
    # the bias of autocorrelated errors: each issue's leads count about (1 + rho)/(1 - rho) times less
    n_eff = max(n_pairs * (1 - rho) / (1 + rho), 1.0)
    se = {
        "s0": float(math.sqrt(max(cov[0, 0], 0.0))),
        "s1": float(math.sqrt(max(cov[1, 1], 0.0))),
        "rho": rho_se,
        "bias": float(math.sqrt(var0 / n_eff)),
    }
    model = ErrorModel(s0=max(s0, 0.0), s1=max(s1, 0.0), rho=rho, bias=bias)
    return ErrorFit(model=model, se=se, n_pairs=n_pairs, n_issues=n_iss, sd_by_lead=s)
