"""Return-period values of Hs (or another variable) per season, month, sector and for the year.

docs/methods.md 3 and 10, RP-H103 8.3.4.2, 8.5.1.1, 8.5.4.1.

**One definition for every method.** Each group ``g`` (a season, a month, a
direction sector) gets ``Lambda_g(x)``, the mean number of independent
exceedances of the level ``x`` per year (within the group). The T-year value
``x_T`` solves ``Lambda(x_T) = 1/T``: the level exceeded on average once in T
years. With Poisson exceedances the group's annual-maximum distribution is
``F_g(x) = exp(-Lambda_g(x))``, so ``x_T`` is also ``F^-1(exp(-1/T))``
(``~ 1 - 1/T`` for T >= 5; it keeps the 1-year value 8.3.4.2 asks for defined).

**The year from its parts (default, ``annual="derived"``).** The annual
maximum is the largest of the groups' maxima: ``F_year = prod_g F_g``, i.e.
``Lambda_year = sum_g Lambda_g``. Then ``x_T(year) >= x_T(g)`` for every g and
T by construction (the issue #14 inconsistency cannot occur). The year is
derived from the seasons (default DJF, MAM, JJA, SON, or the user's seasons
when they cover each month once), from the months for ``by="month"``, from
the sectors for ``sectors=N``. ``annual="fit"`` fits the year on its own and
flags every ``x_T(year) < x_T(g)`` (warning starting ``inconsistent``).

Methods (``method``):

- ``pot``: peaks over threshold, GPD. Threshold ``u`` = a quantile of the
  group's values (default 0.99 for the year, ``1 - 0.01/f`` for a group
  holding a fraction ``f`` of the time: the same exceedance time per year);
  runs declustering (``min_separation_h``); GPD by maximum likelihood
  (:func:`fit_gpd`); ``Lambda(x) = lambda (1 + xi (x-u)/sigma)^(-1/xi)`` with
  ``lambda`` = peaks per year of data. A group with fewer than 10 peaks keeps
  its empirical rate (counted, noted). Bootstrap: peaks resampled.
- ``gev``: block maxima with a GEV (MLE, scipy): calendar years (or the
  season's months of each season-year; DJF counts to the year of its
  January) with at least 90 % of their steps present; the others are left
  out and counted (docs/methods.md 10). ``Lambda = -ln F_GEV``. Bootstrap: maxima
  resampled.
- ``weibull3``: the 3-parameter Weibull of all sea states (DNV-RP-C205's
  long-term Hs model), ``F(h) = 1 - exp(-((h-gamma)/alpha)^beta)`` by MLE
  (:func:`fit_weibull3`); ``Lambda(x) = n (1 - F(x))`` with ``n`` sea states
  of ``sea_state_h`` (default 3 h) per year. Sea states are not independent;
  this is the C205 convention, not a declustered estimate. Bootstrap: whole
  years resampled (keeps the dependence within a year).

Warnings (``ExtremesWarning``; the CLI prints them and lists them in JSON):

- ``record maximum ...``: the record's maximum is above the estimate for the
  record length ``x_N`` AND the fitted model gives a maximum that high in N
  years a probability below 5 % (``1 - exp(-N Lambda(max))``). A plain
  ``max > x_N`` would fire in about 63 % of records from a correct model.
- ``second population ...``: the largest storms (the N largest declustered
  peaks, at least 10) fall in one 3-month window far more often than the
  storms above the threshold do (binomial test, Bonferroni over 12 windows,
  p < 0.01, and at least half of them there): e.g. tropical cyclones on top of
  winter storms. A single-population fit is not what an engineer should sign.
- Record length (8.3.4.1): :class:`RecordLengthWarning` below 20 years, loud
  below 5.

Diagnostics (:func:`threshold_diagnostics`): mean residual life (mean excess
of the declustered peaks over ``u``, with a 95 % band) and parameter
stability (GPD shape and the modified scale ``sigma* = sigma - xi u``) over a
range of thresholds.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from wxops.weather.choices import ANNUAL_METHODS, EXTREMES_METHODS, SEASONAL_BY, check_choice
from wxops.weather.errors import DataError, InputError, RecordLengthWarning
from wxops.weather.events import HOURS_PER_YEAR, _check_frame
from wxops.weather.extremes.diagnostics import threshold_diagnostics
from wxops.weather.extremes.fit_group import _fit_groups, _Series, _the_year
from wxops.weather.extremes.periods import _groups
from wxops.weather.extremes.populations import apart_advice as advice
from wxops.weather.extremes.populations import checked_populations
from wxops.weather.extremes.record import record_length_warning
from wxops.weather.extremes.result import (
    ExtremesResult,
    _Rows,
    _shown_rows,
    _table,
    _year_rows,
)
from wxops.weather.extremes.warnings import (
    ExtremesWarning,
    _inconsistent,
    _record_max_warning,
    _second_population,
)
from wxops.weather.seasons import Period

__all__ = [
    "DEFAULT_RETURN_PERIODS",
    "MAX_BOOT",
    "METHOD_CHOICES",
    "check_n_boot",
    "fit_extremes",
    "return_levels",
]

METHOD_CHOICES = EXTREMES_METHODS


MAX_BOOT = 10_000  # bootstrap resamples accepted (the CLI and hservice bound it too)


DEFAULT_RETURN_PERIODS = (1.0, 3.0, 5.0, 10.0, 25.0)


_COVER_GAP_H = 6.0  # gaps up to this long count as covered time (the docs/methods.md 1.3 default)


def check_n_boot(n_boot: int) -> int:
    """``n_boot`` as an int in ``[0, MAX_BOOT]``; InputError otherwise (absurd values refused)."""
    try:
        n = int(n_boot)
    except (TypeError, ValueError):
        raise InputError(f"n_boot {n_boot!r} must be a whole number of resamples") from None
    if n != n_boot or not 0 <= n <= MAX_BOOT:
        raise InputError(f"n_boot {n_boot!r} must be a whole number between 0 and {MAX_BOOT}")
    return n


def _check_arguments(
    df: pd.DataFrame,
    variable: str,
    by: str,
    method: str,
    annual: str,
    return_periods: Iterable[float],
    threshold_quantile: float | None,
    n_boot: int,
    ci: float,
) -> tuple[np.ndarray, int]:
    """The arguments of :func:`fit_extremes` checked (InputError, DataError otherwise).

    The sea-state duration and the sectors next (:func:`_check_sea_state_sectors`).

    Returns
    -------
    rps : the return periods [years] as floats.
    n_boot : the bootstrap resamples as an int (:func:`check_n_boot`).
    """
    if method not in METHOD_CHOICES:
        raise InputError(f"method {method!r}: choose one of {', '.join(METHOD_CHOICES)}")
    check_choice("annual", annual, ANNUAL_METHODS)
    if by == "year":
        raise InputError(
            "extremes per single year are not meaningful; use --by all, month or season"
        )
    check_choice("--by", by, SEASONAL_BY)
    if variable not in df.columns:
        raise DataError(
            f"variable {variable!r} is not in the series; available variables: "
            f"{', '.join(map(str, df.columns))}"
        )
    rps = np.array([float(x) for x in return_periods])
    if not rps.size or any(not np.isfinite(x) or x <= 0 for x in rps):
        raise InputError(f"return periods {rps.tolist()} must be positive numbers of years")
    if threshold_quantile is not None and not 0.5 <= threshold_quantile < 1:
        raise InputError(f"threshold quantile {threshold_quantile} must be in [0.5, 1)")
    n_boot = check_n_boot(n_boot)
    if not 0 < ci < 1:
        raise InputError(f"ci {ci} must be between 0 and 1")
    return rps, n_boot


def _check_sea_state_sectors(sea_state_h: float, sectors: int | None, by: str) -> None:
    """The ``weibull3`` sea-state duration [h] and the number of sectors checked (InputError)."""
    if not np.isfinite(sea_state_h) or sea_state_h <= 0:
        raise InputError(f"sea-state duration {sea_state_h} h must be positive")
    if sectors is not None:
        if by != "all":
            raise InputError("--sectors works with --by all (sectors of the whole year)")
        if not isinstance(sectors, (int, np.integer)) or not 2 <= sectors <= 36:
            raise InputError(f"--sectors {sectors!r} must be a whole number from 2 to 36")


def _series(df: pd.DataFrame, variable: str) -> tuple[_Series, list[warnings.WarningMessage]]:
    """The variable's steps, its covered time and record length (docs/methods.md 1.3, 3).

    Returns
    -------
    series : the variable on its time axis (:class:`_Series`).
    rec : the record-length warnings (:func:`record_length_warning`), caught to be issued
        after the analysis' own.
    """
    idx, dt_h = _check_frame(df)
    x = df[variable].to_numpy(dtype=float)
    valid = ~np.isnan(x)
    if not valid.any():
        raise DataError(f"variable {variable!r} has no valid values")
    cover = _covered(valid, int(np.floor(_COVER_GAP_H / dt_h + 1e-9)))
    total_years = cover.sum() * dt_h / HOURS_PER_YEAR
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always", RecordLengthWarning)
        record_length_warning(total_years)
    # [h] from the first step, from the index's integers in its own unit (as_unit("ns") would
    # copy a tz-aware index twice): the same ns differences, divided as before
    t = idx.asi8
    ns = _NS_PER[idx.unit]
    t_h = ((t - t[0]) * ns if ns != 1 else t - t[0]) / 3.6e12
    return _Series(x, cover, idx, dt_h, t_h, total_years, valid), rec


_NS_PER = {"s": 1_000_000_000, "ms": 1_000_000, "us": 1_000, "ns": 1}  # ns per index unit


def _covered(valid: np.ndarray, max_steps: int) -> np.ndarray:
    """Steps with a value or inside an interior gap of at most ``max_steps`` steps (bool).

    The steps :func:`~wxops.weather.gaps.fill_short_gaps` would give a value (its result not
    NaN), from the gaps' edges alone: no values interpolated.
    """
    if valid.all() or not valid.any() or max_steps <= 0:
        return valid.copy()
    nan = ~valid
    d = np.diff(nan.view(np.int8), prepend=np.int8(0), append=np.int8(0))
    st, en = np.flatnonzero(d == 1), np.flatnonzero(d == -1)  # NaN runs [st, en)
    short = (st > 0) & (en < valid.size) & (en - st <= max_steps)
    edges = np.zeros(valid.size + 1, dtype=np.int8)  # +1 at a short gap's start, -1 at its end
    edges[st[short]] = 1  # runs never touch: a start is never another run's end
    edges[en[short]] = -1
    return valid | (np.cumsum(edges[:-1]) > 0)


def fit_extremes(
    df: pd.DataFrame,
    variable: str = "hs",
    *,
    by: str = "all",
    seasons: Sequence[Period | str] | None = None,
    sectors: int | None = None,
    direction: str | None = None,
    method: str = "pot",
    annual: str = "derived",
    return_periods: Iterable[float] = DEFAULT_RETURN_PERIODS,
    threshold_quantile: float | None = None,
    min_separation_h: float = 48.0,
    sea_state_h: float = 3.0,
    n_boot: int = 200,
    ci: float = 0.90,
    seed: int = 0,
    diagnostics: bool = False,
    populations: pd.DataFrame | str | Path | None = None,
) -> ExtremesResult:
    """Return values for the year and per season / month / direction sector (see module doc).

    Parameters
    ----------
    df : regular UTC series, NaN = missing.
    variable : canonical column, default ``hs`` [m].
    by : ``all`` | ``season`` | ``month``.
    seasons : seasons for ``by="season"`` (default DJF, MAM, JJA, SON).
    sectors : number of equal direction sectors (``by="all"`` only); the
        direction column is ``direction`` (default ``wave_dir`` for hs,
        ``wind_dir`` for wind_speed), "coming from", sector 0 centred on north.
    method : ``pot`` | ``gev`` | ``weibull3``.
    annual : ``derived`` (``F_year = prod F_group``, default) or ``fit`` (the
        year fitted on its own; violations of ``x_T(year) >= x_T(group)`` flagged).
    return_periods : T [years].
    threshold_quantile : POT threshold quantile for every group; None: 0.99 scaled.
    min_separation_h : POT declustering separation [h].
    sea_state_h : sea-state duration for ``weibull3`` [h] (C205: 3 h).
    n_boot, ci, seed : bootstrap resamples (0..10000), interval level, RNG seed.
    diagnostics : also compute :func:`threshold_diagnostics` (whole record).
    populations : an event list (a CSV or :func:`read_event_list`'s frame; by "all"): its populations.

    Returns
    -------
    ExtremesResult; ``table`` rows: the year first (``period = "all"``) then the
    groups, each with ``period, return_period_y, value, ci_low, ci_high, method,
    method_id`` and the fit's parameters, the period's distribution and ``note``.
    """
    rps, n_boot = _check_arguments(
        df, variable, by, method, annual, return_periods, threshold_quantile, n_boot, ci
    )
    _check_sea_state_sectors(sea_state_h, sectors, by)
    populations = checked_populations(populations, by, sectors)
    s, rec = _series(df, variable)
    years = s.total_years  # the covered record [years]
    caught = [str(w.message) for w in rec]
    rng = np.random.default_rng(seed)
    grouping = (by, seasons, sectors, direction)
    valid = s.valid
    parts, shown, year_from = _groups(df, variable, *grouping, s.idx, valid, populations)
    kw: dict[str, Any] = {  # typed for mypy: the keywords of _fit_group
        "q": threshold_quantile,
        "min_sep": min_separation_h,
        "sea_state_h": sea_state_h,
        "n_boot": n_boot,
        "rng": rng,
    }
    listed = by != "all" or sectors is not None or populations is not None  # rows of their own
    # not listed, the one group shown is the year ("all"): no row of its own, and with a
    # derived year only result.fits holds its fit, so that fit waits for the first look there
    # (the same numbers: nothing draws from rng after it). Fitted on its own with n_boot = 0
    # it is the year's fit (no random draw: the same fit twice).
    later = not listed and annual != "fit"
    fits, empty = _fit_groups(parts if later else parts + shown, method, s, **kw)
    used = [fits[g.name] for g in parts if g.name in fits]
    if not used:
        raise DataError(f"no {variable} data in any of {year_from}")
    own = fits.get("all") if not listed and not n_boot else None
    year_fit, lam_year, lo, hi = _the_year(annual, used, method, s, kw, own)

    r = _Rows(
        method, threshold_quantile, min_separation_h, sea_state_h, ci, n_boot, rps, lo, hi, years
    )
    rows = _year_rows(r, year_fit, used, lam_year, year_from, empty, parts, s.x[valid])
    if listed:
        rows += _shown_rows(r, shown, fits, s.x)
    out = _table(rows, variable, years, method, "fit" if year_fit else year_from)

    # the findings: consistency (always true when derived; flagged when the year is fitted on
    # its own), an improbable record maximum, a second population
    names = [g.name for g in (shown if listed else parts)]
    if year_fit is not None:  # a derived year is never below its parts (Lambda_year >= Lambda_g)
        caught += _inconsistent(rows, names, fits, listed, lo, hi, rps, ci)
    units = (df.attrs.get("units") or {}).get(variable, "")
    finds = [
        _record_max_warning(lam_year, lo, hi, s.x, s.idx, years, units),
        _second_population(
            s.x,
            s.t_h,
            s.month,
            years,
            min_separation_h,
            advice(by, year_from),
            # the year's p99 (its rows come first) is the record's 0.99 quantile: not again
            float(rows[0]["p99"]),
        ),
    ]
    caught += [w for w in finds if w]
    # issued here, not in a helper: the warnings point at fit_extremes' caller
    for w in caught[len(rec) :]:
        warnings.warn(w, ExtremesWarning, stacklevel=2)
    for w in rec:
        warnings.warn(w.message, w.category, stacklevel=2)
    diag = None
    if diagnostics:
        diag = threshold_diagnostics(df, variable, min_separation_h=min_separation_h)
    all_fits = dict(fits) | ({"all": year_fit} if year_fit else {})
    res = ExtremesResult(out, all_fits, out.attrs["year_from"], caught, diag, lam_year, years)
    if later:  # the year's own fit on the first look at res.fits, after the parts' (rng order)
        s_own = s._replace(x=s.x.copy())  # as it is now, whatever the caller does to df
        res.fit_later(lambda: all_fits | _fit_groups(shown, method, s_own, **kw)[0])
    return res


def return_levels(
    df: pd.DataFrame,
    variable: str = "hs",
    *,
    by: str = "all",
    seasons: Sequence[Period | str] | None = None,
    return_periods: Iterable[float] = DEFAULT_RETURN_PERIODS,
    threshold_quantile: float | None = None,
    min_separation_h: float = 48.0,
    n_boot: int = 200,
    ci: float = 0.90,
    seed: int = 0,
    method: str = "pot",
    annual: str = "derived",
    sectors: int | None = None,
    sea_state_h: float = 3.0,
) -> pd.DataFrame:
    """Return-period values of the requested periods (the table of :func:`fit_extremes`).

    ``by="all"``: the year's rows (derived from DJF, MAM, JJA, SON by default);
    ``by="season"`` / ``"month"``: the periods' rows only (concatenate with
    ``by="all"`` for both; with the default seasons the year is the one derived
    from them). ``sectors``: the sectors' rows. Warnings are issued as Python
    warnings (:class:`RecordLengthWarning`, :class:`ExtremesWarning`).
    """
    r = fit_extremes(
        df,
        variable,
        by=by,
        seasons=seasons,
        return_periods=return_periods,
        threshold_quantile=threshold_quantile,
        min_separation_h=min_separation_h,
        n_boot=n_boot,
        ci=ci,
        seed=seed,
        method=method,
        annual=annual,
        sectors=sectors,
        sea_state_h=sea_state_h,
    )
    t = r.table
    keep = t["period"] == "all" if by == "all" and sectors is None else t["period"] != "all"
    out = t[keep].reset_index(drop=True)
    out.attrs = dict(t.attrs)
    return out
