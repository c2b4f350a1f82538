"""The scheduler service's config file (TOML), validated whole before the service starts.

::

    db = "wxops.duckdb"              # optional; default --db / $WXOPS_DB
    misfire_grace_s = 3600           # optional default for every job
    settle_s = 5                     # optional default for every job (0 .. 3600 s)
    output_root = "."                # optional: every output_dir must lie inside it (default: this folder)

    [[job]]
    name = "nightly"
    cron = "0 18 * * *"              # five-field cron, UTC; or interval_s = 600
    site = "field"
    ingest = { glob = "incoming/*.csv", kind = "forecast" }   # or a list of such tables
    operations = ["ops/lift.toml"]
    output_dir = "out"
    max_forecast_age_h = 12          # optional: overrides the operations' own
    run_at_start = false             # optional: run once as soon as the service starts
    misfire_grace_s = 3600           # optional
    settle_s = 5                     # optional: ingest a file once unchanged this long [s]
    forecast_dataset = "met"         # optional: decide on this forecast dataset only

Relative paths are taken against the config file's folder. Validation is the one
configuration layer of the product (:mod:`wxops.weather.validation`): every problem is
listed at once after one summary line ("N problems in service config FILE:"), with dotted
paths such as ``job[0] ('nightly').cron``, including each operation file's own problems
(missing ``t_pop_h``, alpha table outside its range, ...).

Confinement: each job's ``output_dir`` is resolved once, here (symlinks included), and must
lie inside ``output_root`` (default: the config file's folder); operation names must be safe
file names (:func:`wxops.service.files.name_problem`), because they name the reports.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import UTC
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BeforeValidator, Field

from wxops.weather.errors import ConfigError, WxopsError
from wxops.weather.paths import resolved
from wxops.weather.readers import FORMATS
from wxops.weather.store import KINDS
from wxops.weather.tomlfile import read_toml
from wxops.weather.validation import PositiveFloat, Problems, Schema, finite, show, validate

__all__ = [
    "IngestSpec",
    "JobConfig",
    "ServiceConfig",
    "load_service_config",
    "DEFAULT_MISFIRE_GRACE_S",
    "DEFAULT_SETTLE_S",
    "MAX_SETTLE_S",
    "CRON_HORIZON_Y",
    "cron_trigger",
]

DEFAULT_MISFIRE_GRACE_S = 3600
#: a matched file is ingested once its size and mtime have not changed for this long [s]
DEFAULT_SETTLE_S = 5.0
MAX_SETTLE_S = 3600.0
#: most jobs / operations per job / ingest globs per job a config may hold
MAX_JOBS, MAX_OPERATIONS, MAX_INGEST = 100, 100, 20


def _non_empty(s: str) -> str:
    if not s.strip():
        raise ValueError("must not be empty")
    return s


def _grace(x: float) -> float:
    if not 1 <= finite(x) <= 7 * 86400:
        raise ValueError(f"must be a number of seconds in [1, 604800] (got {x:g})")
    return x


def _settle(x: float) -> float:
    if not 0 <= finite(x) <= MAX_SETTLE_S:
        raise ValueError(f"must be a number of seconds in [0, {MAX_SETTLE_S:g}] (got {x:g})")
    return x


def _interval(x: float) -> float:
    if not 1 <= finite(x) <= 366 * 86400:
        raise ValueError(f"must be a number of seconds in [1, 31622400] (got {x:g})")
    return x


#: a cron expression must fire within this many years of the config's load (``0 0 30 2 *`` never does)
CRON_HORIZON_Y = 8
_DOW_NAMES = ("sun", "mon", "tue", "wed", "thu", "fri", "sat")


def _cron_days(field: str) -> str:
    """A cron day-of-week field (0 or 7 = Sunday, names, ranges, steps) as APScheduler day names.

    APScheduler 3's ``CronTrigger.from_crontab`` reads the numbers with 0 = Monday, so
    ``* * * * 1`` would run on Tuesdays; the field is expanded to the named days here instead.
    """
    if field == "*":
        return "*"
    days: set[int] = set()
    for part in field.split(","):
        rng, _, step_s = part.partition("/")
        step = int(step_s) if step_s else 1
        if not step_s and not rng:
            raise ValueError(f"day-of-week {show(field)}: empty list item")
        if step < 1:
            raise ValueError(f"day-of-week {show(field)}: the step must be at least 1")
        if rng == "*":
            lo, hi = 0, 6
        else:
            a, dash, b = rng.partition("-")
            lo = _cron_day(a, field)
            hi = _cron_day(b, field) if dash else (6 if step_s else lo)
            if hi < lo:
                raise ValueError(f"day-of-week {show(field)}: range {show(rng)} runs backwards")
        days.update(d % 7 for d in range(lo, hi + 1, step))
    return ",".join(_DOW_NAMES[d] for d in sorted(days))


def _cron_day(tok: str, field: str) -> int:
    t = tok.strip().lower()
    if t.isdigit() and 0 <= int(t) <= 7:
        return int(t)
    if t in _DOW_NAMES:
        return _DOW_NAMES.index(t)
    raise ValueError(
        f"day-of-week {show(field)}: {show(tok)} is not a day (0-7, 0 and 7 are Sunday, or sun..sat)"
    )


def cron_trigger(expr: str, **kw: Any):
    """The APScheduler trigger of a five-field cron expression (UTC), with cron's own meanings.

    Day-of-week numbers are cron's (0 or 7 = Sunday, :func:`_cron_days`); ``kw`` go to
    ``CronTrigger`` (``start_date``, ``end_date``).
    """
    from apscheduler.triggers.cron import CronTrigger

    minute, hour, day, month, dow = expr.split()
    return CronTrigger(
        minute=minute,
        hour=hour,
        day=day,
        month=month,
        day_of_week=_cron_days(dow),
        timezone="UTC",
        **kw,
    )


def _cron(expr: str) -> str:
    from datetime import datetime, timedelta

    fields = expr.split()
    if len(fields) != 5:
        raise ValueError(
            f"{show(expr)} is not a five-field cron expression (minute hour day month day-of-week)"
        )
    if fields[2] != "*" and fields[4] != "*":
        raise ValueError(
            f"{show(expr)} restricts both day-of-month ({show(fields[2])}) and day-of-week "
            f"({show(fields[4])}): cron runs on a day when either matches, this service only when "
            f"both do; give one of them and * for the other"
        )
    try:
        now = datetime.now(UTC)
        trig = cron_trigger(
            expr, start_date=now, end_date=now + timedelta(days=round(365.25 * CRON_HORIZON_Y))
        )
    except (ValueError, TypeError) as exc:
        raise ValueError(f"bad cron expression {show(expr)}: {exc}") from None
    if trig.get_next_fire_time(None, now) is None:
        raise ValueError(
            f"{show(expr)} never fires in the next {CRON_HORIZON_Y} years: no date has "
            f"day-of-month {show(fields[2])} in month {show(fields[3])}"
        )
    return expr


def _operation_list(ops: list[str]) -> list[str]:
    if not 1 <= len(ops) <= MAX_OPERATIONS:
        raise ValueError(f"must list 1 to {MAX_OPERATIONS} operation files (got {len(ops)})")
    return ops


def _as_list(v: Any) -> Any:
    return [v] if isinstance(v, dict) else v  # ingest = { ... } is a list of one


Text = Annotated[str, AfterValidator(_non_empty)]
GraceS = Annotated[float, AfterValidator(_grace)]
SettleS = Annotated[float, AfterValidator(_settle)]


class _IngestModel(Schema):
    glob: Text
    kind: Literal[KINDS] = "forecast"  # type: ignore[valid-type]
    dataset: Text | None = None
    provider: Text | None = None
    format: Literal[FORMATS] = "auto"  # type: ignore[valid-type]


class _JobModel(Schema):
    name: Text
    site: Text
    operations: Annotated[list[Text], AfterValidator(_operation_list)]
    output_dir: Text
    cron: Annotated[str, AfterValidator(_cron)] | None = None
    interval_s: Annotated[float, AfterValidator(_interval)] | None = None
    ingest: Annotated[list[_IngestModel], BeforeValidator(_as_list)] = Field(default_factory=list)
    max_forecast_age_h: PositiveFloat | None = None
    run_at_start: bool = False
    misfire_grace_s: GraceS | None = None
    settle_s: SettleS | None = None
    description: str | None = None
    forecast_dataset: Text | None = None


class _ServiceModel(Schema):
    db: Text | None = None
    misfire_grace_s: GraceS = DEFAULT_MISFIRE_GRACE_S
    settle_s: SettleS = DEFAULT_SETTLE_S
    output_root: Text | None = None
    job: list[dict[str, Any]] = Field(min_length=1, max_length=MAX_JOBS)


@dataclass(frozen=True)
class IngestSpec:
    """Files to ingest each run: a glob (relative to the config folder) and how."""

    glob: str
    kind: str = "forecast"
    dataset: str | None = None
    provider: str | None = None
    format: str = "auto"


@dataclass(frozen=True)
class JobConfig:
    """One scheduled job (paths resolved; ``output_dir`` resolved and confined)."""

    name: str
    site: str
    operations: tuple[Path, ...]
    output_dir: Path
    cron: str | None = None
    interval_s: float | None = None
    ingest: tuple[IngestSpec, ...] = ()
    max_forecast_age_h: float | None = None
    run_at_start: bool = False
    misfire_grace_s: int = DEFAULT_MISFIRE_GRACE_S
    forecast_dataset: str | None = None
    settle_s: float = DEFAULT_SETTLE_S

    @property
    def schedule(self) -> str:
        return f"cron '{self.cron}' (UTC)" if self.cron else f"every {self.interval_s:g} s"


@dataclass(frozen=True)
class ServiceConfig:
    """A validated service config."""

    path: Path
    jobs: tuple[JobConfig, ...]
    db: Path | None = None
    base_dir: Path = field(default=Path("."))
    output_root: Path | None = None

    def job(self, name: str) -> JobConfig:
        for j in self.jobs:
            if j.name == name:
                return j
        raise ConfigError(
            f"{self.path}: no job named {show(name)} (jobs: {', '.join(j.name for j in self.jobs)})"
        )


def _inside(path: Path, root: Path) -> bool:
    return path == root or root in path.parents


def _operations(
    ops: list[str],
    label: str,
    base: Path,
    probs: Problems,
    names: list[tuple[str, str]] | None = None,
) -> tuple[Path, ...]:
    """Each operation file, loaded once to list its own problems and to check its name.

    ``names`` collects ``(operation name, dotted path of its file)`` of each loaded operation.
    """
    from wxops.activities.gonogo.operation import load_operation
    from wxops.service.files import name_problem

    out = []
    for k, o in enumerate(ops):
        op_path = Path(o) if Path(o).is_absolute() else base / o
        out.append(op_path)
        where = f"{label}.operations[{k}]"
        if not op_path.is_file():
            probs.add(where, f"operation file {str(op_path)!r} not found")
            continue
        try:
            op = load_operation(op_path)
        except WxopsError as exc:
            # the operation file's own list of problems, flattened into this one (one dotted path each)
            lines = str(exc).splitlines()
            items = [ln.strip().removeprefix("- ") for ln in lines[1:]] if len(lines) > 1 else lines
            for item in items:
                probs.add(f"{where} ({op_path.name})", item)
            continue
        if names is not None:
            names.append((op.name, f"{where} ({op_path.name})"))
        why = name_problem(op.name)
        if why:
            probs.add(
                f"{where} ({op_path.name}).name",
                f"{show(op.name)} {why}: operation names name the report files",
            )
    return tuple(out)


def _job(
    raw: dict[str, Any],
    i: int,
    base: Path,
    top: _ServiceModel,
    out_root: Path,
    probs: Problems,
    outputs: dict[Path, list[tuple[str, list[tuple[str, str]]]]],
) -> JobConfig | None:
    name = raw.get("name") if isinstance(raw, dict) else None
    label = f"job[{i}] ({name!r})" if isinstance(name, str) and name else f"job[{i}]"
    m = validate(
        _JobModel, raw, what="service config", where=probs.where, problems=_Prefixed(probs, label)
    )
    if (raw.get("cron") is None) == (raw.get("interval_s") is None):
        probs.add(label, 'give exactly one of cron = "m h dom mon dow" or interval_s = N')
    raw_ops = raw.get("operations")
    if (
        m is None
    ):  # still list the operation files' own problems, so the file fails once with all of them
        names: list[tuple[str, str]] = []
        if isinstance(raw_ops, list) and all(isinstance(o, str) and o for o in raw_ops):
            _operations(raw_ops[:MAX_OPERATIONS], label, base, probs, names)
        raw_out = raw.get("output_dir")
        if isinstance(raw_out, str) and raw_out.strip():  # its report names collide or not
            try:
                outputs.setdefault(resolved(base / raw_out), []).append((label, names))
            except WxopsError:
                pass  # reported by the job's own check once the rest is valid
        return None
    op_names: list[tuple[str, str]] = []
    ops = _operations(m.operations, label, base, probs, op_names)
    out = Path(m.output_dir) if Path(m.output_dir).is_absolute() else base / m.output_dir
    try:  # once: symlinks and '..' resolved here, the reports go exactly there
        out = resolved(out, f"{label}.output_dir")
    except WxopsError as exc:
        probs.add(f"{label}.output_dir", str(exc).split(": ", 1)[-1])
        return None
    outputs.setdefault(out, []).append((label, op_names))
    if not _inside(out, out_root):
        probs.add(
            f"{label}.output_dir",
            f"{show(m.output_dir)} resolves to {out}, outside the output root "
            f"{out_root} (set output_root in the config to allow another folder)",
        )
    ingest = m.ingest
    if len(ingest) > MAX_INGEST:
        probs.add(f"{label}.ingest", f"at most {MAX_INGEST} ingest tables (got {len(ingest)})")
    return JobConfig(
        name=m.name,
        site=m.site,
        operations=ops,
        output_dir=out,
        cron=m.cron,
        interval_s=m.interval_s,
        ingest=tuple(IngestSpec(s.glob, s.kind, s.dataset, s.provider, s.format) for s in ingest),
        max_forecast_age_h=m.max_forecast_age_h,
        run_at_start=m.run_at_start,
        misfire_grace_s=int(
            m.misfire_grace_s if m.misfire_grace_s is not None else top.misfire_grace_s
        ),
        forecast_dataset=m.forecast_dataset,
        settle_s=float(m.settle_s if m.settle_s is not None else top.settle_s),
    )


class _Prefixed(Problems):
    """A view of a Problems collector that puts ``label`` in front of every path it adds."""

    def __init__(self, inner: Problems, label: str):
        super().__init__(inner.what, inner.where)
        self.inner, self.label = inner, label
        self.items = inner.items

    def add(self, path: str, message: str) -> None:
        self.inner.add(
            f"{self.label}.{path}" if path and path != "(top level)" else self.label, message
        )


def _collisions(
    outputs: dict[Path, list[tuple[str, list[tuple[str, str]]]]], probs: Problems
) -> None:
    """Refuse two reports that would be one file: per output folder, operation names whose file
    names are equal (``spool lift`` and ``spool_lift`` are both ``spool_lift.json``; compared
    without case, since a case-insensitive file system makes ``Lift`` and ``lift`` one file), and
    two jobs writing their ``index.html`` into one folder."""
    from wxops.service.files import file_stem

    for folder, jobs in outputs.items():
        if len(jobs) > 1:
            probs.add(
                f"{jobs[1][0]}.output_dir",
                f"{folder} is also the output folder of {jobs[0][0]}: both jobs would write "
                f"index.html there; give each job its own output_dir",
            )
        seen: dict[str, tuple[str, str]] = {}
        for _label, ops in jobs:
            for name, where in ops:
                key = file_stem(name).lower()
                if key not in seen:
                    seen[key] = (name, where)
                    continue
                first, first_where = seen[key]
                names = (
                    f"operation names {show(first)} ({first_where}) and {show(name)}"
                    if first != name
                    else f"operation name {show(name)}, also of {first_where},"
                )
                probs.add(
                    f"{where}.name",
                    f"{names} both name the report file {file_stem(name)}.json/.html in "
                    f"{folder}: rename one",
                )


def load_service_config(path: str | Path) -> ServiceConfig:
    """Read and validate a service config; one ConfigError lists every problem."""
    path = Path(path)
    data = read_toml(path, "service config")
    base = resolved(path, "service config").parent
    probs = Problems("service config", path)
    top = validate(_ServiceModel, data, what="service config", where=path, problems=probs)
    if top is None:  # the top level is broken: still check the jobs that can be read
        raw_jobs = data.get("job") if isinstance(data.get("job"), list) else []
        top = _ServiceModel.model_construct(
            db=None,
            misfire_grace_s=DEFAULT_MISFIRE_GRACE_S,
            settle_s=DEFAULT_SETTLE_S,
            output_root=None,
            job=raw_jobs,
        )
    root = top.output_root
    try:
        out_root = resolved(
            (Path(root) if Path(root).is_absolute() else base / root) if root else base,
            "output_root",
        )
    except WxopsError as exc:
        probs.add("output_root", str(exc).split(": ", 1)[-1])
        probs.raise_if_any()
    jobs = []
    outputs: dict[Path, list[tuple[str, list[tuple[str, str]]]]] = {}
    for i, raw in enumerate(top.job[:MAX_JOBS]):
        if not isinstance(raw, dict):
            probs.add(f"job[{i}]", "must be a table")
            continue
        j = _job(raw, i, base, top, out_root, probs, outputs)
        if j is not None:
            jobs.append(j)
    names = [
        raw.get("name")
        for raw in top.job
        if isinstance(raw, dict) and isinstance(raw.get("name"), str)
    ]
    for n in sorted({n for n in names if names.count(n) > 1}):
        probs.add("job", f"duplicate job name {n!r}")
    _collisions(outputs, probs)
    probs.raise_if_any()
    db = top.db
    return ServiceConfig(
        path=path,
        jobs=tuple(jobs),
        db=(base / db) if db else None,
        base_dir=base,
        output_root=out_root,
    )
