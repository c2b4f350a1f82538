"""The synthetic-record model of a site: seasonal marginals, a VAR on their scores, the
steepness limit (docs/methods.md 14; RP-H103 8.5.1.3).

:func:`fit_model` fits it on a record (a regular frame as :meth:`Store.series` returns it);
:class:`SynthModel` carries what the store keeps (``to_record`` / ``from_record``).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from wxops.weather.errors import DataError, InputError
from wxops.weather.gaps import DIRECTIONS, fill_frame_gaps
from wxops.weather.synth.marginal import SeasonalMarginal, Seasons, fit_marginal
from wxops.weather.synth.var import VarFit, fit_var
from wxops.weather.variables import VARIABLES

__all__ = [
    "SynthModel",
    "fit_model",
    "model_columns",
    "day_of_year",
    "PERIODS",
    "DEFAULT_VARIABLES",
    "G",
]

G = 9.80665  # [m/s^2]
#: period variables the steepness limit applies to (with hs)
PERIODS = ("tp", "tm01", "tz")
#: what ``synth fit`` models when not told (those the record has)
DEFAULT_VARIABLES = ("hs", "tp", "wind_speed", "wave_dir")
#: Hs classes of the steepness limit
_STEEP_BINS = 20
#: a variable with at most this many distinct values in the record keeps them (snapped)
MAX_LEVELS = 2000


def day_of_year(times: np.ndarray) -> np.ndarray:
    """Fractional days since 1 January 00:00 of each time's year (numpy datetime64, any year)."""
    t = np.asarray(times).astype("datetime64[s]")
    y0 = t.astype("datetime64[Y]").astype("datetime64[s]")
    return np.asarray((t - y0).astype(np.int64) / 86400.0)


def model_columns(variables: Sequence[str]) -> list[str]:
    """The VAR's columns: each variable, a direction as its ``_cos`` and ``_sin``."""
    out: list[str] = []
    for v in variables:
        out += [f"{v}_cos", f"{v}_sin"] if v in DIRECTIONS else [v]
    return out


def _stretches(ok: np.ndarray, min_len: int) -> list[tuple[int, int]]:
    """Maximal runs ``[start, end)`` of True longer than ``min_len`` steps."""
    d = np.diff(ok.view(np.int8), prepend=np.int8(0), append=np.int8(0))
    st, en = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    keep = (en - st) > min_len
    return list(zip(st[keep].tolist(), en[keep].tolist()))


@dataclass
class SynthModel:
    """A fitted synthetic-record model.

    Attributes
    ----------
    variables : the record's variables it simulates (directions included).
    columns : the VAR's columns (:func:`model_columns`).
    marginals : one :class:`SeasonalMarginal` per column.
    var : the VAR on the scores.
    step_h : the record's step [h].
    record : facts about the record it was fitted on (``start``, ``end``, ``n_steps``, ...).
    steepness : ``{"period": name, "hs_edges": [...], "s_max": [...]}``: the steepest sea
        state of the record per Hs class (``s = 2 pi Hs / (g T^2)``), or None.
    fit : the fit record (stretches, equations, BIC per order, max order, Fourier orders).
    levels : per variable the record's distinct values, when it has at most
        :data:`MAX_LEVELS` (a record given to 0.1 m, a hindcast's Tp bins): simulated values
        are snapped to the nearest, so that the synthetic record has the record's resolution.
    """

    variables: list[str]
    columns: list[str]
    marginals: list[SeasonalMarginal]
    var: VarFit
    step_h: float
    record: dict[str, Any]
    steepness: dict[str, Any] | None = None
    fit: dict[str, Any] = field(default_factory=dict)
    levels: dict[str, list[float]] = field(default_factory=dict)

    # -- scores ------------------------------------------------------------------------------
    def scores(self, frame: pd.DataFrame) -> np.ndarray:
        """Normal scores ``(n, k)`` of a frame's values (NaN where missing)."""
        index = pd.DatetimeIndex(frame.index)
        day = day_of_year(index.tz_convert("UTC").tz_localize(None).to_numpy())
        cols = _columns_of(frame, self.variables)
        seasons = Seasons(day)
        return np.column_stack(
            [m.to_scores(cols[c], seasons) for m, c in zip(self.marginals, self.columns)]
        )

    def values(self, z: np.ndarray, day: np.ndarray, *, clip: bool = True) -> dict[str, np.ndarray]:
        """The variables of scores ``z`` (``(n, k)``) at days of year ``day``.

        ``clip``: keep simulated values in range (QC range, direction circle) and apply the
        steepness limit; without it the exact inverse of :meth:`scores`.
        """
        cols = {}
        seasons = Seasons(day)
        for j, (m, c) in enumerate(zip(self.marginals, self.columns)):
            cols[c] = m.simulate_values(z[:, j], seasons) if clip else m.to_values(z[:, j], seasons)
        out: dict[str, np.ndarray] = {}
        for v in self.variables:
            if v in DIRECTIONS:
                deg = np.degrees(np.arctan2(cols[f"{v}_sin"], cols[f"{v}_cos"])) % 360.0
                out[v] = deg
            else:
                out[v] = cols[v]
        if clip and self.steepness is not None:
            per = self.steepness["period"]
            out[per] = steepness_limited(out["hs"], out[per], self.steepness)
        if clip:
            for v, lv in self.levels.items():
                out[v] = snap_to_levels(out[v], np.asarray(lv), circular=v in DIRECTIONS)
        return out

    # -- storage ---------------------------------------------------------------------------
    def params(self) -> dict[str, Any]:
        return {
            "variables": self.variables,
            "columns": self.columns,
            "marginals": [m.to_dict() for m in self.marginals],
            "var": self.var.to_dict(),
            "step_h": self.step_h,
            "record": self.record,
            "steepness": self.steepness,
            "levels": self.levels,
        }

    def params_json(self) -> str:
        return json.dumps(self.params(), sort_keys=True)

    @classmethod
    def from_params(
        cls, params: dict[str, Any], fit: dict[str, Any], residuals: np.ndarray | None = None
    ) -> SynthModel:
        return cls(
            variables=list(params["variables"]),
            columns=list(params["columns"]),
            marginals=[SeasonalMarginal.from_dict(m) for m in params["marginals"]],
            var=VarFit.from_dict(params["var"], residuals),
            step_h=float(params["step_h"]),
            record=dict(params["record"]),
            steepness=params.get("steepness"),
            fit=dict(fit),
            levels={k: list(v) for k, v in (params.get("levels") or {}).items()},
        )


def _columns_of(frame: pd.DataFrame, variables: Sequence[str]) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for v in variables:
        x = frame[v].to_numpy(dtype=float)
        if v in DIRECTIONS:
            r = np.radians(x)
            out[f"{v}_cos"], out[f"{v}_sin"] = np.cos(r), np.sin(r)
        else:
            out[v] = x
    return out


def record_levels(x: np.ndarray) -> list[float] | None:
    """The record's distinct values when there are at most :data:`MAX_LEVELS` of them."""
    u = np.unique(x[np.isfinite(x)])
    return u.tolist() if 1 < u.size <= MAX_LEVELS else None


def snap_to_levels(x: np.ndarray, levels: np.ndarray, *, circular: bool = False) -> np.ndarray:
    """Each value replaced by the nearest of the sorted ``levels`` (directions: on the circle)."""
    if circular:
        ext = np.concatenate([levels - 360.0, levels, levels + 360.0])
        return snap_to_levels(x, ext) % 360.0
    i = np.clip(np.searchsorted(levels, x), 1, levels.size - 1)
    lo, hi = levels[i - 1], levels[i]
    return np.where(x - lo <= hi - x, lo, hi)


def steepness_table(hs: np.ndarray, period: np.ndarray, name: str) -> dict[str, Any]:
    """The record's steepest sea state per Hs class (classes of equal counts)."""
    ok = np.isfinite(hs) & np.isfinite(period) & (period > 0) & (hs > 0)
    h, t = hs[ok], period[ok]
    s = 2.0 * np.pi * h / (G * t**2)
    edges = np.unique(np.quantile(h, np.linspace(0.0, 1.0, _STEEP_BINS + 1)))
    cls = np.clip(np.searchsorted(edges, h, side="right") - 1, 0, len(edges) - 2)
    s_max = np.full(len(edges) - 1, 0.0)
    np.maximum.at(s_max, cls, s)
    return {"period": name, "hs_edges": edges.tolist(), "s_max": s_max.tolist()}


def steepness_limited(hs: np.ndarray, period: np.ndarray, table: dict[str, Any]) -> np.ndarray:
    """Periods raised where a sea state would be steeper than the record's steepest at its Hs:
    ``T >= sqrt(2 pi Hs / (g s_max(Hs)))`` (docs/methods.md 14)."""
    edges = np.asarray(table["hs_edges"])
    s_max = np.asarray(table["s_max"])
    cls = np.clip(np.searchsorted(edges, hs, side="right") - 1, 0, len(s_max) - 1)
    t_min = np.sqrt(2.0 * np.pi * np.maximum(hs, 0.0) / (G * s_max[cls]))
    return np.maximum(period, t_min)


def fit_model(
    frame: pd.DataFrame,
    variables: Sequence[str] | None = None,
    *,
    order_max: int = 24,
    order: int | None = None,
    max_gap_h: float = 6.0,
    fourier_max: int = 3,
) -> SynthModel:
    """Fit the synthetic-record model on a regular record (docs/methods.md 14).

    Parameters
    ----------
    frame : a regular record (``Store.series``): UTC index, canonical columns, NaN = missing.
    variables : what to model (default: those of :data:`DEFAULT_VARIABLES` the record has);
        ``hs`` is required; at most one period (``tp``, ``tm01``, ``tz``).
    order_max : the largest VAR order BIC may choose [steps].
    order : a fixed order instead of BIC's.
    max_gap_h : gaps up to this long are filled first (docs/methods.md 1.3) [h].
    fourier_max : the largest Fourier order of the marginals (1-3).

    Raises
    ------
    InputError : unknown or unusable variables, bad orders.
    DataError : a record without a gap-free stretch longer than ten times the order.
    """
    step_h = float(frame.attrs.get("step_h") or np.nan)
    if not np.isfinite(step_h) and len(frame) > 1:
        step_h = (frame.index[1] - frame.index[0]).total_seconds() / 3600.0
    if variables is None:
        variables = [v for v in DEFAULT_VARIABLES if v in frame.columns and frame[v].notna().any()]
    variables = list(dict.fromkeys(variables))
    unknown = [v for v in variables if v not in VARIABLES]
    if unknown:
        raise InputError(f"--variables: unknown variable(s) {', '.join(unknown)}")
    lacking = [v for v in variables if v not in frame.columns or not frame[v].notna().any()]
    if lacking:
        raise InputError(
            f"--variables: the record has no {', '.join(lacking)} (it has "
            f"{', '.join(c for c in frame.columns if frame[c].notna().any())})"
        )
    if "hs" not in variables:
        raise InputError("--variables: hs is required (the steepness limit and the checks use it)")
    periods = [v for v in variables if v in PERIODS]
    if len(periods) > 1:
        raise InputError(f"--variables: one period at most (got {', '.join(periods)})")
    if not 1 <= order_max <= 200:
        raise InputError(f"--order-max {order_max}: between 1 and 200 steps")
    if order is not None and not 1 <= order <= order_max:
        raise InputError(f"--order {order}: between 1 and --order-max ({order_max})")
    if not 1 <= fourier_max <= 3:
        raise InputError(f"fourier order {fourier_max}: 1 to 3")

    filled = fill_frame_gaps(frame, variables, step_h, max_gap_h)
    times = pd.DatetimeIndex(filled.index).tz_convert("UTC").tz_localize(None).to_numpy()
    day = day_of_year(times)
    cols = _columns_of(filled, variables)
    columns = model_columns(variables)
    marginals = []
    for c in columns:
        base = c.rsplit("_", 1)[0] if c.endswith(("_cos", "_sin")) else c
        positive = base not in DIRECTIONS
        lo, hi = (-1.0, 1.0) if not positive else _qc_range(base)
        marginals.append(
            fit_marginal(
                c,
                cols[c],
                day,
                positive=positive,
                max_order=fourier_max,
                lower=lo,
                upper=hi,
                # a direction's cosine and sine pile up at -1 and 1: their seasonal change is in
                # the mean and spread only (seasonal tail nodes would map the piles far out)
                seasonal_shape=positive,
            )
        )
    z = np.column_stack([m.to_scores(cols[c], day) for m, c in zip(marginals, columns)])
    ok = np.isfinite(z).all(axis=1)
    min_len = 10 * order_max
    spans = _stretches(ok, min_len)
    if not spans:
        raise DataError(
            f"site {frame.attrs.get('site', '?')!r}: no stretch free of missing steps is longer "
            f"than ten times --order-max ({min_len} steps); lower --order-max"
        )
    var = fit_var([z[a:b] for a, b in spans], order_max, order)
    steep = None
    if periods:
        steep = steepness_table(cols["hs"], cols[periods[0]], periods[0])
    record = {
        "site": frame.attrs.get("site"),
        "dataset": frame.attrs.get("dataset"),
        "kind": frame.attrs.get("kind"),
        "start": pd.Timestamp(frame.index[0]).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "end": pd.Timestamp(frame.index[-1]).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "n_steps": int(len(frame)),
        "years": float(len(frame) * step_h / (24 * 365.2425)),
    }
    fit: dict[str, Any] = {
        "order": var.order,
        "order_max": order_max,
        "order_by": "fixed" if order is not None else "bic",
        "bic": {str(p): v for p, v in var.bic.items()},
        "stretches": len(spans),
        "stretch_steps": int(sum(b - a for a, b in spans)),
        "equations": var.nobs,
        "missing_steps": int((~ok).sum()),
        "max_gap_h": max_gap_h,
        "fourier_orders": {
            m.name: [(len(m.mean_coef) - 1) // 2, (len(m.sd_coef) - 1) // 2] for m in marginals
        },
        "stable": var.is_stable(),
    }
    levels = {}
    for v in variables:
        lv = record_levels(
            filled[v].to_numpy(dtype=float) if v in DIRECTIONS else frame[v].to_numpy(dtype=float)
        )
        if lv is not None:
            levels[v] = lv
    fit["levels"] = {v: len(lv) for v, lv in levels.items()}
    return SynthModel(variables, columns, marginals, var, step_h, record, steep, fit, levels)


def _qc_range(variable: str) -> tuple[float, float]:
    """The QC range simulated values are clipped into (an exclusive minimum by a millimetre)."""
    v = VARIABLES[variable]
    lo = float(v.valid_min) + (1e-3 if v.min_exclusive else 0.0)
    return max(lo, 0.0), float(v.valid_max)
