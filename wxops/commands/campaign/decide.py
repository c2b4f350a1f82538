"""``wxops simulate ... --decide-on``: the network's start decisions taken on forecasts (docs/methods.md 13).

One option group, :func:`decide_options`, added to ``simulate`` with one decorator: with
``--decide-on`` the command runs :func:`wxops.activities.decide.decide` (or its sweep)
instead of the perfect-foresight simulation; without it the options must stay unset.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from wxops.activities.gonogo.analyses import DECIDE
from wxops.options import param_option, spec_params
from wxops.params import Int, OutputFile
from wxops.weather.errors import InputError

__all__ = ["decide_options", "DECIDE_EXAMPLES", "DECIDE_ONLY"]

DECIDE_EXAMPLES = """
    \b
    Decided on forecasts (docs/methods.md 13):
      wxops simulate nora10 lift.toml --decide-on synthetic --error s0=0.15,s1=0.05,rho=0.8 --realisations 50
      wxops simulate nora10 lift.toml --decide-on synthetic --error s0=0.15 --alpha 0.8 --format json
      wxops simulate nora10 lift.toml --decide-on synthetic --error s0=0.15 --sweep alpha=0.6:1.0:0.05
      wxops simulate nora10 lift.toml --decide-on synthetic --error s0=0.1 --members 20 --p-accept 0.1
"""

#: the options of the face only: where the sweep's curve is drawn, where the realisations run
#: (the API takes a Dask ``client``)
_CLI_ONLY = [
    click.option(
        "--sweep-plot",
        type=OutputFile([".png", ".svg", ".pdf"]),
        default=None,
        help="With --sweep: draw the trade-off curve to this file.",
    ),
    click.option(
        "--workers",
        type=Int(1, 512),
        default=None,
        help="Run the realisations on a local Dask cluster of this many workers.",
    ),
    click.option(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="Run the realisations on this Dask scheduler (tcp://host:8786).",
    ),
]
_OPTIONS = [*(param_option(p) for p in DECIDE.params), *_CLI_ONLY]

#: option name -> (default, flag): what must stay unset without --decide-on
_DEFAULTS = {
    **{p.name: (p.default, p.option) for p in DECIDE.params if p.name != "forecasts"},
    "sweep_plot": (None, "--sweep-plot"),
    "workers": (None, "--workers"),
    "scheduler": (None, "--scheduler"),
}

#: the group's options that only mean something with --decide-on (a grid copies none of them)
DECIDE_ONLY = frozenset(_DEFAULTS)


def decide_options(f: Callable[..., Any]) -> Callable[..., Any]:
    """Add the ``--decide-on`` option group to the simulate command ``f``.

    Without ``--decide-on`` the command runs unchanged (and refuses the group's other
    options); with it, :func:`run_decided` handles the command.
    """

    @functools.wraps(f)
    def wrapper(*args: Any, **kw: Any) -> Any:
        opts = {k: kw.pop(k) for k in ["forecasts", *_DEFAULTS]}
        if opts["forecasts"] is None:
            given = [flag for k, (default, flag) in _DEFAULTS.items() if opts[k] != default]
            if given:
                raise click.UsageError(f"{', '.join(given)} need --decide-on DATASET|synthetic")
            return f(*args, **kw)
        return run_decided(**kw, **opts)

    wrapper.__doc__ = (f.__doc__ or "").rstrip() + "\n" + DECIDE_EXAMPLES
    for opt in reversed(_OPTIONS):
        wrapper = opt(wrapper)
    return wrapper


#: the table's columns per period: decided against perfect-foresight durations [h], and the
#: exceedances, aborts and lost hours the forecasts cost (a sweep's curve leads with these)
_DURATION_COLUMNS = ("p50_h", "p90_h", "p50_h_perfect", "p90_h_perfect", "d_p50_h", "d_p90_h")
_EXCEED_COLUMNS = ("p_exceed_start", "n_exceed_mean", "n_abort_mean", "lost_opportunity_h_mean")


def _client(workers: int | None, scheduler: str | None):
    """The Dask client of the grid engine (a context manager), or a null context."""
    import contextlib

    if workers is None and scheduler is None:
        return contextlib.nullcontext(None)
    from wxops.grid.engine import make_client

    return make_client(workers=workers, scheduler=scheduler)


def _sweep_plot(table: Any, name: str, forecast: str, path: Path) -> None:
    """``--sweep-plot``: the trade-off curve over all starts, saved with its words."""
    from wxops.figures import save_figure
    from wxops.reports.plots.decide import tradeoff_figure

    fig = tradeoff_figure(table[table["period"] == "all"], name, forecast)
    try:
        save_figure(fig, path)
    except OSError as exc:
        raise InputError(f"{path}: cannot write: {exc}") from exc


def _sweep_rows(table: Any, per_period: bool) -> Any:
    """The sweep's printed rows: the curve over all starts; with ``per_period`` (``--by`` given)
    each start period's curve after it, in the table's period order."""
    if not per_period:
        return table[table["period"] == "all"]
    order = {p: i for i, p in enumerate(dict.fromkeys(["all", *table["period"]]))}
    return (
        table.assign(_rank=table["period"].map(order))
        .sort_values(["_rank", "value"], kind="stable")
        .reset_index(drop=True)
    )


def run_decided(
    *,
    site: str,
    network_file: Path,
    starts: str,
    by: str,
    alpha_text: str | None,
    standard: str | None,
    per_start: Path | None,
    kind: str | None,
    dataset: str | None,
    start_months: str | None,
    max_gap_h: float,
    gaps: str,
    fmt: str,
    forecasts: str,
    **rest: Any,
) -> None:
    """``simulate --decide-on``: decide, summarise per period, write and print."""
    import pandas as pd
    from click.core import ParameterSource

    from wxops.activities.decide.run import decide_or_sweep, parse_sweep
    from wxops.activities.fleet.io import is_fleet_file
    from wxops.activities.starts import select_starts
    from wxops.commands.campaign.options import (
        _check_writable,
        _series,
        _write_table,
        network_params,
    )
    from wxops.context import AppContext
    from wxops.decide_store import decision_forecasts
    from wxops.output import emit

    opts = {k: rest.pop(k) for k in _DEFAULTS}
    cctx = click.get_current_context()
    unsupported = [k for k in rest if cctx.get_parameter_source(k) == ParameterSource.COMMANDLINE]
    if unsupported:
        names = ", ".join("--" + k.removesuffix("_text").replace("_", "-") for k in unsupported)
        raise click.UsageError(f"{names}: not available with --decide-on")
    if is_fleet_file(network_file):
        raise InputError(
            f"{network_file}: fleet files with --decide-on are not supported yet "
            "(simulate a network file)"
        )
    app = click.get_current_context().find_object(AppContext)
    assert app is not None
    net, alpha, _deadline = network_params(network_file, alpha_text, standard, None)
    _check_writable(per_start, opts["sweep_plot"])
    params, kernel = spec_params(
        DECIDE, {"forecasts": forecasts, **{k: opts[k] for k in DECIDE.names if k in opts}}
    )
    rule = kernel["rule"]
    flags = {p.name: p.option for p in DECIDE.params}
    fc = decision_forecasts(
        params, site, lambda read_only: app.store(read_only=read_only), flags.__getitem__
    )
    series = _series(app, site, kind, dataset)
    st = select_starts(pd.DatetimeIndex(series.index), starts, start_months)
    with _client(opts["workers"], opts["scheduler"]) as client:
        table, res = decide_or_sweep(
            series,
            net,
            fc,
            params["sweep"],
            by=by,
            rule=rule,
            alpha=alpha,
            starts=st,
            max_gap_h=max_gap_h,
            gaps=gaps,
            standard=standard,
            realisations=params["realisations"],
            client=client,
        )
    if per_start is not None:
        _write_table(res.per_start(), per_start, ["start"])
    if table is not None:
        cols = ["param", "value", "period", "n", *_EXCEED_COLUMNS, *_DURATION_COLUMNS]
        if opts["sweep_plot"] is not None:
            _sweep_plot(table, net.name, res.forecast, opts["sweep_plot"])
        if fmt == "json":
            out = res.summary_dict(by=by, site=site)
            out.pop("by_period")
            out["sweep"] = table.to_dict(orient="records")
            emit(out, fmt)
            return
        if fmt == "table":
            click.echo(
                f"network {net.name!r} on {site}: trade-off over {parse_sweep(params['sweep'])[0]} "
                f"({res.realisations} realisations, {res.n_starts} starts; {res.forecast})"
            )
            by_given = cctx.get_parameter_source("by") == ParameterSource.COMMANDLINE
            table = _sweep_rows(table, by_given and by != "all")
        emit(table[cols] if fmt == "table" else table, fmt)
        return
    out = res.summary_dict(by=by, site=site)
    if fmt == "json":
        emit(out, fmt)
        return
    if fmt == "table":
        c = res.censored_counts()
        why = ", ".join(f"{c[k]} {k[11:]}" for k in c if k != "n_censored" and c[k])
        click.echo(
            f"network {net.name!r} on {site}: {res.n_starts} starts x {res.realisations} "
            f"realisations decided on {res.forecast}; {res.rule.describe()}; "
            f"{c['n_censored']} censored (start, realisation) pairs" + (f" ({why})" if why else "")
        )
        for note in res.notes:
            click.echo(f"  {note}")
        cols = ["period", "n", *_DURATION_COLUMNS, *_EXCEED_COLUMNS]
        emit(pd.DataFrame(out["by_period"])[cols], fmt)
        return
    emit(pd.DataFrame(out["by_period"]), fmt)
