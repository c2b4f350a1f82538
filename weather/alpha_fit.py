"""Site-specific alpha factors from archived forecasts (ALPHA.md method; DNV-OS-H101 2011 B704).

The method behind OS-H101 Table 4-1, reconstructed from the DNV JIP of
2005-07 (Wilcken 2012; Wu and Gao 2021), restated in ALPHA.md:

1. error ``e = Hs_forecast - Hs_observed`` grouped by observed Hs (1 m bands)
   and lead time: bias ``b`` and standard deviation ``s`` per group
   (:func:`error_statistics`);
2. half of a positive bias: ``b' = b/2`` if ``b > 0`` else ``b``;
3. waves in the operation ``n = T_POP * 3600 / Tp``, ``Tp = Tz / 0.7777``
   (JONSWAP gamma 3.3), ``Tz`` the middle of ``8.9 sqrt(Hs/g) .. 13 s``,
   evaluated at ``Hs = OP_LIM`` (the tabulated column);
4. largest of ``n`` Rayleigh waves ``P(Hmax > x | Hs) = 1 - (1 - exp(-2 x^2/Hs^2))^n``;
5. ``Hmax_design`` solves ``P(Hmax > H | Hs = h + b') = 1e-4``; ``Hmax_WF``
   solves ``integral P(Hmax > H | Hs = x) N(x; h, s) dx = 1e-4`` (true Hs
   normal around ``h``, truncated at 0 and renormalised);
6. ``alpha(h, T_POP) = Hmax_design / Hmax_WF``.

The lead time used for a ``T_POP`` row is ``T_POP`` itself (linear
interpolation between tabulated lead times when it is not tabulated).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import optimize

from wxops.weather.alpha import AlphaTable
from wxops.weather.errors import DataError, InputError
from wxops.weather.wavephysics import TZ_MAX_S, G, n_waves, tz_min_s

__all__ = [
    "G",
    "TP_OVER_TZ",
    "waves_in_operation",
    "hmax_exceedance",
    "hmax_design",
    "hmax_forecast",
    "alpha_cell",
    "alpha_from_error_stats",
    "error_statistics",
    "fit_site_alpha",
    "AlphaFit",
    "DEFAULT_T_POP_H",
    "DEFAULT_OP_LIM_M",
]

TP_OVER_TZ = 1.0 / 0.7777  # JONSWAP gamma = 3.3 (ALPHA.md step 3)
DEFAULT_T_POP_H = (12.0, 24.0, 36.0, 48.0, 72.0)
DEFAULT_OP_LIM_M = (1.0, 2.0, 4.0, 6.0)
_P_TARGET = 1e-4  # OS-H101 B704


def waves_in_operation(t_pop_h: float, hs_m: float | np.ndarray) -> float | np.ndarray:
    """Number of waves in ``T_POP`` [h] at ``Hs`` [m] (OS-H101 alpha method, step 3).

    ``N = T_POP / Tp`` with ``Tp = Tz / 0.7777`` (JONSWAP, gamma 3.3) and ``Tz`` the middle of
    the 4.3.2.1 range ``8.9 sqrt(Hs/g) .. 13 s`` (:mod:`wxops.weather.wavephysics`).
    """
    tz = 0.5 * (tz_min_s(hs_m) + TZ_MAX_S)
    return n_waves(t_pop_h, tz * TP_OVER_TZ)


def hmax_exceedance(h_m: float, hs_m: float | np.ndarray, n: float | np.ndarray) -> np.ndarray:
    """``P(Hmax > h | Hs)`` for the largest of ``n`` Rayleigh wave heights (ALPHA.md step 4)."""
    hs = np.asarray(hs_m, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        p1 = np.exp(-2.0 * h_m**2 / np.where(hs > 0, hs, np.nan) ** 2)
        out = -np.expm1(n * np.log1p(-p1))  # 1 - (1 - p1)^n, accurate for tiny p1
    return np.where(hs > 0, out, 0.0)


def _solve(f, hi: float) -> float:
    return float(optimize.brentq(f, 1e-6, hi, xtol=1e-10, rtol=1e-12))


def hmax_design(h_m: float, bias_m: float, t_pop_h: float, *, p: float = _P_TARGET) -> float:
    """``Hmax_design`` [m]: ``P(Hmax > H | Hs = h + b') = p`` with ``b'`` the halved positive bias."""
    b = bias_m / 2.0 if bias_m > 0 else bias_m
    hs = h_m + b
    if hs <= 0:
        raise InputError(f"OP_LIM {h_m:g} m plus bias {b:g} m is not a positive Hs")
    n = waves_in_operation(t_pop_h, h_m)
    return _solve(lambda x: float(hmax_exceedance(x, hs, n)) - p, 20.0 * hs)


def hmax_forecast(
    h_m: float, std_m: float, t_pop_h: float, *, p: float = _P_TARGET, n_nodes: int = 4001
) -> float:
    """``Hmax_WF`` [m]: ``integral P(Hmax > H | Hs = x) N(x; h, s) dx = p`` (truncated at 0)."""
    if not std_m > 0:
        raise InputError(f"forecast error standard deviation must be > 0 m, got {std_m}")
    x = np.linspace(max(1e-6, h_m - 9.0 * std_m), h_m + 9.0 * std_m, n_nodes)
    w = np.exp(-0.5 * ((x - h_m) / std_m) ** 2)
    w /= np.trapezoid(w, x)  # renormalised over x > 0
    n = waves_in_operation(t_pop_h, h_m)
    return _solve(
        lambda H: float(np.trapezoid(hmax_exceedance(H, x, n) * w, x)) - p,
        20.0 * (h_m + 9.0 * std_m),
    )


def alpha_cell(h_m: float, t_pop_h: float, bias_m: float, std_m: float) -> float:
    """Alpha for ``OP_LIM = h_m`` [m] and ``T_POP`` [h]: ``Hmax_design / Hmax_WF`` (ALPHA.md 6)."""
    return hmax_design(h_m, bias_m, t_pop_h) / hmax_forecast(h_m, std_m, t_pop_h)


def _at(table: pd.DataFrame, band_m: float, lead_h: float) -> float:
    """Value of a (band x lead) table at an exact band and a lead interpolated linearly."""
    if band_m not in table.index:
        return float("nan")
    row = table.loc[band_m].dropna()
    leads = row.index.to_numpy(float)
    if leads.size == 0 or lead_h < leads.min() or lead_h > leads.max():
        return float("nan")
    return float(np.interp(lead_h, leads, row.to_numpy(float)))


def alpha_from_error_stats(
    bias: pd.DataFrame,
    std: pd.DataFrame,
    *,
    t_pop_h=DEFAULT_T_POP_H,
    op_lim_m=DEFAULT_OP_LIM_M,
    name: str = "site-fit",
    meta: dict | None = None,
) -> AlphaTable:
    """Alpha table from error statistics (index: observed-Hs band [m]; columns: lead time [h]).

    Each ``OP_LIM`` column uses the band equal to it; each ``T_POP`` row the
    lead time ``T_POP`` (interpolated between tabulated leads). Cells without
    statistics are NaN; alpha is capped at 1 (OS-H101 B701: ``alpha <= 1``).
    """
    bias = bias.copy()
    std = std.copy()
    for t in (bias, std):
        t.index = t.index.astype(float)
        t.columns = pd.Index(t.columns).astype(float)
    vals = np.full((len(t_pop_h), len(op_lim_m)), np.nan)
    for i, tp in enumerate(t_pop_h):
        for j, h in enumerate(op_lim_m):
            b, s = _at(bias, float(h), float(tp)), _at(std, float(h), float(tp))
            if np.isfinite(b) and np.isfinite(s) and s > 0:
                vals[i, j] = min(alpha_cell(float(h), float(tp), b, s), 1.0)  # alpha <= 1 (B701)
    m = {
        "title": "site-specific alpha (ALPHA.md method)",
        "source": "wxops.weather.alpha_fit.alpha_from_error_stats",
        "standard": "os-h101-2011",
        "confidence": "site statistics",
        "arrangement": "as in the archived forecasts",
        **(meta or {}),
    }
    return AlphaTable(
        name=name,
        rows_h=np.asarray(t_pop_h, float),
        columns=tuple(float(h) for h in op_lim_m),
        values=vals,
        meta=m,
    )


def error_statistics(
    archive: pd.DataFrame,
    truth: pd.DataFrame | pd.Series,
    *,
    variable: str = "hs",
    band_m: float = 1.0,
    lead_bins_h=None,
    min_count: int = 2,
    tolerance_min: float = 0.0,
) -> pd.DataFrame:
    """Forecast error ``forecast - observed`` by observed band and lead time (ALPHA.md step 1).

    Parameters
    ----------
    archive : DataFrame with columns ``time`` (valid time, UTC), ``lead_h`` [h]
        and ``variable`` (one row per forecast value; ``store.forecast_archive``).
    truth : observed/hindcast series: a DataFrame with a UTC DatetimeIndex and a
        ``variable`` column, or a Series.
    band_m : band width [m]; a value belongs to the band of the nearest
        multiple (the "1 m" band is [0.5, 1.5) m).
    lead_bins_h : lead times to group on; each forecast goes to the nearest
        (None: the distinct ``lead_h`` values).
    tolerance_min : pair a forecast with the nearest observation within this
        many minutes (0: the same time exactly).

    Returns
    -------
    DataFrame with columns ``hs_band_m``, ``lead_h``, ``n``, ``bias_m``, ``std_m``
    (sample standard deviation, ddof=1); groups with fewer than ``min_count``
    pairs are dropped.
    """
    for c in ("time", "lead_h", variable):
        if c not in archive.columns:
            raise DataError(
                f"forecast archive has no column {c!r} (columns: {list(archive.columns)})"
            )
    obs = truth[variable] if isinstance(truth, pd.DataFrame) else truth
    obs = obs.dropna()
    t = pd.DatetimeIndex(pd.to_datetime(archive["time"], utc=True))
    obs = obs[~obs.index.duplicated()].sort_index()
    if tolerance_min > 0:
        o = obs.reindex(
            t, method="nearest", tolerance=pd.Timedelta(minutes=tolerance_min)
        ).to_numpy(float)
    else:
        o = obs.reindex(t).to_numpy(float)  # exact valid-time match
    f = archive[variable].to_numpy(float)
    lead = archive["lead_h"].to_numpy(float)
    ok = np.isfinite(o) & np.isfinite(f) & np.isfinite(lead)
    if not ok.any():
        raise DataError(f"no forecast value of {variable!r} has an observation at the same time")
    o, f, lead = o[ok], f[ok], lead[ok]
    if lead_bins_h is not None:
        bins = np.sort(np.asarray(lead_bins_h, float))
        k = (
            np.clip(np.searchsorted(bins, lead), 1, bins.size - 1)
            if bins.size > 1
            else np.zeros(lead.size, int)
        )
        if bins.size > 1:
            k = np.where(np.abs(lead - bins[k - 1]) <= np.abs(bins[k] - lead), k - 1, k)
        lead = bins[k]
    df = pd.DataFrame(
        {"hs_band_m": np.floor(o / band_m + 0.5) * band_m, "lead_h": lead, "e": f - o}
    )
    g = df.groupby(["hs_band_m", "lead_h"])["e"]
    out = pd.DataFrame({"n": g.size(), "bias_m": g.mean(), "std_m": g.std(ddof=1)}).reset_index()
    return out[out["n"] >= min_count].reset_index(drop=True)


@dataclass
class AlphaFit:
    """Result of :func:`fit_site_alpha`: the error statistics and the derived table."""

    stats: pd.DataFrame
    table: AlphaTable

    def bias_table(self) -> pd.DataFrame:
        return self.stats.pivot(index="hs_band_m", columns="lead_h", values="bias_m")

    def std_table(self) -> pd.DataFrame:
        return self.stats.pivot(index="hs_band_m", columns="lead_h", values="std_m")


def fit_site_alpha(
    archive: pd.DataFrame,
    truth: pd.DataFrame | pd.Series,
    *,
    t_pop_h=DEFAULT_T_POP_H,
    op_lim_m=DEFAULT_OP_LIM_M,
    lead_bins_h=None,
    min_count: int = 30,
    name: str = "site-fit",
    meta: dict | None = None,
    tolerance_min: float = 0.0,
) -> AlphaFit:
    """Site-specific alpha by T_POP and OP_LIM from paired forecast/truth series (ALPHA.md)."""
    stats = error_statistics(
        archive, truth, lead_bins_h=lead_bins_h, min_count=min_count, tolerance_min=tolerance_min
    )
    fit = AlphaFit(
        stats=stats, table=AlphaTable(name, np.asarray(t_pop_h, float), (), np.empty((0, 0)))
    )
    fit.table = alpha_from_error_stats(
        fit.bias_table(), fit.std_table(), t_pop_h=t_pop_h, op_lim_m=op_lim_m, name=name, meta=meta
    )
    return fit
