"""``Site.decide``: a network decided on forecasts in the Python API (docs/methods.md 13).

The same library calls as ``wxops simulate --decide-on``; the :class:`~wxops.api_result.Result`
holds the per-period summary (``.table``), the per (start, realisation) frame (``.data``), the
:class:`~wxops.activities.decide.DecideResult` (``.raw``), a sweep's trade-off table
(``.diagnostics``) and the plots ``decided`` and (after a sweep) ``tradeoff``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from wxops.api_result import Result

if TYPE_CHECKING:
    from wxops.api_site import Site

__all__ = ["decide_site"]


def _decided_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots.decide import decided_figure

    return decided_figure(r.table, r.meta.get("network", ""), kw.pop("caption", r.title))


def _tradeoff_plot(r: Result, **kw: Any) -> Any:
    from wxops.reports.plots.decide import tradeoff_figure

    t = r.diagnostics
    if t is None:
        raise TypeError("no trade-off: call Site.decide(..., sweep='alpha=0.6:1.0:0.05')")
    period = kw.pop("period", "all")
    return tradeoff_figure(
        t[t["period"] == period], r.meta.get("network", ""), kw.pop("caption", r.title)
    )


def decide_site(
    site: Site,
    network: str | Path,
    *,
    forecasts: str = "synthetic",
    error: Any = None,
    member_error: Any = None,
    issue_every_h: float = 12.0,
    members: int = 0,
    seed: int = 0,
    realisations: int = 1,
    rule: str | None = None,
    alpha: Any = None,
    p_accept: float | None = None,
    on_exceed: str = "abort",
    abort_delay_h: float = 0.0,
    decision_lead_h: float = 0.0,
    by: str = "month",
    sweep: str | None = None,
    starts: Any = "daily",
    start_months: str | None = None,
    dataset: str | None = None,
    client: Any = None,
    **options: Any,
) -> Result:
    """Simulate ``network`` at ``site`` with its start decisions taken on forecasts.

    ``forecasts``: ``"synthetic"`` (with ``error``: an ``ErrorModel`` or
    ``"s0=0.15,s1=0.05,rho=0.8,bias=0"``) or the name of a forecast dataset of the site.
    ``alpha``: a number or an alpha table name (default: the standard's base table);
    ``p_accept`` with ``rule="ensemble"`` or ``"both"``; ``sweep="alpha=0.6:1.0:0.05"``
    also gives the trade-off table (``.diagnostics``) and ``.plot.tradeoff()``.
    ``options`` go to :func:`wxops.activities.decide.decide` (``max_gap_h``, ``gaps``,
    ``standard``).
    """
    from wxops.activities.campaign import parse_alpha
    from wxops.activities.decide import (
        DecisionRule,
        ErrorModel,
        SyntheticForecasts,
        decide,
        parse_error,
    )
    from wxops.activities.decide.run import parse_sweep
    from wxops.activities.decide.run import sweep as run_sweep
    from wxops.activities.network import load_network
    from wxops.activities.starts import select_starts
    from wxops.weather.errors import InputError

    net = load_network(network)
    df = site.series(dataset=dataset)
    st = select_starts(df.index, starts, start_months) if isinstance(starts, str) else starts
    if forecasts == "synthetic":
        if error is None:
            raise InputError(
                "forecasts='synthetic' needs error=... (given or fitted; none invented)"
            )
        err = error if isinstance(error, ErrorModel) else parse_error(str(error))
        mem = member_error
        if mem is not None and not isinstance(mem, ErrorModel):
            mem = parse_error(str(mem), option="member_error")
        fc: Any = SyntheticForecasts(
            err, issue_every_h=issue_every_h, members=members, member_error=mem, seed=seed
        )
    else:
        from wxops.activities.decide.archive import ArchiveForecasts

        store = site.study._store()
        try:
            fc = ArchiveForecasts.from_store(store, site.name, forecasts)
        finally:
            store.close()
    rname = rule or ("ensemble" if p_accept is not None else "alpha")
    drule = DecisionRule(
        rule=rname,
        p_accept=0.0 if p_accept is None else float(p_accept),
        on_exceed=on_exceed,
        abort_delay_h=abort_delay_h,
        decision_lead_h=decision_lead_h,
    )
    a = parse_alpha(alpha) if isinstance(alpha, str) else alpha
    table = None
    if sweep is not None:
        param, values = parse_sweep(sweep)
        table, results = run_sweep(
            df,
            net,
            fc,
            param,
            values,
            by=by,
            rule=drule,
            alpha=a,
            starts=st,
            realisations=realisations,
            client=client,
            **options,
        )
        res = results[-1]
    else:
        res = decide(
            df,
            net,
            fc,
            starts=st,
            rule=drule,
            alpha=a,
            realisations=realisations,
            client=client,
            **options,
        )
    plots = {"decided": _decided_plot}
    if table is not None:
        plots["tradeoff"] = _tradeoff_plot
    return Result(
        "decided",
        f"{net.name} at {site.name}, decided on {res.forecast}",
        res.summary(by=by),
        res.per_start(),
        meta={"by": by, "network": net.name, "rule": rname, "realisations": realisations},
        raw=res,
        diagnostics=table,
        plots=plots,
    )
