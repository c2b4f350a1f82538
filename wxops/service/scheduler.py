"""The go/no-go scheduler service: ingest new forecasts, decide, report, record (APScheduler 3.x).

Behaviour
---------
* Schedules: ``cron`` (five fields, UTC, cron's meanings: day-of-week 0 or 7 = Sunday; :func:`wxops.service.config.cron_trigger`) or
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
* A job holds the store's write lock only in short write sessions: each file's
  ingest, reading the decision inputs, recording the run (it closes the store
  while it decides, renders and writes its pages), so ``wxops history`` and
  every read-only command get in between them (readers retry every 20 ms,
  ``wxops.weather.store.READ_RETRY_S``, for up to their 10 s lock timeout).
  It ingests the regular files matching its globs (symlinks are not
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
  content (:func:`wxops.service.files.redact`).
* A failing job is logged with its traceback and recorded as ``failed``; the
  service carries on.
* Signals. SIGTERM, SIGINT and SIGQUIT stop the service within 10 s, mid-job
  included: no new run starts, the running job ends at its next step (before
  each file, before each operation's decision, before writing its reports),
  logged; the interrupted run is not recorded (what it ingested is); a job
  stuck longer than :data:`STOP_TIMEOUT_S` (6 s: inside a query, waiting for
  a lock) is left behind: the process exits 0 without it, and its open transaction
  is discarded as after a power cut (the store keeps its last committed
  state; every write is one transaction). Further stop signals while stopping
  are ignored (one "service stopped", exit 0). SIGHUP reloads the config:
  validated whole first, then the scheduler is rebuilt from it after the
  running job; an invalid config is logged and the old one kept. SIGUSR1
  logs the status (uptime, the running job, each job's next run). Other
  signals keep their default action (SIGKILL cannot be caught: the store is
  still consistent, ``test_kill_9_mid_job_leaves_the_store_consistent``).
* Logs: stderr, ``%(asctime)s %(levelname)s %(name)s: %(message)s`` in UTC;
  ``--log-file`` adds a file.
"""

from __future__ import annotations

import logging
import os
import signal
import threading
import time
from pathlib import Path
from typing import Any

import pandas as pd

from wxops.service import job as service_job
from wxops.service.config import JobConfig, ServiceConfig, cron_trigger
from wxops.service.job import RunResult, run_job
from wxops.service.store import last_runs
from wxops.weather.errors import InputError, WxopsError
from wxops.weather.store import Store

__all__ = [
    "serve",
    "build_scheduler",
    "missed_runs",
    "setup_logging",
    "LOG_FORMAT",
    "STOP_TIMEOUT_S",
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


def _trigger(job: JobConfig):
    from apscheduler.triggers.interval import IntervalTrigger

    if job.cron:
        return cron_trigger(job.cron)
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
    """Run the scheduler until SIGTERM/SIGINT/SIGQUIT; returns the exit status (0 after a stop).

    Signals (module docstring): SIGTERM/SIGINT/SIGQUIT stop within :data:`STOP_TIMEOUT_S`,
    once, the running job ending at its next step; more of them while stopping are ignored
    (and so are any that arrive after "service stopped", while the interpreter exits), so
    the exit status stays 0. SIGHUP reloads the config file: the new config is validated
    whole first; when it is valid the scheduler is stopped (after its running job) and
    rebuilt from it, otherwise the service keeps the config it runs and logs the problems.
    SIGUSR1 logs the status.
    """
    from wxops.service.config import load_service_config

    if (config.db or db) is None:
        raise WxopsError("no store: give --db, set $WXOPS_DB, or name db in the service config")
    with Store(config.db or db, lock_timeout_s=60.0):
        pass  # create and migrate the store once, before any job thread can race to do it
    service_job.STOP.clear()
    sched = build_scheduler(config, db=db)
    wake = threading.Event()
    state: dict[str, Any] = {"stop": None, "reload": False, "extra": 0, "status": 0}

    def on_signal(signum, _frame) -> None:
        # Only set flags here (no logging: a handler may run inside a logging call); the
        # main loop below acts on them, so a signal at any moment is handled cleanly.
        if signum == signal.SIGHUP:
            state["reload"] = True
        elif signum == signal.SIGUSR1:
            state["status"] += 1
        elif state["stop"] is None:
            state["stop"] = signal.Signals(signum).name
            service_job.STOP.set()  # a running job ends at its next step
        else:
            state["extra"] += 1
        wake.set()

    for sig in _HANDLED:
        signal.signal(sig, on_signal)
    log.info(
        "service started: %d job(s), config %s, store %s (pid %d)",
        len(config.jobs),
        config.path,
        config.db or db,
        os.getpid(),
    )
    started = time.monotonic()
    sched.start()
    while True:
        wake.wait(timeout=1.0)
        wake.clear()
        if state["stop"] is not None:
            break
        if state["status"]:
            state["status"] = 0
            _log_status(sched, config, started)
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
            sched.shutdown(wait=False)
            while not service_job.idle(timeout=0.2) and state["stop"] is None:
                pass  # the running job finishes; a stop signal meanwhile stops at once
            if state["stop"] is not None:
                break
            config = new
            sched = build_scheduler(config, db=db)
            sched.start()
            log.info("config reloaded: %d job(s), store %s", len(config.jobs), config.db or db)
    log.info(
        "%s received: stopping (a running job ends at its next step, within %g s)",
        state["stop"],
        STOP_TIMEOUT_S,
    )
    t_stop = time.monotonic()
    sched.shutdown(wait=False)  # no new runs; the running one sees the stop flag
    finished = service_job.idle(timeout=STOP_TIMEOUT_S)
    for sig in _HANDLED:
        # from here on the process only exits: a late signal must not turn exit 0 into -15
        signal.signal(sig, signal.SIG_IGN)
    if state["extra"]:
        log.info("%d more stop signal(s) received while stopping: ignored", state["extra"])
    if not finished:
        log.warning(
            "job %s did not reach a step within %g s: stopping without it; its open "
            "transaction is discarded (the store keeps its last committed state, as after a "
            "power cut)",
            service_job.running() or "?",
            STOP_TIMEOUT_S,
        )
        log.info("service stopped (%s) after %.1f s", state["stop"], time.monotonic() - t_stop)
        logging.shutdown()  # flush the log: os._exit skips the interpreter's own clean-up
        os._exit(0)  # a thread stuck in a query or a file cannot be joined; exit is bounded
    log.info("service stopped (%s) after %.1f s", state["stop"], time.monotonic() - t_stop)
    return 0


#: SIGTERM, SIGINT or SIGQUIT: the service stops within this many seconds, mid-job included [s]
STOP_TIMEOUT_S = 6.0
#: the signals ``serve`` handles (the rest keep their default action; docs/reliability.md)
_HANDLED = (signal.SIGTERM, signal.SIGINT, signal.SIGQUIT, signal.SIGHUP, signal.SIGUSR1)


def _log_status(sched, config: ServiceConfig, started: float) -> None:
    """SIGUSR1: one log line per job (next run, running or not) and the service's uptime."""
    log.info(
        "status (SIGUSR1): up %.0f s, %d job(s), running: %s",
        time.monotonic() - started,
        len(config.jobs),
        service_job.running() or "none",
    )
    for j in sched.get_jobs():
        nxt = j.next_run_time
        log.info(
            "status: job %s next run %s",
            j.id,
            pd.Timestamp(nxt).strftime("%Y-%m-%dT%H:%M:%SZ") if nxt is not None else "none",
        )
