"""The long-term joint model of Hs and wave period, its scatter diagram, IFORM contours and the
design criteria of weather-unrestricted operations.

docs/methods.md 10; DNV-RP-C205 (2010) 3.6.3 (the conditional model); RP-H103 8.5.1.1,
8.5.4.1 and 4.3.2.1.

Joint model (C205 3.6.3, as virocon's ``get_DNVGL_Hs_Tz``):

- ``Hs``: 3-parameter Weibull ``F(h) = 1 - exp(-((h-gamma)/alpha)^beta)``
  (MLE, :func:`wxops.weather.extremes.fit_weibull3`).
- ``T | Hs`` (``tz`` or ``tp``): log-normal, ``ln T ~ N(mu(h), sigma(h)^2)`` with
  ``mu(h) = a0 + a1 h^a2`` and ``sigma(h) = b0 + b1 exp(b2 h)``. The dependence
  functions are fitted by least squares (a0, a1, b0, b1 >= 0) to the
  per-bin maximum-likelihood ``mu`` (mean of ``ln T``) and ``sigma`` (its
  standard deviation, ddof 0) of Hs bins ``[k w, (k+1) w)`` (w = 0.5 m,
  reference the bin centre) holding at least 50 sea states.

IFORM contour for a return period T [y] and sea-state duration d [h]:
``beta = Phi^-1(1 - d / (T 365.25 24))``; the circle ``u = beta (cos phi,
sin phi)`` maps to ``hs = F^-1(Phi(u1))``, ``t = exp(mu(hs) + sigma(hs) u2)``.

Design criteria (:func:`design_criteria`): operations with a reference
period above 72 h are weather-unrestricted and designed on extreme-value
statistics for the area and season (8.5.1.1). The characteristic Hs is the
T-year value of the operation's months (T given by the user; our spec has no
standard's table and none is invented here), with the zero-up-crossing
period range ``8.9 sqrt(Hs/g) <= Tz <= 13 s`` (4.3.2.1).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import optimize, stats

from wxops.weather.choices import PERIOD_VARIABLES, check_choice
from wxops.weather.errors import DataError, InputError
from wxops.weather.extremes import fit_extremes
from wxops.weather.extremes_weibull3 import fit_weibull3
from wxops.weather.seasons import MONTHS, parse_season

__all__ = [
    "G",
    "JointModel",
    "design_criteria",
    "fit_joint_model",
    "iform_contour",
    "tz_bounds",
]

G = 9.81  # [m/s2], RP-H103 4.3.2.1
HOURS_PER_YEAR_CONTOUR = 365.25 * 24  # the contour convention (virocon's calculate_alpha)


def _power3(x, a, b, c):
    return a + b * np.power(x, c)


def _exp3(x, a, b, c):
    return a + b * np.exp(c * x)


@dataclass(frozen=True)
class JointModel:
    """Hs (3-p Weibull) and T | Hs (log-normal) of DNV-RP-C205 3.6.3.

    ``hs_shape``, ``hs_location`` [m], ``hs_scale`` [m]; ``mu`` = (a0, a1, a2) and
    ``sigma`` = (b0, b1, b2) of the dependence functions; ``period`` is ``tz`` or
    ``tp``; ``bins`` the per-bin fits behind them (``hs_centre_m, n, mu, sigma``).
    """

    period: str
    hs_shape: float
    hs_location: float
    hs_scale: float
    mu: tuple[float, float, float]
    sigma: tuple[float, float, float]
    bins: pd.DataFrame
    n: int

    def hs_cdf(self, h):
        z = np.maximum(np.asarray(h, float) - self.hs_location, 0.0) / self.hs_scale
        return 1.0 - np.exp(-(z**self.hs_shape))

    def hs_ppf(self, p):
        return self.hs_location + self.hs_scale * (-np.log1p(-np.asarray(p, float))) ** (
            1.0 / self.hs_shape
        )

    def mu_of(self, h):
        return _power3(np.asarray(h, float), *self.mu)

    def sigma_of(self, h):
        return _exp3(np.asarray(h, float), *self.sigma)

    def t_cdf(self, t, h):
        """``P(T <= t | Hs = h)``."""
        with np.errstate(divide="ignore"):
            return stats.norm.cdf((np.log(t) - self.mu_of(h)) / self.sigma_of(h))

    def scatter(self, hs_edges, t_edges, *, sub: int = 20) -> pd.DataFrame:
        """Cell probabilities of an Hs x T scatter diagram generated from the model.

        ``P_ij = int_{h_i}^{h_i+1} f(h) [Phi_j+1(h) - Phi_j(h)] dh`` by the midpoint
        rule on ``sub`` slices of each Hs bin (slice probabilities from the CDF, so
        each row sums exactly to the Hs bin's probability). Rows: Hs bins
        (``hs_low_m``), columns: T bins (lower edge [s]).
        """
        he = np.asarray(hs_edges, float)
        te = np.asarray(t_edges, float)
        fine = np.concatenate(
            [np.linspace(he[i], he[i + 1], sub + 1)[:-1] for i in range(he.size - 1)] + [he[-1:]]
        )
        pf = np.diff(self.hs_cdf(fine))
        mid = 0.5 * (fine[1:] + fine[:-1])
        ct = self.t_cdf(np.maximum(te[None, :], 1e-12), mid[:, None])
        cell = pf[:, None] * np.diff(ct, axis=1)
        p = cell.reshape(he.size - 1, sub, te.size - 1).sum(axis=1)
        return pd.DataFrame(
            p,
            index=pd.Index(he[:-1], name="hs_low_m"),
            columns=pd.Index(te[:-1], name=f"{self.period}_low_s"),
        )

    def as_dict(self) -> dict:
        return {
            "period": self.period,
            "hs_shape": self.hs_shape,
            "hs_location_m": self.hs_location,
            "hs_scale_m": self.hs_scale,
            "mu": list(self.mu),
            "sigma": list(self.sigma),
            "n": self.n,
        }


def fit_joint_model(
    df: pd.DataFrame, *, period: str | None = None, hs_bin_m: float = 0.5, min_per_bin: int = 50
) -> JointModel:
    """Fit the C205 joint model of Hs and ``period`` (``tz`` default when present, else ``tp``).

    Parameters
    ----------
    df : series with ``hs`` [m] and ``tz`` or ``tp`` [s]; steps missing either are left out.
    period : ``tz`` | ``tp`` | None.
    hs_bin_m : Hs bin width for the conditional fits [m].
    min_per_bin : bins with fewer sea states are left out of the dependence fits.
    """
    if period is None:
        period = "tz" if "tz" in df.columns else "tp"
    check_choice("period", period, PERIOD_VARIABLES)
    for c in ("hs", period):
        if c not in df.columns:
            raise DataError(
                f"the joint model needs {c!r}; the series has {', '.join(map(str, df.columns))}"
            )
    if not hs_bin_m > 0 or min_per_bin < 2:
        raise InputError("hs bin width must be > 0 and min_per_bin >= 2")
    h = df["hs"].to_numpy(float)
    t = df[period].to_numpy(float)
    ok = np.isfinite(h) & np.isfinite(t) & (h > 0) & (t > 0)
    h, t = h[ok], t[ok]
    if h.size < 10 * min_per_bin:
        raise DataError(
            f"the joint model needs at least {10 * min_per_bin} sea states with hs "
            f"and {period}, got {h.size}"
        )
    b, g, a = fit_weibull3(h)
    k = np.floor(h / hs_bin_m + 1e-12).astype(np.int64)
    lt = np.log(t)
    n = np.bincount(k)
    s1 = np.bincount(k, lt)
    s2 = np.bincount(k, lt * lt)
    keep = n >= min_per_bin
    mu = s1[keep] / n[keep]
    sd = np.sqrt(np.maximum(s2[keep] / n[keep] - mu**2, 0.0))
    centre = (np.flatnonzero(keep) + 0.5) * hs_bin_m
    if centre.size < 3:
        raise DataError(
            f"only {centre.size} Hs bin(s) of {hs_bin_m:g} m hold {min_per_bin} sea "
            "states: too few to fit the dependence functions (3 needed)"
        )
    bounds = ([0, 0, -np.inf], [np.inf, np.inf, np.inf])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optimize.OptimizeWarning)
        pm, _ = optimize.curve_fit(_power3, centre, mu, p0=(1, 1, 1), bounds=bounds, maxfev=20000)
        ps, _ = optimize.curve_fit(_exp3, centre, sd, p0=(1, 1, 1), bounds=bounds, maxfev=20000)
    bins = pd.DataFrame({"hs_centre_m": centre, "n": n[keep], "mu": mu, "sigma": sd})
    return JointModel(
        period, b, g, a, tuple(map(float, pm)), tuple(map(float, ps)), bins, int(h.size)
    )


def iform_contour(
    model: JointModel, return_period_y: float, *, sea_state_h: float = 3.0, n_points: int = 180
) -> pd.DataFrame:
    """IFORM environmental contour (see the module doc): columns ``hs`` [m] and the period [s].

    ``n_points`` angles ``phi = 2 pi k / n`` from 0 (virocon's convention).
    """
    if not return_period_y > 0 or not sea_state_h > 0:
        raise InputError("return period and sea-state duration must be positive")
    alpha = sea_state_h / (return_period_y * HOURS_PER_YEAR_CONTOUR)
    if alpha >= 0.5:
        raise InputError(
            f"return period {return_period_y:g} y is not longer than a few sea "
            f"states of {sea_state_h:g} h"
        )
    beta = stats.norm.ppf(1.0 - alpha)
    phi = np.linspace(0, 2 * np.pi, num=n_points, endpoint=False)
    u1, u2 = beta * np.cos(phi), beta * np.sin(phi)
    hs = model.hs_ppf(stats.norm.cdf(u1))
    t = np.exp(model.mu_of(hs) + model.sigma_of(hs) * u2)
    return pd.DataFrame({"hs": hs, model.period: t})


def tz_bounds(hs_m: float) -> tuple[float, float]:
    """Bounds of the zero-up-crossing period range of a design sea state, RP-H103 4.3.2.1 [s].

    ``8.9 sqrt(Hs/g) <= Tz <= 13 s``; the ends of ``wxops.operability.spectra.tz_range``
    (which lists the Tz values to analyse; weather cannot import operability).
    """
    return float(8.9 * np.sqrt(hs_m / G)), 13.0


def design_criteria(
    df: pd.DataFrame,
    *,
    t_r_h: float,
    months: str = "Jan-Dec",
    return_period_y: float = 10.0,
    method: str = "pot",
    n_boot: int = 200,
    ci: float = 0.90,
    seed: int = 0,
) -> dict:
    """Characteristic Hs of a weather-unrestricted operation in ``months`` (RP-H103 8.5.1.1).

    Parameters
    ----------
    df : series with ``hs`` [m].
    t_r_h : the operation's reference period T_R [h] (planned duration plus
        contingency); above 72 h the operation is weather-unrestricted (8.4.1.1).
    months : ``Mon-Mon`` (inclusive, may wrap), e.g. ``Jun-Aug``; ``Jan-Dec`` = the year.
    return_period_y : T [y], chosen by the user per the governing standard.
    method : extreme-value method, see :func:`wxops.weather.extremes.fit_extremes`.

    Returns
    -------
    dict: ``hs_design_m`` (the T-year Hs of the months), ``ci_low_m``, ``ci_high_m``,
    ``return_period_y``, ``months``, ``t_r_h``, ``tz_min_s``, ``tz_max_s``
    (4.3.2.1), ``method``, ``record_years``, ``notes`` (list) and ``warnings``.
    """
    if not np.isfinite(t_r_h) or t_r_h <= 0:
        raise InputError(f"--t-r {t_r_h!r} must be a positive number of hours")
    if not np.isfinite(return_period_y) or return_period_y <= 0:
        raise InputError(f"--return-period {return_period_y!r} must be a positive number of years")
    try:
        p = parse_season(f"ops={months}")
    except InputError as e:
        raise InputError(
            f"--months {months!r}: write Mon-Mon, e.g. Jun-Aug ({str(e).split(': ', 1)[-1]})"
        ) from None
    whole = len(p.months) == 12
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        if whole:
            r = fit_extremes(
                df,
                "hs",
                method=method,
                return_periods=[return_period_y],
                n_boot=n_boot,
                ci=ci,
                seed=seed,
            )
            row = r.table[r.table.period == "all"].iloc[0]
        else:
            r = fit_extremes(
                df,
                "hs",
                by="season",
                seasons=[p],
                method=method,
                return_periods=[return_period_y],
                n_boot=n_boot,
                ci=ci,
                seed=seed,
            )
            row = r.table[r.table.period == "ops"].iloc[0]
    hs = float(row["value"])
    if not np.isfinite(hs):
        raise DataError(f"no {return_period_y:g}-year Hs for {months}: {row.get('note', '')}")
    lo, hi = tz_bounds(hs)
    notes = []
    if t_r_h <= 72:
        notes.append(
            f"T_R = {t_r_h:g} h <= 72 h: the operation may be planned as weather-"
            "restricted (RP-H103 8.4.1.1) with forecast-based limits and alpha factors; "
            "the extreme-value value is given for reference"
        )
    days = sum(pd.Timestamp(2001, m, 1).days_in_month for m in p.months)
    if t_r_h > days * 24:
        notes.append(
            f"T_R = {t_r_h:g} h is longer than {months} ({days} days): the operation "
            "extends beyond these months; use the months it may run in"
        )
    if lo > hi:
        notes.append(f"8.9 sqrt(Hs/g) = {lo:.1f} s exceeds 13 s: no Tz range per 4.3.2.1")
    notes.append(
        "the return period is the user's choice per the governing standard "
        "(DNV-OS-H101); wxops holds no standard's table"
    )
    names = [f"{MONTHS[m - 1]}" for m in p.months]
    return {
        "hs_design_m": hs,
        "ci_low_m": float(row["ci_low"]),
        "ci_high_m": float(row["ci_high"]),
        "return_period_y": float(return_period_y),
        "months": "-".join([names[0], names[-1]]) if not whole else "Jan-Dec",
        "months_list": names,
        "t_r_h": float(t_r_h),
        "tz_min_s": lo,
        "tz_max_s": hi,
        "method": str(row["method"]),
        "record_years": float(r.record_years),
        "notes": notes,
        "warnings": [str(w.message) for w in rec],
    }
