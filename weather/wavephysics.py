"""Wave physics every layer uses: gravity, period relations, largest waves, the Tz range.

The bottom layer of wxops (RP-H103 2.2.6.8-2.2.6.9, 2.2.8.1, 4.3.2.1; docs/methods.md 4), so
that statistics, forecasts and alpha factors use the same ``g`` and period relations as the
spectra in :mod:`wxops.operability.spectra` (which re-exports these names). Periods [s],
heights [m], durations [h].
"""

from __future__ import annotations

import math
from typing import overload

import numpy as np

__all__ = [
    "G",
    "TZ_MAX_S",
    "tz_over_tp",
    "t1_over_tp",
    "tp_from_tz",
    "tz_from_tp",
    "tp_from_t1",
    "default_gamma",
    "tp_from_tz_auto_gamma",
    "n_waves",
    "hmax_most_probable",
    "hmax_median",
    "hmax_expected",
    "hmax_fractile",
    "tz_min_s",
    "tz_range",
]

G = 9.81
"""Acceleration of gravity used throughout [m/s^2] (RP-H103 4.3.2.1 uses 9.81)."""

TZ_MAX_S = 13.0
"""Upper end of the Tz range to analyse, RP-H103 4.3.2.1 [s]."""

_PM_GAMMA = 1.0


def _gamma_array(gamma: float | np.ndarray | None) -> np.ndarray:
    g = np.asarray(_PM_GAMMA if gamma is None else gamma, dtype=float)
    return g


# a scalar (or no) gamma gives a float; an array gives an array (a 0-d one a float)
@overload
def tz_over_tp(gamma: float | None = None) -> float: ...
@overload
def tz_over_tp(gamma: np.ndarray) -> float | np.ndarray: ...
def tz_over_tp(gamma: float | np.ndarray | None = None) -> float | np.ndarray:
    """``Tz/Tp`` for JONSWAP, RP-H103 2.2.6.8, valid ``1 <= gamma < 7`` [-].

    ``0.6673 + 0.05037 g - 0.006230 g^2 + 0.0003341 g^3``; ``None`` = PM (gamma 1).
    """
    g = _gamma_array(gamma)
    r = 0.6673 + 0.05037 * g - 0.006230 * g**2 + 0.0003341 * g**3
    return float(r) if r.ndim == 0 else r


@overload
def t1_over_tp(gamma: float | None = None) -> float: ...
@overload
def t1_over_tp(gamma: np.ndarray) -> float | np.ndarray: ...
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


# --- largest wave in a stationary sea state (RP-H103 2.2.8.1; docs/methods.md 4) ---


def n_waves(duration_h: float, tz_s: float | np.ndarray) -> float | np.ndarray:
    """Number of wave maxima ``N = t / Tz`` in ``duration_h`` hours [-] (an array for arrays of Tz)."""
    return duration_h * 3600.0 / tz_s


def hmax_most_probable(n: float | np.ndarray) -> float | np.ndarray:
    """Most probable ``Hmax/Hs = sqrt(ln(N)/2)``, RP-H103 2.2.8.1 (Rayleigh heights) [-]."""
    return np.sqrt(np.log(n) / 2.0)


def hmax_median(n: float | np.ndarray) -> float | np.ndarray:
    """Median ``Hmax/Hs = sqrt(ln(N)/2 (1 + 0.367/ln N))``, RP-H103 2.2.8.1 [-].

    The RP's table puts the exponent 1/2 over the whole product (as in its
    p-fractile row; with ``p = 0.5``, ``-ln(-ln 0.5) = 0.367`` gives this
    value). docs/methods.md 4 restates it as ``sqrt(ln(N)/2) (1 + 0.367/ln N)``, which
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


def tz_min_s(hs_m: float | np.ndarray) -> float | np.ndarray:
    """Lower end of the Tz range for a given Hs, ``8.9 sqrt(Hs/g)``, RP-H103 4.3.2.1 [s]."""
    lo = 8.9 * np.sqrt(np.asarray(hs_m, dtype=float) / G)
    return float(lo) if lo.ndim == 0 else lo


def tz_range(hs_m: float, *, step_s: float = 1.0, tz_max_s: float = TZ_MAX_S) -> np.ndarray:
    """Tz values to analyse for a given Hs, RP-H103 4.3.2.1 [s].

    ``8.9 sqrt(Hs/g) <= Tz <= 13 s``; the lower bound, then whole-second steps
    (the RP: steps of 1 s suffice) up to and including 13 s.
    """
    lo = float(tz_min_s(hs_m))
    if lo > tz_max_s:
        return np.array([], dtype=float)
    first = math.ceil(lo / step_s) * step_s
    rest = np.arange(first, tz_max_s + 1e-9, step_s)
    if rest.size and abs(rest[0] - lo) < 1e-9:
        return rest
    return np.concatenate([[lo], rest])
