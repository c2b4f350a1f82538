"""Wave spectra, spectral moments, period relations and largest-wave statistics.

RP-H103 2.2.6-2.2.8 and 4.3.2, as restated in docs/methods.md 4. Frequencies are
angular ``w`` [rad/s], spectral densities ``S(w)`` [m^2 s/rad], heights [m],
periods [s].
"""

from __future__ import annotations

import math

import numpy as np

# Period relations, largest-wave statistics and the Tz range live at the bottom layer
# (wxops.weather.wavephysics) so statistics and forecasts share them; re-exported here.
from wxops.weather.wavephysics import (
    G,
    default_gamma,
    hmax_expected,
    hmax_fractile,
    hmax_median,
    hmax_most_probable,
    n_waves,
    t1_over_tp,
    tp_from_t1,
    tp_from_tz,
    tp_from_tz_auto_gamma,
    tz_from_tp,
    tz_over_tp,
    tz_range,
)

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
    if gamma is None or gamma == 1.0:  # gamma 1 is Pierson-Moskowitz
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


def moments(
    omega: np.ndarray, s: np.ndarray, orders: tuple[int, ...] = (0, 1, 2)
) -> dict[int, float]:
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


def cos_n_spreading(theta_deg, theta_p_deg: float = 0.0, n: float = 2.0):
    """Directional spreading ``D(theta)``, RP-H103 2.2.7.4 [1/rad].

    ``D = Gamma(1 + n/2) / (sqrt(pi) Gamma(1/2 + n/2)) cos^n(theta - theta_p)``
    for ``|theta - theta_p| <= pi/2``, zero outside; integrates to 1 over theta.
    """
    d = np.deg2rad((np.asarray(theta_deg, dtype=float) - theta_p_deg + 180.0) % 360.0 - 180.0)
    c = math.gamma(1.0 + n / 2.0) / (math.sqrt(math.pi) * math.gamma(0.5 + n / 2.0))
    return np.where(np.abs(d) <= np.pi / 2.0, c * np.cos(d).clip(min=0.0) ** n, 0.0)
