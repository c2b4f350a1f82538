"""The result of a fleet campaign: per-start duration, waiting, vessel states, trips and cost.

:class:`FleetResult` is what :func:`wxops.activities.fleet.simulate.simulate_fleet` returns
(docs/methods.md 9); the summaries (:mod:`wxops.activities.fleet.summaries`) and the
report's fleet figures read it. It counts censored starts as the network simulation's
result does (:class:`~wxops.activities.simulate_result.StartOutcomes`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from wxops.activities.fleet.kernel import STATE_INDEX, ActivityRun, Segment
from wxops.activities.fleet.model import STATES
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
    activity_runs : every activity as the kernel ran it (``per_activity=True``): the rows of
        :meth:`per_activity` and the schedule's :attr:`activity_steps`.
    gap_step, gap_activity, gap_item, gap_trip, gap_vessel : per gap-censored start, the first
        missing step met and the activity (item, trip, vessel index) that met it.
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
    activity_runs: list[ActivityRun] = field(default_factory=list)
    gap_step: np.ndarray | None = None
    gap_activity: np.ndarray | None = None
    gap_item: np.ndarray | None = None
    gap_trip: np.ndarray | None = None
    gap_vessel: np.ndarray | None = None

    def censored_counts(self) -> dict[str, int]:
        """``n_censored`` and ``n_censored_end|gap|restarts`` (the JSON keys), as networks."""
        out = {"n_censored": self.n_censored}
        out.update({f"n_censored_{r}": self.n_censored_by(r) for r in ("end", "gap", "restarts")})
        return out

    def _where(self, i: int) -> str:
        """``'upend pile' (item 7, trip 2, vessel feeder)``: what met the gap of start ``i``."""
        assert self.gap_activity is not None
        parts = []
        if self.gap_item is not None and self.gap_item[i]:
            parts.append(f"item {int(self.gap_item[i])}")
        if self.gap_trip is not None and self.gap_trip[i]:
            parts.append(f"trip {int(self.gap_trip[i])}")
        if self.gap_vessel is not None and self.gap_vessel[i] >= 0:
            parts.append(f"vessel {self.vessels[int(self.gap_vessel[i])]}")
        return f"{self.gap_activity[i]!r} ({', '.join(parts)})"

    def censor_detail(self) -> np.ndarray:
        """Per start, why it is censored in words: for ``gap``, the activity (item, trip,
        vessel) and the step (UTC) of the missing value it met; ``""`` when it completed."""
        out = np.asarray(self.reason, dtype=object).copy()
        if self.gap_step is None or self.gap_activity is None:
            return out
        hit = np.flatnonzero((out == "gap") & (self.gap_step >= 0))
        t = self.record_start + pd.to_timedelta(self.gap_step[hit] * self.step_h, unit="h")
        out[hit] = [  # one string per censored start, not a loop over time steps
            f"gap: {self._where(int(i))} met a missing step at {ti:%Y-%m-%d %H:%M}Z"
            for i, ti in zip(hit, t)
        ]
        return out

    def _times(self, idx: np.ndarray) -> pd.DatetimeIndex:
        t0 = self.record_start.as_unit("ns").value
        step_ns = int(round(self.step_h * 3.6e12))
        idx = np.asarray(idx, dtype=np.int64)
        ns = np.where((idx > self.n_record) | (idx < 0), np.iinfo(np.int64).min, t0 + idx * step_ns)
        return pd.DatetimeIndex(ns.astype("datetime64[ns]")).tz_localize("UTC")

    @functools.cached_property
    def _long(self) -> dict[str, np.ndarray]:
        """Every activity run as flat arrays, one entry per (run, start it ran for), with
        ``code`` the schedule key's index in ``keys`` (first appearance order)."""
        if not self.activity_runs:
            raise ValueError("simulate_fleet(..., per_activity=True) keeps the per-activity times")
        labels: dict[tuple[str, int], int] = {}  # (activity, trip or -1 for items) -> id
        cols: dict[str, list[np.ndarray]] = {
            c: [] for c in ("pos", "entry", "vessel_i", "trip", "item", "label", "s", "e")
        }
        for k, run in enumerate(self.activity_runs):  # a loop over activities of the campaign
            pos = np.flatnonzero(run.on)
            item = run.item[pos] if run.item is not None else np.zeros(pos.size, np.int64)
            lab = labels.setdefault(
                (run.activity, -1 if run.item is not None else run.trip), len(labels)
            )
            for c, v in (
                ("pos", pos),
                ("entry", np.full(pos.size, k)),
                ("vessel_i", run.vessel[pos]),
                ("trip", np.full(pos.size, run.trip)),
                ("item", item),
                ("label", np.full(pos.size, lab)),
                ("s", run.start[pos]),
                ("e", run.end[pos]),
            ):
                cols[c].append(v)
        out = {c: np.concatenate(v).astype(np.int64) for c, v in cols.items()}
        names = [a for a, _ in labels]
        out["activity"] = np.asarray(names, dtype=object)[out["label"]]
        base = self.n_items_max + 1
        combo = out["label"] * base + out["item"]
        uniq, first, code = np.unique(combo, return_index=True, return_inverse=True)
        order = np.argsort(first, kind="stable")  # keys in order of first appearance
        rank = np.empty_like(order)
        rank[order] = np.arange(order.size)
        out["code"] = rank[code]
        by_id = {v: key for key, v in labels.items()}
        keys = []
        for u in uniq[order]:  # a loop over the campaign's activities, not starts
            (act, trip), no = by_id[int(u // base)], int(u % base)
            keys.append(
                f"item {no} {act}"
                if trip < 0
                else (f"trip {trip} {act}" if trip else f"installer {act}")
            )
        out["keys"] = np.asarray(keys, dtype=object)
        return out

    @property
    def n_items_max(self) -> int:
        return max((int(r.item.max()) for r in self.activity_runs if r.item is not None), default=0)

    @functools.cached_property
    def activity_steps(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Per activity of the campaign (``trip 1 load``, ``trip 1 transit out``, ``item 1
        <name>`` ..., ``installer transit out`` for a campaign with feeders) its ``(start,
        end)`` step per start, ``-1`` where a start has no such activity (fewer trips):
        what :func:`wxops.activities.aggregate.activity_summary` and the schedule read."""
        if not self.activity_runs:
            return {}
        long = self._long
        codes, keys = long["code"], long["keys"]
        s2 = np.full((len(keys), self.n_starts), -1, dtype=np.int64)
        e2 = np.full((len(keys), self.n_starts), -1, dtype=np.int64)
        s2[codes, long["pos"]] = long["s"]
        e2[codes, long["pos"]] = long["e"]
        return {str(k): (s2[j], e2[j]) for j, k in enumerate(keys)}

    def per_activity(self) -> pd.DataFrame:
        """One row per activity of each start (docs/methods.md 9): ``start, vessel, trip``
        (the campaign's trip number, 0 for the installation vessel's own transits), ``item``
        (0 for load and transits), ``activity, activity_start, activity_end`` (NaT past the
        record), ``censored`` (the start's reason) and ``met_gap`` (this activity met the
        missing step that censors the start). Ordered by start, then activity start."""
        long = self._long
        pos = long["pos"]
        reason = np.asarray(self.reason, dtype=object)
        met = np.zeros(len(long), dtype=bool)
        if self.gap_step is not None and self.gap_activity is not None:
            assert self.gap_item is not None and self.gap_trip is not None
            assert self.gap_vessel is not None
            met = (
                (reason[pos] == "gap")
                & (long["activity"] == self.gap_activity[pos])
                & (long["item"] == self.gap_item[pos])
                & (long["trip"] == self.gap_trip[pos])
                & (long["vessel_i"] == self.gap_vessel[pos])
            )
        out = pd.DataFrame(
            {
                "start": self.start[pos],
                "vessel": np.asarray(self.vessels, dtype=object)[long["vessel_i"]],
                "trip": long["trip"],
                "item": long["item"],
                "activity": long["activity"],
                "activity_start": self._times(long["s"]),
                "activity_end": self._times(long["e"]),
                "censored": reason[pos],
                "met_gap": met,
                "_pos": pos,
                "_s": long["s"],
                "_k": long["entry"],
            }
        )
        out = out.sort_values(["_pos", "_s", "_k"], kind="stable").reset_index(drop=True)
        return out.drop(columns=["_pos", "_s", "_k"])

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
        """One row per start: ``start, end, duration_h, wow_h, calendar_h, censored`` (reason
        or empty), ``censor_detail`` (for ``gap``: the activity, item, trip, vessel and step
        that met it), ``cost, fuel_t, co2_t`` and ``<vessel>_<state>_h`` per vessel and state."""
        out = pd.DataFrame(
            {
                "start": self.start,
                "end": self.end,
                "duration_h": self.duration_h,
                "wow_h": self.wow_h,
                "calendar_h": self.calendar_h,
                "censored": self.reason,
                "censor_detail": self.censor_detail(),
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
