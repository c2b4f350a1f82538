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

from wxops.params import MAX_HOURS, Float, Int, OutputFile
from wxops.weather.choices import GONOGO_RULES, ON_EXCEED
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

_OPTIONS = [
    click.option(
        "--decide-on",
        "decide_on",
        default=None,
        metavar="DATASET|synthetic",
        help="Take every weather-limited start decision on forecasts (docs/methods.md 13): "
        "'synthetic' (drawn from the record with --error) or a forecast dataset of the site.",
    ),
    click.option(
        "--error",
        "error_text",
        default=None,
        metavar="s0=S,s1=S,rho=R,bias=B|fitted[:DATASET]",
        help="Synthetic forecast log error: sd s0 + s1 per day of lead, AR(1) rho in lead, "
        "bias; or 'fitted' (stored by wxops verify --fit-errors). Required with --decide-on "
        "synthetic: none is invented.",
    ),
    click.option(
        "--member-error",
        "member_error_text",
        default=None,
        metavar="s0=S,s1=S,rho=R",
        help="Synthetic ensemble members' own error (default: the same as --error).",
    ),
    click.option(
        "--issue-every-h",
        type=Float(0, MAX_HOURS, lo_open=True, unit="h"),
        default=12.0,
        show_default=True,
        help="Hours between synthetic forecast issues (at 00 UTC and multiples).",
    ),
    click.option(
        "--members",
        type=Int(0, 200),
        default=0,
        show_default=True,
        help="Synthetic ensemble members (0: a deterministic forecast).",
    ),
    click.option(
        "--rule",
        "rule_name",
        type=click.Choice(GONOGO_RULES),
        default=None,
        help="GO rule: alpha (forecast below alpha x OP_LIM), ensemble (p_exceed <= "
        "--p-accept) or both. Default: ensemble when --p-accept is given, else alpha.",
    ),
    click.option(
        "--p-accept",
        type=Float(0, 1),
        default=None,
        help="Acceptable probability of reaching OP_LIM in the window (ensemble rule).",
    ),
    click.option(
        "--on-exceed",
        type=click.Choice(ON_EXCEED),
        default="abort",
        show_default=True,
        help="After a GO into a true exceedance: abort (ready again after --abort-delay-h) "
        "or continue (counted only).",
    ),
    click.option(
        "--abort-delay-h",
        type=Float(0, MAX_HOURS, unit="h"),
        default=0.0,
        show_default=True,
        help="Hours from an abort to the next ready time.",
    ),
    click.option(
        "--decision-lead-h",
        type=Float(0, MAX_HOURS, unit="h"),
        default=0.0,
        show_default=True,
        help="Decide at s on the latest forecast issued at or before s minus this.",
    ),
    click.option(
        "--realisations",
        type=Int(1, 100_000),
        default=1,
        show_default=True,
        help="Realisations of the synthetic forecasts (each draws new errors).",
    ),
    click.option("--seed", type=Int(0, 2**32 - 1), default=0, show_default=True, help="Seed."),
    click.option(
        "--sweep",
        "sweep_text",
        default=None,
        metavar="alpha=A:B:STEP|p_accept=A:B:STEP",
        help="The trade-off curve: one run per value (exceedance probability against "
        "P50/P90 duration).",
    ),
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

#: option name -> default: what must stay unset without --decide-on
_DEFAULTS = {
    "error_text": None,
    "member_error_text": None,
    "issue_every_h": 12.0,
    "members": 0,
    "rule_name": None,
    "p_accept": None,
    "on_exceed": "abort",
    "abort_delay_h": 0.0,
    "decision_lead_h": 0.0,
    "realisations": 1,
    "seed": 0,
    "sweep_text": None,
    "sweep_plot": None,
    "workers": None,
    "scheduler": None,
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
        opts = {k: kw.pop(k) for k in ["decide_on", *_DEFAULTS]}
        if opts["decide_on"] is None:
            given = [k for k, v in _DEFAULTS.items() if opts[k] != v]
            if given:
                names = ", ".join("--" + k.removesuffix("_text").replace("_", "-") for k in given)
                raise click.UsageError(f"{names} need --decide-on DATASET|synthetic")
            return f(*args, **kw)
        return run_decided(**kw, **opts)

    wrapper.__doc__ = (f.__doc__ or "").rstrip() + "\n" + DECIDE_EXAMPLES
    for opt in reversed(_OPTIONS):
        wrapper = opt(wrapper)
    return wrapper


def _forecasts(app, site, decide_on, opts, dataset):
    from wxops.activities.decide import SyntheticForecasts, parse_error

    if decide_on == "synthetic":
        if opts["error_text"] is None:
            raise InputError(
                "--decide-on synthetic needs --error s0=S,s1=S,rho=R,bias=B (given, or fitted "
                "by wxops verify --fit-errors on an archive; none is invented)"
            )
        text = opts["error_text"]
        by_variable: tuple = ()
        if text == "fitted" or text.startswith("fitted:"):
            from wxops.activities.decide import ErrorModel
            from wxops.decide_store import load_fits

            fits = load_fits(app.store(), site, text.partition(":")[2] or None)
            by_variable = tuple(
                (
                    str(r["variable"]),
                    ErrorModel(*(float(r[k]) for k in ("s0", "s1", "rho", "bias"))),
                )
                for r in fits.to_dict(orient="records")
            )
            err = ErrorModel()
        else:
            err = parse_error(text)
        mem = (
            parse_error(opts["member_error_text"], option="--member-error")
            if opts["member_error_text"]
            else None
        )
        return SyntheticForecasts(
            err,
            issue_every_h=opts["issue_every_h"],
            members=opts["members"],
            member_error=mem,
            seed=opts["seed"],
            variables=tuple(v for v, _ in by_variable) if by_variable else None,
            by_variable=by_variable,
        )
    from wxops.activities.decide.archive import ArchiveForecasts

    if opts["error_text"] is not None or opts["members"]:
        raise InputError("--error and --members are for --decide-on synthetic only")
    store = app.store(read_only=True)
    return ArchiveForecasts.from_store(store, site, decide_on)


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
    decide_on: str,
    **rest: Any,
) -> None:
    """``simulate --decide-on``: decide, summarise per period, write and print."""
    import pandas as pd
    from click.core import ParameterSource

    from wxops.activities.decide import DecisionRule, decide
    from wxops.activities.decide.run import parse_sweep, sweep
    from wxops.activities.fleet.io import is_fleet_file
    from wxops.activities.starts import select_starts
    from wxops.commands.campaign.options import (
        _check_writable,
        _series,
        _write_table,
        network_params,
    )
    from wxops.context import AppContext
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
    p_accept = opts["p_accept"]
    rule_name = opts["rule_name"] or ("ensemble" if p_accept is not None else "alpha")
    if (
        rule_name != "alpha"
        and p_accept is None
        and not (opts["sweep_text"] or "").startswith("p_accept")
    ):
        raise InputError(f"--rule {rule_name} needs --p-accept P")
    rule = DecisionRule(
        rule=rule_name,
        p_accept=0.0 if p_accept is None else p_accept,
        on_exceed=opts["on_exceed"],
        abort_delay_h=opts["abort_delay_h"],
        decision_lead_h=opts["decision_lead_h"],
    )
    forecasts = _forecasts(app, site, decide_on, opts, dataset)
    series = _series(app, site, kind, dataset)
    st = select_starts(pd.DatetimeIndex(series.index), starts, start_months)
    with _client(opts["workers"], opts["scheduler"]) as client:
        if opts["sweep_text"]:
            param, values = parse_sweep(opts["sweep_text"])
            table, results = sweep(
                series,
                net,
                forecasts,
                param,
                values,
                by=by,
                rule=rule,
                alpha=alpha,
                starts=st,
                max_gap_h=max_gap_h,
                gaps=gaps,
                standard=standard,
                realisations=opts["realisations"],
                client=client,
            )
            res = results[-1]
        else:
            res = decide(
                series,
                net,
                forecasts,
                starts=st,
                rule=rule,
                alpha=alpha,
                realisations=opts["realisations"],
                max_gap_h=max_gap_h,
                gaps=gaps,
                standard=standard,
                client=client,
            )
            table = None
    if per_start is not None:
        _write_table(res.per_start(), per_start, ["start"])
    if table is not None:
        cols = [
            "param",
            "value",
            "period",
            "n",
            "p_exceed_start",
            "n_exceed_mean",
            "n_abort_mean",
            "lost_opportunity_h_mean",
            "p50_h",
            "p90_h",
            "p50_h_perfect",
            "p90_h_perfect",
            "d_p50_h",
            "d_p90_h",
        ]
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
                f"network {net.name!r} on {site}: trade-off over {param} "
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
        cols = [
            "period",
            "n",
            "p50_h",
            "p90_h",
            "p50_h_perfect",
            "p90_h_perfect",
            "d_p50_h",
            "d_p90_h",
            "p_exceed_start",
            "n_exceed_mean",
            "n_abort_mean",
            "lost_opportunity_h_mean",
        ]
        emit(pd.DataFrame(out["by_period"])[cols], fmt)
        return
    emit(pd.DataFrame(out["by_period"]), fmt)
