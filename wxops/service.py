"""The go/no-go scheduler service: ingest new forecasts, decide, report, record (APScheduler 3.x).

Behaviour
---------
* Schedules: ``cron`` (five fields, UTC, ``CronTrigger.from_crontab``) or
  ``interval_s`` (``IntervalTrigger``); ``run_at_start`` runs a job once at start.
* One instance of a job at a time (``max_instances=1``): a run due while the
  previous one is still going is skipped and logged.
* Misfire policy, one rule for both ways a run can be missed:

  - the process was alive but suspended (machine asleep): ``coalesce=True``
    runs a job ONCE for any number of missed run times, provided the latest
    missed time is at most ``misfire_grace_s`` old (default 3600 s, per job or
    config-wide); older misses are skipped and logged as missed;
  - the service was not running (stopped, crashed, machine off): at start, for
    each ``cron`` job, if its latest scheduled time before now is at most
    ``misfire_grace_s`` old and later than the job's last recorded run (any
    trigger, any status, in the ``runs`` table), the job runs once at start,
    recorded with trigger ``catch-up`` (:func:`missed_runs`). A job that has
    never run is not caught up (nothing was missed yet; ``run_at_start`` runs
    a job at start regardless); ``interval_s`` jobs have no wall-clock schedule
    and simply start their interval at service start.
* A job opens the store for its run only (so ``wxops history`` works between
  runs), ingests the regular files matching its globs (symlinks are not
  followed) that it has not handled before (path + sha256 in
  ``ingested_files``; ingest itself is idempotent by sha256) and whose size
  and mtime have not changed for ``settle_s`` (default 5 s: a forecast still
  being written waits for a later run); a file that changed after its ingest
  is ingested again as a replacement of its own earlier version
  (``on_conflict="replace"``, status ``replaced``, both versions kept in
  ``sources``). It decides every operation, writes ``<operation>.json`` and
  ``<operation>.html`` into ``output_dir`` (confined there; written through an
  exclusively created temporary file, then renamed), and records the run and
  its decisions in one transaction. Errors about a file never quote its
  content (:func:`wxops.service_files.redact`).
* A failing job is logged with its traceback and recorded as ``failed``; the
  service carries on. SIGTERM/SIGINT: ``scheduler.shutdown(wait=True)`` lets
  the running job finish, then the process exits 0; further stop signals
  while stopping are ignored (one "service stopped", exit 0). SIGHUP reloads
  the config: validated whole first, then the scheduler is rebuilt from it
  after the running job; an invalid config is logged and the old one kept.
* Logs: stderr, ``%(asctime)s %(levelname)s %(name)s: %(message)s`` in UTC;
  ``--log-file`` adds a file.
"""

from __future__ import annotations

import json
import logging
import signal
import threading
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from wxops.output import to_jsonable
from wxops.service_config import JobConfig, ServiceConfig
from wxops.service_files import output_path, redact, regular_files, settled, write_replace
from wxops.service_store import (
    ingested_versions,
    known_files,
    last_runs,
    ready,
    record_run,
    remember_file,
)
from wxops.weather.errors import ConfigError, InputError, WxopsError
from wxops.weather.store import Store

__all__ = [
    "RunResult",
    "run_job",
    "serve",
    "build_scheduler",
    "missed_runs",
    "setup_logging",
    "LOG_FORMAT",
]

log = logging.getLogger("wxops.service")
LOG_FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"


def setup_logging(log_file: Path | None = None, level: int = logging.INFO) -> None:
    """Standard log lines on stderr (UTC, ISO-like), plus ``log_file`` when given."""
    fmt = logging.Formatter(LOG_FORMAT, datefmt="%Y-%m-%dT%H:%M:%SZ")
    fmt.converter = time.gmtime
    handlers: list[logging.Handler] = [logging.StreamHandler()]
    if log_file is not None:
        try:
            handlers.append(logging.FileHandler(log_file, encoding="utf-8"))
        except OSError as exc:
            raise InputError(
                f"log file {log_file}: cannot open it for writing: {exc.strerror}"
            ) from None
    root = logging.getLogger()
    root.handlers.clear()
    for h in handlers:
        h.setFormatter(fmt)
        root.addHandler(h)
    root.setLevel(level)
    # the service logs missed and skipped runs itself (build_scheduler's listener): only errors from here
    logging.getLogger("apscheduler").setLevel(logging.ERROR)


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


#: held by a job run for its whole use of the store. Jobs of one service run in the scheduler's
#: threads; two of them writing one DuckDB file at once conflict ("write-write conflict", even on
#: the first migration), and a failed run that cannot open the store cannot be recorded.
_RUN_LOCK = threading.Lock()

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
    return done


def _decide_all(
    store: Store, job: JobConfig, now: pd.Timestamp | None
) -> list[tuple[str, str, dict, str]]:
    """``(operation, file, decision dict, HTML page)`` for each of the job's operations."""
    from wxops.activities.gonogo import decide
    from wxops.activities.gonogo_operation import load_operation
    from wxops.activities.gonogo_store import decision_inputs
    from wxops.reports.sections.gonogo import render_gonogo_page, render_summary_page

    ops = [(load_operation(p), p) for p in job.operations]
    try:
        inp = decision_inputs(store, job.site, now=now, dataset=job.forecast_dataset)
    except WxopsError as exc:  # e.g. no forecast yet: cannot say GO for anything
        inp, why = None, exc
    out = []
    for op, op_path in ops:
        if inp is not None:
            r = decide(
                op,
                inp.forecast,
                now=inp.now,
                issued=inp.forecast.attrs.get("issued"),
                nrt=inp.nrt,
                max_age_h=job.max_forecast_age_h,
                members=list(inp.members) or None,
            )
            d = to_jsonable(r.to_dict())
            page = render_gonogo_page(r, inp.forecast, site=job.site)
        else:
            t = (pd.Timestamp(now) if now is not None else pd.Timestamp.now(tz="UTC")).floor("s")
            d = {
                "operation": op.name,
                "issued": None,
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
    try:
        store = ready(Store(db_path, lock_timeout_s=60.0))  # the service's tables, once
        res.files = _ingest(store, job, config.base_dir, notes)
        decisions = _decide_all(store, job, now)
        job.output_dir.mkdir(parents=True, exist_ok=True)
        if (
            job.output_dir.resolve() != job.output_dir
        ):  # swapped for a symlink since the config was read
            raise ConfigError(
                f"output_dir {job.output_dir} now resolves to {job.output_dir.resolve()}: "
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
    except Exception as exc:  # a failing job is recorded and logged; the service carries on
        res.error = f"{type(exc).__name__}: {exc}"
        log.error("job %s failed: %s\n%s", job.name, res.error, traceback.format_exc().rstrip())
        if store is not None:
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
    finally:
        if store is not None:
            store.close()
        _RUN_LOCK.release()
    return res


def _write_index(
    store: Store, job: JobConfig, decisions: list[tuple[str, str, dict, str]], now: Any
) -> str:
    """``index.html`` beside the per-operation pages: latest decisions and the last 14 days."""
    from wxops.service_index import recent_decisions, render_index

    t = pd.Timestamp(now) if now is not None else pd.Timestamp.now(tz="UTC")
    t = t.tz_localize("UTC") if t.tzinfo is None else t.tz_convert("UTC")
    latest = [(o, d, output_path(job.output_dir, o, ".html").name) for o, _, d, _ in decisions]
    page = render_index(job.name, job.site, latest, recent_decisions(store, job.name, t), t)
    path = (
        job.output_dir / "index.html"
    )  # no operation may take this name (service_files.name_problem)
    write_replace(path, page)  # exclusive temporary file, no symlink followed (as every report)
    return str(path)


def _trigger(job: JobConfig):
    from apscheduler.triggers.cron import CronTrigger
    from apscheduler.triggers.interval import IntervalTrigger

    if job.cron:
        return CronTrigger.from_crontab(job.cron, timezone="UTC")
    return IntervalTrigger(seconds=job.interval_s, timezone="UTC")


def _last_runs(db_path: Path | None) -> dict[str, pd.Timestamp]:
    """Start time (UTC) of each job's latest recorded run; empty when there is no store yet."""
    if db_path is None or not Path(db_path).exists():
        return {}
    with Store(db_path, read_only=True, lock_timeout_s=30.0) as store:
        return last_runs(store)


def missed_runs(
    config: ServiceConfig, *, db: Path | None = None, now: Any = None
) -> dict[str, pd.Timestamp]:
    """Cron jobs whose latest scheduled time was missed while the service was not running.

    ``{job: missed scheduled time}`` for each ``cron`` job whose latest
    scheduled time at or before ``now`` (default: the clock) is at most
    ``misfire_grace_s`` old and later than the job's last recorded run (the
    restart half of the misfire policy, module docstring). Jobs that never
    ran, and ``interval_s`` jobs, are not listed.
    """
    from datetime import timedelta

    t_now = pd.Timestamp(now) if now is not None else pd.Timestamp.now(tz="UTC")
    t_now = (
        t_now.tz_localize("UTC") if t_now.tzinfo is None else t_now.tz_convert("UTC")
    ).to_pydatetime()
    last = _last_runs(config.db or db)
    out: dict[str, pd.Timestamp] = {}
    for job in config.jobs:
        if not job.cron or job.name not in last:
            continue
        trig = _trigger(job)
        fire, latest = (
            trig.get_next_fire_time(None, t_now - timedelta(seconds=job.misfire_grace_s)),
            None,
        )
        while fire is not None and fire <= t_now:  # bounded: fire times within the grace period
            latest = fire
            fire = trig.get_next_fire_time(fire, fire + timedelta(microseconds=1))
        if latest is not None and pd.Timestamp(latest) > last[job.name]:
            out[job.name] = pd.Timestamp(latest).tz_convert("UTC")
    return out


class _Scheduled:
    """The scheduler's callable for one job; its first run is labelled ``catch-up`` when one is due."""

    def __init__(self, config: ServiceConfig, name: str, db: Path | None, catch_up: bool) -> None:
        self.config, self.name, self.db, self.catch_up = config, name, db, catch_up

    def __call__(self) -> RunResult:
        trigger = "catch-up" if self.catch_up else "schedule"
        self.catch_up = False
        return run_job(self.config, self.name, db=self.db, trigger=trigger)


def build_scheduler(config: ServiceConfig, *, db: Path | None = None, now: Any = None):
    """A BackgroundScheduler (UTC) with every job of ``config`` added (not started).

    Each job: ``max_instances=1``, ``coalesce=True``, ``misfire_grace_time`` =
    the job's ``misfire_grace_s``; a job with a run missed while the service was
    down (:func:`missed_runs`) or with ``run_at_start`` is due at once
    (module docstring: the misfire policy).
    """
    from apscheduler.events import EVENT_JOB_MAX_INSTANCES, EVENT_JOB_MISSED
    from apscheduler.schedulers.background import BackgroundScheduler

    sched = BackgroundScheduler(timezone="UTC")
    try:
        missed = missed_runs(config, db=db, now=now)
    except WxopsError as exc:  # e.g. the store is locked for long: no catch-up, but do serve
        log.warning("cannot check for runs missed while the service was down: %s", exc)
        missed = {}
    for job in config.jobs:
        kw: dict[str, Any] = {}
        if job.name in missed:
            log.warning(
                "job %s: the run scheduled at %s was missed while the service was down: "
                "running it once now (catch-up)",
                job.name,
                missed[job.name].strftime("%Y-%m-%dT%H:%M:%SZ"),
            )
        if job.run_at_start or job.name in missed:
            kw["next_run_time"] = pd.Timestamp.now(tz="UTC").to_pydatetime()
        sched.add_job(
            _Scheduled(config, job.name, db, job.name in missed and not job.run_at_start),
            _trigger(job),
            id=job.name,
            name=job.name,
            max_instances=1,
            coalesce=True,
            misfire_grace_time=job.misfire_grace_s,
            replace_existing=True,
            **kw,
        )
        log.info(
            "job %s: %s, site %s, %d operation(s), misfire grace %d s",
            job.name,
            job.schedule,
            job.site,
            len(job.operations),
            job.misfire_grace_s,
        )

    def on_event(ev) -> None:
        what = (
            "missed (beyond misfire grace)"
            if ev.code == EVENT_JOB_MISSED
            else "skipped: the previous run is still going"
        )
        # a missed-run event carries one time, a max-instances (submission) event a list of them
        times = getattr(ev, "scheduled_run_times", None) or [
            getattr(ev, "scheduled_run_time", None)
        ]
        log.warning(
            "job %s: run at %s %s",
            ev.job_id,
            ", ".join(
                pd.Timestamp(t).strftime("%Y-%m-%dT%H:%M:%SZ") for t in times if t is not None
            )
            or "?",
            what,
        )

    sched.add_listener(on_event, EVENT_JOB_MISSED | EVENT_JOB_MAX_INSTANCES)
    return sched


def serve(config: ServiceConfig, *, db: Path | None = None) -> int:
    """Run the scheduler until SIGTERM/SIGINT; returns the exit status (0 after a clean stop).

    Signals (module docstring): SIGTERM/SIGINT stop after the running job, once; more of
    them while stopping are ignored (and so are any that arrive after "service stopped",
    while the interpreter exits), so the exit status stays 0. SIGHUP reloads the config
    file: the new config is validated whole first; when it is valid the scheduler is
    stopped (after its running job) and rebuilt from it, otherwise the service keeps the
    config it runs and logs the problems.
    """
    from wxops.service_config import load_service_config

    if (config.db or db) is None:
        raise WxopsError("no store: give --db, set $WXOPS_DB, or name db in the service config")
    with Store(config.db or db, lock_timeout_s=60.0):
        pass  # create and migrate the store once, before any job thread can race to do it
    sched = build_scheduler(config, db=db)
    wake = threading.Event()
    state: dict[str, Any] = {"stop": None, "reload": False, "extra": 0}

    def on_signal(signum, _frame) -> None:
        # Only set flags here (no logging: a handler may run inside a logging call); the
        # main loop below acts on them, so a signal at any moment is handled cleanly.
        if signum == signal.SIGHUP:
            state["reload"] = True
        elif state["stop"] is None:
            state["stop"] = signal.Signals(signum).name
        else:
            state["extra"] += 1
        wake.set()

    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        signal.signal(sig, on_signal)
    log.info(
        "service started: %d job(s), config %s, store %s",
        len(config.jobs),
        config.path,
        config.db or db,
    )
    sched.start()
    while True:
        wake.wait(timeout=1.0)
        wake.clear()
        if state["stop"] is not None:
            break
        if state["reload"]:
            state["reload"] = False
            try:
                new = load_service_config(config.path)
            except WxopsError as exc:
                log.error(
                    "SIGHUP: config %s not reloaded, the service keeps running the previous one: %s",
                    config.path,
                    str(exc).replace("\n", " "),
                )
                continue
            log.info("SIGHUP received: reloading config %s after the running job", config.path)
            sched.shutdown(wait=True)
            config = new
            sched = build_scheduler(config, db=db)
            sched.start()
            log.info("config reloaded: %d job(s), store %s", len(config.jobs), config.db or db)
    log.info("%s received: stopping after the running job", state["stop"])
    sched.shutdown(wait=True)
    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        # from here on the process only exits: a late signal must not turn exit 0 into -15
        signal.signal(sig, signal.SIG_IGN)
    if state["extra"]:
        log.info("%d more stop signal(s) received while stopping: ignored", state["extra"])
    log.info("service stopped (%s)", state["stop"])
    return 0
