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

from wxops.activities.graph import CriticalPath, critical_path, find_cycle, topological_order
from wxops.weather.errors import ConfigError
from wxops.weather.tomlfile import read_toml
from wxops.weather.variables import VARIABLES

__all__ = ["Limit", "Activity", "Network", "MODES", "load_network", "parse_network"]

MODES = ("continuous", "interruptible")
_ACTIVITY_KEYS = {"name", "duration_h", "contingency_h", "limits", "limit_table", "heading_deg",
                  "mode", "after", "repeat", "steps"}
_TOP_KEYS = {"name", "description", "contingency_h", "mode", "activity"}


@dataclass(frozen=True)
class Limit:
    """One limit of a criterion (METHODS 1.4): ``variable < value`` (max) or ``>= value`` (min)."""

    variable: str
    bound: str  # "max" | "min"
    value: float

    def scaled(self, alpha: float) -> "Limit":
        """``OP_WF = alpha * OP_LIM`` for an upper limit (RP-H103 8.5.3.6, OS-H101 B701)."""
        return Limit(self.variable, self.bound, self.value * alpha) if self.bound == "max" else self


@dataclass(frozen=True)
class Activity:
    """A sub-operation (RP-H103 8.5.3.5).

    Attributes
    ----------
    name : unique name (expanded names for repeats: ``pile[3]``, ``found[2].lift``).
    duration_h : planned operation period ``T_POP`` [h], > 0.
    contingency_h : contingency ``T_C`` [h], >= 0; ``T_R = T_POP + T_C``.
    mode : ``continuous`` or ``interruptible`` (METHODS 6).
    limits : limits, all of which must hold (with ``limit_table``, if any).
    limit_table : path of a limiting-Hs table (METHODS 5), or None.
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

    @property
    def weather_dependent(self) -> bool:
        """False when the activity has no limit at all (it then ignores the weather)."""
        return bool(self.limits) or self.limit_table is not None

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
            if a.limit_table is not None:
                out |= set(self.table_variables.get(a.limit_table, ()))
        return out

    def critical_path(self) -> CriticalPath:
        """Schedule without weather on planned durations ``T_POP`` (every step workable)."""
        preds = {a.name: list(a.after) for a in self.activities}
        return critical_path(preds, {a.name: a.duration_h for a in self.activities},
                             order=[a.name for a in self.activities])


def load_network(path: str | Path) -> Network:
    """Read and validate a network TOML file (see the module docstring).

    Raises
    ------
    ConfigError : the file cannot be read or parsed, or any activity is invalid
        (every problem listed, each with the file and the dotted path).
    """
    path = Path(path)
    return parse_network(read_toml(path, "network file"), source=path)


def _num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


class _Parser:
    """Collects every problem while expanding repeats; one instance per file."""

    def __init__(self, data: dict[str, Any], source: Path | None):
        self.data = data
        self.source = source
        self.where = str(source) if source is not None else "<network>"
        self.errors: list[str] = []
        self.out: list[dict[str, Any]] = []  # expanded activities with their dotted path
        self.blocks: dict[str, list[str]] = {}  # block / repeated name -> expanded names

    def err(self, path: str, label: str | None, msg: str) -> None:
        who = f" ({label!r})" if label else ""
        self.errors.append(f"{self.where}: {path}{who}: {msg}")

    def fields(self, raw: Any, path: str, defaults: dict[str, Any]) -> dict[str, Any] | None:
        """Validate one activity table's own fields (not the graph)."""
        if not isinstance(raw, dict):
            self.err(path, None, "must be a table")
            return None
        name = raw.get("name")
        label = name if isinstance(name, str) else None
        if not isinstance(name, str) or not name.strip():
            self.err(f"{path}.name", None, "missing or empty (a name is required)")
        for k in sorted(set(raw) - _ACTIVITY_KEYS):
            self.err(f"{path}.{k}", label, f"unknown field (known: {', '.join(sorted(_ACTIVITY_KEYS))})")
        rec: dict[str, Any] = {"name": label, "path": path}
        d = raw.get("duration_h")
        if "steps" in raw and "repeat" in raw:
            pass  # a block carries no duration of its own
        elif d is None:
            self.err(f"{path}.duration_h", label, "missing (planned duration T_POP in hours)")
        elif not _num(d) or d <= 0:
            self.err(f"{path}.duration_h", label, f"must be a number > 0 h (got {d!r})")
        rec["duration_h"] = float(d) if _num(d) else 1.0
        c = raw.get("contingency_h", defaults.get("contingency_h", 0.0))
        if not _num(c) or c < 0:
            self.err(f"{path}.contingency_h", label, f"must be a number >= 0 h (got {c!r})")
            c = 0.0
        rec["contingency_h"] = float(c)
        mode = raw.get("mode", defaults.get("mode", "continuous"))
        if mode not in MODES:
            self.err(f"{path}.mode", label, f"must be one of {', '.join(MODES)} (got {mode!r})")
            mode = "continuous"
        rec["mode"] = mode
        rec["limits"] = self.limits(raw.get("limits", {}), f"{path}.limits", label)
        rec["limit_table"] = None
        if "limit_table" in raw:
            t = raw["limit_table"]
            if not isinstance(t, str) or not t:
                self.err(f"{path}.limit_table", label, f"must be a file path (got {t!r})")
            else:
                p = Path(t)
                if not p.is_absolute() and self.source is not None:
                    p = self.source.parent / p
                if not p.is_file():
                    self.err(f"{path}.limit_table", label, f"limit table {str(p)!r} does not exist")
                rec["limit_table"] = p
        h = raw.get("heading_deg")
        if h is not None and not _num(h):
            self.err(f"{path}.heading_deg", label, f"must be a number in degrees (got {h!r})")
            h = None
        rec["heading_deg"] = None if h is None else float(h)
        after = raw.get("after")
        if after is not None:
            if isinstance(after, str):
                after = [after]
            if not isinstance(after, list) or not all(isinstance(x, str) for x in after):
                self.err(f"{path}.after", label, f"must be a list of activity names (got {after!r})")
                after = None
        rec["after"] = after
        return rec

    def limits(self, raw: Any, path: str, label: str | None) -> tuple[Limit, ...]:
        if not isinstance(raw, dict):
            self.err(path, label, f"must be a table like {{ hs_max = 2.5 }} (got {raw!r})")
            return ()
        out = []
        for key, value in raw.items():
            var, _, bound = key.rpartition("_")
            if bound not in ("max", "min") or var not in VARIABLES:
                self.err(f"{path}.{key}", label,
                         "unknown limit: use <variable>_max or <variable>_min with a variable of "
                         f"{', '.join(VARIABLES)}")
                continue
            if not _num(value):
                self.err(f"{path}.{key}", label, f"must be a number (got {value!r})")
                continue
            v = VARIABLES[var]
            if (bound == "max" and value <= v.valid_min) or (bound == "min" and value > v.valid_max):
                # x < max with max <= the least valid value (or x >= min above the largest): never workable
                self.err(f"{path}.{key}", label,
                         f"{value!r} can never hold: {var} lies in [{v.valid_min:g}, {v.valid_max:g}] {v.units}")
                continue
            out.append(Limit(var, bound, float(value)))
        return tuple(sorted(out, key=lambda lim: (lim.variable, lim.bound)))

    def run(self) -> None:
        for k in sorted(set(self.data) - _TOP_KEYS):
            self.err(k, None, f"unknown top-level field (known: {', '.join(sorted(_TOP_KEYS))})")
        defaults = {k: self.data[k] for k in ("contingency_h", "mode") if k in self.data}
        if "contingency_h" in defaults and (not _num(defaults["contingency_h"])
                                            or defaults["contingency_h"] < 0):
            self.err("contingency_h", None, f"must be a number >= 0 h (got {defaults['contingency_h']!r})")
            defaults.pop("contingency_h")
        acts = self.data.get("activity")
        if not isinstance(acts, list) or not acts:
            self.err("activity", None, "the network needs at least one [[activity]] table")
            return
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
                self.out.append(rec)
                prev = [rec["name"]] if rec["name"] else []
                continue
            if isinstance(rep, bool) or not isinstance(rep, int) or rep < 1:
                self.err(f"{path}.repeat", rec["name"], f"must be an integer >= 1 (got {rep!r})")
                continue
            prev = self.expand(rec, raw, rep, path, prev, defaults)

    def expand(self, rec: dict[str, Any], raw: dict[str, Any], rep: int, path: str,
               prev: list[str], defaults: dict[str, Any]) -> list[str]:
        block = rec["name"] or f"block{path}"
        first_after = rec["after"] if rec["after"] is not None else list(prev)
        steps_raw = raw.get("steps")
        if steps_raw is None:
            steps = [dict(rec, name=None)]
        elif not isinstance(steps_raw, list) or not steps_raw:
            self.err(f"{path}.steps", rec["name"], "must be a non-empty array of [[activity.steps]]")
            return [block]
        else:
            steps = [self.fields(s, f"{path}.steps[{j + 1}]", defaults) for j, s in enumerate(steps_raw)]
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
    if not isinstance(name, str) or not name.strip():
        p.err("name", None, "the network needs a name")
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
                p.err(f"{r['path']}.after", r.get("label") or r["name"],
                      f"unknown predecessor {a!r}")
        if r["name"] in resolved and not dup:
            p.err(f"{r['path']}.after", r["name"], "an activity cannot follow itself")
            resolved = [x for x in resolved if x != r["name"]]
        # a duplicate's own predecessors are still checked above; the first definition wins
        preds.setdefault(r["name"], list(dict.fromkeys(resolved)))
    order, left = topological_order(preds)
    if left:
        cyc = find_cycle(preds, left)
        p.err("activity", None, f"the network has a cycle: {' -> '.join(cyc)}")
    table_vars: dict[Path, frozenset[str]] = {}
    tables = {r["limit_table"] for r in p.out if r.get("limit_table") is not None
              and r["limit_table"].is_file()}
    for t in sorted(tables):
        try:
            table_vars[t] = _table_variables(t)
        except Exception as exc:  # the table module's own error, with our file around it
            who = [r for r in p.out if r.get("limit_table") == t][0]
            p.err(f"{who['path']}.limit_table", who["name"], f"cannot load limit table: {exc}")
    if p.errors:
        n = len(p.errors)
        raise ConfigError(f"{n} problem{'s' if n > 1 else ''} in network {p.where}:\n  "
                          + "\n  ".join(p.errors))
    by_name = {r["name"]: r for r in p.out}
    acts = tuple(
        Activity(name=n, duration_h=by_name[n]["duration_h"],
                 contingency_h=by_name[n]["contingency_h"], mode=by_name[n]["mode"],
                 limits=by_name[n]["limits"], limit_table=by_name[n]["limit_table"],
                 heading_deg=by_name[n]["heading_deg"], after=tuple(preds[n]))
        for n in order
    )
    return Network(name=name.strip(), activities=acts, source=src, table_variables=table_vars)


def _table_variables(path: Path) -> frozenset[str]:
    """Variables a limiting-Hs table needs (via :mod:`wxops.operability.limits`)."""
    from wxops.activities.masks import load_table

    return frozenset(load_table(path)[1])
