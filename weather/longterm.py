"""The long-term joint model of Hs and wave period, its scatter diagram, IFORM contours and the
design criteria of weather-unrestricted operations.

docs/methods.md 10; DNV-RP-C205 (2010) 3.6.3 (the conditional model); RP-H103 8.5.1.1,
8.5.4.1 and 4.3.2.1.

Joint model (C205 3.6.3, as virocon's ``get_DNVGL_Hs_Tz``):

- ``Hs``: 3-parameter Weibull ``F(h) = 1 - exp(-((h-gamma)/alpha)^beta)``
  (maximum likelihood, :func:`wxops.weather.extremes.weibull3.fit_weibull3`; ``hs_fit = "mle"``), or
  (``marginal="tail"``) the tail-consistent marginal: above ``u`` (default the 0.99 quantile
  of the sea states) ``P(Hs > h) = P(Hs > u) S_GPD(h - u)`` with the GPD fitted by maximum
  likelihood to all sea states above ``u`` (not declustered) and ``P(Hs > u)`` their share;
  below ``u`` the Weibull scaled to meet it, ``F(h) = F_W(h) (1 - P(Hs > u)) / F_W(u)``, so
  the marginal is continuous at ``u``. The conditional period model is the same.
- ``T | Hs`` (``tz`` or ``tp``): log-normal, ``ln T ~ N(mu(h), sigma(h)^2)`` with
  ``mu(h) = a0 + a1 h^a2`` and ``sigma(h) = b0 + b1 exp(b2 h)``. The dependence
  functions are fitted by least squares (a0, a1, b0, b1 >= 0) to the
  per-bin maximum-likelihood ``mu`` (mean of ``ln T``) and ``sigma`` (its
  standard deviation, ddof 0) of Hs bins ``[k w, (k+1) w)`` (w = 0.5 m,
  reference the bin centre) holding at least 50 sea states.

IFORM contour for a return period T [y] and sea-state duration d [h]:
``beta = Phi^-1(1 - d / (T 365.25 24))``; the circle ``u = beta (cos phi,
sin phi)`` maps to ``hs = F^-1(Phi(u1))``, ``t = exp(mu(hs) + sigma(hs) u2)``.

Agreement with the extremes (:func:`contour_checks`, docs/methods.md 10 "Contours must agree
with the extremes"): per return period N the marginal's N-year Hs (the contour's largest Hs,
``F^-1(1 - d/(N 365.25 24))``), the POT/GPD estimate of the same N with its bootstrap interval
(:func:`wxops.weather.extremes.analysis.fit_extremes`, the defaults of ``wxops extremes``) and the
record maximum; the recorded sea states outside the contour (``|u| > beta`` in standard normal
space, counted in steps of the record) against the number expected, ``Y/N`` sea states of
``d`` hours in a record of ``Y`` years (so for ``N >= Y`` any one is too many). A warning when
the marginal lies below the POT interval's lower bound or more sea states lie outside.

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
from scipy import optimize
from scipy.special import ndtr, ndtri  # Phi and Phi^-1: scipy.stats.norm's own kernels

from wxops.weather.choices import CONTOUR_MARGINALS, PERIOD_VARIABLES, check_choice
from wxops.weather.errors import DataError, InputError
from wxops.weather.extremes.analysis import fit_extremes
from wxops.weather.extremes.gpd import _fit_gpd
from wxops.weather.extremes.weibull3 import fit_weibull3
from wxops.weather.seasons import MONTHS, parse_season

__all__ = [
    "G",
    "ContourChecks",
    "JointModel",
    "contour_checks",
    "outside_contour",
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


def _ls2(z: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least squares of ``y ~ p0 + p1 z`` with ``p0, p1 >= 0``, for each row of ``z``.

    Closed form: the unconstrained solution where it is feasible, else the better of the two
    edges (``p0 = 0``: ``p1 = max(z.y / z.z, 0)``; ``p1 = 0``: ``p0 = max(mean y, 0)``).
    Returns (p0, p1, sum of squared residuals) per row.
    """
    n = y.size
    zb = z.mean(axis=1)
    yb = y.mean()
    szz = ((z - zb[:, None]) ** 2).sum(axis=1)
    szy = ((z - zb[:, None]) * (y - yb)).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        p1 = np.where(szz > 0, szy / szz, 0.0)
        p0 = yb - p1 * zb
        e1 = np.maximum(np.where((z * z).sum(axis=1) > 0, (z @ y) / (z * z).sum(axis=1), 0.0), 0)
    ok = (p0 >= 0) & (p1 >= 0) & np.isfinite(p0) & np.isfinite(p1)

    def sse(a, b):
        r = y[None, :] - a[:, None] - b[:, None] * z
        return np.where(np.isfinite(r).all(axis=1), (r * r).sum(axis=1), np.inf)

    c0 = np.zeros(z.shape[0])
    a_edge, b_edge = c0, np.where(np.isfinite(e1), e1, 0.0)  # p0 = 0
    s_edge0 = sse(a_edge, b_edge)
    s_edge1 = sse(np.full(z.shape[0], max(yb, 0.0)), c0) if n else s_edge0  # p1 = 0
    use0 = s_edge0 <= s_edge1
    pa = np.where(ok, p0, np.where(use0, a_edge, max(yb, 0.0)))
    pb = np.where(ok, p1, np.where(use0, b_edge, 0.0))
    return pa, pb, sse(pa, pb)


def _fit_dependence(x: np.ndarray, y: np.ndarray, basis) -> tuple[float, float, float]:
    """Least squares of ``y ~ p0 + p1 basis(x, c)`` (``p0, p1 >= 0``, c free): the dependence
    functions of the joint model (``mu``: ``x^c``, ``sigma``: ``exp(c x)``).

    Separable least squares: for each c the linear pair in closed form (:func:`_ls2`), c by a
    scan of [-10, 10] and Brent's method between the best point's neighbours (the same
    least-squares optimum ``scipy.optimize.curve_fit`` reaches from (1, 1, 1), without its
    iterations).
    """

    grid = np.linspace(-10.0, 10.0, 401)
    with np.errstate(over="ignore", invalid="ignore"):
        z = basis(x[None, :], grid[:, None])
        _, _, sse = _ls2(z, y)
    k = int(np.argmin(np.where(np.isfinite(sse), sse, np.inf)))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]

    def f(c: float) -> float:
        with np.errstate(over="ignore", invalid="ignore"):
            v = float(_ls2(basis(x, c)[None, :], y)[2][0])
        return v if np.isfinite(v) else np.inf

    r = optimize.minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
    c = float(r.x)
    p0, p1, _ = _ls2(basis(x, c)[None, :], y)
    return float(p0[0]), float(p1[0]), c


@dataclass(frozen=True)
class JointModel:
    """Hs (3-p Weibull, or its tail-consistent form) and T | Hs (log-normal) of DNV-RP-C205 3.6.3.

    ``hs_shape``, ``hs_location`` [m], ``hs_scale`` [m] of the Weibull; ``mu`` = (a0, a1, a2)
    and ``sigma`` = (b0, b1, b2) of the dependence functions; ``period`` is ``tz`` or ``tp``;
    ``bins`` the per-bin fits behind them (``hs_centre_m, n, mu, sigma``); ``hs_fit`` how the
    Weibull was fitted (``mle``); ``marginal`` ``weibull`` or ``tail``, with ``tail`` the GPD
    above the threshold (``threshold_m``, ``quantile``, ``p_exceed`` = P(Hs > u), ``shape``,
    ``scale_m``, ``n``) for ``tail``.
    """

    period: str
    hs_shape: float
    hs_location: float
    hs_scale: float
    mu: tuple[float, float, float]
    sigma: tuple[float, float, float]
    bins: pd.DataFrame
    n: int
    hs_fit: str = "mle"
    marginal: str = "weibull"
    tail: dict | None = None

    def _w_sf(self, h):
        z = np.maximum(np.asarray(h, float) - self.hs_location, 0.0) / self.hs_scale
        return np.exp(-(z**self.hs_shape))

    def _w_isf(self, q):
        return self.hs_location + self.hs_scale * (-np.log(np.asarray(q, float))) ** (
            1.0 / self.hs_shape
        )

    def hs_sf(self, h):
        """``P(Hs > h)`` of the marginal."""
        h = np.asarray(h, float)
        if self.tail is None:
            return self._w_sf(h)
        u, pu = self.tail["threshold_m"], self.tail["p_exceed"]
        xi, sg = self.tail["shape"], self.tail["scale_m"]
        body = 1.0 - (1.0 - self._w_sf(h)) * (1.0 - pu) / (1.0 - self._w_sf(u))
        z = np.maximum(h - u, 0.0) / sg
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            t = 1.0 + xi * z
            gpd = (
                np.exp(-z)
                if abs(xi) < 1e-9
                else np.where(t > 0, np.exp(-np.log1p(xi * z) / xi), 0.0)
            )
        return np.where(h <= u, body, pu * gpd)

    def hs_cdf(self, h):
        return 1.0 - self.hs_sf(h)

    def hs_isf(self, q):
        """The Hs exceeded with probability ``q`` (the inverse of :meth:`hs_sf`) [m]."""
        q = np.asarray(q, float)
        if self.tail is None:
            return self._w_isf(q)
        u, pu = self.tail["threshold_m"], self.tail["p_exceed"]
        xi, sg = self.tail["shape"], self.tail["scale_m"]
        fu = 1.0 - self._w_sf(u)
        with np.errstate(divide="ignore", invalid="ignore"):
            body = self._w_isf(np.clip(1.0 - (1.0 - q) * fu / (1.0 - pu), 0.0, 1.0))
            r = np.clip(q / pu, 0.0, 1.0)
            z = -np.log(r) if abs(xi) < 1e-9 else np.expm1(-xi * np.log(r)) / xi
        return np.where(q >= pu, body, u + sg * z)

    def hs_ppf(self, p):
        return self.hs_isf(1.0 - np.asarray(p, float))

    def mu_of(self, h):
        return _power3(np.asarray(h, float), *self.mu)

    def sigma_of(self, h):
        return _exp3(np.asarray(h, float), *self.sigma)

    def t_cdf(self, t, h):
        """``P(T <= t | Hs = h)``."""
        with np.errstate(divide="ignore"):
            return ndtr((np.log(t) - self.mu_of(h)) / self.sigma_of(h))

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
            "hs_fit": self.hs_fit,
            "marginal": self.marginal,
            "tail": dict(self.tail) if self.tail else None,
        }

    def describe_marginal(self) -> str:
        """One line: the Hs marginal and how it was fitted (the outputs state it)."""
        w = (
            f"Hs Weibull-3P ({self.hs_fit.upper()}) shape {self.hs_shape:.3f}, location "
            f"{self.hs_location:.3f} m, scale {self.hs_scale:.3f} m"
        )
        if self.tail is None:
            return w
        t = self.tail
        return (
            f"{w}; above u = {t['threshold_m']:.2f} m (q{t['quantile']:g}) the tail-consistent "
            f"GPD of all {t['n']} sea states above u (MLE, not declustered): shape "
            f"{t['shape']:.3f}, scale {t['scale_m']:.3f} m, P(Hs > u) = {t['p_exceed']:.4f}"
        )


def fit_joint_model(
    df: pd.DataFrame,
    *,
    period: str | None = None,
    hs_bin_m: float = 0.5,
    min_per_bin: int = 50,
    marginal: str = "weibull",
    tail_quantile: float = 0.99,
) -> JointModel:
    """Fit the C205 joint model of Hs and ``period`` (``tz`` default when present, else ``tp``).

    Parameters
    ----------
    df : series with ``hs`` [m] and ``tz`` or ``tp`` [s]; steps missing either are left out.
    period : ``tz`` | ``tp`` | None.
    hs_bin_m : Hs bin width for the conditional fits [m].
    min_per_bin : bins with fewer sea states are left out of the dependence fits.
    marginal : ``weibull`` (the C205 model) or ``tail`` (the tail-consistent marginal, see
        the module doc).
    tail_quantile : the threshold ``u`` of ``tail`` as a quantile of the sea states' Hs.
    """
    check_choice("marginal", marginal, CONTOUR_MARGINALS)
    if not 0.5 <= tail_quantile < 1:
        raise InputError(f"tail quantile {tail_quantile!r} must be in [0.5, 1)")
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
    pm = _fit_dependence(centre, mu, np.power)
    ps = _fit_dependence(centre, sd, lambda x, c: np.exp(c * x))
    bins = pd.DataFrame({"hs_centre_m": centre, "n": n[keep], "mu": mu, "sigma": sd})
    tail = _tail(h, tail_quantile) if marginal == "tail" else None
    return JointModel(
        period,
        b,
        g,
        a,
        pm,
        ps,
        bins,
        int(h.size),
        "mle",
        marginal,
        tail,
    )


def _tail(h: np.ndarray, q: float) -> dict:
    """The GPD of all sea states above the ``q`` quantile of ``h`` [m] (not declustered)."""
    u = float(np.quantile(h, q))
    over = h[h > u]
    if over.size < 10 or np.ptp(over) == 0:
        raise DataError(
            f"the tail-consistent marginal needs at least 10 distinct sea states above the "
            f"q{q:g} threshold {u:.2f} m, got {over.size}"
        )
    xi, sg = _fit_gpd(over - u)
    return {
        "threshold_m": u,
        "quantile": float(q),
        "p_exceed": float(over.size / h.size),
        "shape": float(xi),
        "scale_m": float(sg),
        "n": int(over.size),
    }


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
    beta = ndtri(1.0 - alpha)
    phi = np.linspace(0, 2 * np.pi, num=n_points, endpoint=False)
    u1, u2 = beta * np.cos(phi), beta * np.sin(phi)
    hs = model.hs_isf(ndtr(-u1))
    t = np.exp(model.mu_of(hs) + model.sigma_of(hs) * u2)
    return pd.DataFrame({"hs": hs, model.period: t})


def _beta(return_period_y: float, sea_state_h: float) -> float:
    """The IFORM reliability index of a return period [y] and sea-state duration [h]."""
    return float(-ndtri(sea_state_h / (return_period_y * HOURS_PER_YEAR_CONTOUR)))


def outside_contour(
    model: JointModel, hs: np.ndarray, t: np.ndarray, return_period_y: float, sea_state_h: float
) -> np.ndarray:
    """Which sea states ``(hs [m], t [s])`` lie outside the IFORM contour of ``return_period_y``.

    Outside means ``|u| > beta`` with ``u = (Phi^-1(F(hs)), (ln t - mu(hs))/sigma(hs))`` (the
    Rosenblatt transform of the joint model; the contour is the image of the circle of
    radius beta, so this is the region beyond the contour line). NaN sea states are inside.
    """
    h = np.asarray(hs, float)
    tt = np.asarray(t, float)
    ok = np.isfinite(h) & np.isfinite(tt) & (tt > 0)
    hh = np.where(ok, h, model.hs_location + model.hs_scale)
    with np.errstate(divide="ignore", invalid="ignore"):
        u1 = -ndtri(model.hs_sf(hh))
        u2 = (np.log(np.where(ok, tt, 1.0)) - model.mu_of(hh)) / model.sigma_of(hh)
    return ok & (np.hypot(u1, u2) > _beta(return_period_y, sea_state_h))


@dataclass(frozen=True)
class ContourChecks:
    """The contours held against the extremes and the record (:func:`contour_checks`).

    ``table``: one row per return period with ``return_period_y``, ``hs_marginal_m`` (the
    marginal's N-year Hs, the contour's largest Hs), ``pot_hs_m``, ``pot_ci_low_m``,
    ``pot_ci_high_m`` (POT/GPD, the defaults of ``wxops extremes``), ``record_max_m``,
    ``n_outside`` (recorded steps outside the contour), ``n_outside_above_hs`` (those with Hs
    above the contour's largest) and ``n_outside_expected``;
    ``warnings`` the findings (texts); ``record_years`` the covered record [y]; ``ci`` the
    interval level; ``pot_method`` how the POT estimate was made.
    """

    table: pd.DataFrame
    warnings: list[str]
    record_years: float
    ci: float
    pot_method: str


def contour_checks(
    df: pd.DataFrame,
    model: JointModel,
    return_periods,
    *,
    sea_state_h: float = 3.0,
    n_boot: int = 200,
    ci: float = 0.90,
    seed: int = 0,
    annual: str = "fit",
) -> ContourChecks:
    """The contours of ``model`` against the POT/GPD extremes and the record (module doc).

    Parameters
    ----------
    df : the series the model was fitted to (``hs`` [m] and the model's period [s]).
    model : the joint model (:func:`fit_joint_model`).
    return_periods : N [years].
    sea_state_h : the contours' sea-state duration d [h].
    n_boot, ci, seed : the POT bootstrap (see :func:`wxops.weather.extremes.analysis.fit_extremes`).
    annual : the POT year: ``fit`` (default: the year fitted on its own, one population like
        the contour's marginal) or ``derived`` (from the seasons, the ``wxops extremes``
        default; at or above ``fit`` at long return periods).
    """
    rps = np.array([float(x) for x in return_periods])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the extremes' own findings belong to `extremes`
        r = fit_extremes(
            df,
            "hs",
            method="pot",
            annual=annual,
            return_periods=rps,
            n_boot=n_boot,
            ci=ci,
            seed=seed,
        )
    yr = r.table[r.table.period == "all"].set_index("return_period_y")
    years = float(r.record_years)
    h = df["hs"].to_numpy(float)
    t = df[model.period].to_numpy(float)
    record_max = float(np.nanmax(h))
    step_h = float(df.attrs.get("step_h") or _step_h(df))
    rows, found = [], []
    for T in rps:
        hs_n = float(model.hs_isf(sea_state_h / (T * HOURS_PER_YEAR_CONTOUR)))
        out = outside_contour(model, h, t, T, sea_state_h)
        n_out = int(out.sum())
        n_hs = int((out & (h > hs_n)).sum())
        expected = 0.0 if years <= T else years / T * sea_state_h / step_h
        pot, lo, hi = (float(yr.loc[T, c]) for c in ("value", "ci_low", "ci_high"))
        rows.append(
            {
                "return_period_y": T,
                "hs_marginal_m": hs_n,
                "pot_hs_m": pot,
                "pot_ci_low_m": lo,
                "pot_ci_high_m": hi,
                "record_max_m": record_max,
                "n_outside": n_out,
                "n_outside_above_hs": n_hs,
                "n_outside_expected": expected,
            }
        )
        if np.isfinite(lo) and hs_n < lo:
            found.append(
                f"the {T:g}-year contour's marginal Hs {hs_n:.2f} m ({model.marginal}) is below "
                f"the POT/GPD interval [{lo:.2f}, {hi:.2f}] m ({ci:.0%}; estimate {pot:.2f} m) "
                f"for the same return period: the joint model misses the tail (record maximum "
                f"{record_max:.2f} m); use the tail-consistent marginal (--marginal tail)"
            )
        if n_out > expected:
            exp_txt = (
                f"none expected for a {T:g}-year contour from {years:.1f} years"
                if expected == 0
                else f"about {expected:.0f} expected in {years:.1f} years"
            )
            found.append(
                f"{n_out} recorded sea states ({n_out * step_h:g} h) lie outside the {T:g}-year "
                f"contour ({exp_txt}), {n_hs} of them above its largest Hs: the contour is "
                "exceeded by the record itself"
            )
    how = "the year fitted on its own" if annual == "fit" else "the year from its seasons"
    return ContourChecks(pd.DataFrame(rows), found, years, ci, f"POT/GPD (declustered), {how}")


def _step_h(df: pd.DataFrame) -> float:
    d = np.diff(pd.DatetimeIndex(df.index).as_unit("ns").asi8)
    return float(np.median(d) / 3.6e12) if d.size else 1.0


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
    method : extreme-value method, see :func:`wxops.weather.extremes.analysis.fit_extremes`.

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
