"""Lift-off from a barge: probability of the barge re-hitting the lifted object, RP-H103 9.5.2.

``P(tau) = 1/2 exp(-tau^2/2) (1 - sqrt(pi)/2 tau exp(tau^2/4) erfc(tau/2))`` with
``tau = U Tz / sigma`` (U hoisting speed [m/s], Tz zero-up-crossing period of
the relative motion [s], sigma its standard deviation [m]); 9.5.2.3.
Requiring ``P < eps`` gives ``tau_min``, so ``sigma_max = U Tz / tau_min``
(9.5.2.4), and a limiting Hs through the relative-motion transfer function:
``Hs_max = sigma_max / sigma(Hs = 1 m)``; when the relative motion equals the
wave motion, ``sigma = Hs / 4`` and ``Hs_max = 4 sigma_max``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.special import erfcx

from wxops.operability.limits import LimitTable
from wxops.weather.errors import InputError

__all__ = ["hit_probability", "tau_for_probability", "BargeHit", "barge_hit", "barge_hit_table"]


def hit_probability(tau: float | np.ndarray) -> float | np.ndarray:
    """``P(tau)``, RP-H103 9.5.2.3 [-]; ``P(0) = 1/2``, decreasing in ``tau``.

    ``exp(tau^2/4) erfc(tau/2)`` is evaluated as ``erfcx(tau/2)`` (no overflow).
    """
    t = np.asarray(tau, dtype=float)
    p = 0.5 * np.exp(-(t**2) / 2.0) * (1.0 - math.sqrt(math.pi) / 2.0 * t * erfcx(t / 2.0))
    return float(p) if p.ndim == 0 else p


def tau_for_probability(probability: float) -> float:
    """Smallest ``tau = U Tz / sigma`` with ``P(tau) <= probability`` (``0 < probability < 0.5``)."""
    if not 0.0 < probability < 0.5:
        raise InputError(f"probability must be between 0 and 0.5 (P(0) = 0.5), got {probability:g}")
    hi = 1.0
    while hit_probability(hi) > probability:
        hi *= 2.0
    return float(brentq(lambda t: hit_probability(t) - probability, 0.0, hi, xtol=1e-12))


@dataclass(frozen=True)
class BargeHit:
    """Result of :func:`barge_hit` (JSON keys ``tau``, ``sigma_max_m``, ``hs_max_m``)."""

    tau: float
    sigma_max_m: float
    hs_max_m: float
    hoist_speed_mps: float
    tz_s: float
    probability: float
    sigma_per_hs: float

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def barge_hit(
    hoist_speed_mps: float, tz_s: float, probability: float, *, sigma_per_hs: float = 0.25
) -> BargeHit:
    """Limiting sigma and Hs for one Tz, RP-H103 9.5.2.4.

    Parameters
    ----------
    hoist_speed_mps : hoisting speed U [m/s].
    tz_s : zero-up-crossing period of the relative motion [s].
    probability : acceptable hit probability per lift (the RP's example: 0.001).
    sigma_per_hs : standard deviation of the relative motion for Hs = 1 m [m/m];
        0.25 (default) = relative motion equal to the wave motion (``sigma = Hs/4``).
    """
    if hoist_speed_mps <= 0 or tz_s <= 0:
        raise InputError("hoist speed and Tz must be > 0")
    if sigma_per_hs <= 0:
        raise InputError(f"sigma per unit Hs must be > 0, got {sigma_per_hs:g}")
    tau = tau_for_probability(probability)
    sigma = hoist_speed_mps * tz_s / tau
    return BargeHit(
        tau=tau,
        sigma_max_m=sigma,
        hs_max_m=sigma / sigma_per_hs,
        hoist_speed_mps=hoist_speed_mps,
        tz_s=tz_s,
        probability=probability,
        sigma_per_hs=sigma_per_hs,
    )


def barge_hit_table(
    hoist_speed_mps: float,
    probability: float,
    tz_s: np.ndarray,
    *,
    sigma_per_hs: np.ndarray | float = 0.25,
    tz_relative_s: np.ndarray | None = None,
    name: str | None = None,
) -> LimitTable:
    """A limiting-Hs table in Tz from the 9.5.2 criterion.

    ``sigma_per_hs`` [m/m] may vary with Tz (a relative-motion transfer
    function, e.g. ``sqrt(m0)`` of the relative-motion RAO for Hs = 1 m);
    ``tz_relative_s`` is the relative motion's Tz (default: the sea state's).
    """
    tz = np.asarray(tz_s, dtype=float)
    sig = np.broadcast_to(np.asarray(sigma_per_hs, dtype=float), tz.shape)
    tzr = tz if tz_relative_s is None else np.asarray(tz_relative_s, dtype=float)
    if np.any(sig <= 0):
        raise InputError("sigma per unit Hs must be > 0 at every Tz")
    tau = tau_for_probability(probability)
    hs = hoist_speed_mps * tzr / tau / sig
    return LimitTable(
        name=name or f"barge hit U={hoist_speed_mps:g} m/s P<{probability:g}",
        period_variable="tz",
        periods_s=tz,
        hs_max_m=hs,
    )
