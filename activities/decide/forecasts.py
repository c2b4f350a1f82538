"""Forecasts a decision can use (docs/methods.md 13): one issue grid, values per (issue, lead).

A :class:`ForecastSet` holds, for issues at record steps ``issues[j]`` (sorted; a
synthetic set may hold issues before the record's first step) and leads
``l = 0 .. horizon - 1`` steps, the forecast value of every variable at the valid
step ``issues[j] + l``: arrays ``(n_issues, horizon)`` for a deterministic
forecast, ``(members, n_issues, horizon)`` for an ensemble. ``cover[j]`` is the
number of leads issue ``j`` covers (a window past it is not covered).

:class:`SyntheticForecasts` draws them from the truth with the error model of
:mod:`wxops.activities.decide.error_model`, one seeded realisation at a time, so
memory holds the realisations in flight, never all ``R`` of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from wxops.activities.decide.error_model import ErrorModel, draw_errors
from wxops.weather.errors import InputError
from wxops.weather.gaps import DIRECTIONS

__all__ = ["ForecastSet", "SyntheticForecasts", "issue_grid"]


@dataclass
class ForecastSet:
    """Forecast values on an (issue, lead) grid of a record's steps (see the module docstring).

    Attributes
    ----------
    name : the dataset's name (``synthetic`` for drawn forecasts).
    issues : issue step indices into the record, sorted, unique (``int64``).
    horizon : leads held per issue [steps].
    cover : leads each issue actually covers [steps], ``<= horizon``.
    values : variable -> ``(n_issues, horizon)`` or ``(members, n_issues, horizon)``.
    members : 0 for a deterministic forecast, else the ensemble size.
    """

    name: str
    issues: np.ndarray
    horizon: int
    cover: np.ndarray
    values: dict[str, np.ndarray]
    members: int = 0
    _frames: dict[str, pd.DataFrame] = field(default_factory=dict, repr=False)

    def frame(self, which: str = "det") -> pd.DataFrame:
        """The values as one flat frame (rows ``member, issue, lead`` in C order).

        ``which``: ``det`` (the forecast; every member for an ensemble) or ``mean``
        (the ensemble mean, docs/methods.md 11).
        """
        fr = self._frames.get(which)
        if fr is None:
            if which == "mean" and self.members:
                cols = {v: a.mean(axis=0).ravel() for v, a in self.values.items()}
            else:
                cols = {v: a.ravel() for v, a in self.values.items()}
            fr = self._frames[which] = pd.DataFrame(cols, copy=False)
        return fr

    @property
    def shape(self) -> tuple[int, ...]:
        return next(iter(self.values.values())).shape


def issue_grid(
    record_start: pd.Timestamp, n: int, step_h: float, issue_every_h: float, lead_steps: int
) -> np.ndarray:
    """Issue steps every ``issue_every_h`` at UTC hours that are multiples of it (00, 12 UTC, ...),
    from the last issue at or before step ``-lead_steps`` to the record's end.

    Raises
    ------
    InputError : ``issue_every_h`` is not a whole number of record steps.
    """
    k = issue_every_h / step_h
    if k < 1 or abs(k - round(k)) > 1e-9:
        raise InputError(
            f"--issue-every-h {issue_every_h:g}: must be a whole number of record steps "
            f"({step_h:g} h)"
        )
    k = int(round(k))
    h0 = pd.Timestamp(record_start).as_unit("ns").value / 3.6e12
    phase = int(round(((-h0) % issue_every_h) / step_h)) % k  # first issue at or after step 0
    first = phase - k * math.ceil((phase + lead_steps) / k)
    return np.arange(first, n, k, dtype=np.int64)


@dataclass(frozen=True)
class SyntheticForecasts:
    """Forecasts drawn from the truth (docs/methods.md 13 (b)), ``F = X exp(b + e)``.

    Attributes
    ----------
    error : the (common) error model.
    issue_every_h : hours between issues (at UTC hours that are multiples of it).
    members : 0 for a deterministic forecast, else ``M`` ensemble members
        ``X exp(b + e_c + e_m)``: the common error ``error`` and member errors ``member_error``.
    member_error : the members' own error model (default: ``error``).
    seed : realisation ``k`` draws from ``numpy.random.default_rng([seed, k])``, so a
        realisation does not depend on how the run is split.
    variables : the variables that get errors (default: every one the decision reads
        except directions, which stay the truth); each draws its own errors.
    by_variable : ``(variable, model)`` pairs that replace ``error`` for those variables
        (fitted per variable by ``verify --fit-errors``).
    """

    error: ErrorModel
    issue_every_h: float = 12.0
    members: int = 0
    member_error: ErrorModel | None = None
    seed: int = 0
    variables: tuple[str, ...] | None = None
    by_variable: tuple[tuple[str, ErrorModel], ...] = ()

    @property
    def name(self) -> str:
        return "synthetic"

    def describe(self) -> str:
        ens = ""
        if self.members:
            me = self.member_error or self.error
            ens = f", {self.members} members (member error {me.describe()})"
        err = (
            "; ".join(f"{v}: {m.describe()}" for v, m in self.by_variable)
            if self.by_variable
            else self.error.describe()
        )
        return (
            f"synthetic forecasts from the record, issued every {self.issue_every_h:g} h, "
            f"log error {err}{ens}, seed {self.seed}"
        )

    def realise(
        self,
        frame: pd.DataFrame,
        step_h: float,
        k: int,
        horizon: int,
        lead_steps: int,
    ) -> ForecastSet:
        """Realisation ``k``: forecasts of every column of ``frame`` (the filled truth)."""
        n = len(frame)
        issues = issue_grid(frame.index[0], n, step_h, self.issue_every_h, lead_steps)
        t = issues[:, None] + np.arange(horizon)[None, :]
        inside = (t >= 0) & (t < n)
        tc = np.clip(t, 0, max(n - 1, 0))
        rng = np.random.default_rng([int(self.seed), int(k)])
        err_vars = self.variables
        if err_vars is None:
            err_vars = tuple(c for c in frame.columns if c not in DIRECTIONS)
        values: dict[str, np.ndarray] = {}
        shape2 = t.shape
        for c in frame.columns:
            x = frame[c].to_numpy(dtype=float)
            truth = np.where(inside, x[tc], np.nan)
            if c not in err_vars:
                values[c] = (
                    truth if not self.members else np.broadcast_to(truth, (self.members, *shape2))
                )
                continue
            model = dict(self.by_variable).get(c, self.error)
            e = draw_errors(rng, shape2, model, step_h) + model.bias
            if self.members:
                me = self.member_error or model
                em = draw_errors(rng, (self.members, *shape2), me, step_h)
                values[c] = truth * np.exp(e + em)
            else:
                values[c] = truth if model.zero else truth * np.exp(e)
        return ForecastSet(
            name="synthetic",
            issues=issues,
            horizon=horizon,
            cover=np.full(issues.size, horizon, dtype=np.int64),
            values=values,
            members=self.members,
        )
