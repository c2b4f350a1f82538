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
  runs), ingests files matching its globs that it has not handled before
  (path + sha256 in ``ingested_files``; ingest itself is idempotent by
  sha256), decides every operation, writes ``<operation>.json`` and
  ``<operation>.html`` into ``output_dir`` (atomically, via a temporary file),
  and records the run and its decisions in one transaction.
* A failing job is logged with its traceback and recorded as ``failed``; the
  service carries on. SIGTERM/SIGINT: ``scheduler.shutdown(wait=True)`` lets
  the running job finish, then the process exits 0.
* Logs: stderr, ``%(asctime)s %(levelname)s %(name)s: %(message)s`` in UTC;
  ``--log-file`` adds a file.
"""

from __future__ import annotations

import glob as globmod
import html
import json
import logging
import os
import re
import signal
import threading
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from wxops.weather.errors import InputError, WxopsError
from wxops.weather.store import Store
from wxops.output import to_jsonable
from wxops.service_config import JobConfig, ServiceConfig
from wxops.service_store import known_files, record_run, remember_file

__all__ = ["RunResult", "run_job", "serve", "build_scheduler", "missed_runs", "setup_logging", "render_html",
           "LOG_FORMAT"]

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
            raise InputError(f"log file {log_file}: cannot open it for writing: {exc.strerror}") from None
    root = logging.getLogger()
    root.handlers.clear()
    for h in handlers:
        h.setFormatter(fmt)
        root.addHandler(h)
    root.setLevel(level)
    logging.getLogger("apscheduler").setLevel(logging.WARNING)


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


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("_") or "operation"


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def render_html(d: dict) -> str:
    """A one-page report of a decision that could not be made on a forecast (escaped HTML, no scripts).

    Decisions made on a forecast get the report's go/no-go page
    (:func:`wxops.reports.sections.gonogo.render_gonogo_page`), plots included.
    """
    def e(v: Any) -> str:
        if isinstance(v, float):
            v = f"{v:.4g}"
        return html.escape("" if v is None else str(v))

    color = "#1a7f37" if d["decision"] == "GO" else "#b42318"
    lim = "".join(f"<tr><td>{e(k)}</td><td>{e(v.get('op_lim', v.get('min')))}</td><td>{e(v.get('alpha'))}"
                  f"</td><td>{e(v.get('op_wf'))}</td></tr>" for k, v in d.get("limits", {}).items())
    win = "".join(f"<tr><td>{e(w['start'])}</td><td>{e(w['latest_start'])}</td><td>{e(w['end'])}</td>"
                  f"<td>{e(w['length_h'])}</td></tr>" for w in d.get("go_windows", []))
    flags = "".join(f"<li>{e(f)}</li>" for f in d.get("flags", []))
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{e(d['operation'])}: {e(d['decision'])}</title>
<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:4px 8px}}</style></head><body>
<h1>{e(d['operation'])}: <span style="color:{color}">{e(d['decision'])}</span></h1>
<p><b>Planned start</b> {e(d['planned_start'])} &middot; <b>T_R</b> {e(d['t_r_h'])} h &middot;
<b>forecast issued</b> {e(d['issued'])} &middot; <b>decided</b> {e(d['now'])} &middot;
<b>standard</b> {e(d['standard'])}</p>
<p><b>Reason:</b> {e(d['reason'])}</p>
<p><b>Earliest GO start:</b> {e(d['earliest_go'] or 'none within the forecast')}</p>
<h2>Limits (OP_WF = alpha &times; OP_LIM)</h2>
<table><tr><th>parameter</th><th>OP_LIM</th><th>alpha</th><th>OP_WF</th></tr>{lim}</table>
<h2>GO windows</h2>
<table><tr><th>first start</th><th>latest start</th><th>clear until</th><th>length [h]</th></tr>{win}</table>
{f'<h2>Flags</h2><ul>{flags}</ul>' if flags else ''}
<p style="color:#666">wxops go/no-go (DNV-RP-H103 8.4, DNV-OS-H101 alpha factors)</p>
</body></html>
"""


def _grid_position(store: Store, site: str, path: Path) -> dict:
    """``lat``/``lon`` of a known site for a gridded file (GRIB, NetCDF): its nearest sea point is read."""
    from wxops.weather.readers import detect_format

    try:
        if detect_format(path) not in ("grib", "netcdf"):
            return {}
        row = store.one("SELECT lat, lon FROM sites WHERE name = ?", [site])
    except WxopsError:
        return {}  # the ingest itself reports what is wrong with the file
    return {"lat": row[0], "lon": row[1]} if row and row[0] is not None and row[1] is not None else {}


def _ingest(store: Store, job: JobConfig, base: Path, notes: list[str]) -> list[dict]:
    from wxops.weather.ingest import ingest_files, sha256_of

    seen = known_files(store)
    done: list[dict] = []
    for spec in job.ingest:
        pattern = spec.glob if Path(spec.glob).is_absolute() else str(base / spec.glob)
        for f in sorted(globmod.glob(pattern)):
            path = Path(f).resolve()
            if not path.is_file():
                continue
            sha = sha256_of(path)
            if (str(path), sha) in seen:
                continue
            try:
                reps = ingest_files(store, [path], site=job.site, kind=spec.kind, dataset=spec.dataset,
                                    provider=spec.provider, fmt=spec.format, progress=False,
                                    **_grid_position(store, job.site, path))
                status = "ingested" if any(r.status == "ingested" for r in reps) else "unchanged"
                remember_file(store, path, sha, job=job.name, site=job.site, kind=spec.kind, status=status)
                done.append({"file": str(path), "status": status, "issues": len(reps)})
                log.info("job %s: %s %s (%d issue/part(s))", job.name, status, path.name, len(reps))
            except WxopsError as exc:
                # remembered as failed: not retried until the file changes (its sha256)
                remember_file(store, path, sha, job=job.name, site=job.site, kind=spec.kind,
                              status="failed", error=str(exc))
                notes.append(f"ingest failed for {path}: {exc}")
                done.append({"file": str(path), "status": "failed", "error": str(exc)})
                log.error("job %s: cannot ingest %s: %s", job.name, path, exc)
            seen.add((str(path), sha))
    return done


def _decide_all(store: Store, job: JobConfig, now: pd.Timestamp | None) -> list[tuple[str, str, dict, str]]:
    """``(operation, file, decision dict, HTML page)`` for each of the job's operations."""
    from wxops.activities.gonogo import decide
    from wxops.activities.gonogo_operation import load_operation
    from wxops.activities.gonogo_store import decision_inputs
    from wxops.reports.sections.gonogo import render_gonogo_page

    ops = [(load_operation(p), p) for p in job.operations]
    try:
        inp = decision_inputs(store, job.site, now=now, dataset=job.forecast_dataset)
    except WxopsError as exc:  # e.g. no forecast yet: cannot say GO for anything
        inp, why = None, exc
    out = []
    for op, op_path in ops:
        if inp is not None:
            r = decide(op, inp.forecast, now=inp.now, issued=inp.forecast.attrs.get("issued"), nrt=inp.nrt,
                       max_age_h=job.max_forecast_age_h, members=list(inp.members) or None)
            d = to_jsonable(r.to_dict())
            page = render_gonogo_page(r, inp.forecast, site=job.site)
        else:
            t = (pd.Timestamp(now) if now is not None else pd.Timestamp.now(tz="UTC")).floor("s")
            d = {"operation": op.name, "issued": None, "now": to_jsonable(t), "t_r_h": op.t_r_h,
                 "t_pop_h": op.t_pop_h, "standard": op.standard.name, "limits": {},
                 "decision": "NO-GO", "planned_start": to_jsonable(op.planned_start),
                 "reason": f"cannot decide: {why}", "earliest_go": None, "go_windows": [], "flags": []}
            page = render_html(d)
        out.append((op.name, str(op_path), d, page))
        log.info("job %s: %s -> %s (%s)", job.name, op.name, d["decision"], d["reason"])
    return out


def run_job(config: ServiceConfig, name: str, *, db: Path | None = None, trigger: str = "manual",
            now: Any = None) -> RunResult:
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
    try:
        store = Store(db_path, lock_timeout_s=60.0)
        res.files = _ingest(store, job, config.base_dir, notes)
        decisions = _decide_all(store, job, now)
        job.output_dir.mkdir(parents=True, exist_ok=True)
        for op_name, _, d, page in decisions:
            stem = job.output_dir / _slug(op_name)
            _write_atomic(stem.with_suffix(".json"), json.dumps(d, indent=2))
            _write_atomic(stem.with_suffix(".html"), page)
            res.outputs += [str(stem.with_suffix(".json")), str(stem.with_suffix(".html"))]
        res.decisions = [d for _, _, d, _ in decisions]
        res.run_id = record_run(store, job=job.name, site=job.site, trigger=trigger, started_at=started,
                                status="ok", decisions=[(o, f, d) for o, f, d, _ in decisions], n_files=len(res.files), notes=notes,
                                config_path=str(config.path))
        res.outputs.append(_write_index(store, job, decisions, now))
        res.status = "ok"
        log.info("job %s: done, run %s: %d file(s), %d decision(s)", job.name, res.run_id,
                 len(res.files), len(decisions))
    except Exception as exc:  # a failing job is recorded and logged; the service carries on
        res.error = f"{type(exc).__name__}: {exc}"
        log.error("job %s failed: %s\n%s", job.name, res.error, traceback.format_exc().rstrip())
        if store is not None:
            try:
                res.run_id = record_run(store, job=job.name, site=job.site, trigger=trigger,
                                        started_at=started, status="failed", decisions=[],
                                        n_files=len(res.files), error=res.error, notes=notes,
                                        config_path=str(config.path))
            except Exception as exc2:  # the store itself is the problem: logging is all we can do
                log.error("job %s: cannot record the failed run: %s", job.name, exc2)
    finally:
        if store is not None:
            store.close()
    return res


def _write_index(store: Store, job: JobConfig, decisions: list[tuple[str, str, dict, str]], now: Any) -> str:
    """``index.html`` beside the per-operation pages: latest decisions and the last 14 days."""
    from wxops.service_index import recent_decisions, render_index

    t = (pd.Timestamp(now) if now is not None else pd.Timestamp.now(tz="UTC"))
    t = t.tz_localize("UTC") if t.tzinfo is None else t.tz_convert("UTC")
    latest = [(o, d, f"{_slug(o)}.html") for o, _, d, _ in decisions]
    page = render_index(job.name, job.site, latest, recent_decisions(store, job.name, t), t)
    path = job.output_dir / "index.html"
    _write_atomic(path, page)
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
        rows = store.con.execute("SELECT job, max(started_at) FROM runs GROUP BY job").fetchall()
    return {job: pd.Timestamp(t).tz_localize("UTC") for job, t in rows}


def missed_runs(config: ServiceConfig, *, db: Path | None = None, now: Any = None) -> dict[str, pd.Timestamp]:
    """Cron jobs whose latest scheduled time was missed while the service was not running.

    ``{job: missed scheduled time}`` for each ``cron`` job whose latest
    scheduled time at or before ``now`` (default: the clock) is at most
    ``misfire_grace_s`` old and later than the job's last recorded run (the
    restart half of the misfire policy, module docstring). Jobs that never
    ran, and ``interval_s`` jobs, are not listed.
    """
    from datetime import timedelta

    t_now = (pd.Timestamp(now) if now is not None else pd.Timestamp.now(tz="UTC"))
    t_now = (t_now.tz_localize("UTC") if t_now.tzinfo is None else t_now.tz_convert("UTC")).to_pydatetime()
    last = _last_runs(config.db or db)
    out: dict[str, pd.Timestamp] = {}
    for job in config.jobs:
        if not job.cron or job.name not in last:
            continue
        trig = _trigger(job)
        fire, latest = trig.get_next_fire_time(None, t_now - timedelta(seconds=job.misfire_grace_s)), None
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
            log.warning("job %s: the run scheduled at %s was missed while the service was down: "
                        "running it once now (catch-up)", job.name, missed[job.name].strftime("%Y-%m-%dT%H:%M:%SZ"))
        if job.run_at_start or job.name in missed:
            kw["next_run_time"] = pd.Timestamp.now(tz="UTC").to_pydatetime()
        sched.add_job(_Scheduled(config, job.name, db, job.name in missed and not job.run_at_start),
                      _trigger(job), id=job.name, name=job.name, max_instances=1, coalesce=True,
                      misfire_grace_time=job.misfire_grace_s, replace_existing=True, **kw)
        log.info("job %s: %s, site %s, %d operation(s), misfire grace %d s", job.name, job.schedule,
                 job.site, len(job.operations), job.misfire_grace_s)

    def on_event(ev) -> None:
        what = "missed (beyond misfire grace)" if ev.code == EVENT_JOB_MISSED else \
            "skipped: the previous run is still going"
        log.warning("job %s: run at %s %s", ev.job_id, ev.scheduled_run_time, what)

    sched.add_listener(on_event, EVENT_JOB_MISSED | EVENT_JOB_MAX_INSTANCES)
    return sched


def serve(config: ServiceConfig, *, db: Path | None = None) -> int:
    """Run the scheduler until SIGTERM/SIGINT; returns the exit status (0 after a clean stop)."""
    if (config.db or db) is None:
        raise WxopsError("no store: give --db, set $WXOPS_DB, or name db in the service config")
    sched = build_scheduler(config, db=db)
    stop = threading.Event()
    stopping = {"sig": None}

    def on_signal(signum, _frame) -> None:
        # Only set a flag here: the main loop below stops the scheduler, so a signal at any
        # moment (even during start-up) stops the service cleanly.
        if stopping["sig"] is None:
            stopping["sig"] = signal.Signals(signum).name
            stop.set()

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    log.info("service started: %d job(s), config %s, store %s", len(config.jobs), config.path,
             config.db or db)
    sched.start()
    while not stop.wait(timeout=1.0):
        pass
    log.info("%s received: stopping after the running job", stopping["sig"])
    sched.shutdown(wait=True)
    log.info("service stopped (%s)", stopping["sig"])
    return 0
