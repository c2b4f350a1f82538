"""The findings of an extreme-value analysis an engineer must see (docs/methods.md 10).

:class:`ExtremesWarning` (issued by :mod:`wxops.weather.extremes.analysis`) and the tests behind
it: a group **inconsistent** with the year (:func:`_inconsistent`), a **record maximum** the
fitted model makes improbable (:func:`_record_max_warning`) and a **second population** of the
largest storms in one 3-month window (:func:`_second_population`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import pandas as pd

from wxops.weather.errors import WxopsWarning
from wxops.weather.extremes.groups import GroupFit, _combined, _solve, _values
from wxops.weather.extremes.quantile import quantile
from wxops.weather.seasons import MONTHS

__all__ = ["ExtremesWarning"]


class ExtremesWarning(WxopsWarning):
    """A finding about an extreme-value analysis an engineer must see (record maximum,
    second population, inconsistent year and seasons)."""


def _inconsistent(
    rows: Sequence[dict],
    names: Sequence[str],
    fits: dict[str, GroupFit],
    listed: bool,
    lo: float,
    hi: float,
    rps: np.ndarray,
    ci: float,
) -> list[str]:
    """The groups whose T-year value exceeds the year's (``inconsistent: ...`` texts).

    Never when the year is derived (``Lambda_year >= Lambda_g``); flagged when the year is
    fitted on its own.

    Parameters
    ----------
    rows : the result's table as its rows (the year's, ``period = "all"``; the groups' when
        listed), read as they are (the table's values are these floats).
    names : the groups to check (the shown ones when listed, else the year's parts); those
        without a fit are skipped.
    fits : the groups' fits by name.
    listed : the groups have their own rows (their values are read there, else computed).
    lo, hi : the levels' range [variable's units]; ``rps`` the return periods [years].
    ci : the interval level [0..1] (no interval is computed here: point values only).
    """
    # the rows, not the frame: two filters of the frame per group cost more than the check
    yr = {r["return_period_y"]: r["value"] for r in rows if r["period"] == "all"}
    out = []
    for name in names:
        if name not in fits:
            continue
        if listed:  # the group's own rows hold its values
            gv = np.array([r["value"] for r in rows if r["period"] == name], dtype=float)
        else:
            gv = _values(_combined([fits[name]]), lo, hi, rps, 0, ci)[0]
        bad = [
            f"{T:g} y ({gv[i]:.2f} > {yr[T]:.2f})"
            for i, T in enumerate(rps)
            if np.isfinite(gv[i]) and np.isfinite(yr[T]) and gv[i] > yr[T] + 1e-9
        ]
        if bad:
            out.append(
                f"inconsistent: {name} exceeds the year at {', '.join(bad)}; the "
                "annual maximum is the largest of the seasonal ones (use the "
                "derived year, the default)"
            )
    return out


def _second_population(
    x: np.ndarray,
    t_h: np.ndarray,
    month: np.ndarray,
    years: float,
    min_sep: float,
    advice: str = "fit them apart (--by season)",
    q99: float | None = None,
) -> str | None:
    """The largest storms concentrated in one 3-month window (binomial, Bonferroni x12).

    ``advice``: what the user can do (it depends on what the analysis already did: seasons,
    populations from an event list; ``extremes._apart_advice``). ``q99``: the record's 0.99
    quantile when the caller has it (the year's ``p99``), else computed.
    """
    # scipy.special, not scipy.stats (0.6 s more to import for one binomial tail): the same
    # Boost incomplete beta, so the p-value is bit for bit binom.sf's (tests/test_startup.py)
    from scipy.special import betainc

    ok = ~np.isnan(x)
    if ok.sum() < 100:
        return None
    u = quantile(x[ok], 0.99) if q99 is None else float(q99)
    xv = x
    over = xv > u  # NaN compares False
    if not over.any():
        return None
    t = t_h[over]
    new = np.concatenate(([True], np.diff(t) > min_sep))
    starts = np.flatnonzero(new)
    vals = xv[over]
    peaks = np.maximum.reduceat(vals, starts)
    # month of each storm's peak: the first step of each storm at its maximum (vectorised)
    pos = np.flatnonzero(over)
    storm = np.cumsum(new) - 1
    at_max = np.flatnonzero(vals == peaks[storm])
    first = np.unique(storm[at_max], return_index=True)[1]
    pm = month[pos[at_max[first]]]
    n_top = int(max(10, round(years)))
    if peaks.size < 2 * n_top:
        return None
    top = pm[np.argsort(peaks)[::-1][:n_top]]
    # the 12 windows of 3 consecutive months, all at once (storms counted per month, summed
    # over each window); the first window with the smallest p-value
    win = (np.arange(12)[:, None] + np.arange(3)[None, :]) % 12 + 1  # (12, 3) months
    k_tops = np.bincount(top, minlength=13)[win].sum(axis=1)
    p_alls = np.bincount(pm, minlength=13)[win].sum(axis=1) / pm.size
    # P(K >= k), K ~ Bin(n_top, p): I_p(k, n_top - k + 1); 1 for k = 0
    sf = np.where(k_tops > 0, betainc(np.maximum(k_tops, 1), n_top - k_tops + 1, p_alls), 1.0)
    pvals = np.minimum(1.0, 12 * sf)
    j = int(np.argmin(pvals))
    pval, w, k_top, p_all = float(pvals[j]), win[j].tolist(), int(k_tops[j]), float(p_alls[j])
    if pval < 0.01 and k_top >= n_top / 2:
        name = f"{MONTHS[w[0] - 1]}-{MONTHS[w[-1] - 1]}"
        return (
            f"second population: {k_top} of the {n_top} largest storms fell in {name}, "
            f"which holds {p_all:.0%} of the {peaks.size} storms above the q0.99 threshold "
            f"(binomial p = {pval:.1g}); the largest events may come from another "
            f"population (e.g. tropical cyclones): {advice} before signing a "
            "single-population value"
        )
    return None


def _record_max_warning(
    lam: Callable[..., np.ndarray],
    lo: float,
    hi: float,
    x: np.ndarray,
    idx: pd.DatetimeIndex,
    years: float,
    units: str,
) -> str | None:
    ok = ~np.isnan(x)
    i = int(np.argmax(np.where(ok, x, -np.inf)))
    xmax = float(x[i])
    if years < 1:
        return None
    p = float(1.0 - np.exp(-years * lam(np.array([[xmax]]), False)[0, 0]))
    if not p < 0.05:  # a probable maximum: no warning, whatever x_N (its root not sought)
        return None
    x_n = float(_solve(lambda v: lam(v, False), lo, hi, np.array([[1.0 / years]]))[0, 0])
    u = f" {units}" if units else ""
    if np.isfinite(x_n) and xmax > x_n:
        return (
            f"record maximum {xmax:.2f}{u} ({idx[i]:%Y-%m-%d %H:%M}) is above the "
            f"{years:.0f}-year estimate for the record length ({x_n:.2f}{u}); the fit "
            f"gives such a maximum in {years:.0f} years a probability of {p:.1%} (< 5 %): "
            "a second population (e.g. tropical cyclones) or a poor fit; check before use"
        )
    return None
