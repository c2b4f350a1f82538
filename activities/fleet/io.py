"""Fleet campaign files (TOML): port, vessels, items and the per-item network (docs/methods.md 9).

A fleet file is recognised by its ``[[vessel]]`` tables (:func:`is_fleet_file`)::

    name = "60 monopiles"
    currency = "EUR"
    [port]
    name = "Esbjerg"
    distance_nm = 60
    [[vessel]]
    name = "jack-up"
    speed_kn = 10
    capacity = 4                      # items per trip
    transit_limits = { hs_max = 3.0 } # or transit_criterion = "..."; transit_mode = "continuous"
    rates = { working = 180000, waiting = 150000, transit = 160000, port = 120000 }  # per day
    fuel_t_per_day = { working = 12, waiting = 6, transit = 30, port = 3 }
    mobilisation = 750000             # cost; mobilisation_h = 0 by default
    [items]
    count = 60
    load = { duration_h = 6 }         # per trip, in port (an activity of the network TOML)
    [[items.activity]]                # the per-item network: keys of the network TOML
    name = "pile and hammer"
    duration_h = 14
    limits = { hs_max = 1.5 }
    with = "feeder"                   # optional: this vessel (or role) must be alongside

The schema goes through the one validation layer (:mod:`wxops.weather.validation`); the
item network, the load activity and each transit are parsed by the network parser
(:func:`wxops.activities.network.parse_network`, called on a mapping), so every network key
(limits, criteria, calendars once supported) means the same here. Every problem of the file
is listed at once, with the file and the dotted field. The schema and the objects it builds
(:class:`Fleet`, :class:`Vessel`) are :mod:`wxops.activities.fleet.model`'s.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from wxops.activities.fleet.model import Fleet, FleetFile, Vessel
from wxops.activities.network import Activity, Network, parse_network
from wxops.weather.errors import ConfigError
from wxops.weather.tomlfile import read_toml
from wxops.weather.validation import Problems, validate

__all__ = [
    "is_fleet_file",
    "is_fleet_mapping",
    "load_fleet",
    "load_network_or_fleet",
    "parse_fleet",
]

#: Network-level keys of a fleet file handed on to the network parser.
_NETWORK_KEYS = ("tz", "contingency_h", "mode", "wind_profile")


def load_network_or_fleet(path: str | Path) -> Network | Fleet:
    """A fleet file (``[[vessel]]`` tables) as a :class:`Fleet`, any other as a network."""
    from wxops.activities.network import load_network

    return load_fleet(path) if is_fleet_file(path) else load_network(path)


def is_fleet_mapping(data: dict[str, Any]) -> bool:
    """A fleet file is one with ``[[vessel]]`` tables."""
    return "vessel" in data


def is_fleet_file(path: str | Path) -> bool:
    """True when ``path`` is a TOML file with ``[[vessel]]`` tables (a fleet, not a network)."""
    try:
        return is_fleet_mapping(read_toml(path, "network or fleet file"))
    except ConfigError:
        return False  # the network loader reports the file's problem


#: the validated vessel's fields the transit activity is built from (not fields of a Vessel)
TRANSIT_FIELDS = ("transit_limits", "transit_criterion", "transit_mode", "transit_contingency_h")


def vessel_of(v: Any, transit: Activity, co2_default: float) -> Vessel:
    """The :class:`Vessel` of a validated ``[[vessel]]`` table: every field taken by name (a
    field added to the schema reaches the vessel, or ``tests/test_fleet.py`` says it does not),
    the transit built from the ``transit_*`` fields, the per-state tables as dicts."""
    import dataclasses

    derived: dict[str, Any] = {
        "transit": transit,
        "rates": v.rates.model_dump(),
        "fuel_t_per_day": v.fuel_t_per_day.model_dump(),
        "co2_per_t_fuel": v.co2_per_t_fuel or co2_default,
    }
    return Vessel(
        **{
            f.name: derived[f.name] if f.name in derived else getattr(v, f.name)
            for f in dataclasses.fields(Vessel)
        }
    )


def load_fleet(path: str | Path) -> Fleet:
    """Read and validate a fleet TOML file (module docstring); ConfigError lists every problem."""
    path = Path(path)
    return parse_fleet(read_toml(path, "fleet file"), source=path)


def _network_problems(
    probs: Problems,
    exc: ConfigError,
    prefix: str,
    where: Path | None,
    single: bool = False,
    rename: dict[str, str] | None = None,
) -> None:
    """Re-home the network parser's problem lines under ``prefix`` in this file's one list."""
    head = f"{where if where is not None else '<network>'}: "
    for line in str(exc).splitlines()[1:]:
        text = line.strip()
        text = text.removeprefix(head)
        if single and text.startswith(
            "activity[1]"
        ):  # "activity[1] ('load'): ..." -> "items.load: ..."
            text = prefix + re.sub(r" \('[^']*'\)", "", text[len("activity[1]") :], count=1)
            for old, new in (rename or {}).items():  # the transit's keys as the vessel names them
                text = text.replace(f"{prefix}.{old}", f"{prefix}.{new}", 1)
        elif not single and text.startswith("activity"):
            text = f"{prefix}.{text}"
        if text not in probs.items:
            probs.items.append(text)


def _parse_one(
    probs: Problems,
    raw: dict[str, Any],
    name: str,
    prefix: str,
    top: dict[str, Any],
    source: Path | None,
    rename: dict[str, str] | None = None,
) -> Activity | None:
    data = {**top, "name": name, "activity": [{**raw, "name": name}]}
    try:
        return parse_network(data, source=source).activities[0]
    except ConfigError as exc:
        _network_problems(probs, exc, prefix, source, single=True, rename=rename)
        return None


def parse_fleet(data: dict[str, Any], *, source: str | Path | None = None) -> Fleet:
    """Validate a parsed fleet mapping into a :class:`Fleet` (see :func:`load_fleet`)."""
    src = Path(source) if source is not None else None
    probs = Problems("fleet file", src)
    model = validate(FleetFile, data, what="fleet file", where=src, problems=probs)
    top = {k: data[k] for k in _NETWORK_KEYS if k in data}
    # The item network: the network parser on a mapping (``with`` is ours, taken out first).
    raw_acts = (
        data.get("items", {}).get("activity") if isinstance(data.get("items"), dict) else None
    )
    with_: dict[str, str] = {}
    items: Network | None = None
    if isinstance(raw_acts, list) and raw_acts:
        clean = []
        for i, a in enumerate(raw_acts):
            if isinstance(a, dict) and "with" in a:
                w = a["with"]
                if not isinstance(w, str) or not w:
                    probs.add(f"items.activity[{i + 1}].with", "must be a vessel name or role")
                elif "repeat" in a:
                    probs.add(f"items.activity[{i + 1}].with", "not allowed on a repeat block")
                else:
                    with_[str(a.get("name"))] = w
                a = {k: v for k, v in a.items() if k != "with"}
            clean.append(a)
        try:
            items = parse_network(
                {**top, "name": str(data.get("name") or "items"), "activity": clean}, source=src
            )
        except ConfigError as exc:
            _network_problems(probs, exc, "items", src)
    if items is not None:
        acts = items.activities
        for k, a in enumerate(acts):
            want = (acts[k - 1].name,) if k else ()
            if a.after != want:
                probs.add(
                    "items.activity",
                    f"{a.name!r}: the item network must be a chain (a vessel "
                    "does one activity at a time; each activity after the one before)",
                )
                break
    load = None
    if model is not None:
        load = _parse_one(probs, dict(model.items.load), "load", "items.load", top, src)
    vessels: list[Vessel] = []
    if model is not None:
        names = [v.name for v in model.vessel]
        for i, v in enumerate(model.vessel):
            if names.count(v.name) > 1 and names.index(v.name) != i:
                probs.add(f"vessel[{i}].name", f"duplicate vessel name {v.name!r}")
            raw_t: dict[str, Any] = {
                "duration_h": model.port.distance_nm / v.speed_kn,
                "mode": v.transit_mode,
                "contingency_h": v.transit_contingency_h,
            }
            if v.transit_limits and v.transit_criterion:
                probs.add(f"vessel[{i}]", "give transit_limits or transit_criterion, not both")
            if v.transit_limits:
                raw_t["limits"] = dict(v.transit_limits)
            if v.transit_criterion:
                raw_t["criterion"] = v.transit_criterion
            tr = _parse_one(
                probs,
                raw_t,
                f"{v.name} transit",
                f"vessel[{i}]",
                top,
                src,
                rename={"limits": "transit_limits", "criterion": "transit_criterion"},
            )
            if tr is not None:
                vessels.append(vessel_of(v, tr, model.co2_per_t_fuel))
        installers = [
            j
            for j, v in enumerate(model.vessel)
            if not any(w in (v.name, v.role) for w in with_.values())
        ]
        named = {v.name for v in model.vessel} | {v.role for v in model.vessel if v.role}
        if with_ and len(installers) != 1 and set(with_.values()) <= named:
            probs.add(
                "vessel",
                f"a campaign with feeders needs exactly one installation vessel (a "
                f"vessel no 'with' names); it has {len(installers)}",
            )
        carriers = (
            sorted(set(range(len(model.vessel))) - set(installers))
            if with_
            else range(len(model.vessel))
        )
        for j in carriers:
            if model.vessel[j].capacity is None and set(with_.values()) <= named:
                probs.add(f"vessel[{j}].capacity", "missing (items per trip, >= 1)")
    # ``with`` names a vessel or a role: checked on the raw tables, so it is reported even
    # when other fields of the file are wrong.
    raw_v = (
        [v for v in data.get("vessel", []) if isinstance(v, dict)]
        if isinstance(data.get("vessel"), list)
        else []
    )
    known = {v.get("name") for v in raw_v} | {v.get("role") for v in raw_v if v.get("role")}
    for i, a in enumerate(raw_acts or []):
        w = a.get("with") if isinstance(a, dict) else None
        if isinstance(w, str) and w and w not in known:
            probs.add(
                f"items.activity[{i + 1}].with",
                f"no vessel named (or with role) {w!r} (vessels: "
                f"{', '.join(str(v.get('name')) for v in raw_v)})",
            )
    # docs/methods.md 8 waits, restarts and back-to-back groups are not in the fleet kernel
    # yet: refused by name rather than ignored.
    later = ("group", "max_wait_h", "on_timeout", "restart_delay_h", "max_restarts")
    raw_load = data.get("items", {}).get("load") if isinstance(data.get("items"), dict) else None
    tables: list[tuple[str, Any]] = [("items.load", raw_load)]
    tables += [(f"items.activity[{i + 1}]", a) for i, a in enumerate(raw_acts or [])]
    for where, raw in tables:
        if not isinstance(raw, dict):
            continue
        for key in later:
            if key in raw:
                probs.add(
                    f"{where}.{key}",
                    "not available in fleet files yet (waits, restarts and back-to-back "
                    "groups run in network files only)",
                )
    probs.raise_if_any()
    assert model is not None and items is not None and load is not None
    return Fleet(
        name=model.name.strip(),
        currency=model.currency,
        port_name=model.port.name,
        distance_nm=model.port.distance_nm,
        vessels=tuple(vessels),
        n_items=model.items.count,
        load=load,
        items=items,
        with_=with_,
        tz=model.tz,
        deadline_h=model.deadline_h,
        source=src,
    )
