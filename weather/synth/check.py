"""The Monte Carlo check of a synthetic record (docs/methods.md 14; Monbet et al. 2007).

The synthetic record is cut into blocks of the real record's length; each statistic is computed
on every block and on the record, and the record's value passes when it lies between the 5 % and
95 % quantiles of the blocks' values (inclusive). Groups: ``marginals`` (per month, quantiles 10
to 99 % of each variable), ``persistence`` (number of calm periods per year and their mean
duration below 4 Hs thresholds, over the year and per season), ``windows`` (the probability that
a window of 12, 24 and 48 h begins, per month and over the year, at each threshold),
``correlations`` (lag correlations 1-48 h of each variable, the Hs-wind correlation over the year
and per month) and ``extremes`` (mean, median and largest annual maximum of Hs and wind speed).
Every statistic is vectorised over the blocks: one array ``(blocks, steps)`` per variable, run
lengths, cumulative sums and one sort per variable, no loop over steps or blocks.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from wxops.weather.choices import SYNTH_GROUPS
from wxops.weather.errors import DataError
from wxops.weather.gaps import DIRECTIONS
from wxops.weather.kernels import runs

__all__ = [
    "GROUPS",
    "CheckResult",
    "block_statistics",
    "check_blocks",
    "hs_thresholds",
    "QUANTILES",
    "WINDOW_H",
    "LAGS_H",
]

GROUPS = SYNTH_GROUPS
QUANTILES = (0.10, 0.25, 0.50, 0.75, 0.90, 0.95, 0.99)
WINDOW_H = (12.0, 24.0, 48.0)
LAGS_H = (1.0, 3.0, 6.0, 12.0, 24.0, 48.0)
THRESHOLD_QUANTILES = (0.3, 0.5, 0.7, 0.9)
#: the lower and upper quantile of the blocks' values a record's value must lie between
BAND = (0.05, 0.95)
MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")
SEASONS = {"DJF": (11, 0, 1), "MAM": (2, 3, 4), "JJA": (5, 6, 7), "SON": (8, 9, 10)}
HOURS_PER_YEAR = 24 * 365.2425
#: fewest blocks a check accepts (the 5 % and 95 % quantiles of fewer say little)
MIN_BLOCKS = 10


def hs_thresholds(hs: np.ndarray) -> list[float]:
    """The 4 Hs thresholds: the record's 30, 50, 70 and 90 % quantiles rounded to 0.1 m."""
    q = np.nanquantile(hs, THRESHOLD_QUANTILES)
    return sorted({float(np.round(v, 1)) for v in q if np.round(v, 1) > 0})


@dataclass
class _Stats:
    """Statistics as rows (group, statistic, variable, period) x blocks."""

    keys: list[tuple[str, str, str, str]] = field(default_factory=list)
    values: list[np.ndarray] = field(default_factory=list)

    def add(self, group: str, stat: str, variable: str, period: str, v: np.ndarray) -> None:
        self.keys.append((group, stat, variable, period))
        self.values.append(np.asarray(v, dtype=float))


def _month_year(time: np.ndarray, block_steps: int, step_h: float) -> tuple[np.ndarray, np.ndarray]:
    """Calendar month (0-11) of each step and the year of the block it falls in (0, 1, ...)."""
    t = np.asarray(time).astype("datetime64[M]").astype(np.int64)
    month = (t % 12).astype(np.int8)
    pos = np.arange(time.size) % block_steps
    year = np.floor(pos * step_h / HOURS_PER_YEAR).astype(np.int32)
    return month, year


def _grouped_quantiles(x: np.ndarray, month: np.ndarray, qs: Sequence[float]) -> np.ndarray:
    """Quantiles (linear, numpy's default) of each block's values per month: ``(12, len(qs), B)``."""
    b = x.shape[0]
    fin = np.isfinite(x)
    lo = float(x[fin].min()) if fin.any() else 0.0
    width = (float(x[fin].max()) - lo if fin.any() else 0.0) * 1.5 + 1.0  # months apart
    key = np.where(fin, month * width + (x - lo), np.inf)
    key.sort(axis=1)
    cnt = np.stack([((month == m) & np.isfinite(x)).sum(axis=1) for m in range(12)])  # (12, B)
    off = np.vstack([np.zeros((1, b), dtype=np.int64), np.cumsum(cnt, axis=0)[:-1]])
    out = np.full((12, len(qs), b), np.nan)
    rows = np.arange(b)
    for j, q in enumerate(qs):
        pos = off + q * np.maximum(cnt - 1, 0)
        i0 = np.floor(pos).astype(np.int64)
        i1 = np.minimum(i0 + 1, off + np.maximum(cnt - 1, 0))
        frac = pos - i0
        for m in range(12):  # 12 months, vectorised over the blocks
            ok = cnt[m] > 0
            a = key[rows, np.clip(i0[m], 0, x.shape[1] - 1)] - m * width + lo
            c = key[rows, np.clip(i1[m], 0, x.shape[1] - 1)] - m * width + lo
            out[m, j] = np.where(ok, a + frac[m] * (c - a), np.nan)
    return out


def _calm_events(calm: np.ndarray, valid: np.ndarray) -> dict[str, np.ndarray]:
    """Complete calm events of every block: block, first step, length [steps]."""
    b, n = calm.shape
    state = np.where(valid, calm.astype(np.int8), np.int8(-1))
    flat = np.concatenate([state, np.full((b, 1), -2, dtype=np.int8)], axis=1).ravel()
    st, ln, val = runs(flat)
    prev = np.concatenate(([-2], val[:-1]))
    nxt = np.concatenate((val[1:], [-2]))
    keep = (val == 1) & (prev == 0) & (nxt == 0)  # bounded by storms in the same block
    st, ln = st[keep], ln[keep]
    return {"block": st // (n + 1), "start": st % (n + 1), "length": ln}


def _corr(a: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Pearson correlation of each row pair (NaN-aware)."""
    ok = np.isfinite(a) & np.isfinite(c)
    n = ok.sum(axis=1)
    a0, c0 = np.where(ok, a, 0.0), np.where(ok, c, 0.0)
    ma, mc = a0.sum(axis=1) / n, c0.sum(axis=1) / n
    da = np.where(ok, a - ma[:, None], 0.0)
    dc = np.where(ok, c - mc[:, None], 0.0)
    return np.asarray((da * dc).sum(axis=1) / np.sqrt((da**2).sum(axis=1) * (dc**2).sum(axis=1)))


def block_statistics(
    values: dict[str, np.ndarray],
    month: np.ndarray,
    year: np.ndarray,
    *,
    step_h: float,
    thresholds: Sequence[float],
) -> tuple[list[tuple[str, str, str, str]], np.ndarray]:
    """Every statistic of the check on each block: keys and a ``(statistics, blocks)`` array.

    ``values``: variable -> ``(blocks, steps)``; ``month``, ``year``: ``(blocks, steps)``.
    """
    st = _Stats()
    b, n = next(iter(values.values())).shape
    scalar = [v for v in values if v not in DIRECTIONS]
    # marginals
    for v in scalar:
        q = _grouped_quantiles(values[v], month, QUANTILES)
        for m in range(12):
            for j, p in enumerate(QUANTILES):
                st.add("marginals", f"q{round(p * 100):02d}", v, MONTHS[m], q[m, j])
    hs = values["hs"]
    valid = np.isfinite(hs)
    years_per_block = valid.sum(axis=1) * step_h / HOURS_PER_YEAR
    month_blocks = np.stack([((month == m) & valid).sum(axis=1) for m in range(12)])
    for thr in thresholds:
        calm = valid & (hs < thr)
        ev = _calm_events(calm, valid)
        ev_month = month[ev["block"], ev["start"]]
        for label, months in (("all", tuple(range(12))), *SEASONS.items()):
            sel = np.isin(ev_month, months)
            nc = np.bincount(ev["block"][sel], minlength=b).astype(float)
            dur = np.bincount(ev["block"][sel], weights=ev["length"][sel] * step_h, minlength=b)
            share = month_blocks[list(months)].sum(axis=0) * step_h / HOURS_PER_YEAR
            st.add("persistence", "Nc_per_year", f"hs<{thr:g}", label, nc / np.maximum(share, 1e-9))
            st.add(
                "persistence",
                "tau_c_h",
                f"hs<{thr:g}",
                label,
                np.where(nc > 0, dur / np.maximum(nc, 1), np.nan),
            )
        # windows: a window of n steps begins at t when t .. t+n-1 are calm (docs/methods.md 2.5)
        c = np.concatenate([np.zeros((b, 1)), np.cumsum(calm, axis=1)], axis=1)
        cv = np.concatenate([np.zeros((b, 1)), np.cumsum(valid, axis=1)], axis=1)
        for d in WINDOW_H:
            k = int(np.ceil(d / step_h - 1e-9))
            if k > n:
                continue
            begins = np.zeros((b, n), dtype=bool)
            elig = np.zeros((b, n), dtype=bool)
            begins[:, : n - k + 1] = (c[:, k:] - c[:, : n - k + 1]) == k
            elig[:, : n - k + 1] = (cv[:, k:] - cv[:, : n - k + 1]) == k
            keyb = np.repeat(np.arange(b)[:, None], n, axis=1) * 12 + month
            nb = np.bincount(keyb[begins], minlength=b * 12).reshape(b, 12)
            ne = np.bincount(keyb[elig], minlength=b * 12).reshape(b, 12)
            with np.errstate(invalid="ignore", divide="ignore"):
                for m in range(12):
                    st.add(
                        "windows", f"p_window_{d:g}h", f"hs<{thr:g}", MONTHS[m], nb[:, m] / ne[:, m]
                    )
                st.add("windows", f"p_window_{d:g}h", f"hs<{thr:g}", "all", nb.sum(1) / ne.sum(1))
    # correlations
    for v in scalar:
        x = values[v]
        for lag_h in LAGS_H:
            lag = int(round(lag_h / step_h))
            if lag < 1 or abs(lag * step_h - lag_h) > 1e-9 or lag >= n:
                continue
            st.add("correlations", f"acf_{lag_h:g}h", v, "all", _corr(x[:, :-lag], x[:, lag:]))
    if "wind_speed" in values:
        w = values["wind_speed"]
        st.add("correlations", "corr_hs_wind", "hs,wind_speed", "all", _corr(hs, w))
        for m in range(12):
            sel = month == m
            st.add(
                "correlations",
                "corr_hs_wind",
                "hs,wind_speed",
                MONTHS[m],
                _corr(np.where(sel, hs, np.nan), np.where(sel, w, np.nan)),
            )
    # extremes: annual maxima (years of a block with at least 90 % of their steps)
    n_years = int(year.max()) + 1
    per_year = HOURS_PER_YEAR / step_h
    for v in [x for x in ("hs", "wind_speed") if x in values]:
        x = values[v]
        key = np.repeat(np.arange(b)[:, None], n, axis=1) * n_years + year
        ok = np.isfinite(x)
        amax = np.full(b * n_years, -np.inf)
        np.maximum.at(amax, key[ok], x[ok])
        cnt = np.bincount(key[ok], minlength=b * n_years)
        amax = np.where(cnt >= 0.9 * per_year, amax, np.nan).reshape(b, n_years)
        with np.errstate(invalid="ignore"):
            st.add("extremes", "annual_max_mean", v, "all", np.nanmean(amax, axis=1))
            st.add("extremes", "annual_max_median", v, "all", np.nanmedian(amax, axis=1))
            st.add("extremes", "annual_max_largest", v, "all", np.nanmax(amax, axis=1))
    del years_per_block
    return st.keys, np.vstack(st.values) if st.values else np.zeros((0, b))


@dataclass
class CheckResult:
    """The check of a synthetic record.

    Attributes
    ----------
    table : one row per statistic: ``group, statistic, variable, period, real, q05, q50, q95,
        passed`` (statistics the record has no value of are left out).
    groups : per group: ``group, passed, of, share``.
    score : the share of all statistics passing.
    n_blocks : blocks of the record's length the synthetic record gave.
    block_steps : their length [steps]; ``thresholds``: the Hs thresholds [m].
    blocks : the statistics of every block, ``(statistics, blocks)`` in the table's order.
    """

    table: pd.DataFrame
    groups: pd.DataFrame
    score: float
    n_blocks: int
    block_steps: int
    thresholds: list[float]
    blocks: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            **self.meta,
            "score": self.score,
            "n_blocks": self.n_blocks,
            "block_steps": self.block_steps,
            "thresholds_m": self.thresholds,
            "groups": self.groups.to_dict(orient="records"),
        }


def check_blocks(
    real: dict[str, np.ndarray],
    real_time: np.ndarray,
    chunks: Iterable[tuple[np.ndarray, np.ndarray]],
    variables: Sequence[str],
    *,
    step_h: float,
    block_steps: int | None = None,
) -> CheckResult:
    """The Monte Carlo check: the record's statistics against those of synthetic blocks.

    Parameters
    ----------
    real : the record's variables (1-D arrays, its gaps filled as the model's fit did).
    real_time : the record's times (``datetime64``).
    chunks : the synthetic record as ``(time, values (n, k))`` pieces of whole blocks
        (:func:`wxops.weather.synth.storage.read_blocks`), columns in ``variables`` order.
    step_h : the common step [h]; ``block_steps``: the blocks' length (default the record's).
    """
    n = len(real_time) if block_steps is None else block_steps
    thresholds = hs_thresholds(real["hs"])
    m_r, y_r = _month_year(real_time[:n], n, step_h)
    keys, real_stats = block_statistics(
        {v: real[v][None, :n] for v in variables},
        m_r[None, :],
        y_r[None, :],
        step_h=step_h,
        thresholds=thresholds,
    )
    parts = []
    for t, x in chunks:
        nb = t.size // n
        if nb == 0:
            continue
        t, x = t[: nb * n], x[: nb * n]
        month, year = _month_year(t, n, step_h)
        k2, s = block_statistics(
            {v: x[:, j].reshape(nb, n) for j, v in enumerate(variables)},
            month.reshape(nb, n),
            year.reshape(nb, n),
            step_h=step_h,
            thresholds=thresholds,
        )
        if k2 != keys:  # pragma: no cover - same variables, same step: same statistics
            raise DataError("the synthetic blocks gave other statistics than the record")
        parts.append(s)
    blocks = np.hstack(parts) if parts else np.zeros((len(keys), 0))
    if blocks.shape[1] < MIN_BLOCKS:
        raise DataError(
            f"the synthetic record holds {blocks.shape[1]} block(s) of the record's length "
            f"({n} steps): at least {MIN_BLOCKS} are needed; run more --years"
        )
    with np.errstate(invalid="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            q = np.nanquantile(blocks, [BAND[0], 0.5, BAND[1]], axis=1)
    r = real_stats[:, 0]
    counted = np.isfinite(r) & np.isfinite(q[0])
    passed = (r >= q[0] - 1e-12) & (r <= q[2] + 1e-12)
    table = pd.DataFrame(keys, columns=["group", "statistic", "variable", "period"])
    table = table.assign(real=r, q05=q[0], q50=q[1], q95=q[2], passed=passed)
    keep = counted
    table, blocks = table[keep].reset_index(drop=True), blocks[keep]
    rows = []
    for g in GROUPS:
        sel = table["group"] == g
        of = int(sel.sum())
        ok = int(table.loc[sel, "passed"].sum())
        rows.append({"group": g, "passed": ok, "of": of, "share": ok / of if of else float("nan")})
    groups = pd.DataFrame(rows)
    score = float(table["passed"].mean()) if len(table) else float("nan")
    return CheckResult(table, groups, score, int(blocks.shape[1]), n, thresholds, blocks)
