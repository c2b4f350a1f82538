"""Activity networks from TOML (RP-H103 8.5.3.2: durations, weather limits and sequence).

A network file holds a ``name``, optional network-wide defaults
(``contingency_h``, ``mode``) and an ordered array of ``[[activity]]`` tables::

    name = "Jacket lift"
    contingency_h = 0                  # default T_C of every activity [h]

    [[activity]]
    name = "load-out"
    duration_h = 12                    # planned duration T_POP [h]
    contingency_h = 6                  # T_C [h]: continuous window T_R = T_POP + T_C
    limits = { wind_speed_max = 15 }   # x < max, x >= min, on canonical variables
    mode = "continuous"                # or "interruptible"; no limits = weather independent

    [[activity]]
    name = "lift"
    after = ["load-out"]               # default: the activity before it
    limit_table = "lift_hs.csv"        # limiting-Hs table, relative to this file
    heading_deg = 0                    # optional, for tables with relative direction

Weather conditions: ``limits`` keys (``<variable>_max`` strict ``x < max``,
``<variable>_min`` ``x >= min``) and/or ``criterion = "hs <= 1.5 and
wind_speed < 12"`` (the language of :mod:`wxops.weather.criteria`), ANDed.
Calendars (docs/methods.md 8): ``daylight = true | "civil"``, ``hours =
"06:00-18:00"``, ``closed = ["06-01..08-31", "2027-12-24..2027-12-26"]``, in
the network's ``tz`` (IANA, default UTC). A network's ``deadline_h`` overrides
the command line's.

A ``repeat = N`` entry expands into ``N`` cycles: either one activity repeated
(``name[1]`` ... ``name[N]``) or a block of ``[[activity.steps]]`` named
``block[i].step``. Cycles follow each other; inside a cycle a step follows the
step before it; ``after`` inside a block names steps of the same cycle first,
then activities outside. Naming a block in ``after`` means every activity of
the block. All problems are collected and raised at once as one
:class:`~wxops.weather.errors.ConfigError` naming the file and the dotted path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wxops.activities.calendar import Calendar
from wxops.activities.graph import (
    CriticalPath,
    critical_path,
    find_cycle,
    rerun_set,
    topological_order,
)
from wxops.activities.network_checks import (
    check_groups_and_restarts,
    limit_table_variables,
    resolve_predecessors,
)
from wxops.activities.network_parse import MAX_ACTIVITIES, MODES, NetworkParser
from wxops.weather.criteria import Criterion, Limit
from wxops.weather.errors import ConfigError
from wxops.weather.tomlfile import read_toml

# The file's schema and parser (network_parse) and the graph checks (network_checks) live
# apart; MODES and MAX_ACTIVITIES stay importable from here.
__all__ = [
    "Limit",
    "Activity",
    "Network",
    "MODES",
    "MAX_ACTIVITIES",
    "load_network",
    "parse_network",
]


@dataclass(frozen=True)
class Activity:
    """A sub-operation (RP-H103 8.5.3.5).

    Attributes
    ----------
    name : unique name (expanded names for repeats: ``pile[3]``, ``found[2].lift``).
    duration_h : planned operation period ``T_POP`` [h], > 0.
    contingency_h : contingency ``T_C`` [h], >= 0; ``T_R = T_POP + T_C``.
    mode : ``continuous`` or ``interruptible`` (docs/methods.md 6).
    limits : limits, all of which must hold (with ``criterion`` and ``limit_table``, if any).
    criterion : a parsed criterion string (docs/methods.md 8 Criteria), or None.
    calendar : the activity's calendar (daylight, hours, closures; docs/methods.md 8).
    limit_table : path of a limiting-Hs table (docs/methods.md 5), or None.
    heading_deg : vessel heading for direction-dependent tables [deg], or None.
    after : predecessor names.
    """

    name: str
    duration_h: float
    contingency_h: float = 0.0
    mode: str = "continuous"
    limits: tuple[Limit, ...] = ()
    limit_table: Path | None = None
    heading_deg: float | None = None
    after: tuple[str, ...] = ()
    criterion: Criterion | None = None
    calendar: Calendar = Calendar()
    group: str | None = None
    max_wait_h: float | None = None
    on_timeout: str | None = None  # the restart target's name ("restart:<name>" in the file)
    restart_delay_h: float = 0.0
    max_restarts: int = 10
    wind_height_m: float | None = None

    @property
    def weather_dependent(self) -> bool:
        """False when the activity has no limit at all (it then ignores the weather)."""
        return bool(self.limits) or self.limit_table is not None or self.criterion is not None

    @property
    def reference_h(self) -> float:
        """Reference period ``T_R = T_POP + T_C`` [h] (RP-H103 8.5.3.6, OS-H101 B402)."""
        return self.duration_h + self.contingency_h


@dataclass(frozen=True)
class Network:
    """A validated activity network: a DAG, activities in topological order."""

    name: str
    activities: tuple[Activity, ...]
    source: Path | None = None
    table_variables: dict[Path, frozenset[str]] = field(default_factory=dict)
    tz: str = "UTC"
    deadline_h: float | None = None
    wind_profile: tuple[str, float] = ("power", 0.11)  # (law, exponent or z0_m)

    def __len__(self) -> int:
        return len(self.activities)

    def activity(self, name: str) -> Activity:
        for a in self.activities:
            if a.name == name:
                return a
        raise KeyError(name)

    def variables(self) -> set[str]:
        """Canonical variables the network's limits need (limit tables included)."""
        out = {lim.variable for a in self.activities for lim in a.limits}
        for a in self.activities:
            if a.criterion is not None:
                out |= set(a.criterion.variables)
            if a.limit_table is not None:
                out |= set(self.table_variables.get(a.limit_table, ()))
        return out

    def groups(self) -> list[list[str]]:
        """Back-to-back groups (docs/methods.md 8) as lists of member names, in order (one per cycle)."""
        out: dict[str, list[str]] = {}
        for a in self.activities:
            if a.group is not None:
                key = a.group if "]." not in a.name else f"{a.group}@{a.name.rsplit('].', 1)[0]}"
                out.setdefault(key, []).append(a.name)
        return list(out.values())

    def rerun(self, name: str) -> set[str]:
        """What a timeout of ``name`` runs again: the paths from its restart target to it."""
        a = self.activity(name)
        preds = {x.name: list(x.after) for x in self.activities}
        return rerun_set(preds, a.on_timeout, name) if a.on_timeout else set()

    def needs_coordinates(self) -> list[str]:
        """Activities whose calendar needs the site's latitude and longitude (daylight)."""
        return [a.name for a in self.activities if a.calendar.daylight is not None]

    def with_site(self, lat: float | None, lon: float | None, site: str | None = None) -> Network:
        """The network with the site's coordinates in every daylight calendar.

        Raises
        ------
        ConfigError : an activity works in daylight and the site has no coordinates.
        """
        need = self.needs_coordinates()
        if not need:
            return self
        if lat is None or lon is None or not (math.isfinite(lat) and math.isfinite(lon)):
            where = f" {self.source}" if self.source is not None else ""
            raise ConfigError(
                f"network {self.name!r}{where}: {', '.join(need[:3])}"
                f"{' ...' if len(need) > 3 else ''} work in daylight, which needs the "
                f"site's latitude and longitude, but site {site or '(series)'!r} has none "
                "(ingest it with --lat/--lon, or drop daylight)"
            )
        from dataclasses import replace

        acts = tuple(
            replace(a, calendar=replace(a.calendar, lat=float(lat), lon=float(lon)))
            if a.calendar.daylight is not None
            else a
            for a in self.activities
        )
        return replace(self, activities=acts)

    def critical_path(self) -> CriticalPath:
        """Schedule without weather on planned durations ``T_POP`` (every step workable)."""
        preds = {a.name: list(a.after) for a in self.activities}
        return critical_path(
            preds,
            {a.name: a.duration_h for a in self.activities},
            order=[a.name for a in self.activities],
        )


def load_network(path: str | Path) -> Network:
    """Read and validate a network TOML file (see the module docstring).

    Raises
    ------
    ConfigError : the file cannot be read or parsed, or any activity is invalid
        (every problem listed, each with the file and the dotted path).
    """
    path = Path(path)
    return parse_network(read_toml(path, "network file"), source=path)


def parse_network(data: dict[str, Any], *, source: str | Path | None = None) -> Network:
    """Validate a parsed TOML mapping into a :class:`Network` (see :func:`load_network`)."""
    src = Path(source) if source is not None else None
    p = NetworkParser(data, src)
    p.run()
    name = data.get("name")
    if isinstance(name, str) and not name.strip():
        p.err("name", None, "the network needs a name")
    if not isinstance(name, str) or not name.strip():
        name = src.stem if src is not None else "network"
    preds = resolve_predecessors(p)
    order, left = topological_order(preds)
    if left:
        cyc = find_cycle(preds, left)
        p.err("activity", None, f"the network has a cycle: {' -> '.join(cyc)}")
    if not left:
        check_groups_and_restarts(p, preds, order)
    table_vars = limit_table_variables(p)
    p.problems.raise_if_any()
    by_name = {r["name"]: r for r in p.out}
    acts = tuple(
        Activity(
            name=n,
            duration_h=by_name[n]["duration_h"],
            contingency_h=by_name[n]["contingency_h"],
            mode=by_name[n]["mode"],
            limits=by_name[n]["limits"],
            limit_table=by_name[n]["limit_table"],
            heading_deg=by_name[n]["heading_deg"],
            after=tuple(preds[n]),
            criterion=by_name[n]["criterion"],
            calendar=by_name[n]["calendar"],
            group=by_name[n]["group"],
            max_wait_h=by_name[n]["max_wait_h"],
            on_timeout=by_name[n].get("on_timeout"),  # resolved by the checks
            restart_delay_h=by_name[n]["restart_delay_h"],
            max_restarts=by_name[n]["max_restarts"],
            wind_height_m=by_name[n]["wind_height_m"],
        )
        for n in order
    )
    return Network(
        name=name.strip(),
        activities=acts,
        source=src,
        table_variables=table_vars,
        tz=p.tz,
        deadline_h=getattr(p, "deadline_h", None),
        wind_profile=getattr(p, "wind_profile", ("power", 0.11)),
    )
