"""``wxops network template|check``: activity networks (TOML) without weather (docs/methods.md 8)."""

from __future__ import annotations

from pathlib import Path

import click

from wxops.context import AppContext, pass_app
from wxops.output import emit, format_option

__all__ = ["network", "template_cmd", "check_cmd", "calendar_warnings", "calendar_notes"]


@click.group()
def network() -> None:
    """Activity networks (TOML): print a template, validate one and show its critical path.

    \b
    Examples:
      wxops network template > plan.toml
      wxops network check plan.toml
    """


@network.command("template")
def template_cmd() -> None:
    """Print a commented example network (valid as it stands).

    \b
    Example:
      wxops network template > lift.toml && wxops network check lift.toml
    """
    from wxops.activities.template import TEMPLATE

    click.echo(TEMPLATE, nl=False)


def calendar_notes(net) -> list[str]:
    """What a calendar means where a user may have meant something else (docs/methods.md 8):
    working hours with equal ends are the whole day."""
    out = []
    for a in net.activities:
        h = a.calendar.hours
        if h is not None and h[0] % 1440 == h[1] % 1440:
            t = f"{h[0] // 60:02d}:{h[0] % 60:02d}"
            out.append(
                f"{a.name}: hours {t}-{t} have equal ends, which means the whole day "
                "(docs/methods.md 8); give the shift's end for working hours"
            )
    return out


def calendar_warnings(net, lat: float | None, lon: float | None) -> list[str]:
    """Activities whose calendar never lets them run in a month (docs/methods.md 8): a continuous
    one whose window (T_R) never fits, an interruptible one with no permitted step."""
    from wxops.activities.calendar import months_without_window
    from wxops.activities.simulate import n_steps
    from wxops.activities.starts import MONTHS

    out = []
    law, par = net.wind_profile
    for z in sorted({a.wind_height_m for a in net.activities if a.wind_height_m is not None}):
        prof = f"power law, exponent {par:g}" if law == "power" else f"log law, z0 {par:g} m"
        out.append(
            f"wind limits at {z:g} m: the dataset's own wind_speed_{z:g}m where it has one, "
            f"else the 10 m wind by the {prof} (the simulation says which)"
        )
    seen: dict[tuple, list[int]] = {}
    for a in net.activities:
        cal = a.calendar
        if not cal.active:
            continue
        if cal.daylight is not None and (lat is None or lon is None):
            out.append(f"{a.name}: daylight not checked (give --site or --lat/--lon)")
            continue
        from dataclasses import replace

        cal = replace(cal, lat=lat, lon=lon) if cal.daylight is not None else cal
        cont = a.mode == "continuous"
        key = (cal, n_steps(a.reference_h, 1.0) if cont else 1)
        if key not in seen:
            seen[key] = months_without_window(cal, key[1])
        bad = seen[key]
        months = "every month" if len(bad) == 12 else ", ".join(MONTHS[m - 1] for m in bad)
        if bad and cont:
            out.append(
                f"{a.name}: its {a.reference_h:g} h window (T_R) never fits its calendar "
                f"({cal.describe()}) in {months}"
            )
        elif bad:
            out.append(f"{a.name}: its calendar ({cal.describe()}) permits no 1 h step in {months}")
    return out


@network.command("check")
@click.argument("file", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--site", default=None, help="Take the latitude/longitude for daylight from this site."
)
@click.option("--lat", type=float, default=None, help="Latitude [deg N] for daylight calendars.")
@click.option("--lon", type=float, default=None, help="Longitude [deg E] for daylight calendars.")
@format_option
@pass_app
def check_cmd(
    app: AppContext, file: Path, site: str | None, lat: float | None, lon: float | None, fmt: str
) -> None:
    """Validate FILE (every problem at once) and print its critical path without weather.

    The schedule uses planned durations T_POP only (every step workable). It
    also names the months in which a continuous activity's window (T_R) can
    never fit its calendar (daylight, hours, closures; docs/methods.md 8), checked on
    the hourly steps of 2001.

    \b
    Examples:
      wxops network check data/examples/network_module_lift.toml
      wxops network check lift.toml --site nora10
    """
    from wxops.activities.fleet.io import is_fleet_file
    from wxops.activities.network import load_network

    if site is not None:
        info = app.store(read_only=True).site(site)
        lat, lon = info.get("lat"), info.get("lon")
    if is_fleet_file(file):  # [[vessel]] tables: a fleet campaign (docs/methods.md 9)
        from wxops.commands.campaign import fleet

        return fleet.check(file, fmt, lat=lat, lon=lon)
    net = load_network(file)
    cp = net.critical_path()
    warnings = calendar_warnings(net, lat, lon)
    notes = calendar_notes(net)
    if fmt == "json":
        emit(
            {
                "network": net.name,
                "n_activities": len(net),
                "total_h": cp.total_h,
                "critical_path": cp.path,
                "deadline_h": net.deadline_h,
                "tz": net.tz,
                "calendar_warnings": [w for w in warnings if not w.startswith("wind limits")],
                "calendar_notes": notes,
                "wind": [w for w in warnings if w.startswith("wind limits")],
                "activities": cp.table,
            },
            fmt,
        )
        return
    table = cp.table.copy()
    modes = {
        a.name: (a.mode if a.weather_dependent or a.calendar.active else "independent")
        for a in net.activities
    }
    table.insert(1, "mode", table["activity"].map(modes))
    if fmt == "table":
        click.echo(
            f"network {net.name!r}: {len(net)} activities, OK; without weather {cp.total_h:g} h"
        )
        path = cp.path
        if len(path) > 12:  # a campaign: the head and tail of the chain say enough
            path = [*path[:5], f"... ({len(cp.path) - 8} more) ...", *path[-3:]]
        click.echo("critical path: " + " -> ".join(path))
        for w in warnings:
            click.echo(w if w.startswith("wind limits") else f"warning: {w}")
        for note in notes:
            click.echo(f"note: {note}")
    emit(table, fmt)
