"""``Site.decide``: a network decided on forecasts in the Python API (docs/methods.md 13).

The same library calls as ``wxops simulate --decide-on``; the :class:`~wxops.api.result.Result`
holds the per-period summary (``.table``), the per (start, realisation) frame (``.data``), the
:class:`~wxops.activities.decide.DecideResult` (``.raw``), a sweep's trade-off table
(``.diagnostics``) and the plots ``decided`` and (after a sweep) ``tradeoff``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from wxops.api.result import Result

if TYPE_CHECKING:
    from wxops.api.site import Site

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


#: the keywords of ``Site.decide`` beyond the declared ones: the network's (alpha, starts, start
#: periods), the series', the Dask client and the simulation's options
FACE = (
    "alpha",
    "by",
    "starts",
    "start_months",
    "dataset",
    "client",
    "max_gap_h",
    "gaps",
    "standard",
)


def _error_text(model: Any) -> Any:
    """An :class:`~wxops.activities.decide.ErrorModel` as the text the parameter takes
    (``repr`` of each number: it reads back exactly); anything else as given."""
    from wxops.activities.decide import ErrorModel

    if not isinstance(model, ErrorModel):
        return model
    return ",".join(f"{k}={v!r}" for k, v in model.as_dict().items())


def decide_site(site: Site, network: str | Path, **given: Any) -> Result:
    """Simulate ``network`` at ``site`` with its start decisions taken on forecasts.

    The keywords are :data:`~wxops.activities.gonogo.analyses.DECIDE`'s (checked by it, a
    wrong one answered with the keywords there are) and :data:`FACE`'s. ``forecasts``
    (default ``"synthetic"``, with ``error``: an ``ErrorModel`` or
    ``"s0=0.15,s1=0.05,rho=0.8,bias=0"``) or the name of a forecast dataset of the site.
    ``alpha``: a number or an alpha table name (default: the standard's base table);
    ``p_accept`` with ``rule="ensemble"`` or ``"both"``; ``sweep="alpha=0.6:1.0:0.05"``
    also gives the trade-off table (``.diagnostics``) and ``.plot.tradeoff()``.
    ``max_gap_h``, ``gaps`` and ``standard`` go to :func:`wxops.activities.decide.decide`.
    """
    from wxops.activities.campaign import parse_alpha
    from wxops.activities.decide.run import decide_or_sweep
    from wxops.activities.gonogo.analyses import DECIDE
    from wxops.activities.network import load_network
    from wxops.activities.starts import select_starts
    from wxops.decide_store import decision_forecasts

    face = {k: given.pop(k) for k in FACE if k in given}
    given.setdefault("forecasts", "synthetic")
    for k in ("error", "member_error"):
        if k in given:
            given[k] = _error_text(given[k])
    params, kernel = site._checked(DECIDE, given, also=FACE)
    by, starts = face.pop("by", "month"), face.pop("starts", "daily")
    dataset, client = face.pop("dataset", None), face.pop("client", None)
    start_months, alpha = face.pop("start_months", None), face.pop("alpha", None)
    options = face  # max_gap_h, gaps, standard

    net = load_network(network)
    df = site.series(dataset=dataset)
    st = select_starts(df.index, starts, start_months) if isinstance(starts, str) else starts
    store = None

    def store_of(read_only: bool) -> Any:
        nonlocal store
        store = store or site.study._store(write=not read_only)
        return store

    try:
        fc = decision_forecasts(params, site.name, store_of, lambda n: n)
    finally:
        if store is not None:
            store.close()
    drule = kernel["rule"]
    a = parse_alpha(alpha) if isinstance(alpha, str) else alpha
    table, res = decide_or_sweep(
        df,
        net,
        fc,
        params["sweep"],
        by=by,
        rule=drule,
        alpha=a,
        starts=st,
        realisations=params["realisations"],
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
        meta={
            "by": by,
            "network": net.name,
            "rule": drule.rule,
            "realisations": params["realisations"],
        },
        raw=res,
        diagnostics=table,
        plots=plots,
    )
