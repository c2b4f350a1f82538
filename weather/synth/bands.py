"""Campaign percentiles with their sampling spread (docs/methods.md 14).

A campaign simulated on a synthetic record has many more starts than on the record; cut into
blocks of the record's length, each block gives the P50 and P90 the record itself would have
given. Their 5 % and 95 % quantiles across blocks are the 90 % band of the record's P50/P90:
how much of a January P90 is sampling noise.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

__all__ = ["block_bands", "block_percentiles", "bands_of", "BAND_COLUMNS"]

#: the columns :func:`block_bands` adds beside ``p50_h`` and ``p90_h``
BAND_COLUMNS = ("p50_h_band_lo", "p50_h_band_hi", "p90_h_band_lo", "p90_h_band_hi", "n_blocks")


def _block_percentiles(dur: np.ndarray, key: np.ndarray, n_keys: int, q: float) -> np.ndarray:
    """Per key the ``q`` percentile (linear) of ``dur``: one sort, vectorised over keys."""
    order = np.lexsort((dur, key))
    d, k = dur[order], key[order]
    cnt = np.bincount(k, minlength=n_keys)
    off = np.concatenate(([0], np.cumsum(cnt)[:-1]))
    pos = off + q / 100.0 * np.maximum(cnt - 1, 0)
    lo = np.floor(pos).astype(np.int64)
    hi = np.minimum(lo + 1, off + np.maximum(cnt - 1, 0))
    out = np.full(n_keys, np.nan)
    ok = cnt > 0
    if d.size:
        lo_c, hi_c = np.clip(lo, 0, d.size - 1), np.clip(hi, 0, d.size - 1)
        val = d[lo_c] + (pos - lo) * (d[hi_c] - d[lo_c])
        out[ok] = val[ok]
    return out


def block_percentiles(
    start: pd.DatetimeIndex,
    duration_h: np.ndarray,
    censored: np.ndarray,
    keys: np.ndarray,
    n_labels: int,
    *,
    block_h: float,
    origin: pd.Timestamp,
    end: pd.Timestamp,
    step_h: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """P50, P90 [h] and the number of completed starts per whole record-length block and
    period, each ``(blocks, periods)`` (NaN where a block has no completed start in a period).

    Blocks count from ``origin`` (the synthetic record's first step) to ``end`` (its last, of
    ``step_h`` [h]); a start in the last, partial block is left out, as are censored ones.
    Several synthetic datasets' arrays stack along the blocks (``numpy.vstack``).
    """
    t_h = (start - origin).total_seconds().to_numpy() / 3600.0
    block = np.floor(t_h / block_h).astype(np.int64)
    span_h = (end - origin).total_seconds() / 3600.0 + step_h
    n_blocks = int(np.floor(span_h / block_h + 1e-9))
    whole = (block >= 0) & (block < n_blocks)
    ok = ~np.asarray(censored, dtype=bool) & whole & np.isfinite(duration_h)
    k = np.asarray(keys, dtype=np.int64)
    cell = np.where(whole, block, 0) * n_labels + k
    n_cells = max(n_blocks, 1) * n_labels
    dur = np.asarray(duration_h, dtype=float)
    p50 = _block_percentiles(dur[ok], cell[ok], n_cells, 50.0).reshape(-1, n_labels)
    p90 = _block_percentiles(dur[ok], cell[ok], n_cells, 90.0).reshape(-1, n_labels)
    counts = np.bincount(cell[ok], minlength=n_cells).reshape(-1, n_labels)
    return p50[:n_blocks], p90[:n_blocks], counts[:n_blocks]


def bands_of(
    p50: np.ndarray,
    p90: np.ndarray,
    counts: np.ndarray,
    periods: Sequence[int],
    labels: Sequence[str],
    band: tuple[float, float] = (5.0, 95.0),
) -> pd.DataFrame:
    """The band across blocks of each period's P50 and P90 (:func:`block_percentiles`' arrays)."""
    import warnings

    rows = []
    for j in periods:
        have = counts[:, j] >= 1
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            b50 = np.nanpercentile(p50[have, j], band) if have.any() else [np.nan, np.nan]
            b90 = np.nanpercentile(p90[have, j], band) if have.any() else [np.nan, np.nan]
        rows.append(
            {
                "period": labels[j],
                "p50_h_band_lo": float(b50[0]),
                "p50_h_band_hi": float(b50[1]),
                "p90_h_band_lo": float(b90[0]),
                "p90_h_band_hi": float(b90[1]),
                "n_blocks": int(have.sum()),
            }
        )
    return pd.DataFrame(rows, columns=["period", *BAND_COLUMNS])


def block_bands(
    start: pd.DatetimeIndex,
    duration_h: np.ndarray,
    censored: np.ndarray,
    keys: np.ndarray,
    labels: Sequence[str],
    *,
    block_h: float,
    origin: pd.Timestamp,
    end: pd.Timestamp,
    step_h: float,
    band: tuple[float, float] = (5.0, 95.0),
) -> pd.DataFrame:
    """Per start period the 90 % band across record-length blocks of its P50 and P90 [h].

    Parameters
    ----------
    start, duration_h, censored : the per-start results of a simulation (censored starts are
        left out, as in the statistics beside them).
    keys, labels : each start's period key and the labels (``period_labels``).
    block_h, origin, end, step_h : the blocks (:func:`block_percentiles`).
    band : the quantiles across blocks [%].

    Returns
    -------
    DataFrame: ``period`` and :data:`BAND_COLUMNS` (``n_blocks``: blocks with a completed
    start in the period).
    """
    p50, p90, counts = block_percentiles(
        start,
        duration_h,
        censored,
        keys,
        len(labels),
        block_h=block_h,
        origin=origin,
        end=end,
        step_h=step_h,
    )
    return bands_of(
        p50, p90, counts, np.unique(np.asarray(keys, dtype=np.int64)).tolist(), labels, band
    )
