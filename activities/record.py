"""The part of a weather record a network needs: columns, short gaps filled, period conversions.

A network's limits name canonical variables; a limiting-Hs table needs ``hs``,
its period (``tz`` or ``tp``; the other one or ``tm01`` converted with the
RP-H103 2.2.6.8 Pierson-Moskowitz relation when absent, as
:func:`wxops.operability.limits.period_source` does) and ``wave_dir`` when
directional. :func:`record_frame` takes those columns, fills short gaps
(docs/methods.md 1.3) and names what is missing; :func:`conversion_notes` states the
period conversions the simulation will make, for its output; :func:`add_wind_heights`
adds the wind at the heights the activities' limits hold at (docs/methods.md 8).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from wxops.activities.masks import load_table
from wxops.activities.network import Network
from wxops.weather.errors import DataError
from wxops.weather.gaps import fill_frame_gaps

__all__ = ["record_frame", "conversion_notes", "step_h_of", "wind_column", "add_wind_heights"]


def _needs(network: Network, have: set[str]) -> tuple[list[str], list[str]]:
    """Columns to take from the series, and the needed variables it lacks (with alternatives)."""
    cols = {lim.variable for a in network.activities for lim in a.limits}
    cols |= {
        v for a in network.activities if a.criterion is not None for v in a.criterion.variables
    }
    # wind at a height comes from wind_speed_<z>m or the 10 m wind (add_wind_heights)
    missing = sorted(cols - have)
    for path in sorted({a.limit_table for a in network.activities if a.limit_table is not None}):
        table, _ = load_table(path)
        base = {"hs"} | ({"wave_dir"} if table.directional else set())
        missing += sorted(base - have - set(missing))
        cols |= base
        # The table's period, or the other one / tm01 converted (wxops.operability.limits.period_source).
        alts = [table.period_variable, "tp" if table.period_variable == "tz" else "tz", "tm01"]
        present = [v for v in alts if v in have]
        if not present:
            missing.append(f"{alts[0]} (or {alts[1]}/{alts[2]}, for limit table {path.name})")
        cols |= set(present)
    return sorted(cols & have), missing


def record_frame(series: pd.DataFrame, network: Network, *, max_gap_h: float = 6.0) -> pd.DataFrame:
    """The columns the network limits, with short gaps filled (docs/methods.md 1.3); checks they exist.

    Raises
    ------
    DataError : the network needs a variable the series lacks (named, with what it has).
    """
    have = [c for c in series.columns if series[c].notna().any()]
    cols, missing = _needs(network, set(have))
    site = series.attrs.get("site")
    where = f"site {site!r}" if site else "the series"
    if missing:
        raise DataError(
            f"network {network.name!r} needs {', '.join(missing)}, which {where} "
            f"lacks; it has {', '.join(have) or 'no data'}"
        )
    out = fill_frame_gaps(series[cols], cols, step_h_of(series), max_gap_h)
    out.attrs = dict(series.attrs)
    return out


def conversion_notes(network: Network, frame: pd.DataFrame) -> list[str]:
    """One line per limit table whose period the record lacks: the relation used to convert it."""
    from wxops.operability.limits import conversion_text

    notes = []
    for path in sorted({a.limit_table for a in network.activities if a.limit_table is not None}):
        want = load_table(path)[0].period_variable
        if want in frame.columns:
            continue
        other = "tp" if want == "tz" else "tz"
        have = other if other in frame.columns else "tm01"
        notes.append(
            f"limit table {path.name}: {want} converted from {have}: "
            f"{conversion_text(want, have)} (Pierson-Moskowitz, RP-H103 2.2.6.8)"
        )
    return notes


def step_h_of(series: pd.DataFrame) -> float:
    """The record step ``dt`` [h]: ``attrs["step_h"]``, else inferred from the index."""
    step_h = series.attrs.get("step_h")
    if step_h is None:
        from wxops.weather.timeaxis import infer_step, step_hours

        step_h = step_hours(infer_step(pd.DatetimeIndex(series.index)))
    return float(step_h)


def wind_column(z_m: float) -> str:
    """Canonical name of the wind speed at ``z`` m: ``wind_speed_100m`` (``wind_speed`` is 10 m)."""
    return f"wind_speed_{z_m:g}m".replace(".", "p")


def add_wind_heights(
    frame: pd.DataFrame, series: pd.DataFrame, network: Network, notes: list[str]
) -> pd.DataFrame:
    """Columns ``wind_speed_<z>m`` for every ``wind_height_m`` of the network (docs/methods.md 8).

    The dataset's own wind at that height where it holds one; otherwise the
    10 m wind extrapolated with the network's profile: power law
    ``U(z) = U10 (z/10)^a`` or log law ``U(z) = U10 ln(z/z0) / ln(10/z0)``.
    Each choice is stated in ``notes``; where the dataset holds both heights,
    the exponent they imply (median of ``ln(Uz/U10)/ln(z/10)``) is stated too.
    """
    heights = sorted({a.wind_height_m for a in network.activities if a.wind_height_m is not None})
    if not heights:
        return frame
    out = frame.copy()
    out.attrs = dict(frame.attrs)
    law, par = network.wind_profile
    for z in heights:
        col = wind_column(z)
        if col in out.columns:
            continue
        if col in series.columns and series[col].notna().any():
            max_gap_h = float(frame.attrs.get("max_gap_h", 6.0))
            out[col] = fill_frame_gaps(series[[col]], [col], step_h_of(series), max_gap_h)[
                col
            ].to_numpy()
            msg = f"wind at {z:g} m: the dataset's own {col}"
            if "wind_speed" in series.columns:
                u10 = series["wind_speed"].to_numpy(dtype=float)
                uz = series[col].to_numpy(dtype=float)
                with np.errstate(divide="ignore", invalid="ignore"):
                    a = np.log(uz / u10) / np.log(z / 10.0)
                a = a[np.isfinite(a)]
                if a.size and z != 10:
                    msg += (
                        f" (with the 10 m wind it implies a power-law exponent {np.median(a):.3f})"
                    )
            notes.append(msg)
            continue
        u10 = out["wind_speed"].to_numpy(dtype=float)
        if law == "power":
            f = (z / 10.0) ** par
            notes.append(
                f"wind at {z:g} m: power law from the 10 m wind, exponent {par:g} "
                f"(U{z:g} = {f:.4g} U10)"
            )
        else:
            f = math.log(z / par) / math.log(10.0 / par)
            notes.append(
                f"wind at {z:g} m: log law from the 10 m wind, z0 {par:g} m (U{z:g} = {f:.4g} U10)"
            )
        out[col] = u10 * f
    return out
