"""Seasonal marginals: values to standard normal scores and back (docs/methods.md 14).

Each variable ``x`` is first mapped by a fixed monotone function ``h`` (``log(x + c)`` for the
positive variables, identity for the direction cosines and sines), then standardised by a mean
and a standard deviation that change smoothly with the day of year (Fourier series of order 1-3,
the order chosen by BIC): ``y = (h(x) - mu(d)) / sigma(d)``. The standardised values' own
distribution is kept as quantile nodes on a grid of normal scores, so that ``z = Phi^-1(F(y))``
is a piecewise-linear, strictly increasing map: exactly invertible on the record (scores back
to values to rounding), extrapolated linearly beyond the record's extreme nodes.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.special import ndtri

__all__ = ["Seasons", "SeasonalMarginal", "fourier_design", "fit_marginal", "YEAR_DAYS"]

#: length of the seasonal cycle [days] (the tropical year)
YEAR_DAYS = 365.2425
#: quantile nodes per marginal
N_NODES = 257


def fourier_design(day: np.ndarray, order: int) -> np.ndarray:
    """Columns ``1, cos(2 pi j d / Y), sin(2 pi j d / Y)`` for ``j = 1..order`` (``d`` in days)."""
    w = 2.0 * np.pi * np.asarray(day, dtype=float) / YEAR_DAYS
    cols = [np.ones_like(w)]
    for j in range(1, order + 1):
        cols += [np.cos(j * w), np.sin(j * w)]
    return np.column_stack(cols)


def _fit_fourier(day: np.ndarray, y: np.ndarray, max_order: int) -> np.ndarray:
    """Least-squares Fourier coefficients of ``y`` on the day of year, order 1..max by BIC."""
    n = y.size
    best: tuple[float, np.ndarray] | None = None
    for order in range(1, max_order + 1):
        x = fourier_design(day, order)
        coef, *_ = np.linalg.lstsq(x, y, rcond=None)
        rss = float(np.sum((y - x @ coef) ** 2))
        bic = n * np.log(max(rss / n, 1e-300)) + x.shape[1] * np.log(n)
        if best is None or bic < best[0]:
            best = (bic, coef)
    assert best is not None
    return best[1]


def _eval_fourier(coef: np.ndarray, day: np.ndarray) -> np.ndarray:
    return np.asarray(fourier_design(day, (len(coef) - 1) // 2) @ coef)


def _increasing(t: np.ndarray) -> np.ndarray:
    """Node rows made strictly increasing: each step at least a millionth of the row's mean step,
    and the two end steps at least the mean step (values beyond the record's range extend
    linearly from them: a record whose largest values tie, cosines at 1, must not extend with a
    near-flat end segment into enormous scores)."""
    step = np.diff(t, axis=1)
    mean = np.maximum((t[:, -1] - t[:, 0]) / step.shape[1], 1e-12)[:, None]
    step = np.maximum(step, 1e-6 * mean)
    step[:, :1] = np.maximum(step[:, :1], mean)
    step[:, -1:] = np.maximum(step[:, -1:], mean)
    return np.concatenate([t[:, :1], t[:, :1] + np.cumsum(step, axis=1)], axis=1)


class Seasons:
    """The Fourier design of the days of year ``day`` up to order 3, formed once and shared by
    the marginals of every variable."""

    def __init__(self, day: np.ndarray):
        self.design = fourier_design(day, 3)
        self.day_index = np.clip(np.floor(np.asarray(day, dtype=float)).astype(np.int64), 0, 365)

    def eval(self, coef: np.ndarray) -> np.ndarray:
        return np.asarray(self.design[:, : len(coef)] @ coef)


@dataclass(frozen=True, eq=False)
class SeasonalMarginal:
    """One variable's seasonal marginal (docs/methods.md 14).

    Attributes
    ----------
    name : the model variable (``hs``, ``tp``, ``wind_speed``, ``wave_dir_cos``, ...).
    transform : ``log`` (``h(x) = log(x + offset)``) or ``identity``.
    offset : ``c`` of the log transform [units of the variable].
    mean_coef, sd_coef : Fourier coefficients of ``mu(d)`` and ``sigma(d)^2`` of ``h(x)``.
    y_nodes, z_nodes : quantile nodes of the standardised values and their normal scores.
    node_coef : per node, the Fourier coefficients (order 2) of its seasonal deviation from
        ``y_nodes`` (the shape of the distribution changing with the season), ``(nodes, 5)``;
        evaluated once per day of year into the table the maps read (strictly increasing
        along the nodes on every day).
    lower, upper : bounds simulated values are clipped into (the variable's physical range).
    """

    name: str
    transform: str
    offset: float
    mean_coef: np.ndarray
    sd_coef: np.ndarray
    y_nodes: np.ndarray
    z_nodes: np.ndarray
    lower: float
    upper: float
    node_coef: np.ndarray | None = None

    @functools.cached_property
    def table(self) -> np.ndarray:
        """The quantile nodes of every day of year 0..365, ``(366, nodes)``."""
        base = np.broadcast_to(self.y_nodes, (366, self.y_nodes.size))
        if self.node_coef is None:
            return _increasing(np.ascontiguousarray(base))
        days = np.arange(366) + 0.5
        t = base + fourier_design(days, 2) @ self.node_coef.T
        return _increasing(t)

    # -- the maps ------------------------------------------------------------------------
    def _h(self, x: np.ndarray) -> np.ndarray:
        if self.transform == "log":
            return np.log(np.maximum(x + self.offset, 1e-12))
        return np.asarray(x, dtype=float)

    def _h_inv(self, u: np.ndarray) -> np.ndarray:
        if self.transform == "log":
            return np.asarray(np.exp(u) - self.offset)
        return u

    def mu_sigma(self, day: np.ndarray | Seasons) -> tuple[np.ndarray, np.ndarray]:
        """Seasonal mean and standard deviation of ``h(x)`` at day of year ``day`` (days, or
        their :class:`Seasons` design, computed once for every variable)."""
        design = day if isinstance(day, Seasons) else Seasons(day)
        mu = design.eval(self.mean_coef)
        var = design.eval(self.sd_coef)
        floor = 0.05 * float(self.sd_coef[0])
        return mu, np.sqrt(np.maximum(var, floor))

    def _interp(self, x: np.ndarray, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
        """Piecewise-linear through the nodes, extended linearly by the end segments."""
        out = np.interp(x, xp, fp)
        lo, hi = x < xp[0], x > xp[-1]
        s_lo = (fp[1] - fp[0]) / (xp[1] - xp[0])
        s_hi = (fp[-1] - fp[-2]) / (xp[-1] - xp[-2])
        out[lo] = fp[0] + (x[lo] - xp[0]) * s_lo
        out[hi] = fp[-1] + (x[hi] - xp[-1]) * s_hi
        return out

    def to_scores(self, x: np.ndarray, day: np.ndarray | Seasons) -> np.ndarray:
        """Normal scores of values ``x`` at days of year ``day`` (NaN stays NaN)."""
        seasons = day if isinstance(day, Seasons) else Seasons(day)
        mu, sd = self.mu_sigma(seasons)
        y = (self._h(np.asarray(x, dtype=float)) - mu) / sd
        tab, d = self.table, seasons.day_index
        i = np.empty(y.shape, dtype=np.int64)
        for dd in np.unique(d):  # one search per day of year, vectorised over its steps
            rows = d == dd
            i[rows] = np.searchsorted(tab[dd], y[rows]) - 1
        i = np.clip(i, 0, tab.shape[1] - 2)
        y0, y1 = tab[d, i], tab[d, i + 1]
        z0, z1 = self.z_nodes[i], self.z_nodes[i + 1]
        return np.asarray(z0 + (y - y0) * (z1 - z0) / (y1 - y0))

    def to_values(self, z: np.ndarray, day: np.ndarray | Seasons) -> np.ndarray:
        """Values of normal scores ``z`` at days of year ``day`` (the inverse of :meth:`to_scores`)."""
        seasons = day if isinstance(day, Seasons) else Seasons(day)
        mu, sd = self.mu_sigma(seasons)
        z = np.asarray(z, dtype=float)
        tab, d = self.table, seasons.day_index
        i = np.clip(np.searchsorted(self.z_nodes, z) - 1, 0, tab.shape[1] - 2)
        y0, y1 = tab[d, i], tab[d, i + 1]
        z0, z1 = self.z_nodes[i], self.z_nodes[i + 1]
        y = y0 + (z - z0) * (y1 - y0) / (z1 - z0)
        return self._h_inv(mu + sd * y)

    def simulate_values(self, z: np.ndarray, day: np.ndarray | Seasons) -> np.ndarray:
        """:meth:`to_values`, clipped into the variable's range (simulation only)."""
        return np.clip(self.to_values(z, day), self.lower, self.upper)

    # -- storage -------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "transform": self.transform,
            "offset": self.offset,
            "mean_coef": self.mean_coef.tolist(),
            "sd_coef": self.sd_coef.tolist(),
            "y_nodes": self.y_nodes.tolist(),
            "z_nodes": self.z_nodes.tolist(),
            "lower": self.lower,
            "upper": self.upper,
            "node_coef": None if self.node_coef is None else self.node_coef.tolist(),
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SeasonalMarginal:
        arr = {
            k: np.asarray(d[k], dtype=float) for k in ("mean_coef", "sd_coef", "y_nodes", "z_nodes")
        }
        return cls(
            name=str(d["name"]),
            transform=str(d["transform"]),
            offset=float(d["offset"]),
            lower=float(d["lower"]),
            upper=float(d["upper"]),
            node_coef=None
            if d.get("node_coef") is None
            else np.asarray(d["node_coef"], dtype=float),
            **arr,
        )


def fit_marginal(
    name: str,
    x: np.ndarray,
    day: np.ndarray,
    *,
    positive: bool,
    max_order: int = 3,
    lower: float = -np.inf,
    upper: float = np.inf,
    seasonal_shape: bool = True,
) -> SeasonalMarginal:
    """Fit a seasonal marginal on the valid values ``x`` at days of year ``day`` [days].

    ``positive``: use ``h(x) = log(x + c)`` with ``c`` a twentieth of the median (a value at 0,
    calm wind, stays finite). The Fourier orders of the mean and the variance are chosen by BIC
    (1..``max_order``). ``seasonal_shape``: the quantile nodes change with the season too
    (:func:`_seasonal_nodes`), not only the mean and the spread.
    """
    ok = np.isfinite(x)
    x, day = np.asarray(x, dtype=float)[ok], np.asarray(day, dtype=float)[ok]
    offset = max(0.05 * float(np.median(x)), 1e-3) if positive else 0.0
    transform = "log" if positive else "identity"
    u = np.log(np.maximum(x + offset, 1e-12)) if positive else x
    mean_coef = _fit_fourier(day, u, max_order)
    r2 = (u - _eval_fourier(mean_coef, day)) ** 2
    sd_coef = _fit_fourier(day, r2, max_order)
    probe = SeasonalMarginal(
        name,
        transform,
        offset,
        mean_coef,
        sd_coef,
        np.array([0.0, 1.0]),
        np.array([0.0, 1.0]),
        lower,
        upper,
    )
    mu, sd = probe.mu_sigma(day)
    y = (u - mu) / sd
    n = y.size
    z_nodes = np.linspace(ndtri(0.5 / n), ndtri(1.0 - 0.5 / n), N_NODES)
    y_nodes = np.quantile(y, _ndtr(z_nodes))
    # strictly increasing nodes (ties of a quantised variable): the smallest step that keeps order
    span = float(y_nodes[-1] - y_nodes[0]) or 1.0
    y_nodes = np.maximum.accumulate(y_nodes + np.arange(N_NODES) * span * 1e-9)
    node_coef = _seasonal_nodes(y, day, y_nodes, z_nodes) if seasonal_shape else None
    return SeasonalMarginal(
        name, transform, offset, mean_coef, sd_coef, y_nodes, z_nodes, lower, upper, node_coef
    )


def _seasonal_nodes(
    y: np.ndarray, day: np.ndarray, y_nodes: np.ndarray, z_nodes: np.ndarray
) -> np.ndarray:
    """Fourier coefficients (order 2) of each node's monthly deviation from the year's node.

    Per twelfth of the year the standardised values' quantiles at the nodes' probabilities
    are taken where that twelfth has data enough (at least 5 values beyond the probability on
    either side); beyond, a node keeps the deviation of the last such node (the year's tail
    shape, shifted). The twelve deviations of each node are fitted by least squares.
    """
    month = np.clip(np.floor(day / (YEAR_DAYS / 12.0)).astype(np.int64), 0, 11)
    p = _ndtr(z_nodes)
    dev = np.zeros((12, z_nodes.size))
    for m in range(12):  # twelve samples, vectorised over the nodes
        ym = y[month == m]
        n = ym.size
        if n < 50:
            continue
        inner = np.flatnonzero((p * n >= 5) & ((1 - p) * n >= 5))
        q = np.quantile(ym, p[inner])
        d = np.zeros(z_nodes.size)
        d[inner] = q - y_nodes[inner]
        d[: inner[0]] = d[inner[0]]
        d[inner[-1] + 1 :] = d[inner[-1]]
        dev[m] = d
    centres = (np.arange(12) + 0.5) * YEAR_DAYS / 12.0
    coef, *_ = np.linalg.lstsq(fourier_design(centres, 2), dev, rcond=None)  # (5, nodes)
    return np.asarray(coef.T)


def _ndtr(z: np.ndarray) -> np.ndarray:
    from scipy.special import ndtr

    return np.asarray(ndtr(z))
