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
from typing import Any, Literal

from pydantic import ValidationError

from wxops.activities.calendar import Calendar, check_tz, parse_closed, parse_hours
from wxops.activities.graph import CriticalPath, critical_path, find_cycle, topological_order
from wxops.weather.criteria import (
    Criterion,
    Limit,
    contradiction,
    limits_from_keys,
    parse_criterion,
)
from wxops.weather.errors import ConfigError, WxopsError
from wxops.weather.tomlfile import read_toml
from wxops.weather.validation import FiniteFloat, NonNegativeFloat, PositiveFloat, Problems, Schema

__all__ = [
    "Limit",
    "Activity",
    "Network",
    "MODES",
    "MAX_ACTIVITIES",
    "load_network",
    "parse_network",
]

MODES = ("continuous", "interruptible")
#: the most activities a network may expand to (repeat counts included)
MAX_ACTIVITIES = 10_000


class ActivitySchema(Schema):
    """One ``[[activity]]`` (or ``[[activity.steps]]``) table; cross-field checks in the parser."""

    name: str
    duration_h: PositiveFloat | None = None
    contingency_h: NonNegativeFloat | None = None
    limits: dict[str, Any] = {}
    criterion: str | None = None
    limit_table: str | None = None
    heading_deg: FiniteFloat | None = None
    mode: str | None = None
    after: list[str] | str | None = None
    repeat: int | None = None
    steps: list[Any] | None = None
    daylight: Any = False  # true | false | "civil": checked by the parser
    hours: str | None = None
    closed: list[str] = []
    group: str | None = None
    max_wait_h: NonNegativeFloat | None = None
    on_timeout: str | None = None
    restart_delay_h: NonNegativeFloat = 0.0
    max_restarts: int = 10
    wind_height_m: PositiveFloat | None = None


class WindProfileSchema(Schema):
    """``wind_profile = { law = "power", exponent = 0.11 }`` or ``{ law = "log", z0_m = 0.0002 }``."""

    law: Literal["power", "log"] = "power"
    exponent: FiniteFloat | None = None
    z0_m: PositiveFloat | None = None


class NetworkSchema(Schema):
    """The top level of a network file."""

    name: str
    description: str | None = None
    contingency_h: NonNegativeFloat | None = None
    mode: Literal["continuous", "interruptible"] | None = None
    tz: str = "UTC"
    deadline_h: PositiveFloat | None = None
    wind_profile: WindProfileSchema | None = None
    activity: list[Any]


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


class _Parser:
    """Collects every problem while expanding repeats; one instance per file."""

    def __init__(self, data: dict[str, Any], source: Path | None):
        self.data = data
        self.source = source
        self.where = str(source) if source is not None else "<network>"
        self.problems = Problems("network", self.where)
        self.out: list[dict[str, Any]] = []  # expanded activities with their dotted path
        self.blocks: dict[str, list[str]] = {}  # block / repeated name -> expanded names
        self.tz = "UTC"

    @property
    def errors(self) -> list[str]:
        return self.problems.items

    def err(self, path: str, label: str | None, msg: str) -> None:
        who = f" ({label!r})" if label else ""
        self.problems.add(f"{path}{who}", msg)

    def schema(self, model: type, raw: Any, path: str, label: str | None) -> Any:
        """Validate ``raw`` against ``model`` (wxops.weather.validation); problems get ``path``."""
        try:
            return model.model_validate(raw)
        except ValidationError as exc:
            tmp = Problems("network", self.where)
            tmp.extend_from(exc, model)
            for item in tmp.items:
                sub, _, msg = item.partition(": ")
                full = path if sub == "(top level)" else (f"{path}.{sub}" if path else sub)
                self.err(full, label, msg)
            return None

    def fields(self, raw: Any, path: str, defaults: dict[str, Any]) -> dict[str, Any] | None:
        """Validate one activity table's own fields (not the graph)."""
        if not isinstance(raw, dict):
            self.err(path, None, "must be a table")
            return None
        name = raw.get("name")
        label = name if isinstance(name, str) and name.strip() else None
        if isinstance(name, str) and not name.strip():
            self.err(f"{path}.name", None, "empty (a name is required)")
        if "duration_h" not in raw and not ("steps" in raw and "repeat" in raw):
            self.err(f"{path}.duration_h", label, "missing (planned duration T_POP in hours)")
        m = self.schema(ActivitySchema, raw, path, label)
        rec: dict[str, Any] = {"name": label, "path": path}
        ok = m is not None
        rec["duration_h"] = float(m.duration_h) if ok and m.duration_h is not None else 1.0
        c = (
            m.contingency_h
            if ok and m.contingency_h is not None
            else defaults.get("contingency_h", 0.0)
        )
        rec["contingency_h"] = float(c)
        mode = raw.get("mode", defaults.get("mode", "continuous"))
        if mode not in MODES:
            if isinstance(mode, str):  # (a non-text mode is the schema's problem)
                self.err(f"{path}.mode", label, f"must be one of {', '.join(MODES)} (got {mode!r})")
            mode = "continuous"
        rec["mode"] = mode
        lims, probs = limits_from_keys(
            raw.get("limits", {}) if isinstance(raw.get("limits"), dict) else {}
        )
        for key, msg in probs:
            self.err(f"{path}.limits.{key}", label, msg)
        rec["limits"] = lims
        rec["criterion"] = None
        if isinstance(raw.get("criterion"), str):
            try:
                rec["criterion"] = parse_criterion(raw["criterion"])
            except WxopsError as exc:
                self.err(f"{path}.criterion", label, str(exc))
        why = contradiction(lims, rec["criterion"].node if rec["criterion"] is not None else None)
        if why:
            self.err(
                f"{path}.limits" if rec["criterion"] is None else f"{path}.criterion",
                label,
                f"{why}: the activity could never start",
            )
        rec["limit_table"] = None
        if ok and m.limit_table is not None:
            if not m.limit_table:
                self.err(f"{path}.limit_table", label, "must be a file path (got '')")
            else:
                p = Path(m.limit_table)
                if not p.is_absolute() and self.source is not None:
                    p = self.source.parent / p
                if not p.is_file():
                    self.err(f"{path}.limit_table", label, f"limit table {str(p)!r} does not exist")
                rec["limit_table"] = p
        rec["heading_deg"] = None if not ok or m.heading_deg is None else float(m.heading_deg)
        after = m.after if ok else None
        if isinstance(after, str):
            after = [after]
        rec["after"] = after
        # Calendar keys are checked from the raw values, so their problems show with the others.
        kw: dict[str, Any] = {"tz": self.tz}
        day = raw.get("daylight", False)
        if day is True or day == "civil":
            kw["daylight"] = "civil" if day == "civil" else "sunrise"
        elif day is not False:
            self.err(f"{path}.daylight", label, f'must be true, false or "civil" (got {day!r})')
        if isinstance(raw.get("hours"), str):
            try:
                kw["hours"] = parse_hours(raw["hours"])
            except ValueError as exc:
                self.err(f"{path}.hours", label, str(exc))
        closed = raw.get("closed")
        if isinstance(closed, list) and all(isinstance(c, str) for c in closed):
            try:
                kw["closed"] = parse_closed(closed)
            except ValueError as exc:
                self.err(f"{path}.closed", label, str(exc))
        rec["calendar"] = Calendar(**kw)
        rec["group"] = m.group if ok else None
        rec["wind_height_m"] = None if not ok or m.wind_height_m is None else float(m.wind_height_m)
        if (
            rec["wind_height_m"] is not None
            and not any(lim.variable == "wind_speed" for lim in rec["limits"])
            and not (rec["criterion"] is not None and "wind_speed" in rec["criterion"].variables)
        ):
            self.err(
                f"{path}.wind_height_m",
                label,
                "the activity has no wind_speed limit to apply it to",
            )
        rec["max_wait_h"] = None if not ok or m.max_wait_h is None else float(m.max_wait_h)
        rec["restart_delay_h"] = float(m.restart_delay_h) if ok else 0.0
        rec["max_restarts"] = int(m.max_restarts) if ok else 10
        if ok and m.max_restarts < 0:
            self.err(f"{path}.max_restarts", label, f"must be >= 0 (got {m.max_restarts})")
        rec["on_timeout"] = None
        if ok and m.on_timeout is not None:
            kind, _, target = m.on_timeout.partition(":")
            if kind.strip() != "restart" or not target.strip():
                self.err(
                    f"{path}.on_timeout",
                    label,
                    f'must be "restart:<activity>" (got {m.on_timeout!r})',
                )
            else:
                rec["on_timeout"] = target.strip()
            if m.max_wait_h is None:
                self.err(f"{path}.on_timeout", label, "needs max_wait_h (the wait that times out)")
        if ok and m.max_wait_h is not None and rec["mode"] != "continuous":
            self.err(
                f"{path}.max_wait_h",
                label,
                "only a continuous activity (or group) waits for "
                "a window: an interruptible one has no maximum wait",
            )
        return rec

    def run(self) -> None:
        acts = self.data.get("activity")
        if not isinstance(acts, list) or not acts:
            self.err("activity", None, "the network needs at least one [[activity]] table")
            return
        top = self.schema(NetworkSchema, dict(self.data.items()), "", None)
        defaults: dict[str, Any] = {}
        if top is not None:
            if top.contingency_h is not None:
                defaults["contingency_h"] = float(top.contingency_h)
            if top.mode is not None:
                defaults["mode"] = top.mode
            try:
                self.tz = check_tz(top.tz)
            except ValueError as exc:
                self.err("tz", None, str(exc))
            self.deadline_h = top.deadline_h
            wp = top.wind_profile
            if wp is not None:
                if wp.law == "power":
                    if wp.z0_m is not None:
                        self.err("wind_profile.z0_m", None, 'belongs to law = "log"')
                    a = 0.11 if wp.exponent is None else float(wp.exponent)
                    if not 0 < a < 1:
                        self.err(
                            "wind_profile.exponent",
                            None,
                            f"must be in (0, 1) (got {a:g}; offshore values are 0.10-0.14)",
                        )
                    self.wind_profile = ("power", a)
                else:
                    if wp.exponent is not None:
                        self.err("wind_profile.exponent", None, 'belongs to law = "power"')
                    if wp.z0_m is None:
                        self.err(
                            "wind_profile.z0_m",
                            None,
                            "missing: the roughness length z0 [m], e.g. 0.0002 over open sea",
                        )
                    self.wind_profile = ("log", float(wp.z0_m or 0.0002))
        self.n_expanded = 0
        prev: list[str] = []  # default predecessors of the next top-level entry
        for i, raw in enumerate(acts):
            path = f"activity[{i + 1}]"
            rec = self.fields(raw, path, defaults)
            if rec is None:
                continue
            rep = raw.get("repeat")
            if rep is None and "steps" in raw:
                self.err(f"{path}.steps", rec["name"], "steps need a repeat = N count")
            if rep is None:
                rec["after"] = rec["after"] if rec["after"] is not None else list(prev)
                rec["local"] = None
                self.n_expanded += 1
                self.out.append(rec)
                prev = [rec["name"]] if rec["name"] else []
                continue
            if isinstance(rep, bool) or not isinstance(rep, int) or rep < 1:
                self.err(f"{path}.repeat", rec["name"], f"must be an integer >= 1 (got {rep!r})")
                continue
            n_steps = len(raw["steps"]) if isinstance(raw.get("steps"), list) else 1
            self.n_expanded += rep * n_steps
            if self.n_expanded > MAX_ACTIVITIES:
                self.err(
                    f"{path}.repeat",
                    rec["name"],
                    f"repeat = {rep} expands the network past {MAX_ACTIVITIES:,} activities "
                    f"(the most a network may have, MAX_ACTIVITIES)",
                )
                continue
            prev = self.expand(rec, raw, rep, path, prev, defaults)

    def expand(
        self,
        rec: dict[str, Any],
        raw: dict[str, Any],
        rep: int,
        path: str,
        prev: list[str],
        defaults: dict[str, Any],
    ) -> list[str]:
        block = rec["name"] or f"block{path}"
        first_after = rec["after"] if rec["after"] is not None else list(prev)
        steps_raw = raw.get("steps")
        if steps_raw is None:
            steps = [dict(rec, name=None)]
        elif not isinstance(steps_raw, list) or not steps_raw:
            self.err(
                f"{path}.steps", rec["name"], "must be a non-empty array of [[activity.steps]]"
            )
            return [block]
        else:
            steps = [
                self.fields(s, f"{path}.steps[{j + 1}]", defaults) for j, s in enumerate(steps_raw)
            ]
            steps = [s for s in steps if s is not None]
        local = {s["name"] for s in steps if s["name"]}
        names: list[str] = []
        last_of_prev: list[str] = []
        for i in range(1, rep + 1):

            def full(step: str | None, i: int = i) -> str:
                return f"{block}[{i}]" if step is None else f"{block}[{i}].{step}"

            for j, s in enumerate(steps):
                r = dict(s, name=full(s["name"]), label=s["name"])
                if s["after"] is not None:
                    r["after"] = [full(a) if a in local else a for a in s["after"]]
                elif j > 0:
                    r["after"] = [full(steps[j - 1]["name"])]
                else:
                    r["after"] = list(first_after) if i == 1 else list(last_of_prev)
                r["local"] = block
                self.out.append(r)
                names.append(r["name"])
            last_of_prev = [full(steps[-1]["name"])] if steps else []
        self.blocks[block] = names
        return [block]


def parse_network(data: dict[str, Any], *, source: str | Path | None = None) -> Network:
    """Validate a parsed TOML mapping into a :class:`Network` (see :func:`load_network`)."""
    src = Path(source) if source is not None else None
    p = _Parser(data, src)
    p.run()
    name = data.get("name")
    if isinstance(name, str) and not name.strip():
        p.err("name", None, "the network needs a name")
    if not isinstance(name, str) or not name.strip():
        name = src.stem if src is not None else "network"
    seen: dict[str, str] = {}
    for r in p.out:
        if r["name"] is None:
            continue
        if r["name"] in seen:
            p.err(r["path"], r["name"], f"duplicate activity name (also at {seen[r['name']]})")
        seen.setdefault(r["name"], r["path"])
    for b in p.blocks:
        if b in seen:
            p.err(seen[b], b, "duplicate name: a repeat block has the same name")
    preds: dict[str, list[str]] = {}
    for r in p.out:
        if r["name"] is None:
            continue
        dup = r["name"] in preds  # already reported as a duplicate name
        resolved: list[str] = []
        for a in r["after"]:
            if a in p.blocks:
                resolved.extend(p.blocks[a])
            elif a in seen:
                resolved.append(a)
            else:
                p.err(
                    f"{r['path']}.after", r.get("label") or r["name"], f"unknown predecessor {a!r}"
                )
        if r["name"] in resolved and not dup:
            p.err(f"{r['path']}.after", r["name"], "an activity cannot follow itself")
            resolved = [x for x in resolved if x != r["name"]]
        # a duplicate's own predecessors are still checked above; the first definition wins
        preds.setdefault(r["name"], list(dict.fromkeys(resolved)))
    order, left = topological_order(preds)
    if left:
        cyc = find_cycle(preds, left)
        p.err("activity", None, f"the network has a cycle: {' -> '.join(cyc)}")
    if not left:
        _check_groups_and_restarts(p, preds, order)
    table_vars: dict[Path, frozenset[str]] = {}
    tables = {
        r["limit_table"]
        for r in p.out
        if r.get("limit_table") is not None and r["limit_table"].is_file()
    }
    for t in sorted(tables):
        try:
            table_vars[t] = _table_variables(t)
        except Exception as exc:  # the table module's own error, with our file around it
            who = [r for r in p.out if r.get("limit_table") == t][0]
            p.err(f"{who['path']}.limit_table", who["name"], f"cannot load limit table: {exc}")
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
            on_timeout=_full_target(by_name[n]),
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


def _full_target(rec: dict[str, Any]) -> str | None:
    """The restart target's expanded name (resolved by :func:`_check_groups_and_restarts`)."""
    return rec.get("on_timeout")


def ancestors(preds: dict[str, list[str]], name: str) -> set[str]:
    """Every activity that must finish before ``name`` (transitively)."""
    out: set[str] = set()
    todo = list(preds[name])
    while todo:
        a = todo.pop()
        if a not in out:
            out.add(a)
            todo.extend(preds[a])
    return out


def rerun_set(preds: dict[str, list[str]], target: str, name: str) -> set[str]:
    """docs/methods.md 8: the activities on the paths from ``target`` to ``name``, both ends included."""
    anc = ancestors(preds, name)
    return {a for a in anc | {name} if a == target or target in ancestors(preds, a)} | {
        target,
        name,
    }


def _check_groups_and_restarts(p: _Parser, preds: dict[str, list[str]], order: list[str]) -> None:
    """Groups are consecutive chains of continuous activities; restart targets are ancestors."""
    recs = {r["name"]: r for r in p.out if r["name"] is not None}
    names = set(recs)
    for r in recs.values():  # resolve a repeat cycle's local restart target
        t = r.get("on_timeout")
        if t is not None and r.get("local") and r.get("label"):
            cand = r["name"][: -len(r["label"])] + t
            if cand in names:
                r["on_timeout"] = cand
    for r in recs.values():
        t = r.get("on_timeout")
        if t is None:
            continue
        who = r.get("label") or r["name"]
        if t not in names:
            p.err(f"{r['path']}.on_timeout", who, f"unknown activity {t!r}")
        elif t not in ancestors(preds, r["name"]):
            p.err(
                f"{r['path']}.on_timeout",
                who,
                f"restart target {t!r} is not an ancestor of "
                f"{r['name']!r} (it must finish before it)",
            )
    groups: dict[str, list[str]] = {}
    for n in order:
        g = recs[n].get("group")
        if g is not None:
            if recs[n].get("local"):  # each repeat cycle is its own group
                g = f"{g}@{recs[n]['name'].rsplit('].', 1)[0]}"
            groups.setdefault(g, []).append(n)
    for g, members in groups.items():
        for k, n in enumerate(members):
            r = recs[n]
            who = r.get("label") or n
            if r["mode"] != "continuous":
                p.err(
                    f"{r['path']}.group",
                    who,
                    f"group {r['group']!r}: an interruptible activity "
                    "cannot be a member (a group runs without a pause)",
                )
            if k > 0 and preds[n] != [members[k - 1]]:
                p.err(
                    f"{r['path']}.group",
                    who,
                    f"group {r['group']!r} is not a consecutive chain: "
                    f"{n!r} must follow {members[k - 1]!r} and nothing else",
                )
            if k > 0 and (r.get("max_wait_h") is not None or r.get("on_timeout") is not None):
                p.err(
                    f"{r['path']}.max_wait_h",
                    who,
                    f"group {r['group']!r}: only its first member "
                    "carries max_wait_h / on_timeout (for the group)",
                )
        for n in members[:-1]:
            succ = [m for m in preds if n in preds[m]]
            nxt = members[members.index(n) + 1]
            if any(m != nxt for m in succ):
                r = recs[n]
                p.err(
                    f"{r['path']}.group",
                    r.get("label") or n,
                    f"group {r['group']!r} is not a "
                    f"consecutive chain: {n!r} has successors outside the group",
                )


def _table_variables(path: Path) -> frozenset[str]:
    """Variables a limiting-Hs table needs (via :mod:`wxops.operability.limits`)."""
    from wxops.activities.masks import load_table

    return frozenset(load_table(path)[1])
