"""The part of a weather record a network needs: columns, short gaps filled, period conversions.

A network's limits name canonical variables; a limiting-Hs table needs ``hs``,
its period (``tz`` or ``tp``; the other one or ``tm01`` converted with the
RP-H103 2.2.6.8 Pierson-Moskowitz relation when absent, as
:func:`wxops.operability.limits.period_source` does) and ``wave_dir`` when
directional. :func:`record_frame` takes those columns, fills short gaps
(docs/methods.md 1.3) and names what is missing; :func:`conversion_notes` states the
period conversions the simulation will make, for its output.
"""

from __future__ import annotations

import pandas as pd

from wxops.activities.masks import load_table
from wxops.activities.network import Network
from wxops.weather.errors import DataError
from wxops.weather.gaps import fill_frame_gaps

__all__ = ["record_frame", "conversion_notes", "step_h_of"]


def _needs(network: Network, have: set[str]) -> tuple[list[str], list[str]]:
    """Columns to take from the series, and the needed variables it lacks (with alternatives)."""
    cols = {lim.variable for a in network.activities for lim in a.limits}
    cols |= {
        v for a in network.activities if a.criterion is not None for v in a.criterion.variables
    }
    # wind at a height comes from wind_speed_<z>m or the 10 m wind (simulate.add_wind_heights)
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

        step_h = step_hours(infer_step(series.index))
    return float(step_h)
