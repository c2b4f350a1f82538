"""Reading a network file: its schema, the calendar keys and the expansion of repeats.

:class:`NetworkParser` validates each ``[[activity]]`` table against
:class:`ActivitySchema` (the one validation layer, :mod:`wxops.weather.validation`),
reads the limits, the criterion, the limit table, the calendar keys (``daylight``,
``hours``, ``closed``; docs/methods.md 8), the wait and restart keys and the network's
``wind_profile``, and expands ``repeat = N`` entries and their ``[[activity.steps]]``.
Every problem is collected with its dotted path; the graph checks that need the whole
network follow in :mod:`wxops.activities.network_checks`, and
:func:`wxops.activities.network.parse_network` raises them all at once.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field, ValidationError

from wxops.activities.calendar import (
    Calendar,
    check_tz,
    closes_every_day,
    parse_closed,
    parse_hours,
)
from wxops.weather.criteria import contradiction, limits_from_keys, parse_criterion
from wxops.weather.errors import WxopsError
from wxops.weather.validation import FiniteFloat, NonNegativeFloat, PositiveFloat, Problems, Schema

__all__ = [
    "MAX_ACTIVITIES",
    "MAX_HOURS",
    "MODES",
    "ActivitySchema",
    "NetworkParser",
    "NetworkSchema",
    "WindProfileSchema",
]

MODES = ("continuous", "interruptible")
#: the most activities a network may expand to (repeat counts included)
MAX_ACTIVITIES = 10_000
#: the longest duration, contingency, wait or deadline [h]: ten years, the bound of every
#: duration the CLI takes (a duration of 1e300 h overflowed the time arithmetic downstream)
MAX_HOURS = 87_660.0
Hours = Annotated[PositiveFloat, Field(le=MAX_HOURS)]
HoursOrZero = Annotated[NonNegativeFloat, Field(le=MAX_HOURS)]


class ActivitySchema(Schema):
    """One ``[[activity]]`` (or ``[[activity.steps]]``) table; cross-field checks in the parser."""

    name: str
    duration_h: Hours | None = None
    contingency_h: HoursOrZero | None = None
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
    max_wait_h: HoursOrZero | None = None
    on_timeout: str | None = None
    restart_delay_h: HoursOrZero = 0.0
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
    contingency_h: HoursOrZero | None = None
    mode: Literal["continuous", "interruptible"] | None = None
    tz: str = "UTC"
    deadline_h: Hours | None = None
    wind_profile: WindProfileSchema | None = None
    activity: list[Any]


class NetworkParser:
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

    def schema(self, model: type[Schema], raw: Any, path: str, label: str | None) -> Any:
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
        rec["calendar"] = self.calendar(raw, path, label)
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

    def calendar(self, raw: dict[str, Any], path: str, label: str | None) -> Calendar:
        """The activity's calendar from its ``daylight``, ``hours`` and ``closed`` keys
        (docs/methods.md 8), in the network's ``tz``; problems go to the others."""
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
            else:
                if closes_every_day(kw["closed"]):
                    self.err(
                        f"{path}.closed",
                        label,
                        "closes every day of the year: the activity can never run, whatever "
                        "the weather",
                    )
        return Calendar(**kw)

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
            parsed = [
                self.fields(s, f"{path}.steps[{j + 1}]", defaults) for j, s in enumerate(steps_raw)
            ]
            steps = [s for s in parsed if s is not None]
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
