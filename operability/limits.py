"""Limiting-Hs tables: ``Hs_max`` by wave period (and direction), and their evaluation.

docs/methods.md 5 / RP-H103 8.2.2 guidance. A table is data (CSV or TOML, see
:mod:`wxops.operability.limits_io`); this module evaluates it.

Conventions (decided here, relied on by activities and forecasts)
-----------------------------------------------------------------
Strictness
    A time step is workable when ``hs < hs_max`` (strict), as "calm" in
    docs/methods.md 1 (``Hs < Hs'``). ``hs_max = 0`` therefore means never workable.
Period
    ``period_variable`` is ``"tz"`` or ``"tp"`` [s]. Between table points:
    linear interpolation. Outside ``[periods_s[0], periods_s[-1]]``: not
    workable (``hs_max`` NaN) unless ``extrapolate`` is True, in which case the
    end value holds (constant extension).
Period conversion
    When a frame lacks the table's period but has the other one (or ``tm01``),
    it is converted with the RP-H103 2.2.6.8 relations (docs/methods.md 4). Default
    spectrum: Pierson-Moskowitz, ``Tp = 1.4049 Tz`` (``T1 = 1.0867 Tz``), the
    spectrum docs/methods.md 5 and RP 4.3.2 build limiting-Hs tables with.
    ``gamma=3.3`` gives ``Tp = 1.2859 Tz``; ``gamma="auto"`` applies the
    default gamma rule of 2.2.6.9 step by step. The conversion used is
    reported as a note string by :func:`period_source` and
    :func:`workable_with_note` (:func:`table_workable` returns the mask only).
Direction
    Table directions are the direction the waves come FROM relative to the
    vessel heading, in degrees clockwise: ``rel = (wave_dir - heading) mod 360``
    with ``wave_dir`` (coming-from, clockwise from north, the store's
    convention) and ``heading`` the direction the bow points to (clockwise
    from north). So ``0`` = head seas, ``90`` = waves on the starboard beam,
    ``180`` = following seas, ``270`` = port beam. ``heading_deg=None`` means
    heading 0: the table's directions are then compass directions.
    ``symmetric=True`` (port/starboard symmetry) folds ``rel`` to
    ``[0, 180]`` first (``rel > 180 -> 360 - rel``).
    ``direction_method="nearest"`` (default): each table direction is the
    centre of a sector bounded midway to its neighbours (circular); a
    direction exactly on a boundary takes the smaller ``hs_max``
    (conservative). ``"interpolate"``: linear in direction between the two
    neighbouring table directions, circularly.
Missing values
    A step with a missing ``hs``, period or (directional table) direction is
    not workable (``False``).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pandas as pd

from wxops.operability import spectra
from wxops.weather.errors import ConfigError, DataError

__all__ = [
    "LimitTable",
    "load_limit_table",
    "limit_variables",
    "period_source",
    "table_workable",
    "workable_with_note",
    "combine",
    "relative_direction",
    "frame_period",
    "conversion_factor",
    "conversion_text",
]

PeriodVar = Literal["tz", "tp"]
DirectionMethod = Literal["nearest", "interpolate"]
GammaArg = float | Literal["auto"] | None


@dataclass(frozen=True, eq=False)
class LimitTable:
    """A limiting-Hs table.

    Attributes
    ----------
    name : label used in reports (defaults to the file stem).
    period_variable : ``"tz"`` or ``"tp"``: which period ``periods_s`` are [s].
    periods_s : strictly increasing periods [s], shape ``(n_periods,)``.
    hs_max_m : limiting Hs [m], shape ``(n_periods,)`` or ``(n_dirs, n_periods)``.
    directions_deg : relative wave directions [deg, 0 = head seas, see module
        docstring], strictly increasing in ``[0, 360)``, or None.
    extrapolate : outside the period range, hold the end values (True) or not
        workable (False, default).
    direction_method : ``"nearest"`` sector (default) or ``"interpolate"``.
    symmetric : port/starboard symmetry, fold relative directions to [0, 180].
    source : file the table came from (for messages), or None.
    """

    name: str
    period_variable: PeriodVar
    periods_s: np.ndarray
    hs_max_m: np.ndarray
    directions_deg: np.ndarray | None = None
    extrapolate: bool = False
    direction_method: DirectionMethod = "nearest"
    symmetric: bool = False
    source: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        from wxops.operability.limits_io import validate_arrays

        validate_arrays(self)

    # --- loading (parsers live in limits_io) ---
    @classmethod
    def from_csv(cls, path: str | Path, *, name: str | None = None) -> LimitTable:
        """Read a CSV table (see :func:`wxops.operability.limits_io.read_csv_table`)."""
        from wxops.operability.limits_io import read_csv_table

        return read_csv_table(path, name=name)

    @classmethod
    def from_toml(
        cls,
        source: str | Path | Mapping[str, Any],
        *,
        name: str | None = None,
        where: str | None = None,
    ) -> LimitTable:
        """Read a TOML file or an inline mapping (see :func:`wxops.operability.limits_io.table_from_mapping`)."""
        from wxops.operability.limits_io import read_toml_table

        return read_toml_table(source, name=name, where=where)

    @classmethod
    def load(cls, path: str | Path) -> LimitTable:
        """``.toml`` -> :meth:`from_toml`, anything else -> :meth:`from_csv`."""
        return load_limit_table(path)

    @property
    def directional(self) -> bool:
        return self.directions_deg is not None

    @property
    def hs_max_2d(self) -> np.ndarray:
        """``hs_max_m`` as ``(n_dirs, n_periods)`` (one row when not directional)."""
        return np.atleast_2d(self.hs_max_m)

    def to_frame(self) -> pd.DataFrame:
        """Long form: columns ``[direction_deg,] <period_variable>, hs_max`` (the CSV layout)."""
        h = self.hs_max_2d
        dirs = self.directions_deg
        if dirs is None:
            return pd.DataFrame({self.period_variable: self.periods_s, "hs_max": h[0]})
        d = np.repeat(dirs, self.periods_s.size)
        p = np.tile(self.periods_s, len(dirs))
        return pd.DataFrame({"direction_deg": d, self.period_variable: p, "hs_max": h.ravel()})

    # --- evaluation ---
    def hs_max_by_period(self, period_s: np.ndarray) -> np.ndarray:
        """``(n_dirs, N)`` limiting Hs for every table direction at ``period_s`` [m]."""
        p = np.asarray(period_s, dtype=float).ravel()
        rows = np.empty((self.hs_max_2d.shape[0], p.size))
        end = {} if self.extrapolate else {"left": np.nan, "right": np.nan}  # NaN period -> NaN
        for i, row in enumerate(self.hs_max_2d):  # loop over directions (few), not steps
            rows[i] = np.interp(p, self.periods_s, row, **end)
        return rows

    def hs_max(self, period_s: np.ndarray, direction_deg: np.ndarray | None = None) -> np.ndarray:
        """Limiting Hs at each ``period_s`` (and relative direction) [m]; NaN = not workable.

        ``direction_deg`` is relative to the heading (module docstring); it is
        required for a directional table and ignored otherwise.
        """
        p = np.asarray(period_s, dtype=float)
        shape = p.shape
        rows = self.hs_max_by_period(p)
        dirs = self.directions_deg
        if dirs is None:
            return rows[0].reshape(shape)
        if direction_deg is None:
            raise DataError(f"limit table {self.name!r} is directional: a wave direction is needed")
        d = np.broadcast_to(np.asarray(direction_deg, dtype=float), shape).ravel() % 360.0
        if self.symmetric:
            d = np.where(d > 180.0, 360.0 - d, d)
        if dirs.size == 1:
            out = rows[0]
        elif self.direction_method == "interpolate":
            out = _interp_direction(rows, dirs, d)
        else:
            dist = np.abs((d[None, :] - dirs[:, None] + 180.0) % 360.0 - 180.0)
            best = dist <= dist.min(axis=0, keepdims=True) + 1e-9
            cand = np.where(best, np.where(np.isnan(rows), -np.inf, rows), np.inf).min(axis=0)
            out = np.where(np.isneginf(cand), np.nan, cand)
        out = np.where(np.isnan(d), np.nan, out)
        return out.reshape(shape)


def _interp_direction(rows: np.ndarray, dirs: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Linear interpolation in direction between circular neighbours (NaN propagates)."""
    ext = np.concatenate([dirs, [dirs[0] + 360.0]])
    dd = np.where(d < dirs[0], d + 360.0, d)
    hi = np.searchsorted(ext, dd, side="right").clip(1, ext.size - 1)
    lo = hi - 1
    w = (dd - ext[lo]) / (ext[hi] - ext[lo])
    n = dirs.size
    cols = np.arange(d.size)
    a = rows[lo % n, cols]
    b = rows[hi % n, cols]
    return a + w * (b - a)


def load_limit_table(path: str | Path) -> LimitTable:
    """Load a limiting-Hs table from ``.csv`` or ``.toml`` (ConfigError naming the file)."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p}: limit table file not found")
    if p.suffix.lower() == ".toml":
        return LimitTable.from_toml(p)
    return LimitTable.from_csv(p)


def limit_variables(table: LimitTable | Sequence[LimitTable]) -> set[str]:
    """Canonical variables a table needs: ``{"hs", period}`` (+ ``"wave_dir"`` if directional).

    The other period (``tp`` for a ``tz`` table and vice versa) may stand in
    for the stated one, converted as :func:`period_source` says.
    """
    tables = [table] if isinstance(table, LimitTable) else list(table)
    out: set[str] = set()
    for t in tables:
        out |= {"hs", t.period_variable}
        if t.directional:
            out.add("wave_dir")
    return out


def relative_direction(
    wave_dir_deg: np.ndarray, heading_deg: float | np.ndarray | None
) -> np.ndarray:
    """``(wave_dir - heading) mod 360`` [deg]; 0 = head seas (waves from ahead)."""
    w = np.asarray(wave_dir_deg, dtype=float)
    return w % 360.0 if heading_deg is None else (w - np.asarray(heading_deg, dtype=float)) % 360.0


def period_source(
    table: LimitTable, frame: pd.DataFrame, *, gamma: GammaArg = None
) -> tuple[np.ndarray, str | None]:
    """The period series to evaluate ``table`` at, and a note when it was converted.

    Uses ``frame[table.period_variable]`` when present; otherwise converts
    ``tp``/``tz``/``tm01`` (in that order of preference) with the RP-H103
    2.2.6.8 relations (``gamma`` None = PM, a number, or ``"auto"``).
    """
    return frame_period(
        frame, table.period_variable, gamma=gamma, what=f"limit table {table.name!r}"
    )


def frame_period(
    frame: pd.DataFrame, want: str, *, gamma: GammaArg = None, what: str = "the analysis"
) -> tuple[np.ndarray, str | None]:
    """``frame[want]`` (``"tz"`` or ``"tp"``) [s], converted from the other period when absent.

    Returns the values and a note naming the relation used (None when not converted).
    """
    if want in frame.columns:
        return frame[want].to_numpy(dtype=float), None
    other = "tp" if want == "tz" else "tz"
    have = other if other in frame.columns else ("tm01" if "tm01" in frame.columns else None)
    if have is None:
        raise DataError(
            f"{what} needs {want!r} (or {other!r}/'tm01' to convert);"
            f" the series has {sorted(map(str, frame.columns))}"
        )
    x = frame[have].to_numpy(dtype=float)
    hs = frame["hs"].to_numpy(dtype=float) if "hs" in frame.columns else np.full(x.shape, np.nan)
    label = _gamma_label(gamma)
    if gamma == "auto":
        if have == "tp":
            tp = x
        elif have == "tz":
            tp = spectra.tp_from_tz_auto_gamma(x, hs)
        else:
            tp = _tp_from_t1_auto(x, hs)
        g = spectra.default_gamma(hs, tp)
        values = tp if want == "tp" else spectra.tz_from_tp(tp, g)
        note = f"{want} converted from {have} with the default gamma rule (RP-H103 2.2.6.9)"
        return np.asarray(values, dtype=float), note
    g = None if gamma is None else float(gamma)
    tp = (
        x
        if have == "tp"
        else (spectra.tp_from_tz(x, g) if have == "tz" else spectra.tp_from_t1(x, g))
    )
    values = tp if want == "tp" else spectra.tz_from_tp(tp, g)
    return np.asarray(values, dtype=float), (
        f"{want} converted from {have}: {conversion_text(want, have, gamma)} ({label}, RP-H103 2.2.6.8)"
    )


def conversion_factor(want: str, have: str, gamma: float | None = None) -> float:
    """``want = factor * have`` for a fixed gamma (None = PM); periods ``tz``, ``tp``, ``tm01``."""
    to_tp = {
        "tp": 1.0,
        "tz": 1.0 / spectra.tz_over_tp(gamma),
        "tm01": 1.0 / spectra.t1_over_tp(gamma),
    }
    return to_tp[have] / to_tp[want]


def conversion_text(want: str, have: str, gamma: GammaArg = None) -> str:
    """E.g. ``"Tz = Tp / 1.4049"`` or ``"Tp = 1.4049 Tz"``."""
    if gamma == "auto":
        return "default gamma rule"
    f = conversion_factor(want, have, None if gamma is None else float(gamma))
    w, h = want.capitalize(), {"tm01": "T1"}.get(have, have.capitalize())
    return f"{w} = {f:.4f} {h}" if f >= 1 else f"{w} = {h} / {1.0 / f:.4f}"


def _tp_from_t1_auto(t1: np.ndarray, hs: np.ndarray, iterations: int = 30) -> np.ndarray:
    tp = t1 / spectra.t1_over_tp(None)
    for _ in range(iterations):
        tp = t1 / spectra.t1_over_tp(spectra.default_gamma(hs, tp))
    return tp


def _gamma_label(gamma: GammaArg) -> str:
    if gamma is None or gamma == 1:
        return "Pierson-Moskowitz"
    if gamma == "auto":
        return "JONSWAP, default gamma rule"
    return f"JONSWAP gamma {float(gamma):g}"


def workable_with_note(
    table: LimitTable | Sequence[LimitTable],
    frame: pd.DataFrame,
    *,
    heading_deg: float | None = None,
    gamma: GammaArg = None,
) -> tuple[np.ndarray, list[str]]:
    """Like :func:`table_workable`, also returning the period-conversion notes (one per conversion).

    Several tables combine as the most restrictive: a step is workable when
    it is workable for every table.
    """
    tables = [table] if isinstance(table, LimitTable) else list(table)
    if not tables:
        raise ConfigError("no limit table given")
    if "hs" not in frame.columns:
        raise DataError(f"the series has no 'hs' column (has {sorted(map(str, frame.columns))})")
    hs = frame["hs"].to_numpy(dtype=float)
    ok = np.ones(hs.shape, dtype=bool)
    notes: list[str] = []
    for t in tables:
        period, note = period_source(t, frame, gamma=gamma)
        if note and note not in notes:
            notes.append(note)
        direction = None
        if t.directional:
            if "wave_dir" not in frame.columns:
                raise DataError(
                    f"limit table {t.name!r} is directional but the series has no 'wave_dir'"
                )
            direction = relative_direction(frame["wave_dir"].to_numpy(dtype=float), heading_deg)
        limit = t.hs_max(period, direction)
        with np.errstate(invalid="ignore"):
            ok &= hs < limit  # NaN in hs or limit compares False: not workable
    return ok, notes


def table_workable(
    table: LimitTable | Sequence[LimitTable],
    frame: pd.DataFrame,
    *,
    heading_deg: float | None = None,
    gamma: GammaArg = None,
) -> np.ndarray:
    """Boolean per step: ``frame.hs < hs_max(period, direction)`` (missing -> False).

    Parameters
    ----------
    table : a table, or several (most restrictive: all must be workable).
    frame : canonical columns ``hs`` [m], ``tz``/``tp`` [s], ``wave_dir`` [deg, from].
    heading_deg : vessel heading [deg clockwise from north]; None = 0.
    gamma : period conversion spectrum when the frame lacks the table's period
        (None = PM ``Tp = 1.4049 Tz``; see :func:`period_source` for the note).
    """
    return workable_with_note(table, frame, heading_deg=heading_deg, gamma=gamma)[0]


def combine(tables: Sequence[LimitTable], *, name: str | None = None) -> LimitTable:
    """One table equal to the pointwise minimum of non-directional tables in the same period.

    The grid is the union of the period points plus every crossing of two
    curves, so the piecewise-linear minimum is exact. Outside a table's range
    (without ``extrapolate``) the combination is not workable: the result
    covers the intersection of the non-extrapolating ranges.
    """
    tables = list(tables)
    if not tables:
        raise ConfigError("combine: no limit table given")
    pv = {t.period_variable for t in tables}
    if len(pv) > 1 or any(t.directional for t in tables):
        raise ConfigError(
            "combine: tables must share the period variable and be non-directional;"
            " evaluate them together with table_workable instead"
        )
    lo = max([t.periods_s[0] for t in tables if not t.extrapolate], default=None)
    hi = min([t.periods_s[-1] for t in tables if not t.extrapolate], default=None)
    grid = np.unique(np.concatenate([t.periods_s for t in tables]))
    if lo is not None:
        if lo > hi:
            raise ConfigError("combine: the tables' period ranges do not overlap")
        grid = np.unique(np.concatenate([[lo, hi], grid[(grid >= lo) & (grid <= hi)]]))
    vals = np.array([np.interp(grid, t.periods_s, t.hs_max_2d[0]) for t in tables])
    extra = []
    # Where two tables' curves cross between grid points, add the crossing (exact pointwise minimum).
    for a, b in itertools.combinations(vals, 2):
        diff = a - b
        k = np.nonzero(diff[:-1] * diff[1:] < 0)[0]
        extra.append(grid[k] + (grid[k + 1] - grid[k]) * diff[k] / (diff[k] - diff[k + 1]))
    if extra:
        grid = np.unique(np.concatenate([grid, *extra]))
    hs = np.min([np.interp(grid, t.periods_s, t.hs_max_2d[0]) for t in tables], axis=0)
    return LimitTable(
        name=name or " & ".join(t.name for t in tables),
        period_variable=pv.pop(),
        periods_s=grid,
        hs_max_m=hs,
        extrapolate=all(t.extrapolate for t in tables),
    )
