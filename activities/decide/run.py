"""A network simulated with its start decisions taken on forecasts (docs/methods.md 13).

:func:`decide` prepares the record as :func:`wxops.activities.simulate.simulate` does,
runs the perfect-foresight simulation on the same starts (the reference), compiles
the plan twice (start conditions with alpha, and ``OP_LIM`` itself), precomputes
the truth side of every decided step once, and then runs the decision kernel
(:mod:`wxops.activities.decide.kernel`) once per realisation of the forecasts.
Only one realisation's forecasts are in memory at a time (or one per Dask
worker with ``client``); what is kept of each is its per-start outcomes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, cast

import numpy as np
import pandas as pd

from wxops.activities.calendar import Calendar, permitted
from wxops.activities.decide.forecasts import ForecastSet
from wxops.activities.decide.kernel import (
    DecisionRule,
    StepTruth,
    decision_masks,
    run_decided,
    step_truths,
)
from wxops.activities.decide.result import REASON_CODES, DecideResult
from wxops.activities.masks import StepMasks, usable_masks
from wxops.activities.network import Network
from wxops.activities.plan import AlphaSource, PlanStep, alpha_name, base_steps, compile_plan
from wxops.activities.plan import n_steps as steps_of
from wxops.activities.plan_run import run_plan
from wxops.activities.record import add_wind_heights, conversion_notes, record_frame, step_h_of
from wxops.activities.simulate import simulate
from wxops.activities.simulate_result import SimulationResult
from wxops.activities.starts import start_indices
from wxops.weather.errors import DataError

__all__ = ["decide", "sweep", "parse_sweep", "Forecasts", "DecideContext", "prepare", "realisation"]


class Forecasts(Protocol):
    """Where forecasts come from: synthetic draws or an archive (``realise(...)`` per realisation)."""

    @property
    def name(self) -> str: ...

    def describe(self) -> str: ...

    def realise(
        self, frame: pd.DataFrame, step_h: float, k: int, horizon: int, lead_steps: int
    ) -> ForecastSet: ...


@dataclass
class DecideContext:
    """Everything a realisation needs, computed once (picklable for a Dask worker)."""

    frame: pd.DataFrame
    step_h: float
    n: int
    start_idx: np.ndarray
    go_plan: list[PlanStep]
    truths: dict[str, StepTruth]
    cache: dict[tuple, Any]
    forecasts: Any
    rule: DecisionRule
    horizon: int
    lead_steps: int
    cal_steps: np.ndarray  # per start: the perfect-weather duration with the calendar [steps]
    gaps: str

    def masks(self, key: tuple) -> StepMasks:
        m = self.cache.get(key)
        if m is None:
            cond, cal = key
            perm = self._permitted(cal) if cal is not None else None
            m = self.cache[key] = usable_masks(
                cond, self.frame, self.n, permitted=perm, gaps=self.gaps
            )
        return m

    def _permitted(self, cal: Calendar) -> np.ndarray:
        p = self.cache.get(("permitted", cal))
        if p is None:
            idx = pd.DatetimeIndex(self.frame.index)
            p = self.cache[("permitted", cal)] = permitted(cal, idx, self.step_h)
        return p


def prepare(
    series: pd.DataFrame,
    network: Network,
    forecasts: Forecasts,
    *,
    starts: pd.DatetimeIndex | None = None,
    rule: DecisionRule | None = None,
    alpha: float | AlphaSource | None = None,
    max_gap_h: float = 6.0,
    gaps: str = "censor",
    standard: str | None = None,
    reuse: tuple[SimulationResult, dict[tuple, Any]] | None = None,
) -> tuple[DecideContext, SimulationResult, list[str]]:
    """The context of :func:`realisation`, the perfect-foresight result and the run's notes.

    ``reuse``: the perfect-foresight result and mask cache of an earlier call on the same
    series, network and starts (a sweep over alpha or ``p_accept``).
    """
    rule = rule or DecisionRule()
    step_h = step_h_of(series)
    network = network.with_site(
        series.attrs.get("lat"), series.attrs.get("lon"), series.attrs.get("site")
    )
    frame0 = record_frame(series, network, max_gap_h=max_gap_h)
    if reuse is not None:
        perfect, cache = reuse
    else:
        cache = {}
        perfect = simulate(
            series,
            network,
            starts=starts,
            max_gap_h=max_gap_h,
            frame=frame0,
            mask_cache=cache,
            standard=standard,
            gaps=gaps,
        )
    notes: list[str] = conversion_notes(network, frame0)
    frame = add_wind_heights(frame0, series, network, notes)
    n = len(frame)
    start_idx = start_indices(pd.DatetimeIndex(series.index), perfect.start, step_h)
    if rule.rule in ("alpha", "both") and alpha is None:
        from wxops.weather.alpha import DEFAULT_TABLE, load_alpha_table

        alpha = cast(AlphaSource, load_alpha_table(DEFAULT_TABLE))
    go_plan = compile_plan(
        network, step_h, alpha if rule.rule in ("alpha", "both") else None, notes, standard
    )
    plain_plan = compile_plan(network, step_h, None, None, standard)
    ctx = DecideContext(
        frame=frame,
        step_h=step_h,
        n=n,
        start_idx=start_idx,
        go_plan=go_plan,
        truths={},
        cache=cache,
        forecasts=forecasts,
        rule=rule,
        horizon=0,
        lead_steps=steps_of(rule.decision_lead_h, step_h),
        cal_steps=np.zeros(0),
        gaps=gaps,
    )
    ctx.truths = step_truths(go_plan, plain_plan, ctx.masks, n)
    span = max((t.span for t in ctx.truths.values()), default=1)
    every = float(getattr(forecasts, "issue_every_h", step_h))
    ctx.horizon = ctx.lead_steps + steps_of(every, step_h) + span
    calendars = [mb.calendar for st in plain_plan for mb in (st.members or (st,)) if mb.calendar]
    if calendars:
        ctx.cal_steps = run_plan(plain_plan, ctx.masks, start_idx, n, perfect=True).completion
        ctx.cal_steps = ctx.cal_steps - start_idx
    else:
        ctx.cal_steps = np.full(start_idx.size, base_steps(plain_plan), dtype=np.int64)
    if rule.rule in ("alpha", "both"):
        notes.insert(0, f"decision: alpha {alpha_name(alpha)}" if alpha is not None else "")
    return ctx, perfect, [x for x in notes if x]


@dataclass
class Outcome:
    """One realisation's per-start outcome (what :class:`DecideResult` stacks)."""

    completion: np.ndarray
    reason_code: np.ndarray  # into REASON_CODES
    n_exceed: np.ndarray
    n_abort: np.ndarray
    lost_steps: np.ndarray


def realisation(ctx: DecideContext, k: int) -> Outcome:
    """Realisation ``k``: its forecasts drawn (or read), the decisions, the kernel."""
    fset = ctx.forecasts.realise(ctx.frame, ctx.step_h, k, ctx.horizon, ctx.lead_steps)
    dec = decision_masks(ctx.truths, fset, ctx.rule, ctx.step_h, ctx.n)
    run = run_decided(
        ctx.go_plan, ctx.truths, dec, ctx.masks, ctx.start_idx, ctx.n, ctx.rule, ctx.step_h
    )
    n = ctx.n
    comp = run.completion
    end = (comp > n) | (ctx.cal_steps + ctx.start_idx > n)
    # codes of REASON_CODES: the last that holds wins (gap over restarts over no_forecast over end)
    code = np.zeros(comp.size, dtype=np.uint8)
    for c, flag in enumerate((end, run.no_forecast, run.restarts, run.gap), start=1):
        code[flag] = c
    return Outcome(
        comp.astype(np.int64),
        code,
        run.n_exceed.astype(np.int32),
        run.n_abort.astype(np.int32),
        run.lost_steps.astype(np.int32),
    )


def decide(
    series: pd.DataFrame,
    network: Network,
    forecasts: Forecasts,
    *,
    starts: pd.DatetimeIndex | None = None,
    rule: DecisionRule | None = None,
    alpha: float | AlphaSource | None = None,
    realisations: int = 1,
    max_gap_h: float = 6.0,
    gaps: str = "censor",
    standard: str | None = None,
    client: Any = None,
    prepared: tuple[DecideContext, SimulationResult, list[str]] | None = None,
) -> DecideResult:
    """Simulate ``network`` on ``series`` with start decisions on ``forecasts`` (docs/methods.md 13).

    Parameters
    ----------
    series : the truth (a regular UTC record, as ``Store.series`` returns).
    network : the network; its weather-limited activities decide on forecasts.
    forecasts : :class:`~wxops.activities.decide.forecasts.SyntheticForecasts` or an archive.
    starts : start times (default daily at 00:00 UTC).
    rule : the decision rule (default: alpha rule, abort on exceedance).
    alpha : one number or an alpha table for the ``alpha``/``both`` rules (default: the
        standard's base table, ``os-h101-4-1``, by T_POP and ``OP_LIM``).
    realisations : ``R`` realisations of the forecasts (``k = 0 .. R - 1``).
    client : a ``dask.distributed.Client``: realisations as tasks on its workers.
    prepared : the result of :func:`prepare` to reuse (a sweep over alpha reuses the truth).

    Raises
    ------
    DataError : no start (of any realisation) completes inside the record.
    ConfigError : a rule that needs members on a deterministic forecast; on_timeout restarts.
    """
    if realisations < 1:
        raise DataError("realisations must be >= 1")
    if prepared is None:
        prepared = prepare(
            series,
            network,
            forecasts,
            starts=starts,
            rule=rule,
            alpha=alpha,
            max_gap_h=max_gap_h,
            gaps=gaps,
            standard=standard,
        )
    ctx, perfect, notes = prepared
    if client is not None:
        fut_ctx = client.scatter(ctx, broadcast=True)
        futs = client.map(realisation, [fut_ctx] * realisations, range(realisations))
        outs = client.gather(futs)
    else:
        outs = [realisation(ctx, k) for k in range(realisations)]
    code = np.stack([o.reason_code for o in outs])
    cens = code != 0
    comp = np.stack([o.completion for o in outs])
    dur = np.where(cens, np.nan, (comp - ctx.start_idx[None, :]).astype(float)) * ctx.step_h
    del comp
    wow = dur - ctx.cal_steps[None, :] * ctx.step_h
    if cens.all():
        why = sorted({REASON_CODES[c] for c in np.unique(code)})
        raise DataError(
            f"no start can complete network {network.name!r} inside the record with decisions "
            f"on {forecasts.name} forecasts: all {cens.size} (start, realisation) pairs are "
            f"censored ({', '.join(why)})"
        )
    return DecideResult(
        network=network.name,
        forecast=forecasts.describe(),
        rule=ctx.rule,
        alpha=notes[0].removeprefix("decision: alpha ") if ctx.rule.rule != "ensemble" else "",
        step_h=ctx.step_h,
        start=perfect.start,
        duration_h=dur,
        wow_h=wow,
        reason_code=code,
        n_exceed=np.stack([o.n_exceed for o in outs]),
        n_abort=np.stack([o.n_abort for o in outs]),
        lost_h=np.stack([o.lost_steps for o in outs]) * ctx.step_h,
        perfect=perfect,
        notes=notes,
    )


def parse_sweep(text: str) -> tuple[str, list[float]]:
    """``"alpha=0.6:1.0:0.05"`` (start:stop:step, both ends included) or ``"p_accept=0,0.1,0.2"``.

    Raises
    ------
    InputError : not ``alpha=`` or ``p_accept=``, values outside (0, 1] (alpha) or [0, 1].
    """
    from wxops.weather.errors import InputError

    key, eq, rest = text.partition("=")
    key = key.strip().replace("-", "_")
    if key not in ("alpha", "p_accept") or not eq:
        raise InputError(f"--sweep {text!r}: use alpha=START:STOP:STEP or p_accept=A,B,C")
    try:
        if ":" in rest:
            a, b, c = (float(x) for x in rest.split(":"))
            if c <= 0 or b < a:
                raise ValueError
            k = int(np.floor((b - a) / c + 1e-9))
            values = [round(a + i * c, 10) for i in range(k + 1)]
        else:
            values = [float(x) for x in rest.split(",") if x.strip()]
    except ValueError:
        raise InputError(
            f"--sweep {text!r}: START:STOP:STEP with STEP > 0 and STOP >= START, or a list"
        ) from None
    lo_ok = (lambda v: 0 < v <= 1) if key == "alpha" else (lambda v: 0 <= v <= 1)
    bad = [v for v in values if not lo_ok(v)]
    if not values or bad or len(values) > 200:
        raise InputError(
            f"--sweep {text!r}: 1 to 200 values, "
            + ("alpha in (0, 1]" if key == "alpha" else "p_accept in [0, 1]")
        )
    return key, values


def sweep(
    series: pd.DataFrame,
    network: Network,
    forecasts: Forecasts,
    param: str,
    values: list[float],
    *,
    by: str = "month",
    rule: DecisionRule | None = None,
    alpha: float | AlphaSource | None = None,
    **kw: Any,
) -> tuple[pd.DataFrame, list[DecideResult]]:
    """The trade-off of risk against duration (docs/methods.md 13): one run per value of
    ``alpha`` (one number for every activity) or ``p_accept``, on the same forecasts
    (the same seeds) and the same perfect-foresight reference.

    Returns the table (``param, value, period`` and the summary columns of
    :meth:`DecideResult.summary`, plus ``by = all`` rows) and the results.
    """
    from dataclasses import replace

    rule = rule or DecisionRule()
    rows, results = [], []
    reuse: tuple[SimulationResult, dict[tuple, Any]] | None = None
    keys = ("starts", "max_gap_h", "gaps", "standard")
    prep_kw = {k: kw[k] for k in keys if k in kw}
    run_kw = {k: v for k, v in kw.items() if k not in keys}
    for v in values:
        r = replace(rule, p_accept=v) if param == "p_accept" else rule
        a = v if param == "alpha" else alpha
        prepared = prepare(series, network, forecasts, rule=r, alpha=a, reuse=reuse, **prep_kw)
        reuse = (prepared[1], prepared[0].cache)
        res = decide(series, network, forecasts, rule=r, prepared=prepared, **run_kw)
        results.append(res)
        for b in dict.fromkeys(["all", by]):
            t = res.summary(by=b)
            t.insert(0, "value", v)
            t.insert(0, "param", param)
            rows.append(t)
    return pd.concat(rows, ignore_index=True), results


def decide_or_sweep(
    series: pd.DataFrame,
    network: Network,
    forecasts: Forecasts,
    sweep_text: str | None,
    *,
    by: str = "month",
    **kw: Any,
) -> tuple[pd.DataFrame | None, DecideResult]:
    """``(trade-off table or None, the decided result)``: :func:`sweep` over ``sweep_text``
    (``"alpha=0.6:1.0:0.05"``; its last run is the result) when given, else one :func:`decide`.
    The one path of the CLI's ``--decide-on`` and ``Site.decide``."""
    if sweep_text:
        param, values = parse_sweep(sweep_text)
        table, results = sweep(series, network, forecasts, param, values, by=by, **kw)
        return table, results[-1]
    return None, decide(series, network, forecasts, **kw)
