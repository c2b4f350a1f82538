"""The validated operation of a forecast go/no-go: its checked steps and their limits.

:class:`Operation` (one operation, or a network's activities as :class:`Step` s at their
planned offsets) and :class:`LimitSpec` (one limited parameter: OP_LIM, a number or a
limiting-Hs table, and its alpha, RP-H103 8.4 / OS-H101 B701) are what
:func:`wxops.activities.gonogo.decision.decide` reads; :func:`next_start_at` is the daily
``start_at`` rule (docs/methods.md 11).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, overload

import numpy as np
import pandas as pd

from wxops.activities.gonogo.schema import DEFAULT_MAX_AGE_H, DEFAULT_NRT_MAX_AGE_H
from wxops.weather.alpha import AlphaSpec, Standard

__all__ = ["LimitSpec", "Operation", "Step", "next_start_at"]


@overload
def next_start_at(issued: pd.Timestamp, start_at: str, tz: str = "UTC") -> pd.Timestamp: ...
@overload
def next_start_at(issued: pd.DatetimeIndex, start_at: str, tz: str = "UTC") -> pd.DatetimeIndex: ...
def next_start_at(
    issued: pd.DatetimeIndex | pd.Timestamp, start_at: str, tz: str = "UTC"
) -> pd.DatetimeIndex | pd.Timestamp:
    """The next ``HH:MM`` in ``tz`` strictly after each issue time (docs/methods.md 11), in UTC.

    A local time that does not exist (spring DST gap) moves forward; an ambiguous one takes
    the first (summer-time) instant.
    """
    one = isinstance(issued, pd.Timestamp)
    t = pd.DatetimeIndex([issued]) if isinstance(issued, pd.Timestamp) else pd.DatetimeIndex(issued)
    t = t.tz_localize("UTC") if t.tz is None else t.tz_convert("UTC")
    hh, mm = (int(x) for x in start_at.split(":"))
    local = t.tz_convert(tz).tz_localize(None)
    day = local.normalize()
    off = pd.Timedelta(hours=hh, minutes=mm)

    def at(d: pd.DatetimeIndex) -> pd.DatetimeIndex:
        return (
            (d + off)
            .tz_localize(tz, ambiguous=np.ones(len(d), bool), nonexistent="shift_forward")
            .tz_convert("UTC")
        )

    cand = at(day).as_unit("ns").asi8
    later = at(day + pd.Timedelta(days=1)).as_unit("ns").asi8
    out = pd.to_datetime(np.where(cand > t.as_unit("ns").asi8, cand, later), utc=True)
    return out[0] if one else out


@dataclass(frozen=True)
class LimitSpec:
    """One limited parameter: the forecast must stay below ``OP_WF = alpha * OP_LIM``.

    ``op_lim`` is a number, or ``table`` a limiting-Hs table (``wxops.operability.limits``)
    evaluated at the forecast's period (and direction), for ``parameter == "hs"``.
    ``bound = "min"`` (network ``x_min`` limits) keeps its value unscaled: ``x >= value``.
    """

    parameter: str
    op_lim: float | None
    alpha: AlphaSpec
    table: Any = None
    table_path: Path | None = None
    heading_deg: float | None = None
    bound: str = "max"

    @property
    def op_lim_label(self) -> Any:
        return self.op_lim if self.table is None else str(self.table_path)


@dataclass(frozen=True)
class Step:
    """A checked part of the operation: the whole operation, or one activity of a network.

    ``offset_h`` is its planned start after the operation start [h] (the
    network's schedule without weather); ``checked`` is False for activities
    that do not need a window (interruptible, weather independent).
    """

    name: str
    t_pop_h: float
    t_c_h: float
    limits: tuple[LimitSpec, ...]
    offset_h: float = 0.0
    checked: bool = True
    mode: str = "continuous"

    @property
    def t_r_h(self) -> float:
        """Reference period ``T_R = T_POP + T_C`` [h] (OS-H101 B402)."""
        return self.t_pop_h + self.t_c_h


@dataclass(frozen=True)
class Operation:
    """A validated operation file."""

    name: str
    steps: tuple[Step, ...]
    standard: Standard
    planned_start: pd.Timestamp | None = None
    max_forecast_age_h: float = DEFAULT_MAX_AGE_H
    nrt_margin: dict = field(default_factory=dict)
    nrt_action: str = "flag"
    nrt_max_age_h: float = DEFAULT_NRT_MAX_AGE_H
    network: Any = None
    source: Path | None = None
    p_accept: float | None = None
    rule: str = "both"
    start_at: str | None = None
    tz: str = "UTC"
    forecast_dataset: str | None = None

    @property
    def needs_members(self) -> bool:
        """The governing rule reads ensemble members (``ensemble`` or ``both`` with a p_accept)."""
        return self.governing_rule in ("ensemble", "both")

    @property
    def governing_rule(self) -> str:
        """The rule that decides: ``alpha`` when no ``p_accept`` is set, else the file's ``rule``."""
        return "alpha" if self.p_accept is None else self.rule

    def start_for(self, issued: pd.Timestamp | None, now: pd.Timestamp) -> pd.Timestamp | None:
        """The planned start: ``planned_start``, else the next ``start_at`` after the issue (else None)."""
        if self.planned_start is not None:
            return self.planned_start
        if self.start_at is not None:
            return next_start_at(issued if issued is not None else now, self.start_at, self.tz)
        return None

    @property
    def t_pop_h(self) -> float:
        return max(s.offset_h + s.t_pop_h for s in self.steps)

    @property
    def t_r_h(self) -> float:
        return (
            max(s.offset_h + s.t_r_h for s in self.steps if s.checked)
            if any(s.checked for s in self.steps)
            else self.t_pop_h
        )

    def parameters(self) -> list[str]:
        out: list[str] = []
        for s in self.steps:
            for lim in s.limits:
                if lim.parameter not in out:
                    out.append(lim.parameter)
        return out

    def unrestricted_steps(self) -> list[Step]:
        """Checked steps whose T_POP/T_R make them weather-unrestricted under the standard."""
        return [
            s
            for s in self.steps
            if s.checked and not self.standard.is_weather_restricted(s.t_pop_h, s.t_r_h)
        ]
