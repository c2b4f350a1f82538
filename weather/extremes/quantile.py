"""Sample quantiles equal to numpy's, at a fraction of its cost on long records (issue 25).

``np.quantile(a, q)`` (the default ``linear`` method, Hyndman & Fan's 7th) partitions the whole
array at four positions (the two order statistics around ``(n - 1) q``, the first and the last);
on a long, tied record (25 years of hourly Hs: 219,144 values, 41,891 distinct) that costs
2-3 ms, and an extreme-value analysis asks for one per group and three for the record's
distribution. :func:`quantile` gives the same number to the last bit: the two order statistics
are taken from the few values between two bounds read off a strided subsample (checked by
counting, so a bad guess only costs the full partition), then numpy's own interpolation.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["quantile"]

#: below this many values a plain partition is as quick as the bounds
_SMALL = 4096
#: the subsample's size (every ``n // _SUB``-th value)
_SUB = 2048


def _order_pair(a: np.ndarray, k: int) -> tuple[float, float]:
    """The ``k``-th and ``k + 1``-th smallest values of ``a`` (0-based; 1-D, no NaN)."""
    n = a.size
    if n > _SMALL:
        sub = np.sort(a[:: n // _SUB])
        m = sub.size
        r = (k + 1.0) / n * m
        # the rank's spread in a subsample (binomial) with a wide margin: the series is
        # autocorrelated, so a strided subsample varies more than a random one
        margin = 5.0 * math.sqrt(m * (k + 1.0) / n * (1.0 - (k + 1.0) / n)) + m / 200.0 + 2.0
        i_lo, i_hi = int(r - margin), int(math.ceil(r + margin))
        c_lo = float(sub[i_lo]) if i_lo >= 0 else -np.inf
        c_hi = float(sub[i_hi]) if i_hi < m else np.inf
        below = int(np.count_nonzero(a < c_lo)) if i_lo >= 0 else 0
        mid = a[(a >= c_lo) & (a <= c_hi)] if i_hi < m or i_lo >= 0 else a
        j = k - below
        # exact only when both order statistics lie between the bounds (else the partition)
        if j >= 0 and j + 1 < mid.size:
            a, k = mid, j
    part = np.partition(a, k + 1)
    return float(part[: k + 1].max()), float(part[k + 1])


def quantile(a: np.ndarray, q: float) -> float:
    """``np.quantile(a, q)`` (linear interpolation) of a 1-D float array without NaN.

    Parameters
    ----------
    a : the values [any units]; not modified.
    q : the quantile, ``0 <= q <= 1``.

    Returns
    -------
    The same float as ``float(np.quantile(a, q))``: the order statistics at ``floor((n-1) q)``
    and the next, interpolated as numpy's ``_lerp`` does (``b - (b - a)(1 - g)`` for ``g >=
    0.5``, so that ``q = 1`` gives the maximum exactly).
    """
    a = np.asarray(a, dtype=float)
    n = a.size
    v = (n - 1) * q
    p = math.floor(v)
    if p >= n - 1:  # numpy takes the last value for both neighbours
        return float(a.max())
    lo, hi = _order_pair(a, p)
    g = v - p
    d = hi - lo
    return float(hi - d * (1 - g)) if g >= 0.5 else float(lo + d * g)
