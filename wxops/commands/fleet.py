"""CLI glue for fleet campaigns (docs/methods.md 9): ``network check``, ``simulate`` and ``campaign``
on a file with ``[[vessel]]`` tables. :mod:`wxops.commands.activities` dispatches here."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click
import pandas as pd

from wxops.context import AppContext
from wxops.output import emit
from wxops.weather.errors import InputError

__all__ = ["campaign", "check", "refuse_network_options", "simulate"]


def refuse_network_options(**given: Any) -> None:
    """Options of network simulations that a fleet run does not take: a clear error."""
    bad = [f"--{k.replace('_', '-')}" for k, v in given.items() if v]
    if bad:
        raise InputError(f"{', '.join(bad)}: not available for fleet files ([[vessel]] tables) yet")


def check(file: Path, fmt: str) -> None:
    """Validate a fleet file and print its trips without weather: trips per vessel, nominal
    duration and cost (every step workable)."""
    from wxops.activities.fleet import nominal
    from wxops.activities.fleet_io import load_fleet

    fleet = load_fleet(file)
    nom = nominal(fleet)
    rows = []
    for v in fleet.vessels:
        sh = nom["state_h"][v.name]
        rows.append(
            {
                "vessel": v.name,
                "role": "feeder"
                if fleet.vessels.index(v) in fleet.feeders
                else ("installation" if fleet.with_ else "carrier"),
                "capacity": v.capacity,
                "trips": nom["trips"][v.name],
                "transit_h": v.transit.duration_h,
                **{f"{s}_h": h for s, h in sh.items()},
            }
        )
    table = pd.DataFrame(rows)
    if fmt == "json":
        emit(
            {
                "fleet": fleet.name,
                "n_items": fleet.n_items,
                "port": fleet.port_name,
                "distance_nm": fleet.distance_nm,
                "currency": fleet.currency,
                "nominal_duration_h": nom["duration_h"],
                "nominal_cost": nom["cost"],
                "nominal_fuel_t": nom["fuel_t"],
                "nominal_co2_t": nom["co2_t"],
                "item_network": [a.name for a in fleet.items.activities],
                "with": fleet.with_,
                "vessels": rows,
            },
            fmt,
        )
        return
    if fmt == "table":
        chain = " -> ".join(
            a.name + (f" (with {fleet.with_[a.name]})" if a.name in fleet.with_ else "")
            for a in fleet.items.activities
        )
        click.echo(
            f"fleet {fleet.name!r}: {fleet.n_items} items, {len(fleet.vessels)} vessels, port "
            f"{fleet.port_name!r} at {fleet.distance_nm:g} nm, OK"
        )
        click.echo(f"per item: {chain}")
        click.echo(
            f"without weather (1 h steps): {nom['duration_h']:g} h, cost {nom['cost']:,.0f} {fleet.currency}, "
            f"fuel {nom['fuel_t']:,.1f} t, CO2 {nom['co2_t']:,.1f} t"
        )
    emit(table, fmt)


def _run(
    app: AppContext,
    site: str,
    file: Path,
    starts: str,
    start_months: str | None,
    kind: str | None,
    dataset: str | None,
    max_gap_h: float,
    gaps: str = "censor",
):
    from wxops.activities.fleet import simulate_fleet
    from wxops.activities.fleet_io import load_fleet
    from wxops.activities.starts import select_starts

    fleet = load_fleet(file)
    series = app.store(read_only=True).series(site, kind=kind, dataset=dataset)
    st = select_starts(series.index, starts, start_months)
    return fleet, series, simulate_fleet(series, fleet, starts=st, max_gap_h=max_gap_h, gaps=gaps)


def _header(res: Any, site: str) -> str:
    return (
        f"fleet {res.fleet!r} on {site}: {res.n_starts} starts, {res.n_censored} censored "
        f"({res.n_censored_end} end of record, {res.n_censored_gap} data gaps); without weather "
        f"{res.base_h:g} h, {res.base_cost:,.0f} {res.currency} (step {res.step_h:g} h)"
    )


def simulate(
    app: AppContext,
    site: str,
    file: Path,
    *,
    starts: str,
    by: str,
    deadline_h: float | None,
    per_start: Path | None,
    kind: str | None,
    dataset: str | None,
    start_months: str | None,
    max_gap_h: float,
    fmt: str,
    write_table: Any,
    gaps: str = "censor",
) -> None:
    """``wxops simulate SITE FLEET.toml``: per-period duration, waiting, cost and CO2."""
    from wxops.activities.fleet import summary_json

    fleet, _, res = _run(app, site, file, starts, start_months, kind, dataset, max_gap_h, gaps)
    out = summary_json(
        res, by=by, deadline_h=deadline_h if deadline_h is not None else fleet.deadline_h, site=site
    )
    if per_start is not None:
        write_table(res.per_start(), per_start, ["start", "end"])
    if fmt == "json":
        emit(out, fmt)
        return
    table = pd.DataFrame(out["by_period"])
    if fmt == "table":
        click.echo(_header(res, site))
        for note in res.notes:
            click.echo(f"  {note}")
        click.echo(
            "  utilisation (share of hours working): "
            + ", ".join(f"{v} {u:.0%}" for v, u in out["utilisation"].items())
        )
        from wxops.activities.fleet import SUMMARY_COLUMNS

        table = table[[*SUMMARY_COLUMNS, *(c for c in table.columns if c == "p_deadline")]]
    emit(table, fmt)


def campaign(
    app: AppContext,
    site: str,
    file: Path,
    *,
    by: str,
    starts: str,
    rank_by: str,
    compare: Path | None,
    kind: str | None,
    dataset: str | None,
    start_months: str | None,
    max_gap_h: float,
    fmt: str,
) -> None:
    """``wxops campaign SITE FLEET.toml``: start periods ranked; ``--compare B.toml`` side by side."""
    from wxops.activities.fleet import compare_fleets, rank_fleet, simulate_fleet
    from wxops.activities.fleet_io import load_fleet

    _, series, res = _run(app, site, file, starts, start_months, kind, dataset, max_gap_h)
    if compare is not None:
        other = load_fleet(compare)
        res_b = simulate_fleet(series, other, starts=res.start, max_gap_h=max_gap_h)
        table = compare_fleets(res, res_b, by=by)
        if fmt == "json":
            emit(
                {
                    "a": res.fleet,
                    "b": res_b.fleet,
                    "site": site,
                    "currency": res.currency,
                    "by": by,
                    "n_starts": res.n_starts,
                    "comparison": table,
                },
                fmt,
            )
            return
        if fmt == "table":
            click.echo(
                f"A = {res.fleet!r} ({res.n_censored} censored) against B = {res_b.fleet!r} "
                f"({res_b.n_censored} censored) on {site}, {res.n_starts} starts; d_ = A - B; "
                "p_a_cheaper_years = share of start years in which A costs less"
            )
        emit(table, fmt)
        return
    ranked = rank_fleet(res, by=by, rank_by=rank_by)
    if fmt == "json":
        emit(
            {
                "fleet": res.fleet,
                "site": site,
                "currency": res.currency,
                "n_starts": res.n_starts,
                "n_censored": res.n_censored,
                "n_censored_end": res.n_censored_end,
                "n_censored_gap": res.n_censored_gap,
                "base_duration_h": res.base_h,
                "base_cost": res.base_cost,
                "by": by,
                "rank_by": rank_by,
                "ranking": ranked,
            },
            fmt,
        )
        return
    if fmt == "table":
        click.echo(_header(res, site) + f"; ranked by {rank_by}, best first")
        keep = [
            "rank",
            "period",
            "n",
            "p50_h",
            "p90_h",
            "wow_p50_h",
            "cost_p50",
            "cost_p90",
            "co2_p50_t",
        ]
        ranked = ranked[keep + [c for c in ranked.columns if c.endswith("_utilisation")]]
    emit(ranked, fmt)
