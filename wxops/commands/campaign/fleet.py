"""A fleet file's views (docs/methods.md 9): ``network check``, ``simulate`` and ``campaign`` on a
file with ``[[vessel]]`` tables. The commands of :mod:`wxops.commands.campaign` run the plan
(:mod:`wxops.activities.campaign`) and show a fleet's results here."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click
import pandas as pd

from wxops.output import emit

__all__ = ["check", "ranking", "simulation"]


def check(file: Path, fmt: str, *, lat: float | None = None, lon: float | None = None) -> None:
    """Validate a fleet file and print its trips without weather: trips per vessel, nominal
    duration and cost (every step workable), and with calendars the duration per start
    month with the calendars kept, the months a window never fits (as for a network) and
    what a calendar means where a user may have meant something else."""
    import math

    from wxops.activities.fleet.io import load_fleet
    from wxops.activities.fleet.simulate import nominal, nominal_calendar
    from wxops.commands.campaign.network import calendar_notes, calendar_warnings
    from wxops.weather.errors import ConfigError

    fleet = load_fleet(file)
    nom = nominal(fleet)
    if not all(math.isfinite(nom[k]) for k in ("cost", "fuel_t", "co2_t")):
        raise ConfigError(
            f"fleet file {file}: the nominal cost, fuel or CO2 is not a finite number (rates, "
            "fuel per day and mobilisation too large together): give values within the bounds"
        )
    net = fleet.network()
    warnings = [w for w in calendar_warnings(net, lat, lon) if not w.startswith("wind limits")]
    notes = calendar_notes(net)
    has_cal = any(a.calendar.active for a in net.activities)
    by_month: dict[str, float | None] | None = None
    if has_cal and (not net.needs_coordinates() or (lat is not None and lon is not None)):
        by_month = nominal_calendar(fleet, lat, lon)
    elif has_cal:
        notes.append(
            "daylight not applied to the duration without weather (give --site or --lat/--lon)"
        )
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
                "nominal_calendar_h": by_month,
                "deadline_h": fleet.deadline_h,
                "item_network": [a.name for a in fleet.items.activities],
                "with": fleet.with_,
                "calendar_warnings": warnings,
                "calendar_notes": notes,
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
        if by_month is not None:
            click.echo(
                "without weather, calendars kept (a start on the 1st of each month): "
                + ", ".join(f"{m} {'-' if h is None else f'{h:g}'} h" for m, h in by_month.items())
            )
        for w in warnings:
            click.echo(f"warning: {w}")
        for note in notes:
            click.echo(f"note: {note}")
    emit(table, fmt)


def _header(res: Any, site: str) -> str:
    return (
        f"fleet {res.fleet!r} on {site}: {res.n_starts} starts, {res.n_censored} censored "
        f"({res.n_censored_end} end of record, {res.n_censored_gap} data gaps); without weather "
        f"{res.base_h:g} h, {res.base_cost:,.0f} {res.currency} (step {res.step_h:g} h)"
    )


def simulation(out: dict[str, Any], res: Any, site: str, fmt: str, day: str | None) -> None:
    """``wxops simulate SITE FLEET.toml`` as a table or CSV: the header lines, the per-period
    duration, waiting, cost and CO2 (or, with ``--schedule``, the schedule's dates)."""
    if fmt == "table":
        click.echo(_header(res, site))
        if res.method != "record":
            click.echo(f"  {res.method}")
        for note in res.notes:
            click.echo(f"  {note}")
        for w in out["censoring_warnings"]:
            click.echo(f"  warning: {w}")
        click.echo(
            "  utilisation (share of hours working): "
            + ", ".join(f"{v} {u:.0%}" for v, u in out["utilisation"].items())
        )
    if day is not None and fmt == "table":
        from wxops.activities.starts import schedule_header, start_time_of_day

        click.echo(
            schedule_header(
                day, res.n_starts, f"{res.n_censored} censored", start_time_of_day(res.start)
            )
        )
        sched = pd.DataFrame(out["schedule"])
        cols = ["activity", *(c for c in sched.columns if c.endswith("_date"))]
        emit(sched[cols], fmt)
        return
    table = pd.DataFrame(out["by_period"])
    if fmt == "table":
        from wxops.activities.fleet.summaries import SUMMARY_COLUMNS

        extra = ("calendar_p50_h", "p_deadline")
        table = table[[*SUMMARY_COLUMNS, *(c for c in extra if c in table.columns)]]
    emit(table, fmt)


#: a fleet ranking's columns in the table (then each vessel's utilisation)
_RANKING = [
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


def ranking(res: Any, ranked: pd.DataFrame, site: str, by: str, rank_by: str, fmt: str) -> None:
    """``wxops campaign SITE FLEET.toml`` as a table or CSV: start periods ranked, best first."""
    if fmt == "table":
        click.echo(_header(res, site) + f"; ranked by {rank_by}, best first")
        for w in res.censoring_warnings(by):
            click.echo(f"  warning: {w}")
        ranked = ranked[_RANKING + [c for c in ranked.columns if c.endswith("_utilisation")]]
    emit(ranked, fmt)
