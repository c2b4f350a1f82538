"""2-parameter Weibull fits of event durations and the RP's derived quantities.

``F(t) = 1 - exp(-(t/tc)^beta)``, scale ``tc`` [h], shape ``beta``
(RP-H103 8.5.2.2, docs/methods.md 2.1). Fits:

- ``mle``: maximum likelihood, location fixed at 0 (the RP default). The shape
  solves the profile equation ``1/b + mean(ln t) - sum(t^b ln t)/sum(t^b) = 0``
  (Newton with the analytic derivative, brentq as the safeguard); then
  ``tc = (mean t^b)^(1/b)``.
- ``lsq``: least squares of ``ln(-ln(1-F_i))`` on ``ln t_i`` with Bernard's
  median ranks ``F_i = (i - 0.3)/(n + 0.4)`` (the Weibull plot).
- ``censored``: right-censored MLE (docs/methods.md 2.2): complete durations
  contribute the density, censored ones the survival ``exp(-(t/tc)^b)``
  ("at least this long"). Profile: ``tc^b = sum_all t^b / r`` with ``r`` the
  number of complete events, and
  ``r/b + sum_complete ln t - r sum_all(t^b ln t)/sum_all t^b = 0``.

Goodness of fit: the Kolmogorov-Smirnov statistic of the complete durations
against the fitted CDF, judged against the 5 % critical value
``ks_critical = 1.36/sqrt(n)`` (large-n asymptote; docs/methods.md 10): a fit with
``ks > ks_critical`` is ``supported = False``, the case of RP-H103 8.5.2.3's
"unless data indicate otherwise". Durations in samples mode are multiples of
``dt``, so KS is inflated by the ties; the critical value ignores that, and
the parameters being fitted makes it conservative the other way: treat a
flag near the limit as a prompt to look at the Weibull plot, not a verdict.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize, special

from wxops.weather.choices import WEIBULL_METHODS as METHODS  # defined once, light for the CLI
from wxops.weather.errors import DataError, InputError

__all__ = [
    "METHODS",
    "WeibullFit",
    "duration_functions",
    "fit_weibull",
    "graham_fit",
    "ks_critical",
    "ks_statistic",
    "lambda_fraction",
    "tau_c_from_fhs",
    "tau_c_graham",
    "weibull_mean",
]


@dataclass(frozen=True)
class WeibullFit:
    """A fitted 2-parameter Weibull: ``scale_h`` (tc) [h], ``shape`` (beta), KS statistic."""

    scale_h: float
    shape: float
    ks: float
    method: str
    n: int
    n_censored: int = 0

    @property
    def ks_critical(self) -> float:
        """5 % Kolmogorov-Smirnov critical value ``1.36/sqrt(n)`` (n complete events)."""
        return ks_critical(self.n)

    @property
    def supported(self) -> bool:
        """False when ``ks > ks_critical``: the data indicate otherwise (RP-H103 8.5.2.3)."""
        return bool(self.ks <= self.ks_critical)

    @property
    def mean_h(self) -> float:
        """``tau = tc * Gamma(1/beta + 1)`` [h] (8.5.2.3)."""
        return weibull_mean(self.scale_h, self.shape)

    def cdf(self, t):
        return 1.0 - np.exp(-((np.asarray(t, dtype=float) / self.scale_h) ** self.shape))

    def as_dict(self) -> dict:
        return {
            "scale_h": self.scale_h,
            "shape": self.shape,
            "ks": self.ks,
            "ks_critical": self.ks_critical,
            "supported": self.supported,
            "method": self.method,
            "n": self.n,
            "n_censored": self.n_censored,
        }


def weibull_mean(scale_h: float, shape: float) -> float:
    """Mean duration ``tc * Gamma(1/beta + 1)`` [h], RP-H103 8.5.2.3."""
    return float(scale_h * special.gamma(1.0 / shape + 1.0))


def ks_critical(n: int) -> float:
    """5 % Kolmogorov-Smirnov critical value, large-n form ``1.36/sqrt(n)`` (docs/methods.md 10).

    (``1.36 ~ sqrt(-ln(0.025)/2)``.) NaN for ``n < 1``.
    """
    if n < 1:
        return float("nan")
    return float(1.36 / np.sqrt(n))


def ks_statistic(t: np.ndarray, scale_h: float, shape: float) -> float:
    """Kolmogorov-Smirnov distance of the sample ``t`` to the Weibull CDF."""
    t = np.sort(np.asarray(t, dtype=float))
    n = t.size
    F = 1.0 - np.exp(-((t / scale_h) ** shape))
    i = np.arange(1, n + 1)
    return float(max(np.max(i / n - F), np.max(F - (i - 1) / n)))


def _profile_root(g, lo=1e-3, hi=50.0) -> float:
    glo, ghi = g(lo), g(hi)
    k = 0
    while glo * ghi > 0 and k < 20:  # widen: g is decreasing in b
        lo, hi = lo / 2, hi * 2
        glo, ghi = g(lo), g(hi)
        k += 1
    if glo * ghi > 0:
        raise DataError("Weibull shape equation has no root (degenerate durations)")
    return float(optimize.brentq(g, lo, hi, xtol=1e-12, rtol=1e-12, maxiter=500))


def _mle(t: np.ndarray, c: np.ndarray) -> tuple[float, float]:
    """Right-censored Weibull MLE (c = censored flags; all False = plain MLE)."""
    x = t / np.max(t)  # scale-free: improves conditioning, undone below
    lx = np.log(x)
    r = int((~c).sum())
    s_unc = lx[~c].sum()

    def g(b):
        w = np.exp(b * lx)
        return r / b + s_unc - r * np.dot(w, lx) / w.sum()

    b = _newton(lx, r, s_unc)
    if b is None:  # safeguard: bracketing root finder
        b = _profile_root(g)
    scale = (np.sum(np.exp(b * lx)) / r) ** (1.0 / b) * np.max(t)
    return float(scale), b


def _newton(lx: np.ndarray, r: int, s_unc: float) -> float | None:
    """Newton iterations on the profile equation (analytic derivative); None if it fails.

    ``g(b) = r/b + s_unc - r S1/S0``, ``g'(b) = -r/b^2 - r (S2 S0 - S1^2)/S0^2`` with
    ``Sk = sum exp(b lx) lx^k``; g is decreasing, so Newton from the moment
    estimate ``1.28/std(ln t)`` converges in a few steps.
    """
    sd = lx.std()
    if not np.isfinite(sd) or sd == 0:
        return None
    b = 1.2825 / sd
    lx2 = lx * lx
    for _ in range(50):
        w = np.exp(b * lx)
        s0, s1, s2 = w.sum(), np.dot(w, lx), np.dot(w, lx2)
        g = r / b + s_unc - r * s1 / s0
        dg = -r / b**2 - r * (s2 * s0 - s1 * s1) / s0**2
        step = g / dg
        nb = b - step
        if not np.isfinite(nb) or nb <= 0:
            nb = b / 2 if step > 0 else b * 2
        if abs(nb - b) <= 1e-12 * b:
            return float(nb)
        b = nb
    return None


def _lsq(t: np.ndarray) -> tuple[float, float]:
    ts = np.sort(t)
    n = ts.size
    F = (np.arange(1, n + 1) - 0.3) / (n + 0.4)
    x, y = np.log(ts), np.log(-np.log1p(-F))
    if np.ptp(x) == 0:
        raise DataError("least-squares Weibull fit needs durations that are not all equal")
    b, a = np.polyfit(x, y, 1)  # y = b ln t - b ln tc
    return float(np.exp(-a / b)), float(b)


def fit_weibull(durations_h, censored=None, *, method: str = "mle") -> WeibullFit:
    """Fit a 2-parameter Weibull (location 0) to durations [h] (RP-H103 8.5.2.2, docs/methods.md 2.1-2.2).

    Parameters
    ----------
    durations_h : event durations [h], > 0.
    censored : bool flags, True for censored events (used by ``method="censored"``
        only; the other methods use the complete events alone).
    method : ``mle`` | ``lsq`` | ``censored``.

    Raises
    ------
    DataError : fewer than 2 complete events, or all durations equal (no shape).
    """
    if method not in METHODS:
        raise InputError(f"Weibull method {method!r}: choose one of {', '.join(METHODS)}")
    t = np.asarray(durations_h, dtype=float)
    c = np.zeros(t.shape, bool) if censored is None else np.asarray(censored, dtype=bool)
    keep = t > 0
    t, c = t[keep], c[keep]
    if method != "censored":
        t, c = t[~c], c[~c]
    tu = t[~c]
    if tu.size < 2:
        raise DataError(f"a Weibull fit needs at least 2 complete events, got {tu.size}")
    if method == "lsq":
        scale, shape = _lsq(tu)
    else:
        if np.ptp(t) == 0:
            raise DataError("all durations are equal: the Weibull shape is undefined")
        scale, shape = _mle(t, c)
    return WeibullFit(
        scale, shape, ks_statistic(tu, scale, shape), method, int(tu.size), int(c.sum())
    )


# ------------------------------------------------------------- 8.5.2.4 - 8.5.2.6
def _partial_mean(t_prime, scale_h, shape):
    """``integral_0^t' t dF(t)`` for the Weibull [h] (closed form, lower incomplete gamma)."""
    a = 1.0 / shape + 1.0
    z = (np.asarray(t_prime, dtype=float) / scale_h) ** shape
    return scale_h * special.gamma(a) * special.gammainc(a, z)


def lambda_fraction(t_prime, scale_h: float, shape: float):
    """``lambda(t') = int_0^t' t dF / int_0^inf t dF`` (RP-H103 8.5.2.5).

    The fraction of calm time spent in calms shorter than ``t'``.
    """
    a = 1.0 / shape + 1.0
    return special.gammainc(a, (np.asarray(t_prime, dtype=float) / scale_h) ** shape)


def duration_functions(
    durations_h, t_prime_h, *, fit: WeibullFit | None, p_calm: float, n_calm: int
) -> dict:
    """The functions of RP-H103 8.5.2.5-8.5.2.6 at ``t'``, fitted and empirical side by side.

    Parameters
    ----------
    durations_h : complete calm durations [h].
    t_prime_h : ``t'`` [h], > 0.
    fit : Weibull fit of the calm durations; None (too few events) gives NaN fitted values.
    p_calm : ``F_Hs(Hs')``, fraction of time the criterion holds.
    n_calm : ``Nc``.

    Returns
    -------
    dict with ``lambda``, ``p_calm_longer`` = ``F_Hs(Hs') (1 - lambda)``,
    ``n_shorter`` = ``F(t') Nc``, ``tau_shorter_h`` = ``int_0^t' t dF / F(t')``, each
    as ``*_fit`` and ``*_emp`` (empirical: from the durations, ``t < t'``).
    """
    t = np.asarray(durations_h, dtype=float)
    tp = float(t_prime_h)
    if not np.isfinite(tp) or tp <= 0:
        raise InputError(f"t' = {t_prime_h!r} h must be a positive number of hours")
    nan = float("nan")
    if fit is not None:
        lam = float(lambda_fraction(tp, fit.scale_h, fit.shape))
        F = float(fit.cdf(tp))
        pm = float(_partial_mean(tp, fit.scale_h, fit.shape))
    else:
        lam = F = pm = nan
    short = t[t < tp]
    lam_e = float(short.sum() / t.sum()) if t.size else nan
    return {
        "t_prime_h": tp,
        "lambda_fit": lam,
        "lambda_emp": lam_e,
        "p_calm_longer_fit": p_calm * (1.0 - lam),
        "p_calm_longer_emp": p_calm * (1.0 - lam_e),
        "n_shorter_fit": F * n_calm,
        "n_shorter_emp": int(short.size),
        "tau_shorter_h_fit": pm / F if F > 0 else nan,
        "tau_shorter_h_emp": float(short.mean()) if short.size else nan,
    }


def tau_c_from_fhs(t_tot_h: float, f_hs: float, n_calm: int) -> float:
    """``tau_c(h) ~= Ttot F_Hs(h) / Nc`` [h] (RP-H103 8.5.2.4)."""
    return t_tot_h * f_hs / n_calm if n_calm else float("nan")


def tau_c_graham(f_hs, a_h: float = 20.0, beta: float = 1.3):
    """``tau_c(h) ~= A (-ln F_Hs(h))^(-1/beta)`` [h] (RP-H103 8.5.2.4).

    Defaults: the RP's North Sea values A = 20 h, beta = 1.3.
    """
    return a_h * (-np.log(np.asarray(f_hs, dtype=float))) ** (-1.0 / beta)


def graham_fit(f_hs, tau_c_h) -> tuple[float, float]:
    """Site ``A`` [h] and ``beta`` by regressing ``ln tau_c`` on ``ln(-ln F_Hs)`` (docs/methods.md 2.3).

    ``ln tau_c = ln A - (1/beta) ln(-ln F)``; needs >= 2 thresholds with
    ``0 < F < 1`` and finite ``tau_c``. Returns ``(nan, nan)`` otherwise.
    """
    f = np.asarray(f_hs, dtype=float)
    tau = np.asarray(tau_c_h, dtype=float)
    ok = (f > 0) & (f < 1) & np.isfinite(tau) & (tau > 0)
    if ok.sum() < 2 or np.ptp(f[ok]) == 0:
        return float("nan"), float("nan")
    slope, icpt = np.polyfit(np.log(-np.log(f[ok])), np.log(tau[ok]), 1)
    if slope >= 0:
        return float("nan"), float("nan")
    return float(np.exp(icpt)), float(-1.0 / slope)
