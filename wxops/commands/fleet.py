"""CLI glue for fleet campaigns (docs/methods.md 9): ``network check``, ``simulate`` and ``campaign``
on a file with ``[[vessel]]`` tables. The activity commands (:mod:`wxops.commands.activities`)
dispatch here."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click
import pandas as pd

from wxops.context import AppContext
from wxops.output import emit
from wxops.weather.errors import InputError

__all__ = ["campaign", "check", "compare_campaigns", "refuse_network_options", "simulate"]


def refuse_network_options(**given: Any) -> None:
    """Options of network simulations that a fleet run does not take: a clear error."""
    bad = [f"--{k.replace('_', '-')}" for k, v in given.items() if v]
    if bad:
        raise InputError(f"{', '.join(bad)}: not available for fleet files ([[vessel]] tables) yet")


def check(file: Path, fmt: str, *, lat: float | None = None, lon: float | None = None) -> None:
    """Validate a fleet file and print its trips without weather: trips per vessel, nominal
    duration and cost (every step workable), and with calendars the duration per start
    month with the calendars kept, the months a window never fits (as for a network) and
    what a calendar means where a user may have meant something else."""
    import math

    from wxops.activities.fleet.io import load_fleet
    from wxops.activities.fleet.simulate import nominal, nominal_calendar
    from wxops.commands.activities_network import calendar_notes, calendar_warnings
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
    *,
    per_activity: bool = False,
    schedule_day: str | None = None,
    alpha: Any = None,
    standard: str | None = None,
):
    from wxops.activities.fleet.io import load_fleet
    from wxops.activities.fleet.simulate import simulate_fleet
    from wxops.activities.starts import schedule_starts, select_starts

    fleet = load_fleet(file)
    series = app.store(read_only=True).series(site, kind=kind, dataset=dataset)
    if schedule_day is not None:
        st = schedule_starts(series.index, schedule_day)
    else:
        st = select_starts(series.index, starts, start_months)
    res = simulate_fleet(
        series,
        fleet,
        starts=st,
        max_gap_h=max_gap_h,
        gaps=gaps,
        per_activity=per_activity,
        alpha=alpha,
        standard=standard,
    )
    return fleet, series, res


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
    per_activity: Path | None = None,
    schedule_day: str | None = None,
    activity_summary: Path | None = None,
    exceedance_file: Path | None = None,
    alpha: Any = None,
    standard: str | None = None,
) -> None:
    """``wxops simulate SITE FLEET.toml``: per-period duration, waiting, cost and CO2, and
    every output a network has (docs/methods.md 9): per-activity rows naming the vessel and
    the trip, the schedule, the activity summary, exceedance curves, ``p_deadline``."""
    from wxops.activities.aggregate import exceedance
    from wxops.activities.fleet.summaries import summary_json

    keep = per_activity is not None or activity_summary is not None or schedule_day is not None
    fleet, _, res = _run(
        app,
        site,
        file,
        starts,
        start_months,
        kind,
        dataset,
        max_gap_h,
        gaps,
        per_activity=keep,
        schedule_day=schedule_day,
        alpha=alpha,
        standard=standard,
    )
    # the file's own deadline_h overrides --deadline-h (docs/methods.md 8), as for a network
    if fleet.deadline_h is not None:
        deadline_h = fleet.deadline_h
    out = summary_json(res, by=by, deadline_h=deadline_h, site=site)
    if deadline_h is not None:
        out["deadline_h"] = float(deadline_h)
    if schedule_day is not None:
        from wxops.activities.aggregate import schedule

        out["schedule_day"] = schedule_day
        out["schedule"] = schedule(res, schedule_day)  # type: ignore[arg-type]
    if per_start is not None:
        write_table(res.per_start(), per_start, ["start", "end"])
    if per_activity is not None:
        write_table(res.per_activity(), per_activity, ["start", "activity_start", "activity_end"])
    if activity_summary is not None:
        from wxops.activities.aggregate import activity_summary as act_summary

        write_table(act_summary(res, by=by), activity_summary, [])  # type: ignore[arg-type]
    if exceedance_file is not None:
        write_table(exceedance(res, by=by), exceedance_file, [])  # type: ignore[arg-type]
    if fmt == "json":
        emit(out, fmt)
        return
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
    if schedule_day is not None and fmt == "table":
        from wxops.activities.starts import schedule_header

        click.echo(schedule_header(schedule_day, res.n_starts, f"{res.n_censored} censored"))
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


def compare_campaigns(
    app: AppContext,
    site: str,
    file_a: Path,
    file_b: Path,
    *,
    by: str,
    starts: str,
    kind: str | None,
    dataset: str | None,
    start_months: str | None,
    max_gap_h: float,
    gaps: str,
    fmt: str,
    alpha: Any = None,
    standard: str | None = None,
) -> None:
    """``wxops campaign SITE A.toml --compare B.toml``: A against B start by start
    (docs/methods.md 9 "Comparing two campaigns"; fleets or networks, same starts)."""
    from wxops.activities.compare import PAIRED_COLUMNS, compare_paired
    from wxops.activities.fleet.io import load_network_or_fleet
    from wxops.activities.fleet.simulate import simulate_fleet
    from wxops.activities.simulate import simulate as simulate_network
    from wxops.activities.starts import select_starts

    series = app.store(read_only=True).series(site, kind=kind, dataset=dataset)
    st = select_starts(series.index, starts, start_months)
    from wxops.activities.fleet.model import Fleet

    results: list[Any] = []
    for f in (file_a, file_b):
        obj = load_network_or_fleet(f)
        if isinstance(obj, Fleet):
            results.append(
                simulate_fleet(
                    series,
                    obj,
                    starts=st,
                    max_gap_h=max_gap_h,
                    gaps=gaps,
                    alpha=alpha,
                    standard=standard,
                )
            )
        else:
            results.append(
                simulate_network(
                    series,
                    obj,
                    starts=st,
                    max_gap_h=max_gap_h,
                    gaps=gaps,
                    alpha=alpha,
                    standard=standard,
                )
            )
    ra, rb = results
    table = compare_paired(ra, rb, by=by)
    name_a, name_b = ra.network, rb.network
    warn = {name_a: ra.censoring_warnings(by), name_b: rb.censoring_warnings(by)}
    if fmt == "json":
        emit(
            {
                "a": name_a,
                "b": name_b,
                "site": site,
                "currency": getattr(ra, "currency", None),
                "by": by,
                "paired": True,
                "n_starts": ra.n_starts,
                "n_paired": int((~ra.censored & ~rb.censored).sum()),
                "n_censored_a": ra.n_censored,
                "n_censored_b": rb.n_censored,
                "censoring_warnings": warn,
                "comparison": table,
            },
            fmt,
        )
        return
    if fmt == "table":
        n_p = int((~ra.censored & ~rb.censored).sum())
        click.echo(
            f"A = {name_a!r} ({ra.n_censored} censored) against B = {name_b!r} "
            f"({rb.n_censored} censored) on {site}: {ra.n_starts} starts, {n_p} uncensored in "
            "both (paired); d_ = percentiles of the per-start differences A - B over the paired "
            "starts; p_a_faster / p_a_cheaper = share of paired starts where A is faster / "
            "cheaper"
        )
        for nm, ws in warn.items():
            for w in ws:
                click.echo(f"  warning ({nm}): {w}")
        table = table[[c for c in PAIRED_COLUMNS if c in table.columns]]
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
    gaps: str = "censor",
    alpha: Any = None,
    standard: str | None = None,
) -> None:
    """``wxops campaign SITE FLEET.toml``: start periods ranked; ``--compare B.toml`` paired."""
    from wxops.activities.fleet.summaries import rank_fleet

    if compare is not None:
        return compare_campaigns(
            app,
            site,
            file,
            compare,
            by=by,
            starts=starts,
            kind=kind,
            dataset=dataset,
            start_months=start_months,
            max_gap_h=max_gap_h,
            gaps=gaps,
            fmt=fmt,
            alpha=alpha,
            standard=standard,
        )
    res = _run(
        app,
        site,
        file,
        starts,
        start_months,
        kind,
        dataset,
        max_gap_h,
        gaps,
        alpha=alpha,
        standard=standard,
    )[2]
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
                "censoring_warnings": res.censoring_warnings(by),
                "ranking": ranked,
            },
            fmt,
        )
        return
    if fmt == "table":
        click.echo(_header(res, site) + f"; ranked by {rank_by}, best first")
        for w in res.censoring_warnings(by):
            click.echo(f"  warning: {w}")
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
