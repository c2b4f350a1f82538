"""Persistence statistics per criterion and period (RP-H103 8.5.2, 8.5.1.4, docs/methods.md 2-3).

One row per criterion x period with ``Ttot_h``, ``Nc``, ``Ns``, ``tau_c_h``,
``tau_s_h``, ``Tc_h``, ``Ts_h`` over the complete events, the censored counts
and durations, Weibull fits of calm and storm durations with KS, the
Weibull mean ``tc Gamma(1/beta + 1)``, the 8.5.2.4 approximations (``Ttot
F_Hs / Nc`` and Graham's ``A (-ln F_Hs)^(-1/beta)`` with a site ``A``, ``beta``
fitted over the thresholds of the table), optionally the 8.5.2.5-6 functions
at ``t'``, the spread between years (P10/P50/P90) and the data basis.

Period rule (8.5.1.4): an event belongs to the period of its first step and is
followed to the next crossing, even past the period's end. ``p_calm`` (the
``F_Hs(Hs')`` of 8.5.2.4-5) is the fraction of the period's known steps where
the criterion holds.

Empty results: a criterion with no complete event anywhere in the record is
a :class:`DataError` (never a table of NaN). When only some periods lack
complete events, their statistics are NaN and the row's ``note`` says why.
Months, default seasons and years without data are left out; a season the
user named that has no data (an empty period) is a :class:`DataError`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import pandas as pd

from wxops.weather.criteria import Criterion, Limit
from wxops.weather.errors import DataError, InputError
from wxops.weather.events import Events, Prepared, detect_events, prepare
from wxops.weather.periods import (
    BASIS_KEYS,
    PeriodCells,
    by_list,
    criteria_list,
    period_cells,
    year_groups,
)
from wxops.weather.seasons import Calendar, Period, spread
from wxops.weather.weibull import (
    METHODS,
    WeibullFit,
    duration_functions,
    graham_fit,
    tau_c_from_fhs,
    tau_c_graham,
)
from wxops.weather.weibull_groups import fit_weibull_groups

__all__ = ["persistence_table", "tidy", "tidy_functions", "fit_of", "FIT_KEYS", "FUNCTION_KEYS"]

#: keys of a Weibull fit dict (``weibull_calm``), the ``wc_*`` / ``ws_*`` columns of :func:`tidy`
FIT_KEYS = ("method", "scale_h", "shape", "ks", "ks_critical", "supported")
#: keys of one ``duration_functions`` entry (RP-H103 8.5.2.5-6 at one ``t'``)
FUNCTION_KEYS = (
    "t_prime_h",
    "lambda_fit",
    "lambda_emp",
    "p_calm_longer_fit",
    "p_calm_longer_emp",
    "n_shorter_fit",
    "n_shorter_emp",
    "tau_shorter_h_fit",
    "tau_shorter_h_emp",
)
_FIT_PREFIX = {"weibull_calm": "wc", "weibull_storm": "ws"}

_CATS = ("calm", "storm", "calm_x", "storm_x")  # complete calm/storm, censored calm/storm


def _event_cells(
    ev: Events, ev_cell: np.ndarray, n_cells: int
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Event counts and hours per calendar cell (of the first step) for the four categories."""
    cens = ev.censored
    masks = (ev.calm & ~cens, ~ev.calm & ~cens, ev.calm & cens, ~ev.calm & cens)
    n = {k: np.bincount(ev_cell[m], minlength=n_cells) for k, m in zip(_CATS, masks)}
    h = {
        k: np.bincount(ev_cell[m], weights=ev.duration_h[m], minlength=n_cells)
        for k, m in zip(_CATS, masks)
    }
    return n, h


_MEAN_DAYS = np.array([31, 28.2425, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31])
MIN_YEAR_COVER = 0.5  # a period-year enters the spread with data for >= half its time


def _year_spread(
    pc: PeriodCells, en: dict, eh: dict, p: Period, cm: np.ndarray, dt_h: float
) -> dict[str, float]:
    """Per-period-year tau_c, Nc and p_calm, and their P10/P50/P90 across years.

    Only period-years with data (after gap filling) for at least ``MIN_YEAR_COVER``
    of their length count: the partial first and last years (e.g. a winter of the
    record's last December alone) would bias the counts ``Nc`` low.
    """
    years, code = year_groups(pc, p, cm, pc.known_cells)
    ny = years.size
    ok = code >= 0
    c = code[ok]
    known_n = np.bincount(c, weights=pc.known_cells[ok], minlength=ny)
    calm_n = np.bincount(c, weights=pc.calm_cells[ok], minlength=ny)
    nc = np.bincount(c, weights=en["calm"][ok], minlength=ny)
    tc = np.bincount(c, weights=eh["calm"][ok], minlength=ny)
    full_h = 24.0 * _MEAN_DAYS[np.asarray(p.months) - 1].sum()
    full = known_n * dt_h >= MIN_YEAR_COVER * full_h
    with np.errstate(invalid="ignore", divide="ignore"):
        tau = np.where(nc > 0, tc / nc, np.nan)
    out: dict[str, float] = {}
    for key, v in (("tau_c_h", tau), ("Nc", nc), ("p_calm", calm_n / known_n)):
        out[f"{key}_p10"], out[f"{key}_p50"], out[f"{key}_p90"] = spread(v[full])
    out["n_years"] = int(full.sum())
    return out


def _as_dict(f: WeibullFit | None, method: str) -> dict | None:
    if f is None:
        return None
    return {
        "scale_h": f.scale_h,
        "shape": f.shape,
        "ks": f.ks,
        "method": method,
        "ks_critical": f.ks_critical,
        "supported": f.supported,
    }


def _fit_periods(
    ev: Events, emasks: list[np.ndarray], weibull: str, unit: float | None
) -> tuple[list[WeibullFit | None], list[WeibullFit | None]]:
    """Calm and storm Weibull fits of every period, in one vectorised call."""
    cens, d = ev.censored, ev.duration_h
    groups_t, groups_c = [], []
    for kind in (ev.calm, ~ev.calm):
        sel_kind = kind if weibull == "censored" else kind & ~cens
        for em in emasks:
            sel = em & sel_kind
            groups_t.append(d[sel])
            groups_c.append(cens[sel])
    fits = fit_weibull_groups(groups_t, groups_c, weibull, unit=unit)
    k = len(emasks)
    return fits[:k], fits[k:]


def _row(
    prep: Prepared,
    ev: Events,
    pc: PeriodCells,
    en: dict,
    eh: dict,
    p: Period,
    cm: np.ndarray,
    emask: np.ndarray,
    fc: WeibullFit | None,
    fs: WeibullFit | None,
    *,
    weibull: str,
    t_prime_h: list[float],
    spread_years: bool,
) -> dict:
    nc, ns = int(en["calm"][cm].sum()), int(en["storm"][cm].sum())
    tc_h, ts_h = float(eh["calm"][cm].sum()), float(eh["storm"][cm].sum())
    p_calm = float(pc.calm_cells[cm].sum() / pc.known_cells[cm].sum())
    wc, ws = _as_dict(fc, weibull), _as_dict(fs, weibull)
    notes = []
    if nc == 0:
        notes.append("no complete calm event in period")
    if ns == 0:
        notes.append("no complete storm event in period")
    if nc and wc is None:
        notes.append("too few calm events for a Weibull fit")
    row = {
        "criterion": prep.criterion.text,
        "period": p.name,
        "Ttot_h": tc_h + ts_h,
        "Nc": nc,
        "Ns": ns,
        "tau_c_h": tc_h / nc if nc else np.nan,
        "tau_s_h": ts_h / ns if ns else np.nan,
        "Tc_h": tc_h,
        "Ts_h": ts_h,
        "censored_calm": int(en["calm_x"][cm].sum()),
        "censored_storm": int(en["storm_x"][cm].sum()),
        "censored_calm_h": float(eh["calm_x"][cm].sum()),
        "censored_storm_h": float(eh["storm_x"][cm].sum()),
        "weibull_calm": wc,
        "weibull_storm": ws,
        "tau_c_weibull_h": fc.mean_h if fc else np.nan,
        "tau_s_weibull_h": fs.mean_h if fs else np.nan,
        "p_calm": p_calm,
        "tau_c_fhs_h": tau_c_from_fhs(tc_h + ts_h, p_calm, nc),
    }
    if t_prime_h:
        calm = ev.duration_h[emask & ev.calm & ~ev.censored]
        funcs = [duration_functions(calm, tp, fit=fc, p_calm=p_calm, n_calm=nc) for tp in t_prime_h]
        if len(funcs) == 1:
            row |= funcs[0]
        row["duration_functions"] = funcs
    if spread_years:
        row |= _year_spread(pc, en, eh, p, cm, prep.dt_h)
    row["note"] = "; ".join(notes)
    return row


def _t_primes(t_prime_h: Any) -> list[float]:
    """``t'`` values [h] as a list (empty for None); InputError unless all are > 0.

    ``t_prime_h`` is the caller's input as given (None, a number of hours or several):
    anything else is the InputError, so it is typed as anything.
    """
    if t_prime_h is None:
        return []
    # the user's values, of any type: each is checked by float() below
    vals: list[Any] = [t_prime_h] if np.isscalar(t_prime_h) else list(t_prime_h)
    out = []
    for v in vals:
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise InputError(f"t' {v!r} is not a number of hours") from None
        if not np.isfinite(x) or x <= 0:
            raise InputError(f"t' {v!r} h must be a positive number of hours")
        out.append(x)
    return out


def _sweep_variable(criteria: Sequence[Criterion]) -> bool:
    """True for a threshold sweep: every criterion one ``x < c`` (or ``<=``) on the same x."""
    nodes = [c.node for c in criteria]
    limits = [n for n in nodes if isinstance(n, Limit)]
    return (
        len(nodes) >= 2
        and len(limits) == len(nodes)
        and all(n.op in ("<", "<=") for n in limits)
        and len({n.variable for n in limits}) == 1
    )


def persistence_table(
    df: pd.DataFrame,
    criteria: str | Criterion | Iterable[str | Criterion],
    *,
    by: str | Sequence[str] = "all",
    seasons: Sequence[Period | str] | None = None,
    mode: str = "samples",
    max_gap_h: float = 6.0,
    weibull: str = "mle",
    t_prime_h: float | Sequence[float] | None = None,
) -> pd.DataFrame:
    """Persistence statistics, one row per criterion x period (RP-H103 8.5.2, docs/methods.md 2-3).

    Parameters
    ----------
    df : regular UTC series with canonical columns (NaN = missing), e.g.
        ``store.series(site)``.
    criteria : one or several criteria (text such as ``"hs < 2"`` or parsed).
    by : ``all`` | ``month`` | ``season`` | ``year``, or several (e.g.
        ``("all", "month")``: the rows of each, events detected once).
    seasons : user seasons (``"summer=Apr-Sep"``) for ``by="season"``.
    mode : ``samples`` (duration = n samples x dt) or ``interpolate`` (crossing times).
    max_gap_h : gaps up to this many hours are filled (docs/methods.md 1.3).
    weibull : ``mle`` | ``lsq`` | ``censored`` fit of calm and storm durations.
    t_prime_h : ``t'`` [h] (one or several, > 0): add the 8.5.2.5-6 functions, fitted
        and empirical (``duration_functions``: a list of dicts, one per ``t'``; with
        one ``t'`` also as flat columns ``lambda_fit, lambda_emp, ...``).

    Returns
    -------
    DataFrame with columns ``criterion, period, Ttot_h, Nc, Ns, tau_c_h, tau_s_h,
    Tc_h, Ts_h, censored_calm, censored_storm, censored_calm_h, censored_storm_h,
    weibull_calm, weibull_storm`` (dicts ``scale_h, shape, ks, method``, or None),
    ``tau_c_weibull_h, tau_s_weibull_h, p_calm, tau_c_fhs_h`` (8.5.2.4 first form),
    ``tau_c_graham_ns_h`` (Graham with the RP's North Sea A = 20 h, beta = 1.3),
    ``graham_A_h, graham_beta, tau_c_graham_h`` (site A, beta fitted over a threshold
    sweep of the table, per period; NaN unless the criteria are >= 2 limits
    ``x < c``), the spread across years (``tau_c_h_p10/p50/p90``, ``Nc_*``,
    ``p_calm_*``, ``n_years``: over the period-years with data for at least half
    their time; not for ``by="year"``), the basis (``start, end,
    step_h, n_samples, missing_pct, n_segments, record_years, data_years``:
    years of usable steps after gap filling) and ``note``.
    Durations in hours.
    ``df.attrs["basis"]`` holds the basis per criterion.

    Raises
    ------
    DataError : no complete event for a criterion in the whole record; a named
        season without data; unknown variable.
    InputError : bad criterion, mode, ``by``, season.
    """
    crits = criteria_list(df, criteria)
    bys = by_list(by, seasons)
    if weibull not in METHODS:
        raise InputError(f"Weibull method {weibull!r}: choose one of {', '.join(METHODS)}")
    t_primes = _t_primes(t_prime_h)
    cache: dict = {}
    cal = None
    rows, bases = [], {}
    for crit in crits:
        prep = prepare(df, crit, max_gap_h=max_gap_h, mode=mode, cache=cache)
        cal = cal or Calendar.from_index(prep.index)
        ev = detect_events(prep)
        complete = ~ev.censored
        if not complete.any():
            n_c = int(ev.calm.sum())
            raise DataError(
                f"criterion {crit.text!r}: no complete calm or storm event in the record "
                f"({prep.basis['start']:%Y-%m-%d} to {prep.basis['end']:%Y-%m-%d}, "
                f"{prep.basis['n_segments']} segment(s); {n_c} censored calm and "
                f"{len(ev) - n_c} censored storm event(s)"
                + "".join(
                    f"; {n} {v} values flagged by QC (outside its range), read as missing"
                    for v, n in prep.qc_flagged.items()
                )
                + "): the state never changes inside a segment, so there are no statistics "
                "to give"
            )
        basis = {k: prep.basis[k] for k in BASIS_KEYS}
        bases[crit.text] = basis
        ev_cell = cal.cell[ev.start]
        unit = prep.dt_h if mode == "samples" else None
        pc = period_cells(prep, bys, seasons, cal, cache)
        en, eh = _event_cells(ev, ev_cell, cal.n_cells)
        emasks = [cm[ev_cell] for _, cm in pc.periods]
        calm_fits, storm_fits = _fit_periods(ev, emasks, weibull, unit)
        for (p, cm), b, em, fc, fs in zip(pc.periods, pc.breakdown, emasks, calm_fits, storm_fits):
            r = _row(
                prep,
                ev,
                pc,
                en,
                eh,
                p,
                cm,
                em,
                fc,
                fs,
                weibull=weibull,
                t_prime_h=t_primes,
                spread_years=(b != "year"),
            )
            rows.append(r | basis)
    out = pd.DataFrame(rows)
    with np.errstate(divide="ignore", invalid="ignore"):  # RP's North Sea A = 20 h, beta = 1.3
        f_all = out["p_calm"].to_numpy(dtype=float)
        out["tau_c_graham_ns_h"] = np.where((f_all > 0) & (f_all < 1), tau_c_graham(f_all), np.nan)
    out["graham_A_h"] = np.nan
    out["graham_beta"] = np.nan
    out["tau_c_graham_h"] = np.nan
    if _sweep_variable(crits):
        for _period, g in out.groupby("period", sort=False):
            a_h, beta = graham_fit(g["p_calm"].to_numpy(), g["tau_c_h"].to_numpy())
            if np.isfinite(a_h):
                f = g["p_calm"].to_numpy()
                out.loc[g.index, "graham_A_h"] = a_h
                out.loc[g.index, "graham_beta"] = beta
                with np.errstate(divide="ignore", invalid="ignore"):
                    out.loc[g.index, "tau_c_graham_h"] = np.where(
                        (f > 0) & (f < 1), tau_c_graham(f, a_h, beta), np.nan
                    )
    front = [c for c in out.columns if c not in BASIS_KEYS and c != "note"]
    out = out[front + list(BASIS_KEYS) + ["note"]]
    out.attrs["basis"] = bases
    out.attrs["by"] = by
    out.attrs["mode"] = mode
    return out


def tidy(table: pd.DataFrame) -> pd.DataFrame:
    """The flat form of a :func:`persistence_table`: one scalar per cell (docs/methods.md 2).

    The one flattening the CLI's table and CSV, ``wxops.Site.persistence().table`` and the
    report's tables read: the Weibull dicts ``weibull_calm`` / ``weibull_storm`` become
    ``wc_method, wc_scale_h, wc_shape, wc_ks, wc_ks_critical, wc_supported`` and the same
    ``ws_*`` (None where there is no fit), appended after the other columns. With one ``t'``
    the 8.5.2.5-6 functions are already flat columns and ``duration_functions`` is dropped;
    with several it stays (a list per row: :func:`tidy_functions` gives them one row each).
    A table that is already tidy is returned as it is.
    """
    if not any(c in table.columns for c in _FIT_PREFIX):
        return table
    out = table.copy()
    for col, pre in _FIT_PREFIX.items():
        fits = list(out[col]) if col in out.columns else [None] * len(out)
        for key in FIT_KEYS:
            out[f"{pre}_{key}"] = [f[key] if isinstance(f, dict) else None for f in fits]
    out = out.drop(columns=[c for c in _FIT_PREFIX if c in out.columns])
    if "duration_functions" in out.columns and "lambda_fit" in out.columns:  # one t'
        out = out.drop(columns=["duration_functions"])
    out.attrs = dict(table.attrs)
    return out


_FUNCTION_HEAD = ("criterion", "period", "Nc", "p_calm", "wc_scale_h", "wc_shape")


def tidy_functions(table: pd.DataFrame) -> pd.DataFrame:
    """The 8.5.2.5-6 functions as one row per criterion x period x ``t'`` (RP-H103 8.5.2.5-6).

    Columns ``criterion, period, Nc, p_calm, wc_scale_h, wc_shape`` and
    :data:`FUNCTION_KEYS`; ``table`` is a :func:`persistence_table` made with ``t_prime_h``
    (nested or :func:`tidy`).
    """
    if "duration_functions" not in table.columns:
        if "lambda_fit" not in table.columns:
            raise ValueError("no 8.5.2.5-6 functions: make the table with t_prime_h=...")
        lists = [[f] for f in table[list(FUNCTION_KEYS)].to_dict(orient="records")]
    else:
        lists = list(table["duration_functions"])
    flat = tidy(table)
    counts = np.array([len(f) for f in lists], dtype=int)
    head = flat.loc[:, list(_FUNCTION_HEAD)].iloc[np.repeat(np.arange(len(flat)), counts)]
    funcs = pd.DataFrame([f for fs in lists for f in fs], columns=list(FUNCTION_KEYS))
    return pd.concat([head.reset_index(drop=True), funcs], axis=1)


def fit_of(row: pd.Series, kind: str = "calm") -> dict | None:
    """The Weibull fit of one :func:`tidy` row as the dict of ``weibull_calm`` (or None).

    ``kind``: ``calm`` (the ``wc_*`` columns) or ``storm`` (``ws_*``).
    """
    pre = {"calm": "wc", "storm": "ws"}[kind]
    nested = row.get(f"weibull_{kind}")
    if isinstance(nested, dict):
        return nested
    if row.get(f"{pre}_scale_h") is None or pd.isna(row.get(f"{pre}_scale_h")):
        return None
    return {key: row[f"{pre}_{key}"] for key in FIT_KEYS}
