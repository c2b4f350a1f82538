"""The result of a network simulation: per-start durations, waiting on weather and censoring.

:class:`SimulationResult` is what :func:`wxops.activities.simulate.simulate` returns; the
aggregates (:mod:`wxops.activities.aggregate`) and the reports read its arrays and its tidy
tables (:meth:`SimulationResult.per_start`, :meth:`SimulationResult.per_activity`).
:class:`StartOutcomes` holds the censoring counts it shares with the fleet campaign's result
(:class:`wxops.activities.fleet.result.FleetResult`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import cast

import numpy as np
import pandas as pd

__all__ = ["REASONS", "SimulationResult", "StartOutcomes"]

#: censoring reasons, in increasing precedence (docs/methods.md 8 "Several reasons")
REASONS = ("end", "restarts", "gap")


class StartOutcomes:
    """Counts over the starts of a result with ``start`` and a censoring ``reason`` per start.

    Shared by :class:`SimulationResult` and the fleet campaign's result, so both count
    censored starts the same way (``""`` = completed, else the reason).
    """

    start: pd.DatetimeIndex
    reason: np.ndarray | None
    record_start: pd.Timestamp
    step_h: float

    @property
    def censored(self) -> np.ndarray:
        return cast(np.ndarray, np.asarray(self.reason) != "")

    def n_censored_by(self, reason: str) -> int:
        """Number of starts censored for ``reason`` (one of :data:`REASONS`)."""
        return int(cast(np.ndarray, np.asarray(self.reason) == reason).sum())

    def censor_detail(self) -> np.ndarray:
        """Per start, why it is censored in words: for ``gap``, the activity and the step
        (UTC) of the missing value it met (docs/methods.md 6 Gaps); ``""`` when it completed."""
        reason = np.asarray(self.reason, dtype=object)
        out = reason.copy()
        acts = getattr(self, "gap_activity", None)
        steps = getattr(self, "gap_step", None)
        if acts is None or steps is None:
            return out
        hit = np.flatnonzero((reason == "gap") & (np.asarray(steps) >= 0))
        if hit.size:
            t = self.record_start + pd.to_timedelta(np.asarray(steps)[hit] * self.step_h, unit="h")
            out[hit] = [
                f"gap: {a!r} met a missing step at {ti:%Y-%m-%d %H:%M}Z"
                for a, ti in zip(np.asarray(acts)[hit], t)
            ]  # one string per censored start, not a loop over time steps
        return out

    def censoring_warnings(self, by: str = "month") -> list[str]:
        """Where censoring may bias the percentiles (docs/methods.md 8), one line each:
        :func:`wxops.activities.aggregate.censoring_warnings` (the CLI and the report read it)."""
        from wxops.activities.aggregate import censoring_warnings

        return censoring_warnings(self, by=by)

    @property
    def n_starts(self) -> int:
        return len(self.start)

    @property
    def n_censored(self) -> int:
        return int(self.censored.sum())


@dataclass
class SimulationResult(StartOutcomes):
    """Per-start outcome of a network simulation.

    Attributes
    ----------
    network : network name.
    method : how forecast uncertainty was treated (``record``, ``alpha ...``, ``perturbed ...``).
    step_h : record step ``dt`` [h].
    start : start times (UTC).
    end : completion times (UTC; NaT when censored).
    duration_h : ``completion - start`` [h] (NaN when censored).
    wow_h : waiting on weather [h] (NaN when censored): duration minus the duration with
        every step workable and the calendar kept (docs/methods.md 8).
    calendar_h : the calendar's own share [h]: that perfect-weather duration minus ``base_h``.
    reason : per start, why it is censored: ``""`` (completed), ``"end"`` (the
        network cannot finish inside the record), ``"gap"`` (it met a missing
        step, docs/methods.md 6) or ``"restarts"`` (docs/methods.md 8); ``gap`` wins over
        ``restarts``, which wins over ``end``.
    gaps : ``censor`` (default, docs/methods.md 6) or ``unworkable`` (missing = bad weather).
    base_h : network duration with every step workable [h].
    record_start, record_end : first and last step of the record.
    activity_steps : per activity ``(start, end)`` step indices, when asked for.
    gap_activity, gap_step : per gap-censored start, the activity that met the missing step
        and that step's index (``""`` / ``-1`` otherwise); :meth:`censor_detail` in words.
    """

    network: str
    method: str
    step_h: float
    start: pd.DatetimeIndex
    end: pd.DatetimeIndex
    duration_h: np.ndarray
    wow_h: np.ndarray
    base_h: float
    record_start: pd.Timestamp
    record_end: pd.Timestamp
    n_record: int
    activity_steps: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    reason: np.ndarray | None = None
    gaps: str = "censor"
    calendar_h: np.ndarray | None = None
    has_calendar: bool = False
    activity_attempts: dict[str, list] = field(default_factory=dict)
    gap_activity: np.ndarray | None = None
    gap_step: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.reason is None:
            self.reason = np.where(np.isnan(self.duration_h), "end", "")
        if self.calendar_h is None:
            self.calendar_h = np.where(np.isnan(self.duration_h), np.nan, 0.0)

    def censored_counts(self) -> dict[str, int]:
        """``n_censored`` and ``n_censored_end|gap|restarts`` (the JSON keys)."""
        out = {"n_censored": self.n_censored}
        out.update({f"n_censored_{r}": self.n_censored_by(r) for r in ("end", "gap", "restarts")})
        return out

    def _times(self, idx: np.ndarray) -> pd.DatetimeIndex:
        t0 = self.record_start.as_unit("ns").value
        step_ns = int(round(self.step_h * 3.6e12))
        ns = np.where(idx > self.n_record, np.iinfo(np.int64).min, t0 + idx * step_ns)
        return pd.DatetimeIndex(ns.astype("datetime64[ns]")).tz_localize("UTC")

    def per_start(self) -> pd.DataFrame:
        """One row per start: ``start``, ``end`` (NaT censored), ``duration_h``, ``wow_h``,
        ``censored`` (the reason, ``end``/``gap``/``restarts``, empty when the start completed)
        and ``censor_detail`` (for ``gap``: the activity and the step that met it)."""
        return pd.DataFrame(
            {
                "start": self.start,
                "end": self.end,
                "duration_h": self.duration_h,
                "wow_h": self.wow_h,
                "calendar_h": self.calendar_h,
                "censored": self.reason,
                "censor_detail": self.censor_detail(),
            }
        )

    def per_activity(self) -> pd.DataFrame:
        """Long table, one row per attempt: ``start``, ``activity``, ``attempt`` (1, 2, ... after
        restarts, docs/methods.md 8), ``activity_start``, ``activity_end`` (NaT past the record, and for
        an abandoned attempt, which never started), ``censored`` (the start's reason, empty when
        it completed) and ``met_gap`` (this activity, or the group it begins, met the missing
        step that censors the start; docs/methods.md 6 Gaps). Ordered by start, activity, attempt."""
        if not self.activity_steps:
            raise ValueError("simulate(..., per_activity=True) keeps the per-activity times")
        frames = []
        order = {name: k for k, name in enumerate(self.activity_steps)}
        for name, parts in self.activity_attempts.items():
            for idx, no, s, e in parts:
                frames.append(
                    pd.DataFrame(
                        {
                            "pos": idx,
                            "act": order[name],
                            "activity": name,
                            "attempt": no,
                            "activity_start": self._times(s),
                            "activity_end": self._times(e),
                        }
                    )
                )
        out = pd.concat(frames, ignore_index=True)
        out = out.sort_values(["pos", "act", "attempt"], kind="stable").reset_index(drop=True)
        pos = out["pos"].to_numpy()
        out.insert(0, "start", self.start[pos])
        reason = np.asarray(self.reason, dtype=object)
        out["censored"] = reason[pos]
        met = np.zeros(len(out), dtype=bool)
        if self.gap_activity is not None:
            met = (reason[pos] == "gap") & (
                out["activity"].to_numpy() == np.asarray(self.gap_activity, dtype=object)[pos]
            )
        out["met_gap"] = met
        return out.drop(columns=["pos", "act"])
