"""One run of a service job: ingest new forecasts, decide every operation, write, record.

:func:`run_job` is what the scheduler of :mod:`wxops.service.scheduler` calls per job (and ``wxops run
JOB`` once); the behaviour (settled files, replacements, confined outputs, one transaction per
run, redacted errors) is described in :mod:`wxops.service.scheduler`'s docstring. It logs as
``wxops.service``, as the scheduler does: one service, one logger.
"""

from __future__ import annotations

import json
import logging
import threading
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from wxops.output import to_jsonable
from wxops.service.config import JobConfig, ServiceConfig
from wxops.service.files import output_path, redact, regular_files, settled, write_replace
from wxops.service.store import (
    ingested_versions,
    known_files,
    ready,
    record_run,
    remember_file,
)
from wxops.weather.errors import ConfigError, WxopsError
from wxops.weather.paths import resolved
from wxops.weather.store import Store

__all__ = ["RunResult", "run_job", "STOP", "Stopped", "WRITE_LOCK_TIMEOUT_S"]

log = logging.getLogger("wxops.service")


@dataclass
class RunResult:
    """What one job run did."""

    job: str
    status: str
    run_id: int | None = None
    files: list[dict] = field(default_factory=list)
    decisions: list[dict] = field(default_factory=list)
    outputs: list[str] = field(default_factory=list)
    error: str | None = None


#: how long a job waits for readers to let go of the store before its write fails [s]
WRITE_LOCK_TIMEOUT_S = 60.0

#: held by a job run for its whole use of the store. Jobs of one service run in the scheduler's
#: threads; two of them writing one DuckDB file at once conflict ("write-write conflict", even on
#: the first migration), and a failed run that cannot open the store cannot be recorded.
_RUN_LOCK = threading.Lock()

#: set by the service when it is told to stop (SIGTERM, SIGINT, SIGQUIT): a running job ends at its
#: next step (before the next file, before each decision, before writing) and is not recorded
STOP = threading.Event()


class Stopped(Exception):
    """A job run ended early because the service is stopping."""


_RUNNING: list[str] = []  # the job holding _RUN_LOCK (for the status line and the stop message)


def running() -> str | None:
    """The name of the job running now, if any."""
    return _RUNNING[0] if _RUNNING else None


def idle(timeout: float) -> bool:
    """Wait up to ``timeout`` seconds for no job to be running; True when none is."""
    if not _RUN_LOCK.acquire(timeout=timeout):
        return False
    _RUN_LOCK.release()
    return True


def _check_stop(job: JobConfig, where: str) -> None:
    if STOP.is_set():
        raise Stopped(f"the service is stopping: run ended {where}")


#: paths already reported as skipped (not regular files), so a symlink is logged once, not every run
_WARNED_SKIPPED: set[Path] = set()


def _grid_position(store: Store, site: str, path: Path) -> dict:
    """``lat``/``lon`` of a known site for a gridded file (GRIB, NetCDF): its nearest sea point is read."""
    from wxops.weather.readers import detect_format

    try:
        if detect_format(path) not in ("grib", "netcdf"):
            return {}
        row = store.one("SELECT lat, lon FROM sites WHERE name = ?", [site])
    except WxopsError:
        return {}  # the ingest itself reports what is wrong with the file
    return (
        {"lat": row[0], "lon": row[1]} if row and row[0] is not None and row[1] is not None else {}
    )


def _ingest(store: Store, job: JobConfig, base: Path, notes: list[str]) -> list[dict]:
    """Ingest the job's new, settled, regular files; a file that changed since its ingest replaces itself.

    A file is handled once per content (path + sha256 in ``ingested_files``). A file
    still being written (modified less than ``settle_s`` ago, or changing between the
    listing and the hashing) waits for a later run. A file whose earlier version (same
    path, other sha256) was ingested is ingested with ``on_conflict="replace"``: its new
    values win, the store keeps both versions' provenance (``sources``) and the file is
    remembered as ``replaced``. Error texts are redacted (:func:`redact`): they name the
    file and the reason, never the file's content.
    """
    from wxops.weather.ingest import ingest_files, sha256_of

    seen = known_files(store)
    earlier = ingested_versions(store)
    done: list[dict] = []
    for spec in job.ingest:
        pattern = spec.glob if Path(spec.glob).is_absolute() else str(base / spec.glob)
        files, skipped = regular_files(pattern)
        for p in skipped:
            if p not in _WARNED_SKIPPED:  # once per path and process: a symlink stays a symlink
                _WARNED_SKIPPED.add(p)
                log.warning(
                    "job %s: skipped %s: not a regular file (symlinks are not followed)",
                    job.name,
                    p,
                )
        for cand in files:
            path = cand.path
            _check_stop(job, f"before ingesting {path.name}")
            if not settled(cand, job.settle_s):
                log.info(
                    "job %s: %s is still changing (settle time %g s): not ingested yet",
                    job.name,
                    path.name,
                    job.settle_s,
                )
                continue
            try:
                sha = sha256_of(path)
            except OSError as exc:
                log.warning(
                    "job %s: cannot read %s: %s", job.name, path, exc.strerror or type(exc).__name__
                )
                continue
            if not settled(cand, job.settle_s):  # written to while we hashed it: next run
                continue
            if (str(path), sha) in seen:
                continue
            replaces = earlier.get(str(path))
            try:
                reps = ingest_files(
                    store,
                    [path],
                    site=job.site,
                    kind=spec.kind,
                    dataset=spec.dataset,
                    provider=spec.provider,
                    fmt=spec.format,
                    progress=False,
                    on_conflict="replace" if replaces else "error",
                    **_grid_position(store, job.site, path),
                )
                status = (
                    "unchanged"
                    if not any(r.status == "ingested" for r in reps)
                    else ("replaced" if replaces else "ingested")
                )
                note = (
                    f"replaces the earlier version (sha256 {replaces[:12]}) of the same file"
                    if replaces
                    else None
                )
                remember_file(
                    store,
                    path,
                    sha,
                    job=job.name,
                    site=job.site,
                    kind=spec.kind,
                    status=status,
                    error=note,
                )
                row = {"file": str(path), "status": status, "issues": len(reps)}
                if replaces:
                    row["replaces_sha256"] = replaces
                    notes.append(f"{path}: {note}")
                done.append(row)
                earlier[str(path)] = sha
                log.info(
                    "job %s: %s %s (%d issue/part(s))%s",
                    job.name,
                    status,
                    path.name,
                    len(reps),
                    f": {note}" if note else "",
                )
            except Exception as exc:
                why = redact(
                    f"{type(exc).__name__}: {exc}" if not isinstance(exc, WxopsError) else str(exc),
                    path,
                )
                # remembered as failed: not retried until the file changes (its sha256)
                remember_file(
                    store,
                    path,
                    sha,
                    job=job.name,
                    site=job.site,
                    kind=spec.kind,
                    status="failed",
                    error=why,
                )
                notes.append(f"ingest failed for {path}: {why}")
                done.append({"file": str(path), "status": "failed", "error": why})
                log.error("job %s: cannot ingest %s: %s", job.name, path, why)
            seen.add((str(path), sha))
            store.close()  # the write lock is held per file: readers get in between files
    return done


def _decide_all(
    store: Store, job: JobConfig, now: pd.Timestamp | None
) -> list[tuple[str, str, dict, str]]:
    """``(operation, file, decision dict, HTML page)`` for each of the job's operations."""
    from wxops.activities.gonogo.decision import decide
    from wxops.activities.gonogo.operation import load_operation
    from wxops.activities.gonogo.store import DecisionInputs, decision_inputs
    from wxops.reports.sections.gonogo import render_gonogo_page, render_summary_page

    ops = [(load_operation(p), p) for p in job.operations]
    inputs: dict[str | None, DecisionInputs | WxopsError] = {}  # one fetch per forecast dataset
    for op, _ in ops:
        name = job.forecast_dataset or op.forecast_dataset  # the job's, else the operation's
        if name not in inputs:
            try:
                inputs[name] = decision_inputs(
                    store,
                    job.site,
                    now=now,
                    dataset=name,
                    name_with="forecast_dataset in the job (or the operation file)",
                )
            except WxopsError as exc:  # e.g. no forecast yet: cannot say GO for anything
                inputs[name] = exc
    store.close()  # not held while deciding and rendering: readers get in (it reopens to record)
    out = []
    for op, op_path in ops:
        _check_stop(job, f"before deciding {op.name}")
        inp = inputs[job.forecast_dataset or op.forecast_dataset]
        why: WxopsError | None = inp if isinstance(inp, WxopsError) else None
        if not isinstance(inp, WxopsError):
            try:
                r = decide(
                    op,
                    inp.forecast,
                    now=inp.now,
                    issued=inp.forecast.attrs.get("issued"),
                    nrt=inp.nrt,
                    max_age_h=job.max_forecast_age_h,
                    members=list(inp.members) or None,
                    dataset=inp.dataset,
                )
            except WxopsError as exc:  # e.g. a rule that needs members on a deterministic run
                why = exc
            else:
                d = to_jsonable(r.to_dict())
                page = render_gonogo_page(r, inp.forecast, site=job.site)
        if why is not None:
            t = (pd.Timestamp(now) if now is not None else pd.Timestamp.now(tz="UTC")).floor("s")
            d = {
                "operation": op.name,
                "issued": None if isinstance(inp, WxopsError) else to_jsonable(inp.issued),
                "forecast_dataset": None if isinstance(inp, WxopsError) else inp.dataset,
                "now": to_jsonable(t),
                "t_r_h": op.t_r_h,
                "t_pop_h": op.t_pop_h,
                "standard": op.standard.name,
                "limits": {},
                "decision": "NO-GO",
                "planned_start": to_jsonable(op.planned_start),
                "reason": f"cannot decide: {why}",
                "earliest_go": None,
                "go_windows": [],
                "flags": [],
            }
            page = render_summary_page(d)
        out.append((op.name, str(op_path), d, page))
        log.info("job %s: %s -> %s (%s)", job.name, op.name, d["decision"], d["reason"])
    return out


def run_job(
    config: ServiceConfig,
    name: str,
    *,
    db: Path | None = None,
    trigger: str = "manual",
    now: Any = None,
) -> RunResult:
    """Run one job now: ingest, decide, write reports, record. Never raises for a job failure.

    ``db`` is used unless the config names a store; ``now`` replays the
    decisions as of a past time (default: the clock).
    """
    job = config.job(name)
    db_path = config.db or db
    if db_path is None:
        raise WxopsError("no store: give --db, set $WXOPS_DB, or name db in the service config")
    started = pd.Timestamp.now(tz="UTC")
    res = RunResult(job=job.name, status="failed")
    notes: list[str] = []
    log.info("job %s: start (%s)", job.name, trigger)
    store = None
    _RUN_LOCK.acquire()  # one job at a time per process: concurrent DuckDB writers of one file conflict
    _RUNNING.append(job.name)
    try:
        _check_stop(job, "before it started")
        # Opened for writing, but closed between its short write sessions (each file's ingest, the
        # decision inputs, the record): `store.con` reopens it on demand, so readers are not kept
        # out while the run decides and renders (docs/reliability.md, readers and the service).
        store = ready(Store(db_path, lock_timeout_s=WRITE_LOCK_TIMEOUT_S))
        res.files = _ingest(store, job, config.base_dir, notes)
        decisions = _decide_all(store, job, now)
        _check_stop(job, "after deciding, before writing its reports")
        job.output_dir.mkdir(parents=True, exist_ok=True)
        now_at = resolved(job.output_dir, f"job {job.name}: output_dir")
        if now_at != job.output_dir:  # swapped for a symlink since the config was read
            raise ConfigError(
                f"output_dir {job.output_dir} now resolves to {now_at}: "
                f"refusing to write reports through a symlink"
            )
        for op_name, _, d, page in decisions:
            for suffix, text in ((".json", json.dumps(d, indent=2)), (".html", page)):
                target = output_path(job.output_dir, op_name, suffix)
                write_replace(target, text)
                res.outputs.append(str(target))
        res.decisions = [d for _, _, d, _ in decisions]
        res.run_id = record_run(
            store,
            job=job.name,
            site=job.site,
            trigger=trigger,
            started_at=started,
            status="ok",
            decisions=[(o, f, d) for o, f, d, _ in decisions],
            n_files=len(res.files),
            notes=notes,
            config_path=str(config.path),
        )
        res.outputs.append(_write_index(store, job, decisions, now))
        res.status = "ok"
        log.info(
            "job %s: done, run %s: %d file(s), %d decision(s)",
            job.name,
            res.run_id,
            len(res.files),
            len(decisions),
        )
    except Stopped as exc:  # not a failure and not a run: nothing is recorded but its ingests
        res.error = f"Stopped: {exc}"
        log.warning("job %s: %s (not recorded as a run)", job.name, exc)
    except Exception as exc:  # a failing job is recorded and logged; the service carries on
        res.error = f"{type(exc).__name__}: {exc}"
        log.error("job %s failed: %s\n%s", job.name, res.error, traceback.format_exc().rstrip())
        if store is not None:
            _record_failed(store, res, job, config, trigger, started, notes)
    finally:
        if store is not None:
            store.close()
        _RUNNING.clear()
        _RUN_LOCK.release()
    return res


def _record_failed(
    store: Store,
    res: RunResult,
    job: JobConfig,
    config: ServiceConfig,
    trigger: str,
    started: pd.Timestamp,
    notes: list[str],
) -> None:
    """Record a failed (or stopped) run; when the store itself is the problem, only log it."""
    try:
        res.run_id = record_run(
            store,
            job=job.name,
            site=job.site,
            trigger=trigger,
            started_at=started,
            status="failed",
            decisions=[],
            n_files=len(res.files),
            error=res.error,
            notes=notes,
            config_path=str(config.path),
        )
    except Exception as exc2:  # the store itself is the problem: logging is all we can do
        log.error("job %s: cannot record the failed run: %s", job.name, exc2)


def _write_index(
    store: Store, job: JobConfig, decisions: list[tuple[str, str, dict, str]], now: Any
) -> str:
    """``index.html`` beside the per-operation pages: latest decisions and the last 14 days."""
    from wxops.service.index import recent_decisions, render_index

    t = pd.Timestamp(now) if now is not None else pd.Timestamp.now(tz="UTC")
    t = t.tz_localize("UTC") if t.tzinfo is None else t.tz_convert("UTC")
    latest = [(o, d, output_path(job.output_dir, o, ".html").name) for o, _, d, _ in decisions]
    recent = recent_decisions(store, job.name, t)
    store.close()  # the run is recorded: the store is not held while the page renders
    page = render_index(job.name, job.site, latest, recent, t)
    path = (
        job.output_dir / "index.html"
    )  # no operation may take this name (wxops.service.files.name_problem)
    write_replace(path, page)  # exclusive temporary file, no symlink followed (as every report)
    return str(path)
