"""The site analyses, per grid point: each calls the one kernel the site command calls.

An :class:`Analysis` turns one point's series (as :func:`wxops.grid.source.point_frame`
builds it) into the site command's long table: its key columns become the
result's dimensions (``criterion``, ``duration_h``, ``period``, ``limit``,
``method``) and its numeric columns the result's variables, named as the site
command's JSON fields. Parameters are plain picklable values (criteria text,
durations, loaded limit tables, a loaded network), so a block task can carry them.

| analysis | kernel (as the site command calls it) | METHODS |
|---|---|---|
| windows | declared: :data:`wxops.weather.analyses.WINDOWS` | 2.5 |
| persistence | declared: :data:`wxops.weather.analyses.PERSISTENCE` | 2 |
| operability | declared: :data:`wxops.operability.analyses.OPERABILITY` | 5 |
| simulate | declared: :data:`wxops.activities.analyses.SIMULATE` (+ the record's counts) | 6 |
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from wxops.activities.analyses import SIMULATE
from wxops.declared import generic_specs
from wxops.operability.analyses import OPERABILITY
from wxops.weather.analyses import PERSISTENCE, WINDOWS
from wxops.weather.analysis import AnalysisSpec

__all__ = ["ANALYSES", "BASIS", "Analysis"]

#: per-point data basis (docs/methods.md 1.3), one value per point, from the table's first row
BASIS = ("n_samples", "missing_pct", "n_segments", "record_years", "data_years")


@dataclass(frozen=True)
class Analysis:
    """One site statistic applied per point.

    ``run(frame, **params)`` returns the site command's long table; ``keys``
    are its dimension columns, in the order of the result's dimensions.
    """

    name: str
    keys: tuple[str, ...]
    run: Callable[..., pd.DataFrame]
    main: str  # the variable a summary or map shows by default
    long_name: str

    @classmethod
    def of(cls, spec: AnalysisSpec) -> Analysis:
        """A declared analysis, per point: its kernel, keys and main variable."""
        return cls(spec.name, spec.keys, spec.run, spec.main, spec.title)


def _simulate(frame: pd.DataFrame, **params: Any) -> pd.DataFrame:
    """SIMULATE's table at one point, with the record's base duration and censored count
    (one value per point, as variables beside the per-period ones)."""
    from wxops.activities.campaign import plan_starts, run_plan, simulation_summary

    st = plan_starts(frame.index, params.pop("starts"), params.pop("start_months"))
    by, deadline_h, network = params.pop("by"), params.pop("deadline_h"), params.pop("network")
    res = run_plan(frame, network, starts=st, **params)
    out = simulation_summary(res, by=by, deadline_h=deadline_h, with_exceedance=False)
    table = pd.DataFrame(out["by_period"])
    table["base_duration_h"] = out["base_duration_h"]
    table["n_censored_record"] = out["n_censored"]
    return table


ANALYSES: dict[str, Analysis] = {
    a.name: a
    for a in [
        Analysis.of(WINDOWS),
        Analysis.of(PERSISTENCE),
        Analysis.of(OPERABILITY),
        *(Analysis.of(s) for s in generic_specs() if s.grid),
        Analysis(SIMULATE.name, SIMULATE.keys, _simulate, SIMULATE.main, SIMULATE.title),
    ]
}


def numeric_columns(table: pd.DataFrame, keys: tuple[str, ...]) -> list[str]:
    """The table's numeric value columns (not keys, not text, not times)."""
    out = []
    for c in table.columns:
        if c in keys:
            continue
        s = table[c]
        if pd.api.types.is_bool_dtype(s) or pd.api.types.is_numeric_dtype(s):
            out.append(str(c))
    return out


def as_float(values: Any) -> np.ndarray:
    return np.asarray(values, dtype=np.float64)
