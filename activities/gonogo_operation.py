"""Operation files for forecast go/no-go (TOML), validated with every problem listed at once.

A single operation (ALPHA.md terms; RP-H103 8.4, OS-H101 B402/B701): ``name``,
``t_pop_h`` (T_POP [h]), optional ``t_c_h`` (T_C [h]; default ``T_POP``, i.e.
``T_R = 2 T_POP``), ``planned_start``, ``standard`` (weather-restricted
threshold: ``os-h101-2011`` default, ``rp-h103-2010``, ``st-n001``),
``max_forecast_age_h`` (12), and ``[limits.<variable>]`` tables with
``op_lim`` (a number, or a limiting-Hs table file for ``hs``), ``alpha`` (a
shipped table name, a table file, or a number; default ``os-h101-4-1`` for
hs), ``alpha_column`` (named-column tables such as 4-6), ``alpha_below_min``
(the "case by case" alpha below the table's first OP_LIM) and ``heading_deg``.
``[nrt]``: ``margin`` per variable, ``action`` (``flag``/``no-go``), ``max_age_h``.

Ensembles and daily starts (docs/methods.md 11): ``p_accept`` (acceptable probability
that a member reaches OP_LIM in the window, 0..1), ``rule`` (``ensemble``,
``alpha`` or ``both``, default ``both``: GO only when both allow), ``start_at``
(``"HH:MM"``: the planned start is the next such time after the forecast issue,
in ``tz``, default ``UTC``; instead of ``planned_start``).

The file's shape (types, unknown fields, finite numbers, hours at most one
year) is checked by the one validation layer (:mod:`wxops.weather.validation`),
the meaning (tables, standards, networks) here, all problems in one error.

Or ``network = "file.toml"`` (:mod:`wxops.activities.network`) with ``[alpha]``
per variable: each continuous activity is then checked over its own ``T_R``
under its own OP_WF. Examples: ``data/examples/operation_*.toml``.
"""

from __future__ import annotations

import datetime as _dt
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import pandas as pd
from pydantic import AfterValidator, Field

from wxops.weather.alpha import AlphaSpec, Standard, get_standard, load_alpha_table
from wxops.weather.choices import GONOGO_RULES
from wxops.weather.errors import ConfigError, WxopsError
from wxops.weather.tomlfile import read_toml
from wxops.weather.validation import (
    FiniteFloat,
    NonNegativeFloat,
    Problems,
    Schema,
    finite,
    validate,
)
from wxops.weather.variables import VARIABLES

__all__ = [
    "AlphaSpec",
    "LimitSpec",
    "Step",
    "Operation",
    "OperationFile",
    "load_operation",
    "parse_operation",
    "next_start_at",
    "DEFAULT_MAX_AGE_H",
    "DEFAULT_NRT_MAX_AGE_H",
    "DEFAULT_NRT_MARGIN_FRACTION",
]

DEFAULT_MAX_AGE_H = 12.0
DEFAULT_NRT_MAX_AGE_H = 5.0  # NRT data have a time history of 1-5 h (RP-H103 8.1.2.3)
DEFAULT_NRT_MARGIN_FRACTION = 0.1  # default margin: 10 % of OP_LIM
_TOP = {
    "name",
    "description",
    "t_pop_h",
    "t_c_h",
    "planned_start",
    "standard",
    "max_forecast_age_h",
    "limits",
    "nrt",
    "network",
    "alpha",
    "p_accept",
    "rule",
    "start_at",
    "tz",
}
MAX_HOURS = (
    8760.0  # durations beyond a year are typing errors, not operations (1e300 would overflow times)
)
RULES = GONOGO_RULES  # one list: wxops.weather.choices
_LIMIT = {"op_lim", "alpha", "alpha_column", "alpha_below_min", "heading_deg"}
_NRT = {"margin", "action", "max_age_h"}


#: longest T_POP, T_C or forecast age an operation file may state [h] (one year: a forecast
#: go/no-go is about hours or days; 1e300 h is a typo, not a plan)
MAX_PERIOD_H = 8760.0


def _num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _hours(x: float) -> float:
    if not 0 < x <= MAX_HOURS:
        raise ValueError(f"must be a number in (0, {MAX_HOURS:g}] h (got {x:g})")
    return x


def _hours0(x: float) -> float:
    if not 0 <= x <= MAX_HOURS:
        raise ValueError(f"must be a number in [0, {MAX_HOURS:g}] h (got {x:g})")
    return x


def _probability(x: float) -> float:
    if not 0 <= x <= 1:
        raise ValueError(f"must be a probability in [0, 1] (got {x:g})")
    return x


def _hhmm(v: str) -> str:
    m = re.fullmatch(r"([01]\d|2[0-3]):([0-5]\d)", v.strip())
    if not m:
        raise ValueError(f'must be a time of day "HH:MM" (got {v[:20]!r})')
    return v.strip()


def _zone(v: str) -> str:
    try:
        pd.Timestamp("2020-01-01", tz=v)
    except (ValueError, KeyError, TypeError, LookupError):  # pytz/zoneinfo: unknown names
        raise ValueError(f"unknown time zone {v[:40]!r} (e.g. UTC, Europe/Oslo)") from None
    return v


Hours = Annotated[float, AfterValidator(finite), AfterValidator(_hours)]
Hours0 = Annotated[float, AfterValidator(finite), AfterValidator(_hours0)]
Probability = Annotated[float, AfterValidator(finite), AfterValidator(_probability)]


class _LimitFile(Schema):
    op_lim: FiniteFloat | str | None = None
    alpha: FiniteFloat | str | None = None
    alpha_column: str | None = None
    alpha_below_min: FiniteFloat | None = None
    heading_deg: FiniteFloat | None = None


class _NrtFile(Schema):
    margin: dict[str, NonNegativeFloat] = Field(default_factory=dict)
    action: Literal["flag", "no-go"] = "flag"
    max_age_h: Hours = DEFAULT_NRT_MAX_AGE_H


class OperationFile(Schema):
    """The shape of an operation TOML file (module docstring); meaning is checked in :func:`parse_operation`."""

    name: str | None = None
    description: str | None = None
    t_pop_h: Hours | None = None
    t_c_h: Hours0 | None = None
    planned_start: str | _dt.datetime | None = None
    start_at: Annotated[str, AfterValidator(_hhmm)] | None = None
    tz: Annotated[str, AfterValidator(_zone)] = "UTC"
    standard: str | None = None
    max_forecast_age_h: Hours = DEFAULT_MAX_AGE_H
    p_accept: Probability | None = None
    rule: Literal["ensemble", "alpha", "both"] | None = None
    limits: dict[str, Any] | None = None
    nrt: _NrtFile | None = None
    network: str | None = None
    alpha: dict[str, Any] | None = None


def next_start_at(issued: pd.DatetimeIndex | pd.Timestamp, start_at: str, tz: str = "UTC"):
    """The next ``HH:MM`` in ``tz`` strictly after each issue time (docs/methods.md 11), in UTC.

    A local time that does not exist (spring DST gap) moves forward; an ambiguous one takes
    the first (summer-time) instant.
    """
    one = isinstance(issued, pd.Timestamp)
    t = pd.DatetimeIndex([issued] if one else issued)
    t = t.tz_localize("UTC") if t.tz is None else t.tz_convert("UTC")
    hh, mm = (int(x) for x in start_at.split(":"))
    local = t.tz_convert(tz).tz_localize(None)
    day = local.normalize()
    off = pd.Timedelta(hours=hh, minutes=mm)

    def at(d: pd.DatetimeIndex) -> pd.DatetimeIndex:
        return (
            (d + off)
            .tz_localize(tz, ambiguous=np.ones(len(d), bool), nonexistent="shift_forward")
            .tz_convert("UTC")
        )

    cand = at(day).as_unit("ns").asi8
    later = at(day + pd.Timedelta(days=1)).as_unit("ns").asi8
    out = pd.to_datetime(np.where(cand > t.as_unit("ns").asi8, cand, later), utc=True)
    return out[0] if one else out


@dataclass(frozen=True)
class LimitSpec:
    """One limited parameter: the forecast must stay below ``OP_WF = alpha * OP_LIM``.

    ``op_lim`` is a number, or ``table`` a limiting-Hs table (``wxops.operability.limits``)
    evaluated at the forecast's period (and direction), for ``parameter == "hs"``.
    ``bound = "min"`` (network ``x_min`` limits) keeps its value unscaled: ``x >= value``.
    """

    parameter: str
    op_lim: float | None
    alpha: AlphaSpec
    table: Any = None
    table_path: Path | None = None
    heading_deg: float | None = None
    bound: str = "max"

    @property
    def op_lim_label(self) -> Any:
        return self.op_lim if self.table is None else str(self.table_path)


@dataclass(frozen=True)
class Step:
    """A checked part of the operation: the whole operation, or one activity of a network.

    ``offset_h`` is its planned start after the operation start [h] (the
    network's schedule without weather); ``checked`` is False for activities
    that do not need a window (interruptible, weather independent).
    """

    name: str
    t_pop_h: float
    t_c_h: float
    limits: tuple[LimitSpec, ...]
    offset_h: float = 0.0
    checked: bool = True
    mode: str = "continuous"

    @property
    def t_r_h(self) -> float:
        """Reference period ``T_R = T_POP + T_C`` [h] (OS-H101 B402)."""
        return self.t_pop_h + self.t_c_h


@dataclass(frozen=True)
class Operation:
    """A validated operation file."""

    name: str
    steps: tuple[Step, ...]
    standard: Standard
    planned_start: pd.Timestamp | None = None
    max_forecast_age_h: float = DEFAULT_MAX_AGE_H
    nrt_margin: dict = field(default_factory=dict)
    nrt_action: str = "flag"
    nrt_max_age_h: float = DEFAULT_NRT_MAX_AGE_H
    network: Any = None
    source: Path | None = None
    p_accept: float | None = None
    rule: str = "both"
    start_at: str | None = None
    tz: str = "UTC"

    @property
    def governing_rule(self) -> str:
        """The rule that decides: ``alpha`` when no ``p_accept`` is set, else the file's ``rule``."""
        return "alpha" if self.p_accept is None else self.rule

    def start_for(self, issued: pd.Timestamp | None, now: pd.Timestamp) -> pd.Timestamp | None:
        """The planned start: ``planned_start``, else the next ``start_at`` after the issue (else None)."""
        if self.planned_start is not None:
            return self.planned_start
        if self.start_at is not None:
            return next_start_at(issued if issued is not None else now, self.start_at, self.tz)
        return None

    @property
    def t_pop_h(self) -> float:
        return max(s.offset_h + s.t_pop_h for s in self.steps)

    @property
    def t_r_h(self) -> float:
        return (
            max(s.offset_h + s.t_r_h for s in self.steps if s.checked)
            if any(s.checked for s in self.steps)
            else self.t_pop_h
        )

    def parameters(self) -> list[str]:
        out: list[str] = []
        for s in self.steps:
            for lim in s.limits:
                if lim.parameter not in out:
                    out.append(lim.parameter)
        return out

    def unrestricted_steps(self) -> list[Step]:
        """Checked steps whose T_POP/T_R make them weather-unrestricted under the standard."""
        return [
            s
            for s in self.steps
            if s.checked and not self.standard.is_weather_restricted(s.t_pop_h, s.t_r_h)
        ]


_Problems = Problems


def _alpha_spec(
    raw: dict, path: str, base: Path | None, p: _Problems, default_param: str
) -> AlphaSpec:
    a = raw.get("alpha", "os-h101-4-1" if default_param == "hs" else None)
    col = raw.get("alpha_column")
    below = raw.get("alpha_below_min")
    if below is not None and not (_num(below) and 0 < below <= 1):
        p.add(f"{path}.alpha_below_min", f"must be a number in (0, 1] (got {below!r})")
        below = None
    if a is None:
        p.add(
            f"{path}.alpha",
            f"missing: give a number in (0, 1] or a table name/file "
            f"(no default table for {default_param})",
        )
        return AlphaSpec(value=1.0)
    if _num(a):
        if not 0 < a <= 1:
            p.add(f"{path}.alpha", f"must be in (0, 1] (OP_WF = alpha x OP_LIM; got {a!r})")
        return AlphaSpec(value=float(a))
    if not isinstance(a, str):
        p.add(f"{path}.alpha", f"must be a number or a table name/file (got {a!r})")
        return AlphaSpec(value=1.0)
    try:
        t = load_alpha_table(a, base_dir=base)
    except WxopsError as exc:
        p.add(f"{path}.alpha", str(exc))
        return AlphaSpec(value=1.0)
    if t.columns_kind == "category" and col not in t.columns:
        p.add(
            f"{path}.alpha_column",
            f"table {t.name} has named columns: alpha_column must be one of "
            f"{', '.join(t.columns)} (got {col!r})",
        )
        col = t.columns[0]
    return AlphaSpec(table=t, column=col, below_min=below)


def _check_alpha(spec: AlphaSpec, lim: LimitSpec, t_pop_h: float, path: str, p: _Problems) -> None:
    """The table must cover T_POP (and a numeric OP_LIM): "alpha table outside its range"."""
    if spec.table is None:
        return
    try:
        op = (
            lim.op_lim
            if lim.op_lim is not None
            else float(spec.table.columns[0])
            if spec.table.columns_kind == "op_lim"
            else None
        )
        spec.resolve(t_pop_h, op if op is not None else 0.0, lead_h=np.array([t_pop_h]))
    except WxopsError as exc:
        p.add(f"{path}.alpha", f"outside the alpha table's range: {exc}")


def _limit(param: str, raw: Any, path: str, base: Path | None, p: _Problems) -> LimitSpec | None:
    if param not in VARIABLES:
        p.add(path, f"unknown parameter {param!r} (known: {', '.join(VARIABLES)})")
        return None
    if not isinstance(raw, dict):
        p.add(path, f'must be a table like {{ op_lim = 2.5, alpha = "os-h101-4-1" }} (got {raw!r})')
        return None
    for k in sorted(set(raw) - _LIMIT):
        p.add(f"{path}.{k}", f"unknown field (known: {', '.join(sorted(_LIMIT))})")
    op = raw.get("op_lim")
    table = tpath = None
    if isinstance(op, str):
        if param != "hs":
            p.add(f"{path}.op_lim", "a limiting-Hs table applies to hs only")
        tpath = Path(op) if Path(op).is_absolute() or base is None else base / op
        try:
            from wxops.operability.limits import load_limit_table

            table = load_limit_table(tpath)
        except WxopsError as exc:
            p.add(f"{path}.op_lim", f"cannot load limiting-Hs table: {exc}")
        op = None
    elif not (_num(op) and op > 0):
        p.add(f"{path}.op_lim", f"missing or not a positive number / table file (got {op!r})")
        op = 1.0
    h = raw.get("heading_deg")
    if h is not None and not _num(h):
        p.add(f"{path}.heading_deg", f"must be a number in degrees (got {h!r})")
        h = None
    spec = _alpha_spec(raw, path, base, p, param)
    return LimitSpec(
        param,
        None if op is None else float(op),
        spec,
        table,
        tpath,
        None if h is None else float(h),
    )


def load_operation(path: str | Path) -> Operation:
    """Read and validate an operation TOML file (module docstring); ConfigError lists every problem."""
    path = Path(path)
    return parse_operation(read_toml(path, "operation file"), source=path)


def _time(v: Any, path: str, p: _Problems) -> pd.Timestamp | None:
    if v is None:
        return None
    try:
        t = pd.Timestamp(v)
    except (ValueError, TypeError):
        p.add(path, f"not an ISO time (got {v!r})")
        return None
    return t.tz_localize("UTC") if t.tzinfo is None else t.tz_convert("UTC")


def parse_operation(data: dict, *, source: str | Path | None = None) -> Operation:
    """Validate a parsed operation mapping into an :class:`Operation`."""
    src = Path(source) if source is not None else None
    base = src.parent if src is not None else None
    p = Problems("operation", str(src) if src else "<operation>")
    # the shape (types, bounds) through the one validation layer; the meaning checks below still
    # run on what they can read, so every problem is listed at once (one message per field)
    shape = validate(OperationFile, data, what="operation", where=p.where, problems=p)
    if shape is None:
        shape = OperationFile()
    if data.get("start_at") is not None and data.get("planned_start") is not None:
        p.add("start_at", "give planned_start (one time) or start_at (a daily time), not both")
    if data.get("rule") in ("ensemble", "both") and data.get("p_accept") is None:
        p.add(
            "rule",
            f"rule {data['rule']!r} needs p_accept (the acceptable probability of reaching OP_LIM)",
        )
    name = data.get("name")
    if not isinstance(name, str) or not name.strip():
        p.add("name", "missing or empty (the operation needs a name)")
        name = src.stem if src else "operation"
    try:
        standard = get_standard(data.get("standard"))
    except ConfigError as exc:
        p.add("standard", str(exc))
        standard = get_standard(None)
    age = data.get("max_forecast_age_h", DEFAULT_MAX_AGE_H)
    if not (_num(age) and 0 < age <= MAX_PERIOD_H):
        p.add("max_forecast_age_h", f"must be a number in (0, {MAX_PERIOD_H:g}] h (got {age!r})")
        age = DEFAULT_MAX_AGE_H
    start = _time(data.get("planned_start"), "planned_start", p)
    nrt = data.get("nrt", {})
    margin: dict = {}
    action, nrt_age = "flag", DEFAULT_NRT_MAX_AGE_H
    if not isinstance(nrt, dict):
        p.add("nrt", "must be a table")
    else:
        for k in sorted(set(nrt) - _NRT):
            p.add(f"nrt.{k}", f"unknown field (known: {', '.join(sorted(_NRT))})")
        m = nrt.get("margin", {})
        if not isinstance(m, dict) or not all(_num(v) and v >= 0 for v in m.values()):
            p.add("nrt.margin", f"must be a table of numbers >= 0 per parameter (got {m!r})")
        else:
            margin = {str(k): float(v) for k, v in m.items()}
        action = nrt.get("action", "flag")
        if action not in ("flag", "no-go"):
            p.add("nrt.action", f"must be 'flag' or 'no-go' (got {action!r})")
            action = "flag"
        nrt_age = nrt.get("max_age_h", DEFAULT_NRT_MAX_AGE_H)
        if not (_num(nrt_age) and nrt_age > 0):
            p.add("nrt.max_age_h", f"must be a number > 0 h (got {nrt_age!r})")
            nrt_age = DEFAULT_NRT_MAX_AGE_H
    network = None
    if "network" in data:
        steps, network = _network_steps(data, base, p, standard)
    else:
        steps = _single_step(data, name, base, p, standard)
    seen: set[str] = set()
    p.items = [
        x for x in p.items if not (x.split(": ", 1)[0] in seen or seen.add(x.split(": ", 1)[0]))
    ]
    p.raise_if_any()
    return Operation(
        name=name.strip(),
        steps=tuple(steps),
        standard=standard,
        planned_start=start,
        max_forecast_age_h=float(age),
        nrt_margin=margin,
        nrt_action=action,
        nrt_max_age_h=float(nrt_age),
        network=network,
        source=src,
        p_accept=shape.p_accept,
        rule=shape.rule or "both",
        start_at=shape.start_at,
        tz=shape.tz,
    )


def _single_step(
    data: dict, name: str, base: Path | None, p: _Problems, standard: Standard
) -> list[Step]:
    t_pop = data.get("t_pop_h")
    if t_pop is None:
        p.add("t_pop_h", "missing (planned operation period T_POP in hours)")
        t_pop = 1.0
    elif not (_num(t_pop) and 0 < t_pop <= MAX_PERIOD_H):
        p.add("t_pop_h", f"must be a number in (0, {MAX_PERIOD_H:g}] h (got {t_pop!r})")
        t_pop = 1.0
    t_c = data.get("t_c_h", t_pop)  # OS-H101 B402: T_R >= 2 T_POP when T_C is not assessed
    if not (_num(t_c) and 0 <= t_c <= MAX_PERIOD_H):
        p.add("t_c_h", f"must be a number in [0, {MAX_PERIOD_H:g}] h (got {t_c!r})")
        t_c = t_pop
    if "alpha" in data:
        p.add("alpha", "a top-level [alpha] table is for network operations; give alpha per limit")
    limits_raw = data.get("limits")
    limits: list[LimitSpec] = []
    if not isinstance(limits_raw, dict) or not limits_raw:
        p.add("limits", "missing: at least one [limits.<parameter>] table with op_lim and alpha")
    else:
        for param, raw in limits_raw.items():
            lim = _limit(str(param), raw, f"limits.{param}", base, p)
            if lim is not None:
                limits.append(lim)
    step = Step(name=name, t_pop_h=float(t_pop), t_c_h=float(t_c), limits=tuple(limits))
    if standard.is_weather_restricted(step.t_pop_h, step.t_r_h):
        for lim in limits:
            _check_alpha(lim.alpha, lim, step.t_pop_h, f"limits.{lim.parameter}", p)
    return [step]


def _network_steps(
    data: dict, base: Path | None, p: _Problems, standard: Standard
) -> tuple[list[Step], Any]:
    for k in ("t_pop_h", "t_c_h", "limits"):
        if k in data:
            p.add(
                k, "not allowed with network = ...: durations and limits come from the network file"
            )
    net_path = data.get("network")
    if not isinstance(net_path, str):
        p.add("network", f"must be a network file path (got {net_path!r})")
        return [], None
    path = Path(net_path) if Path(net_path).is_absolute() or base is None else base / net_path
    try:
        from wxops.activities.network import load_network

        net = load_network(path)
    except WxopsError as exc:
        p.add("network", str(exc))
        return [], None
    alpha_raw = data.get("alpha", {})
    if not isinstance(alpha_raw, dict):
        p.add("alpha", 'must be a table of alpha per parameter, e.g. { hs = "os-h101-4-1" }')
        alpha_raw = {}
    specs: dict[str, AlphaSpec] = {}
    params = {lim.variable for a in net.activities for lim in a.limits if lim.bound == "max"}
    if any(a.limit_table is not None for a in net.activities):
        params.add("hs")
    for prm in sorted(params):
        raw = alpha_raw.get(prm)
        raw = {"alpha": raw} if raw is not None and not isinstance(raw, dict) else (raw or {})
        specs[prm] = _alpha_spec(raw, f"alpha.{prm}", base, p, prm)
    cp = net.critical_path().table
    offsets = dict(zip(cp["activity"], cp["earliest_start_h"]))
    steps: list[Step] = []
    for a in net.activities:
        lims: list[LimitSpec] = []
        for lim in a.limits:
            spec = (
                specs.get(lim.variable, AlphaSpec(value=1.0))
                if lim.bound == "max"
                else AlphaSpec(value=1.0)
            )
            lims.append(
                LimitSpec(lim.variable, lim.value, spec, bound=lim.bound, heading_deg=a.heading_deg)
            )
        if a.limit_table is not None:
            from wxops.operability.limits import load_limit_table

            lims.append(
                LimitSpec(
                    "hs",
                    None,
                    specs["hs"],
                    load_limit_table(a.limit_table),
                    a.limit_table,
                    a.heading_deg,
                )
            )
        checked = a.mode == "continuous" and a.weather_dependent
        step = Step(
            a.name,
            a.duration_h,
            a.contingency_h,
            tuple(lims),
            float(offsets[a.name]),
            checked,
            a.mode,
        )
        if checked and standard.is_weather_restricted(step.t_pop_h, step.t_r_h):
            for lim in step.limits:
                if lim.bound == "max":
                    _check_alpha(
                        lim.alpha, lim, step.t_pop_h, f"alpha.{lim.parameter} ({a.name})", p
                    )
        steps.append(step)
    return steps, net
