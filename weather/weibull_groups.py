"""Many Weibull fits at once: one per period, vectorised over the groups (RP-H103 8.5.2.2).

A persistence table fits calm and storm durations for every period (13 x 2
fits per threshold for year + months). Fitting them one by one is dominated by
per-call overhead, so this module runs the same estimators as
:func:`wxops.weather.weibull.fit_weibull` on all groups together: the samples are
concatenated and every per-group sum is an ``np.add.reduceat``.

- ``mle`` / ``censored``: Newton on the profile equation (see
  :mod:`wxops.weather.weibull`), all groups updated together until each converges.
- ``lsq``: Bernard's median ranks within each group, closed-form regression.
- KS statistic per group on its complete durations.

Groups that cannot be fitted this way (fewer than 2 complete events, all
durations equal, Newton not converging) fall back to
:func:`~wxops.weather.weibull.fit_weibull`, which gives the same answer or a
:class:`DataError` (-> ``None``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from wxops.weather.errors import DataError
from wxops.weather.weibull import WeibullFit, fit_weibull

__all__ = ["fit_weibull_groups"]


def _concat(arrays: Sequence[np.ndarray], dtype) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    sizes = np.array([a.size for a in arrays], dtype=np.int64)
    starts = np.concatenate(([0], np.cumsum(sizes)[:-1]))
    cat = (
        np.concatenate([np.asarray(a, dtype=dtype) for a in arrays])
        if len(arrays)
        else np.array([], dtype=dtype)
    )
    return cat, starts, sizes


def _gsum(x: np.ndarray, starts: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """Per-group sums (0 for empty groups; reduceat alone would repeat a neighbour)."""
    if x.size == 0:
        return np.zeros(sizes.size)
    out = np.add.reduceat(x, np.minimum(starts, x.size - 1))
    return np.where(sizes > 0, out, 0.0)


def _ks_sorted(v, n_unc, grp, starts, sizes, scale, shape) -> np.ndarray:
    """KS distance per group; ``v`` sorted within groups, ``n_unc`` complete events at ``v``.

    With ties the ECDF jumps by the tie count, and the KS maximum is reached
    at the ends of each tie block, so the (value, count) form gives exactly the
    per-sample statistic.
    """
    N = _gsum(n_unc.astype(float), starts, sizes)
    cum = np.cumsum(n_unc) - np.repeat(
        np.cumsum(n_unc)[np.maximum(starts - 1, 0)] * (starts > 0), sizes
    )
    F = 1.0 - np.exp(-((v / scale[grp]) ** shape[grp]))
    Ng = np.maximum(N[grp], 1)
    d = np.maximum(cum / Ng - F, F - (cum - n_unc) / Ng)
    d = np.where(n_unc > 0, d, -np.inf)
    if d.size == 0:
        return np.full(sizes.size, np.nan)
    out = np.maximum.reduceat(d, np.minimum(starts, d.size - 1))
    return np.where(sizes > 0, out, np.nan)


def _newton_groups(v, n_all, n_unc, grp, starts, sizes):
    """Weighted profile-equation Newton: ``n_all``/``n_unc`` events (all / complete) at ``v``."""
    vmax = np.maximum.reduceat(v, np.minimum(starts, v.size - 1))
    lx = np.log(v / vmax[grp])
    r = _gsum(n_unc, starts, sizes)
    s_unc = _gsum(n_unc * lx, starts, sizes)
    n = np.maximum(_gsum(n_all, starts, sizes), 1)
    m1 = _gsum(n_all * lx, starts, sizes) / n
    var = _gsum(n_all * lx * lx, starts, sizes) / n - m1**2
    with np.errstate(divide="ignore", invalid="ignore"):
        b = 1.2825 / np.sqrt(np.maximum(var, 0))
    ok = np.isfinite(b) & (r >= 2)
    b = np.where(ok, b, 1.0)
    a1, a2 = n_all * lx, n_all * lx * lx
    done = ~ok
    for _ in range(50):  # iterations, each over all groups at once
        w = np.exp(b[grp] * lx)
        s0, s1, s2 = (
            _gsum(n_all * w, starts, sizes),
            _gsum(a1 * w, starts, sizes),
            _gsum(a2 * w, starts, sizes),
        )
        with np.errstate(divide="ignore", invalid="ignore"):
            g = r / b + s_unc - r * s1 / s0
            dg = -r / b**2 - r * (s2 * s0 - s1 * s1) / s0**2
            nb = b - g / dg
        bad = ~np.isfinite(nb) | (nb <= 0)
        nb = np.where(bad, np.where(g / dg > 0, b / 2, b * 2), nb)
        conv = np.abs(nb - b) <= 1e-12 * b
        b = np.where(done, b, nb)
        done |= conv
        if done.all():
            break
    w = np.exp(b[grp] * lx)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = (_gsum(n_all * w, starts, sizes) / r) ** (1.0 / b) * vmax
    return scale, b, ok & done


def _compress(ts, cs, unit):
    """Concatenate groups as sorted (value, n_all, n_complete) triples.

    With ``unit`` (durations are whole multiples of it, samples mode) this is a
    bincount on (group, multiple) codes, no sort; otherwise a lexsort.
    """
    G = len(ts)
    t, st, sz = _concat(ts, float)
    c, _, _ = _concat(cs, bool)
    g = np.repeat(np.arange(G), sz)
    if unit:
        k = np.rint(t / unit).astype(np.int64)
        if t.size and np.allclose(k * unit, t, rtol=1e-9, atol=0):
            width = int(k.max()) + 1
            code = g * width + k
            n_all = np.bincount(code, minlength=G * width)
            n_unc = np.bincount(code, weights=~c, minlength=G * width)
            nz = np.flatnonzero(n_all)
            grp = nz // width
            v = (nz % width) * unit
            sizes = np.bincount(grp, minlength=G)
            starts = np.concatenate(([0], np.cumsum(sizes)[:-1]))
            return v.astype(float), n_all[nz].astype(float), n_unc[nz], grp, starts, sizes
    order = np.lexsort((t, g))
    ones = np.ones(t.size)
    return t[order], ones, (~c[order]).astype(float), g[order], st, sz


def _lsq_groups(t, grp, starts, sizes):
    order = np.lexsort((t, grp))
    ts, gs = t[order], grp[order]
    n = sizes[gs]
    i = np.arange(ts.size) - starts[gs] + 1
    F = (i - 0.3) / (n + 0.4)
    x, y = np.log(ts), np.log(-np.log1p(-F))
    nn = np.maximum(sizes, 1)
    mx, my = _gsum(x, starts, sizes) / nn, _gsum(y, starts, sizes) / nn
    sxx = _gsum(x * x, starts, sizes) - nn * mx**2
    sxy = _gsum(x * y, starts, sizes) - nn * mx * my
    with np.errstate(divide="ignore", invalid="ignore"):
        b = sxy / sxx
        scale = np.exp(-(my - b * mx) / b)
    ok = (sizes >= 2) & (sxx > 1e-12 * np.maximum(1.0, nn * mx**2)) & np.isfinite(scale)
    return scale, b, ok


def fit_weibull_groups(
    durations: Sequence[np.ndarray],
    censored: Sequence[np.ndarray],
    method: str = "mle",
    *,
    unit: float | None = None,
) -> list[WeibullFit | None]:
    """Fit each group ``(durations[k], censored[k])`` as :func:`fit_weibull` would.

    ``unit`` [h]: when every duration is a whole multiple of it (samples mode:
    ``dt``), tied durations are counted instead of repeated, which is exact.
    Returns one :class:`WeibullFit` per group, or ``None`` where the fit is
    impossible (fewer than 2 complete events, no spread).
    """
    G = len(durations)
    if G == 0:
        return []
    keep = [np.asarray(d, float) > 0 for d in durations]
    ts = [np.asarray(d, float)[k] for d, k in zip(durations, keep)]
    cs = [np.asarray(c, bool)[k] for c, k in zip(censored, keep)]
    if method != "censored":
        ts = [t[~c] for t, c in zip(ts, cs)]
        cs = [c[~c] for c in cs]
    if sum(t.size for t in ts) == 0:
        return [None] * G
    v, n_all, n_unc, grp, starts, sizes = _compress(ts, cs, unit)
    nu = _gsum(n_unc, starts, sizes)
    if method == "lsq":
        tu, su, szu = _concat([t[~c] for t, c in zip(ts, cs)], float)
        scale, shape, ok = _lsq_groups(tu, np.repeat(np.arange(G), szu), su, szu)
    else:
        scale, shape, ok = _newton_groups(v, n_all, n_unc, grp, starts, sizes)
        red = np.minimum(starts, v.size - 1)
        ok &= (np.maximum.reduceat(v, red) > np.minimum.reduceat(v, red)) & (sizes > 0)
    ok &= nu >= 2
    ks = _ks_sorted(
        v, n_unc, grp, starts, sizes, np.where(ok, scale, 1.0), np.where(ok, shape, 1.0)
    )
    out: list[WeibullFit | None] = []
    for k in range(G):
        if ok[k]:
            out.append(
                WeibullFit(
                    float(scale[k]),
                    float(shape[k]),
                    float(ks[k]),
                    method,
                    int(nu[k]),
                    int(cs[k].sum()),
                )
            )
            continue
        try:  # the few degenerate groups: the scalar path decides (and explains)
            out.append(fit_weibull(ts[k], cs[k], method=method))
        except DataError:
            out.append(None)
    return out
