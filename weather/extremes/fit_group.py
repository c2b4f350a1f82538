"""One group fitted by the chosen method, with its bootstrap (docs/methods.md 10).

:func:`_fit_group` turns a group's steps (:mod:`wxops.weather.extremes.periods`) into a
:class:`~wxops.weather.extremes.groups.GroupFit`: POT (declustered peaks and the GPD,
:mod:`~wxops.weather.extremes.gpd`), GEV of block maxima (:mod:`~wxops.weather.extremes.gev`)
or the 3-parameter Weibull of all sea states (:mod:`~wxops.weather.extremes.weibull3`), or an
unfitted group with its empirical rate and a note when there is too little to fit.
:func:`_fit_groups` fits each group of an analysis once, :func:`_the_year` gives the year's
``Lambda`` (the sum of its parts', or the year fitted on its own), both on the series as
:class:`_Series` holds it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from wxops.weather.errors import DataError
from wxops.weather.events import HOURS_PER_YEAR
from wxops.weather.extremes.gev import _gev_fit_rows, fit_gev
from wxops.weather.extremes.gpd import _fit_gpd, decluster_peaks, fit_gpd
from wxops.weather.extremes.groups import GroupFit, _combined
from wxops.weather.extremes.periods import (
    _Group,
    _year_fraction,
    auto_quantile,
    block_maxima,
    month_year,
)
from wxops.weather.extremes.quantile import quantile
from wxops.weather.extremes.weibull3 import _w3_boot, fit_weibull3
from wxops.weather.seasons import Period

__all__: list[str] = []


class _Series(NamedTuple):
    """The analysed variable on its time axis (in the order :func:`_fit_group` takes it)."""

    x: np.ndarray  # the variable at every step [its units], NaN = missing
    cover: np.ndarray  # steps covered: valid, or in a short gap (extremes._COVER_GAP_H)
    idx: pd.DatetimeIndex  # the steps (UTC, regular)
    dt_h: float  # the step [h]
    t_h: np.ndarray  # each step's time from the first [h]
    total_years: float  # the covered record [years]
    valid: np.ndarray  # steps with a value (bool), once for every group

    @property
    def month(self) -> np.ndarray:
        """Each step's calendar month (1-12, UTC)."""
        return month_year(self.idx)[0]


def _fit_group(
    g: _Group,
    method: str,
    x: np.ndarray,
    cover: np.ndarray,
    idx: pd.DatetimeIndex,
    dt_h: float,
    t_h: np.ndarray,
    total_years: float,
    valid: np.ndarray,
    *,
    q: float | None,
    min_sep: float,
    sea_state_h: float,
    n_boot: int,
    rng: np.random.Generator,
) -> GroupFit:
    if method == "gev":  # blocks of the period: neither the group's steps nor its years
        return _fit_gev_group(g, x, cover, idx, dt_h, n_boot, rng)
    m = g.mask & valid
    # a period's group holds its period's steps (g.mask is g.period.mask, _groups): its
    # covered time from the mask at hand
    covered = np.count_nonzero(g.mask & cover)
    years = (
        total_years
        if g.per_record_year
        else float(covered * dt_h / (HOURS_PER_YEAR * _year_fraction(g.period)))
    )
    vals = x[m]
    if method == "pot":
        if g.record_threshold:  # one level for every population: the record's quantile
            qq = 0.99 if q is None else float(q)
            u = quantile(x[~np.isnan(x)], qq)
        else:
            qq = auto_quantile(g.frac) if q is None else float(q)
            u = quantile(vals, qq)
        over = m & (x > u)  # the group's steps above u: declustered on those alone
        peaks = decluster_peaks(x[over], t_h[over], u, min_sep)
        rate = peaks.size / years
        p = {"threshold": u, "threshold_quantile": qq, "rate": rate}
        extra = {
            "n_peaks": int(peaks.size),
            "threshold": u,
            "threshold_quantile": qq,
            "rate_per_year": rate,
        }
        if peaks.size < 10:
            return GroupFit(
                g.name,
                method,
                years,
                peaks,
                p,
                fitted=False,
                extra=extra,
                note=f"only {peaks.size} peak(s) above the threshold: no fit "
                "(10 needed); empirical rate used",
            )
        xi, sig = _fit_gpd(peaks - u)
        boot = {}
        if n_boot:
            cb, sb = fit_gpd(rng.choice(peaks, size=(n_boot, peaks.size)) - u)
            boot = {"shape": cb, "scale": sb}
        note = (
            f"GPD shape {xi:.2f} < -0.5: irregular MLE, try another threshold" if xi < -0.5 else ""
        )
        return GroupFit(
            g.name,
            method,
            years,
            peaks,
            p | {"shape": xi, "scale": sig},
            boot,
            note=note,
            extra=extra | {"shape": xi, "scale": sig},
        )
    # weibull3: all sea states of the group
    n_per_year = (
        float(np.count_nonzero(m & cover) * dt_h / years / sea_state_h) if years > 0 else 0.0
    )
    extra = {"n_sea_states_per_year": n_per_year}
    try:
        b, gam, a = fit_weibull3(vals)
    except DataError as e:
        return GroupFit(
            g.name,
            method,
            years,
            vals,
            {"n_per_year": n_per_year},
            fitted=False,
            extra=extra,
            note=str(e),
        )
    boot = {}
    if n_boot:
        boot = _w3_boot(vals, g.period.period_year(*month_year(idx))[m], n_boot, rng)
    p = {"shape": b, "location": gam, "scale": a, "n_per_year": n_per_year}
    return GroupFit(
        g.name,
        method,
        years,
        vals,
        p,
        boot,
        extra=extra | {"shape": b, "location": gam, "scale": a},
    )


def _fit_gev_group(
    g: _Group,
    x: np.ndarray,
    cover: np.ndarray,
    idx: pd.DatetimeIndex,
    dt_h: float,
    n_boot: int,
    rng: np.random.Generator,
) -> GroupFit:
    """The ``gev`` fit of a group (:func:`_fit_group`): its block maxima, their GEV."""
    method = "gev"
    mx, _, left = block_maxima(
        x, cover, idx, dt_h, g.period, None if not g.per_record_year else g.mask
    )
    extra = {"n_blocks": int(mx.size), "blocks_left_out": left}
    years_b = float(mx.size)
    if mx.size < 5 or np.ptp(mx) == 0:
        return GroupFit(
            g.name,
            method,
            max(years_b, 1e-9),
            mx,
            {},
            fitted=False,
            extra=extra,
            note=f"{mx.size} complete block(s) (>= 90 % of steps): no GEV fit (5 needed)",
        )
    xi, mu, sig = fit_gev(mx)
    boot = {}
    if n_boot:
        res = _gev_fit_rows(rng.choice(mx, size=(n_boot, mx.size)), (mu, np.log(sig), xi))
        boot = {"shape": res[:, 0], "location": res[:, 1], "scale": res[:, 2]}
    note = f"{left} block(s) with < 90 % of steps left out" if left else ""
    return GroupFit(
        g.name,
        method,
        years_b,
        mx,
        {"shape": xi, "location": mu, "scale": sig},
        boot,
        note=note,
        extra=extra | {"shape": xi, "location": mu, "scale": sig},
    )


def _fit_groups(
    groups: Sequence[_Group], method: str, s: _Series, **kw: Any
) -> tuple[dict[str, GroupFit], list[str]]:
    """Each group fitted once (:func:`_fit_group`), in order; the groups without data left out.

    Parameters
    ----------
    groups : the groups (a group listed twice, the same object, is fitted once: the year's
        parts that are also shown).
    method, s, kw : the method, the series and the keywords of :func:`_fit_group`.

    Returns
    -------
    fits : the fit of each group with data, by name (in the groups' order: the bootstrap's
        random stream is drawn in that order).
    empty : the names of the groups without a valid value.
    """
    fits: dict[str, GroupFit] = {}
    empty = []
    valid = s.valid
    for g in {id(g): g for g in groups}.values():  # each group once
        if not (g.mask & valid).any():
            empty.append(g.name)
            continue
        fits[g.name] = _fit_group(g, method, *s, **kw)
    return fits, empty


def _the_year(
    annual: str,
    used: list[GroupFit],
    method: str,
    s: _Series,
    kw: dict[str, Any],
    own: GroupFit | None = None,
) -> tuple[GroupFit | None, Callable[..., np.ndarray], float, float]:
    """The year's ``Lambda``: the sum of its parts' (``derived``) or its own fit (``fit``).

    Parameters
    ----------
    annual : ``derived`` or ``fit``.
    used : the fits of the year's parts with data.
    method, s, kw : the method, the series and the keywords of :func:`_fit_group`.
    own : the year's group already fitted (``fit``; only without a bootstrap, whose draws from
        ``kw["rng"]`` would differ a second time), or None: fitted here.

    Returns
    -------
    year_fit : the year's own fit (``fit``), else None.
    lam_year : the year's ``Lambda(x)`` [1/year].
    lo, hi : the levels' range [variable's units]: at or below every fit's modelled range, and
        the bisection's first upper bound (the record's maximum + 1).
    """
    year_fit = None
    if annual == "fit":
        yg = _Group("all", Period("all"), np.ones(s.x.size, bool), 1.0, False)
        year_fit = own if own is not None else _fit_group(yg, method, *s, **kw)
        lam_year = _combined([year_fit])
    else:
        lam_year = _combined(used)
    lo = min(f.lower() for f in used + ([year_fit] if year_fit else []))
    hi = float(np.nanmax(s.x)) + 1.0
    return year_fit, lam_year, lo, hi
