"""The scheduler service's config file (TOML), validated whole before the service starts.

::

    db = "wxops.duckdb"              # optional; default --db / $WXOPS_DB
    misfire_grace_s = 3600           # optional default for every job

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
    forecast_dataset = "met"         # optional: decide on this forecast dataset only

Relative paths are taken against the config file's folder. Every problem is
listed at once (dotted paths such as ``job[0].cron``), including each
operation file's own problems (missing ``t_pop_h``, alpha table outside its
range, ...).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wxops.weather.errors import ConfigError, WxopsError
from wxops.weather.tomlfile import read_toml

__all__ = ["IngestSpec", "JobConfig", "ServiceConfig", "load_service_config", "DEFAULT_MISFIRE_GRACE_S"]

DEFAULT_MISFIRE_GRACE_S = 3600
_TOP = {"db", "misfire_grace_s", "job"}
_JOB = {"name", "cron", "interval_s", "site", "ingest", "operations", "output_dir",
        "max_forecast_age_h", "run_at_start", "misfire_grace_s", "description", "forecast_dataset"}
_INGEST = {"glob", "kind", "dataset", "provider", "format"}
_KINDS = ("hindcast", "measured", "nrt", "forecast")


def _num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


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
    """One scheduled job (paths resolved)."""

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

    def job(self, name: str) -> JobConfig:
        for j in self.jobs:
            if j.name == name:
                return j
        raise ConfigError(f"{self.path}: no job named {name!r} (jobs: {', '.join(j.name for j in self.jobs)})")


def _cron_problem(expr: str) -> str | None:
    from apscheduler.triggers.cron import CronTrigger

    if len(expr.split()) != 5:
        return f"{expr!r} is not a five-field cron expression (minute hour day month day-of-week)"
    try:
        CronTrigger.from_crontab(expr, timezone="UTC")
    except (ValueError, TypeError) as exc:
        return f"bad cron expression {expr!r}: {exc}"
    return None


def _ingest(raw: Any, path: str, problems: list[str]) -> list[IngestSpec]:
    items = raw if isinstance(raw, list) else [raw]
    out = []
    for i, it in enumerate(items):
        p = path if not isinstance(raw, list) else f"{path}[{i}]"
        if not isinstance(it, dict):
            problems.append(f"{p}: must be a table like {{ glob = \"incoming/*.csv\", kind = \"forecast\" }}")
            continue
        for k in sorted(set(it) - _INGEST):
            problems.append(f"{p}.{k}: unknown field (known: {', '.join(sorted(_INGEST))})")
        g = it.get("glob")
        if not isinstance(g, str) or not g:
            problems.append(f"{p}.glob: missing (a file pattern relative to the config folder)")
            continue
        kind = it.get("kind", "forecast")
        if kind not in _KINDS:
            problems.append(f"{p}.kind: must be one of {', '.join(_KINDS)} (got {kind!r})")
        out.append(IngestSpec(g, kind, it.get("dataset"), it.get("provider"), it.get("format", "auto")))
    return out


def _job(raw: Any, i: int, base: Path, default_grace: int, problems: list[str]) -> JobConfig | None:
    p = f"job[{i}]"
    if not isinstance(raw, dict):
        problems.append(f"{p}: must be a table")
        return None
    name = raw.get("name")
    if isinstance(name, str) and name:
        p = f"job[{i}] ({name!r})"
    else:
        problems.append(f"{p}.name: missing")
        name = f"job{i}"
    for k in sorted(set(raw) - _JOB):
        problems.append(f"{p}.{k}: unknown job field (known: {', '.join(sorted(_JOB))})")
    cron, interval = raw.get("cron"), raw.get("interval_s")
    if (cron is None) == (interval is None):
        problems.append(f"{p}: give exactly one of cron = \"m h dom mon dow\" or interval_s = N")
    if cron is not None:
        msg = _cron_problem(cron) if isinstance(cron, str) else f"must be a string (got {cron!r})"
        if msg:
            problems.append(f"{p}.cron: {msg}")
    if interval is not None and not (_num(interval) and interval > 0):
        problems.append(f"{p}.interval_s: must be a number > 0 s (got {interval!r})")
    site = raw.get("site")
    if not isinstance(site, str) or not site:
        problems.append(f"{p}.site: missing (the store's site name)")
    ops = raw.get("operations", [])
    if not isinstance(ops, list) or not all(isinstance(o, str) for o in ops) or not ops:
        problems.append(f"{p}.operations: must be a non-empty list of operation files")
        ops = []
    op_paths = []
    from wxops.activities.gonogo_operation import load_operation

    for k, o in enumerate(ops):
        op = Path(o) if Path(o).is_absolute() else base / o
        op_paths.append(op)
        if not op.is_file():
            problems.append(f"{p}.operations[{k}]: operation file {str(op)!r} not found")
            continue
        try:
            load_operation(op)
        except WxopsError as exc:
            # the operation file's own list of problems, flattened into this one (one dotted path each)
            _, sep, items = str(exc).partition(":\n")  # "N problems in operation F:" then one per line
            for item in ([ln.strip().removeprefix("- ") for ln in items.splitlines()] if sep else [str(exc)]):
                problems.append(f"{p}.operations[{k}] ({op.name}): {item}")
    out = raw.get("output_dir")
    if not isinstance(out, str) or not out:
        problems.append(f"{p}.output_dir: missing (folder for the reports)")
        out = "out"
    age = raw.get("max_forecast_age_h")
    if age is not None and not (_num(age) and age > 0):
        problems.append(f"{p}.max_forecast_age_h: must be a number > 0 h (got {age!r})")
    ras = raw.get("run_at_start", False)
    if not isinstance(ras, bool):
        problems.append(f"{p}.run_at_start: must be true or false (got {ras!r})")
    grace = raw.get("misfire_grace_s", default_grace)
    if not (_num(grace) and grace >= 1):
        problems.append(f"{p}.misfire_grace_s: must be a number >= 1 s (got {grace!r})")
        grace = default_grace
    ingest = _ingest(raw["ingest"], f"{p}.ingest", problems) if "ingest" in raw else []
    fds = raw.get("forecast_dataset")
    if fds is not None and not isinstance(fds, str):
        problems.append(f"{p}.forecast_dataset: must be a dataset name (got {fds!r})")
        fds = None
    return JobConfig(name=name, site=str(site), operations=tuple(op_paths), output_dir=base / out,
                     cron=cron if isinstance(cron, str) else None,
                     interval_s=float(interval) if _num(interval) else None, ingest=tuple(ingest),
                     max_forecast_age_h=float(age) if _num(age) else None, run_at_start=bool(ras),
                     misfire_grace_s=int(grace), forecast_dataset=fds)


def load_service_config(path: str | Path) -> ServiceConfig:
    """Read and validate a service config; one ConfigError lists every problem."""
    path = Path(path)
    data = read_toml(path, "service config")
    base = path.resolve().parent
    problems: list[str] = []
    for k in sorted(set(data) - _TOP):
        problems.append(f"{k}: unknown field (known: {', '.join(sorted(_TOP))})")
    grace = data.get("misfire_grace_s", DEFAULT_MISFIRE_GRACE_S)
    if not (_num(grace) and grace >= 1):
        problems.append(f"misfire_grace_s: must be a number >= 1 s (got {grace!r})")
        grace = DEFAULT_MISFIRE_GRACE_S
    jobs_raw = data.get("job")
    if not isinstance(jobs_raw, list) or not jobs_raw:
        problems.append("job: at least one [[job]] table is needed")
        jobs_raw = []
    jobs = [j for i, raw in enumerate(jobs_raw) if (j := _job(raw, i, base, int(grace), problems))]
    names = [j.name for j in jobs]
    for n in sorted({n for n in names if names.count(n) > 1}):
        problems.append(f"job: duplicate job name {n!r}")
    db = data.get("db")
    if db is not None and not isinstance(db, str):
        problems.append(f"db: must be a file path (got {db!r})")
        db = None
    if problems:
        n = len(problems)
        raise ConfigError(f"{n} problem{'s' if n > 1 else ''} in service config {path}:\n  - "
                          + "\n  - ".join(problems))
    return ServiceConfig(path=path, jobs=tuple(jobs), db=(base / db) if db else None, base_dir=base)
