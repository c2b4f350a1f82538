"""The result of a fleet campaign: per-start duration, waiting, vessel states, trips and cost.

:class:`FleetResult` is what :func:`wxops.activities.fleet.simulate_fleet` returns
(docs/methods.md 9); the summaries (:mod:`wxops.activities.fleet_summaries`) and the
report's fleet figures read it. It counts censored starts as the network simulation's
result does (:class:`~wxops.activities.simulate_result.StartOutcomes`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from wxops.activities.fleet_kernel import STATE_INDEX, Segment
from wxops.activities.fleet_model import STATES
from wxops.activities.simulate_result import StartOutcomes

__all__ = ["FleetResult"]


@dataclass
class FleetResult(StartOutcomes):
    """Per-start outcome of a fleet campaign (docs/methods.md 9).

    Attributes
    ----------
    fleet : the campaign name; currency : of the costs.
    vessels : vessel names, in file order.
    step_h : record step [h]; start : start times (UTC).
    duration_h, wow_h : from the start to the last release, and minus the all-workable
        duration [h] (NaN when censored).
    reason : ``""`` (completed), ``"gap"`` or ``"end"`` per start.
    state_h : hours per vessel, state (:data:`STATES`), start, shape ``(V, 4, S)`` (NaN censored).
    trips : trips per vessel and start, ``(V, S)``.
    cost, fuel_t, co2_t : per start [currency], [t], [t CO2] (NaN censored).
    base_h, base_cost : the all-workable duration [h] and cost.
    segments : per traced start position, its :class:`Segment` s (``trace_starts``).
    """

    fleet: str
    currency: str
    vessels: tuple[str, ...]
    step_h: float
    start: pd.DatetimeIndex
    duration_h: np.ndarray
    wow_h: np.ndarray
    reason: np.ndarray
    state_h: np.ndarray
    trips: np.ndarray
    cost: np.ndarray
    fuel_t: np.ndarray
    co2_t: np.ndarray
    base_h: float
    base_cost: float
    record_start: pd.Timestamp
    record_end: pd.Timestamp
    n_record: int
    method: str = "record"
    notes: list[str] = field(default_factory=list)
    segments: dict[int, list[Segment]] = field(default_factory=dict)  # traced starts (timeline)
    calendar_h: np.ndarray | None = None  # the calendar's own share [h] (docs/methods.md 8)
    has_calendar: bool = False

    @property
    def n_censored_gap(self) -> int:
        return self.n_censored_by("gap")

    @property
    def n_censored_end(self) -> int:
        return self.n_censored_by("end")

    @property
    def network(self) -> str:  # what the shared summaries call the simulated thing
        return self.fleet

    @property
    def end(self) -> pd.DatetimeIndex:
        return self.start + pd.to_timedelta(self.duration_h, unit="h")

    def per_start(self) -> pd.DataFrame:
        """One row per start: ``start, end, duration_h, wow_h, censored`` (reason or empty),
        ``cost, fuel_t, co2_t`` and ``<vessel>_<state>_h`` per vessel and state."""
        out = pd.DataFrame(
            {
                "start": self.start,
                "end": self.end,
                "duration_h": self.duration_h,
                "wow_h": self.wow_h,
                "censored": self.reason,
                "cost": self.cost,
                "fuel_t": self.fuel_t,
                "co2_t": self.co2_t,
            }
        )
        for i, v in enumerate(self.vessels):
            for j, s in enumerate(STATES):
                out[f"{v}_{s}_h"] = self.state_h[i, j]
        return out

    def utilisation(self) -> dict[str, float]:
        """Per vessel: the share of its hours (mobilisation to release) spent working, over
        the completed starts."""
        ok = ~self.censored
        out = {}
        for i, v in enumerate(self.vessels):
            tot = np.nansum(self.state_h[i][:, ok])
            out[v] = (
                float(np.nansum(self.state_h[i, STATE_INDEX["working"]][ok]) / tot)
                if tot > 0
                else float("nan")
            )
        return out
