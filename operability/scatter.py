"""Scatter diagrams of Hs against Tz or Tp (RP-H103 8.2.3.1, Table 8-1), by month/season/year and sector.

Cell convention
---------------
A cell is ``hs_edges[i] <= Hs < hs_edges[i+1]`` and ``t_edges[j] <= T < t_edges[j+1]``
(left-closed, right-open). Default bins: 0.5 m x 1 s, Hs edges from 0 and T
edges from the whole second below the smallest period, extended to cover the
largest value. Steps with a missing ``hs`` or period are left out
(``n_missing``); with user-given edges, values outside are counted in
``n_outside`` and left out.

Grouping (``by``)
-----------------
``"all"`` (the whole record, label ``"all"``), ``"month"`` (calendar months
``"Jan"``..``"Dec"`` pooled over years), ``"season"`` (``"DJF"``, ``"MAM"``,
``"JJA"``, ``"SON"``) or ``"year"`` (each calendar year, ``"1996"``...).

Direction sectors
-----------------
``direction_sectors=n`` splits by ``n`` equal sectors of the direction the
waves come FROM (clockwise from north), sector 0 centred on 0 deg (north):
``[c - w/2, c + w/2)``. With ``heading_deg`` the direction is relative to the
heading (0 = head seas, as in :mod:`wxops.operability.limits`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from wxops.operability.limits import GammaArg, frame_period, relative_direction
from wxops.weather.choices import (  # defined once, light for the CLI
    BY_CHOICES,
    PERIOD_VARIABLES,
    SCATTER_VALUES,
    check_choice,
)
from wxops.weather.errors import DataError, InputError

__all__ = [
    "ScatterDiagram",
    "scatter_diagram",
    "group_codes",
    "bin_index",
    "default_edges",
    "sector_codes",
    "BY_CHOICES",
    "MONTHS",
]

MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")
_SEASONS = ("DJF", "MAM", "JJA", "SON")


def group_codes(index: pd.Index, by: str) -> tuple[np.ndarray, list[str]]:
    """Integer group code per step and the group labels, for ``by`` in :data:`BY_CHOICES`."""
    if by not in BY_CHOICES:
        raise InputError(f"--by must be one of {', '.join(BY_CHOICES)}, got {by!r}")
    n = len(index)
    if by == "all":
        return np.zeros(n, dtype=np.int64), ["all"]
    if not isinstance(index, pd.DatetimeIndex):
        raise DataError(f"grouping by {by} needs a DatetimeIndex, got {type(index).__name__}")
    month = index.month.to_numpy()
    if by == "month":
        return month.astype(np.int64) - 1, list(MONTHS)
    if by == "season":
        return (month % 12 // 3).astype(np.int64), list(_SEASONS)
    years = index.year.to_numpy()
    if n == 0:
        return np.zeros(0, dtype=np.int64), []
    y0 = int(years.min())
    labels = [str(y) for y in range(y0, int(years.max()) + 1)]
    return (years - y0).astype(np.int64), labels


def default_edges(values: np.ndarray, step: float, *, start: float | None = None) -> np.ndarray:
    """Edges of width ``step`` covering ``values`` (from ``start`` or the multiple below the minimum)."""
    v = values[np.isfinite(values)]
    if v.size == 0:
        lo = 0.0 if start is None else start
        return np.array([lo, lo + step])
    lo = math.floor(v.min() / step) * step if start is None else start
    n = max(1, int(math.floor((v.max() - lo) / step)) + 1)
    return lo + step * np.arange(n + 1)


def bin_index(values: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Bin of each value in left-closed bins ``[e_i, e_i+1)``; -1 outside or NaN.

    Uniform edges use arithmetic (``floor((x - e0)/w)``, corrected by one
    comparison against the edges so that rounding never moves a value across
    an edge); others ``searchsorted``.
    """
    v = np.asarray(values, dtype=float)
    nb = edges.size - 1
    w = np.diff(edges)
    if nb >= 1 and np.allclose(w, w[0], rtol=1e-12, atol=0):
        with np.errstate(invalid="ignore"):
            i = np.floor((v - edges[0]) / w[0])
        i = np.where(np.isfinite(i), i, -1).astype(np.int64).clip(-1, nb)
        inner = (i >= 0) & (i < nb)
        ic = i.clip(0, nb - 1)
        i = np.where(inner & (v < edges[ic]), i - 1, i)
        i = np.where(inner & (v >= edges[ic + 1]), i + 1, i)
    else:
        i = np.searchsorted(edges, v, side="right") - 1
    ok = np.isfinite(v) & (i >= 0) & (i < nb) & (v >= edges[0]) & (v < edges[-1])
    return np.where(ok, i, -1)


def sector_codes(direction_deg: np.ndarray, n_sectors: int) -> np.ndarray:
    """Sector of each direction, sector 0 centred on 0 deg; -1 for NaN."""
    w = 360.0 / n_sectors
    d = np.asarray(direction_deg, dtype=float)
    with np.errstate(invalid="ignore"):
        s = np.floor(((d + w / 2.0) % 360.0) / w)
    s = np.where(np.isfinite(d), s, -1).astype(np.int64)
    return np.where(s >= n_sectors, 0, s)  # (359.99.. + w/2) % 360 rounding


@dataclass(frozen=True, eq=False)
class ScatterDiagram:
    """Counts of sea states per (group, sector, Hs bin, period bin).

    Attributes
    ----------
    period_variable : ``"tz"`` or ``"tp"``.
    hs_edges : Hs bin edges [m]; ``t_edges`` : period bin edges [s].
    counts : int array ``(n_groups, n_sectors, n_hs, n_t)`` (``n_sectors = 1``
        without direction sectors).
    groups : group labels (see module docstring); ``by`` : the grouping.
    sectors_deg : sector centres [deg] or None.
    note : period conversion note, or None.
    n_missing, n_outside : steps left out (missing value / outside given edges).
    step_h : sampling step of the series [h] when known (``attrs['step_h']``).
    """

    period_variable: str
    hs_edges: np.ndarray
    t_edges: np.ndarray
    counts: np.ndarray
    groups: list[str]
    by: str
    sectors_deg: np.ndarray | None = None
    note: str | None = None
    n_missing: int = 0
    n_outside: int = 0
    step_h: float | None = None

    @property
    def total(self) -> np.ndarray:
        """``(n_hs, n_t)`` counts summed over groups and sectors."""
        return self.counts.sum(axis=(0, 1))

    def probabilities(self) -> np.ndarray:
        """Counts / group total, same shape as ``counts`` (0 in empty groups) [-]."""
        tot = self.counts.sum(axis=(1, 2, 3), keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(tot > 0, self.counts / np.where(tot > 0, tot, 1), 0.0)

    def parts_per_thousand(self) -> np.ndarray:
        """Probabilities in the classic parts-per-thousand form [1/1000]."""
        return 1000.0 * self.probabilities()

    def to_frame(self, *, values: str = "counts", group: str | None = None) -> pd.DataFrame:
        """A classic table: rows = Hs bins (``"0.0-0.5"``), columns = period bins, one group.

        ``values`` is ``"counts"``, ``"probability"`` or ``"ppt"``; ``group``
        defaults to the sum over groups (probabilities then over the whole record).
        """
        check_choice("values", values, SCATTER_VALUES)
        if group is None:
            c = self.total[None, None]
        else:
            if group not in self.groups:
                raise InputError(f"no group {group!r}; groups are {self.groups}")
            c = self.counts[self.groups.index(group)].sum(axis=0)[None, None]
        c2 = c[0, 0].astype(float)
        if values in ("probability", "ppt"):
            tot = c2.sum()
            c2 = c2 / tot if tot else c2
            if values == "ppt":
                c2 = c2 * 1000.0
        rows = [f"{a:g}-{b:g}" for a, b in zip(self.hs_edges[:-1], self.hs_edges[1:])]
        cols = [f"{a:g}-{b:g}" for a, b in zip(self.t_edges[:-1], self.t_edges[1:])]
        df = pd.DataFrame(
            c2, index=pd.Index(rows, name=f"hs \\ {self.period_variable}"), columns=cols
        )
        return df.astype("int64") if values == "counts" else df


def scatter_diagram(
    frame: pd.DataFrame,
    *,
    period: str | None = None,
    hs_step: float = 0.5,
    t_step: float = 1.0,
    hs_edges: np.ndarray | None = None,
    t_edges: np.ndarray | None = None,
    by: str = "all",
    direction_sectors: int | None = None,
    heading_deg: float | None = None,
    gamma: GammaArg = None,
) -> ScatterDiagram:
    """Hs x period scatter diagram of a series (vectorised with ``np.bincount``).

    Parameters
    ----------
    frame : regular UTC-indexed frame with canonical ``hs`` [m] and ``tz``/``tp`` [s]
        (``wave_dir`` [deg] for sectors).
    period : ``"tz"`` or ``"tp"``; None = ``tz`` if present, else ``tp``. A
        missing period is converted from the other (RP-H103 2.2.6.8, ``gamma``
        None = PM) and ``note`` says so.
    hs_step, t_step : default bin widths [m], [s]; ``hs_edges``/``t_edges`` override.
    by : grouping, see module docstring.
    direction_sectors : number of equal direction sectors, or None.
    """
    if "hs" not in frame.columns:
        raise DataError(
            f"a scatter diagram needs 'hs'; the series has {sorted(map(str, frame.columns))}"
        )
    if period is None:
        period = "tz" if "tz" in frame.columns else "tp"
    check_choice("period", period, PERIOD_VARIABLES)
    if hs_step <= 0 or t_step <= 0:
        raise InputError("bin widths must be > 0")
    hs = frame["hs"].to_numpy(dtype=float)
    t, note = frame_period(frame, period, gamma=gamma, what="the scatter diagram")
    valid = np.isfinite(hs) & np.isfinite(t)
    sec = None
    if direction_sectors:
        if "wave_dir" not in frame.columns:
            raise DataError("direction sectors need 'wave_dir' in the series")
        rel = relative_direction(frame["wave_dir"].to_numpy(dtype=float), heading_deg)
        valid &= np.isfinite(rel)
        sec = sector_codes(rel, int(direction_sectors))
    he = (
        np.asarray(hs_edges, dtype=float)
        if hs_edges is not None
        else default_edges(hs[valid], hs_step, start=0.0)
    )
    te = (
        np.asarray(t_edges, dtype=float) if t_edges is not None else default_edges(t[valid], t_step)
    )
    for name, e in (("hs_edges", he), ("t_edges", te)):
        if e.ndim != 1 or e.size < 2 or np.any(np.diff(e) <= 0):
            raise InputError(f"{name} must be at least two strictly increasing values")
    codes, labels = group_codes(frame.index, by)
    i, j = bin_index(hs, he), bin_index(t, te)
    inside = valid & (i >= 0) & (j >= 0)
    n_s = int(direction_sectors) if direction_sectors else 1
    s = sec if sec is not None else np.zeros(hs.shape, dtype=np.int64)
    nh, nt, ng = he.size - 1, te.size - 1, max(len(labels), 1)
    flat = ((codes * n_s + s) * nh + i) * nt + j
    counts = np.bincount(flat[inside], minlength=ng * n_s * nh * nt).reshape(ng, n_s, nh, nt)
    sectors = None if not direction_sectors else np.arange(n_s) * (360.0 / n_s)
    step = frame.attrs.get("step_h") if hasattr(frame, "attrs") else None
    return ScatterDiagram(
        period_variable=period,
        hs_edges=he,
        t_edges=te,
        counts=counts,
        groups=labels,
        by=by,
        sectors_deg=sectors,
        note=note,
        n_missing=int((~valid).sum()),
        n_outside=int((valid & ~inside).sum()),
        step_h=None if step is None else float(step),
    )
