"""Wave spectra, spectral moments, period relations and largest-wave statistics.

RP-H103 2.2.6-2.2.8 and 4.3.2, as restated in METHODS 4. Frequencies are
angular ``w`` [rad/s], spectral densities ``S(w)`` [m^2 s/rad], heights [m],
periods [s].
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "G",
    "pierson_moskowitz",
    "jonswap",
    "jonswap_normalisation",
    "spectrum",
    "default_omega",
    "spectral_moment",
    "moments",
    "hs_from_moments",
    "tz_from_moments",
    "t1_from_moments",
    "tz_over_tp",
    "t1_over_tp",
    "tp_from_tz",
    "tz_from_tp",
    "tp_from_t1",
    "default_gamma",
    "tp_from_tz_auto_gamma",
    "hmax_most_probable",
    "hmax_median",
    "hmax_expected",
    "hmax_fractile",
    "n_waves",
    "tz_range",
    "cos_n_spreading",
]

G = 9.81
"""Acceleration of gravity used throughout [m/s^2] (RP-H103 4.3.2.1 uses 9.81)."""

_PM_GAMMA = 1.0


def pierson_moskowitz(omega: np.ndarray, hs_m: float, tp_s: float) -> np.ndarray:
    """Pierson-Moskowitz spectrum, RP-H103 2.2.6.1 [m^2 s/rad].

    ``S(w) = 5/16 Hs^2 wp^4 w^-5 exp(-5/4 (w/wp)^-4)``, ``wp = 2 pi / Tp``.
    ``S(0) = 0``.
    """
    w = np.asarray(omega, dtype=float)
    wp = 2.0 * np.pi / tp_s
    out = np.zeros_like(w)
    pos = w > 0
    wr = w[pos]
    out[pos] = 5.0 / 16.0 * hs_m**2 * wp**4 * wr**-5 * np.exp(-1.25 * (wr / wp) ** -4)
    return out


def jonswap_normalisation(gamma: float | np.ndarray) -> float | np.ndarray:
    """``A_gamma = 1 - 0.287 ln(gamma)``, RP-H103 2.2.6.2 [-]."""
    return 1.0 - 0.287 * np.log(gamma)


def jonswap(omega: np.ndarray, hs_m: float, tp_s: float, gamma: float = 3.3) -> np.ndarray:
    """JONSWAP spectrum, RP-H103 2.2.6.2 [m^2 s/rad].

    ``S_J = A_g S_PM gamma^exp(-0.5 ((w - wp)/(sigma wp))^2)`` with
    ``sigma = 0.07`` for ``w <= wp`` and ``0.09`` above. ``gamma = 1`` gives PM.
    The normalisation ``A_g`` makes ``Hs = 4 sqrt(m0)`` hold within about 1 %
    for ``1 <= gamma < 7`` (it is an approximation: tests measure it).
    """
    if not gamma >= 1.0:
        raise ValueError(f"JONSWAP gamma must be >= 1, got {gamma}")
    w = np.asarray(omega, dtype=float)
    wp = 2.0 * np.pi / tp_s
    sigma = np.where(w <= wp, 0.07, 0.09)
    peak = gamma ** np.exp(-0.5 * ((w - wp) / (sigma * wp)) ** 2)
    return jonswap_normalisation(gamma) * pierson_moskowitz(w, hs_m, tp_s) * peak


def spectrum(omega: np.ndarray, hs_m: float, tp_s: float, gamma: float | None = None) -> np.ndarray:
    """PM when ``gamma`` is None or 1, JONSWAP otherwise [m^2 s/rad]."""
    if gamma is None or gamma == _PM_GAMMA:
        return pierson_moskowitz(omega, hs_m, tp_s)
    return jonswap(omega, hs_m, tp_s, gamma)


def default_omega(tp_s: float, n: int = 4000, upper_factor: float = 30.0) -> np.ndarray:
    """A frequency grid fine enough for moments up to order 2 [rad/s].

    From ``0.1 wp`` (where ``S`` is ~1e-4000 of its peak) to ``upper_factor wp``;
    the tail above contributes ``~wp^4 / (4 w^4)`` relative to ``m0`` for ``m2``
    (below 1e-6 at the default), which :func:`spectral_moment` adds analytically.
    """
    wp = 2.0 * np.pi / tp_s
    return np.linspace(0.1 * wp, upper_factor * wp, n)


def spectral_moment(omega: np.ndarray, s: np.ndarray, n: int, *, tail: bool = True) -> float:
    """``m_n = integral w^n S(w) dw`` by the trapezoidal rule, RP-H103 2.2.6.3.

    With ``tail`` the ``w^-5`` tail beyond the last frequency is added in closed
    form (``S`` behaves as ``S_end (w/w_end)^-5`` there), valid for ``n < 4``.
    """
    w = np.asarray(omega, dtype=float)
    s = np.asarray(s, dtype=float)
    m = float(np.trapezoid(w**n * s, w))
    if tail and n < 4 and w[-1] > 0:
        m += s[-1] * w[-1] ** (n + 1) / (4.0 - n)
    return m


def moments(omega: np.ndarray, s: np.ndarray, orders: tuple[int, ...] = (0, 1, 2)) -> dict[int, float]:
    """Spectral moments ``{n: m_n}``."""
    return {n: spectral_moment(omega, s, n) for n in orders}


def hs_from_moments(m0: float | np.ndarray) -> float | np.ndarray:
    """``Hs = 4 sqrt(m0)``, RP-H103 2.2.6.5 [m]."""
    return 4.0 * np.sqrt(m0)


def tz_from_moments(m0: float, m2: float) -> float:
    """Zero-up-crossing period ``Tz = 2 pi sqrt(m0/m2)``, RP-H103 2.2.6.5 [s]."""
    return 2.0 * math.pi * math.sqrt(m0 / m2)


def t1_from_moments(m0: float, m1: float) -> float:
    """Mean period ``T1 = 2 pi m0/m1``, RP-H103 2.2.6.5 [s]."""
    return 2.0 * math.pi * m0 / m1


def _gamma_array(gamma: float | np.ndarray | None) -> np.ndarray:
    g = np.asarray(_PM_GAMMA if gamma is None else gamma, dtype=float)
    return g


def tz_over_tp(gamma: float | np.ndarray | None = None) -> float | np.ndarray:
    """``Tz/Tp`` for JONSWAP, RP-H103 2.2.6.8, valid ``1 <= gamma < 7`` [-].

    ``0.6673 + 0.05037 g - 0.006230 g^2 + 0.0003341 g^3``; ``None`` = PM (gamma 1).
    """
    g = _gamma_array(gamma)
    r = 0.6673 + 0.05037 * g - 0.006230 * g**2 + 0.0003341 * g**3
    return float(r) if r.ndim == 0 else r


def t1_over_tp(gamma: float | np.ndarray | None = None) -> float | np.ndarray:
    """``T1/Tp`` for JONSWAP, RP-H103 2.2.6.8, valid ``1 <= gamma < 7`` [-].

    ``0.7303 + 0.04936 g - 0.006556 g^2 + 0.0003610 g^3``; ``None`` = PM.
    """
    g = _gamma_array(gamma)
    r = 0.7303 + 0.04936 * g - 0.006556 * g**2 + 0.0003610 * g**3
    return float(r) if r.ndim == 0 else r


def tp_from_tz(tz_s, gamma: float | np.ndarray | None = None):
    """``Tp = Tz / (Tz/Tp)(gamma)`` [s]; PM (default): ``Tp = 1.4049 Tz``."""
    return np.asarray(tz_s, dtype=float) / tz_over_tp(gamma)


def tz_from_tp(tp_s, gamma: float | np.ndarray | None = None):
    """``Tz = (Tz/Tp)(gamma) Tp`` [s]; PM (default): ``Tz = Tp / 1.4049``."""
    return np.asarray(tp_s, dtype=float) * tz_over_tp(gamma)


def tp_from_t1(t1_s, gamma: float | np.ndarray | None = None):
    """``Tp = T1 / (T1/Tp)(gamma)`` [s]."""
    return np.asarray(t1_s, dtype=float) / t1_over_tp(gamma)


def default_gamma(hs_m, tp_s):
    """Default JONSWAP gamma from ``Tp/sqrt(Hs)``, RP-H103 2.2.6.9 [-].

    5 for ``Tp/sqrt(Hs) <= 3.6``; ``exp(5.75 - 1.15 Tp/sqrt(Hs))`` between 3.6
    and 5; 1 for ``>= 5`` (Tp in s, Hs in m). NaN in, NaN out; ``Hs <= 0`` gives 1.
    """
    hs = np.asarray(hs_m, dtype=float)
    tp = np.asarray(tp_s, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = tp / np.sqrt(hs)
    g = np.where(r <= 3.6, 5.0, np.where(r < 5.0, np.exp(5.75 - 1.15 * r), 1.0))
    g = np.where(np.isnan(r) & ~(hs <= 0), np.nan, g)
    return float(g) if g.ndim == 0 else g


def tp_from_tz_auto_gamma(tz_s, hs_m, *, iterations: int = 30):
    """``Tp`` from ``Tz`` and ``Hs`` when gamma follows the default rule [s].

    Solves ``Tp = Tz / (Tz/Tp)(gamma(Hs, Tp))`` by fixed-point iteration
    (vectorised; the map is a contraction because ``Tz/Tp`` varies slowly with
    ``Tp``), starting from PM.
    """
    tz = np.asarray(tz_s, dtype=float)
    hs = np.asarray(hs_m, dtype=float)
    tp = tz / tz_over_tp(None)
    for _ in range(iterations):
        tp = tz / tz_over_tp(default_gamma(hs, tp))
    return tp


# --- largest wave in a stationary sea state (RP-H103 2.2.8.1; METHODS 4) ---

def n_waves(duration_h: float, tz_s: float) -> float:
    """Number of wave maxima ``N = t / Tz`` in ``duration_h`` hours [-]."""
    return duration_h * 3600.0 / tz_s


def hmax_most_probable(n: float | np.ndarray) -> float | np.ndarray:
    """Most probable ``Hmax/Hs = sqrt(ln(N)/2)``, RP-H103 2.2.8.1 (Rayleigh heights) [-]."""
    return np.sqrt(np.log(n) / 2.0)


def hmax_median(n: float | np.ndarray) -> float | np.ndarray:
    """Median ``Hmax/Hs = sqrt(ln(N)/2 (1 + 0.367/ln N))``, RP-H103 2.2.8.1 [-].

    The RP's table puts the exponent 1/2 over the whole product (as in its
    p-fractile row; with ``p = 0.5``, ``-ln(-ln 0.5) = 0.367`` gives this
    value). METHODS 4 restates it as ``sqrt(ln(N)/2) (1 + 0.367/ln N)``, which
    doubles the correction term and is 2-4 % above the exact Rayleigh maximum
    for N = 100-10,000; the RP's form is used here (tests check both against
    the exact distribution ``(1 - exp(-2 x^2))^N``).
    """
    ln = np.log(n)
    return np.sqrt(ln / 2.0 * (1.0 + 0.367 / ln))


def hmax_expected(n: float | np.ndarray) -> float | np.ndarray:
    """Expected ``Hmax/Hs = sqrt(ln(N)/2 (1 + 0.577/ln N))``, RP-H103 2.2.8.1 [-].

    0.577 is Euler's constant (the mean of the Gumbel limit); see
    :func:`hmax_median` for the reading of the RP's exponent.
    """
    ln = np.log(n)
    return np.sqrt(ln / 2.0 * (1.0 + 0.577 / ln))


def hmax_fractile(n: float | np.ndarray, p: float | np.ndarray) -> float | np.ndarray:
    """p-fractile ``Hmax/Hs = sqrt(ln(N)/2 (1 - ln(-ln p)/ln N))``, RP-H103 2.2.8.1 [-].

    Asymptotic (Gumbel) form of the exact ``P(Hmax < x Hs) = (1 - exp(-2 x^2))^N``.
    """
    ln = np.log(n)
    return np.sqrt(ln / 2.0 * (1.0 - np.log(-np.log(p)) / ln))


def tz_range(hs_m: float, *, step_s: float = 1.0, tz_max_s: float = 13.0) -> np.ndarray:
    """Tz values to analyse for a given Hs, RP-H103 4.3.2.1 [s].

    ``8.9 sqrt(Hs/g) <= Tz <= 13 s``; the lower bound, then whole-second steps
    (the RP: steps of 1 s suffice) up to and including 13 s.
    """
    lo = 8.9 * math.sqrt(hs_m / G)
    if lo > tz_max_s:
        return np.array([], dtype=float)
    first = math.ceil(lo / step_s) * step_s
    rest = np.arange(first, tz_max_s + 1e-9, step_s)
    if rest.size and abs(rest[0] - lo) < 1e-9:
        return rest
    return np.concatenate([[lo], rest])


def cos_n_spreading(theta_deg, theta_p_deg: float = 0.0, n: float = 2.0):
    """Directional spreading ``D(theta)``, RP-H103 2.2.7.4 [1/rad].

    ``D = Gamma(1 + n/2) / (sqrt(pi) Gamma(1/2 + n/2)) cos^n(theta - theta_p)``
    for ``|theta - theta_p| <= pi/2``, zero outside; integrates to 1 over theta.
    """
    d = np.deg2rad((np.asarray(theta_deg, dtype=float) - theta_p_deg + 180.0) % 360.0 - 180.0)
    c = math.gamma(1.0 + n / 2.0) / (math.sqrt(math.pi) * math.gamma(0.5 + n / 2.0))
    return np.where(np.abs(d) <= np.pi / 2.0, c * np.cos(d).clip(min=0.0) ** n, 0.0)
