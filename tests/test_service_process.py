"""The REAL scheduler service as a subprocess: runs, signals (SIGINT, SIGTERM mid-job), kill -9
mid-job, and the runs missed while it was down (which ones, and caught up by the real service).

Config, run-job and the scheduler's policy in-process: test_service.py.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from service_helpers import (
    KILL_DRIVER,
    REPO,
    forecast_file,
    nora10,
    serve,
    service_setup,
    with_a_failing_job,
)

from wxops.service.config import load_service_config
from wxops.service.job import run_job
from wxops.weather.store import Store


def _record(db: Path, job: str, started: str) -> None:
    from wxops.service.store import record_run

    with Store(db) as s:
        record_run(
            s,
            job=job,
            site="field",
            trigger="schedule",
            started_at=pd.Timestamp(started),
            status="ok",
            decisions=[],
        )


@pytest.mark.slow
def test_real_service_subprocess(tmp_path, real_data):
    h, issued_a, cfg = with_a_failing_job(tmp_path, real_data)
    db, log = tmp_path / "w.duckdb", tmp_path / "service.log"
    proc = serve(cfg, db, log=log)
    out_json = tmp_path / "out" / "spool_lift.json"
    try:

        def wait_for(cond, timeout=20.0):
            t0 = time.monotonic()
            while time.monotonic() - t0 < timeout:
                if cond():
                    return True
                time.sleep(0.1)
            return False

        def issued_now():
            try:
                return json.loads(out_json.read_text())["issued"]
            except (OSError, ValueError):
                return None

        assert wait_for(lambda: issued_now() is not None), "first report never appeared"
        assert issued_now() == issued_a.strftime("%Y-%m-%dT%H:%M:%SZ")
        # a newer issue dropped in (3 h later in the hindcast, 1 h later on the clock)
        issued_b = issued_a + pd.Timedelta(hours=1)
        forecast_file(h, "1979-12-15T15:00Z", issued_b, tmp_path / "incoming" / "b.csv")
        assert wait_for(lambda: issued_now() == issued_b.strftime("%Y-%m-%dT%H:%M:%SZ")), (
            "b never decided"
        )
        n_lines = len(log.read_text().splitlines())
        assert wait_for(lambda: log.read_text().count("job nightly: done") >= 4), "too few cycles"
    finally:
        proc.send_signal(signal.SIGTERM)
        _stdout, stderr = proc.communicate(timeout=30)
    assert proc.returncode == 0, stderr
    assert "SIGTERM received: stopping (a running job ends at its next step, within 6 s)" in stderr
    assert "service stopped (SIGTERM)" in stderr
    assert (
        "job broken failed: FileExistsError" in stderr
    )  # logged with its error; service carried on
    assert n_lines > 0 and "INFO wxops.service: job nightly: start (schedule)" in log.read_text()
    with Store(db, read_only=True) as s:
        runs = s.con.execute("SELECT job, status, error FROM runs ORDER BY run_id").df()
        dec = s.con.execute(
            "SELECT issued, decision, earliest_go FROM decisions ORDER BY run_id"
        ).df()
        files = s.con.execute("SELECT path, status FROM ingested_files ORDER BY path").df()
    ok = runs[runs["job"] == "nightly"]
    assert len(ok) >= 4 and (ok["status"] == "ok").all()
    bad = runs[runs["job"] == "broken"]
    assert (
        len(bad) >= 1
        and (bad["status"] == "failed").all()
        and bad["error"].str.contains("FileExistsError").all()
    )
    assert [Path(p).name for p in files["path"]] == ["a.csv", "b.csv"]  # each file ingested once
    assert (files["status"] == "ingested").all()
    assert set(dec["decision"]) == {"NO-GO"}
    iss = pd.to_datetime(dec["issued"]).dt.tz_localize("UTC")
    assert iss.iloc[0] == issued_a and iss.iloc[-1] == issued_b
    # issue a (hindcast 1979-12-15 12:00): earliest GO 15 h after its issue (hindcast 12-16 03:00)
    first_go = pd.Timestamp(dec["earliest_go"].iloc[0]).tz_localize("UTC")
    assert first_go == issued_a + pd.Timedelta(hours=15)


@pytest.mark.slow
def test_sigint_stops_idle_service(tmp_path, real_data):
    cfg = service_setup(
        tmp_path, real_data, planned=pd.Timestamp("2030-01-01T00:00Z")
    )  # cron: never due here
    proc = serve(cfg, tmp_path / "w.duckdb")
    try:
        line = ""
        t0 = time.monotonic()
        while "service started" not in line and time.monotonic() - t0 < 20:
            line = proc.stderr.readline()
        assert "service started: 1 job(s)" in line
        assert re.match(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ INFO wxops.service: ", line)
    finally:
        proc.send_signal(signal.SIGINT)
        _, rest = proc.communicate(timeout=20)
    assert proc.returncode == 0
    assert "SIGINT received" in rest and "service stopped (SIGINT)" in rest


@pytest.mark.slow
def test_sigusr1_logs_the_status_and_sigquit_stops_like_sigterm(tmp_path, real_data):
    """SIGUSR1 logs one status line per job and the service goes on; SIGQUIT stops it as SIGTERM
    does (exit 0, no core dump)."""
    cfg = service_setup(tmp_path, real_data, planned=pd.Timestamp("2030-01-01T00:00Z"))
    proc = serve(cfg, tmp_path / "w.duckdb")
    try:
        line, t0 = "", time.monotonic()
        while "service started" not in line and time.monotonic() - t0 < 20:
            line = proc.stderr.readline()
        proc.send_signal(signal.SIGUSR1)
        while "status: job" not in line and time.monotonic() - t0 < 20:
            line = proc.stderr.readline()
        assert re.search(r"status: job nightly next run \d{4}-\d\d-\d\dT18:00:00Z", line), line
        assert proc.poll() is None  # still serving
    finally:
        proc.send_signal(signal.SIGQUIT)
        _, rest = proc.communicate(timeout=20)
    assert proc.returncode == 0, rest
    assert "SIGQUIT received" in rest and "service stopped (SIGQUIT)" in rest


@pytest.mark.slow
@pytest.mark.parametrize(
    "kill_at, committed_samples, remembered",
    [
        (r"INSERT INTO samples", False, False),  # mid-ingest: inside the ingest transaction
        (
            r"INSERT OR REPLACE INTO ingested_files",
            True,
            False,
        ),  # ingest committed, file not yet remembered
        (r"INSERT INTO decisions", True, True),  # mid-record: runs row written, transaction open
    ],
)
def test_kill_9_mid_job_leaves_the_store_consistent(
    tmp_path, real_data, kill_at, committed_samples, remembered
):
    h = nora10(real_data)
    issued = pd.Timestamp("2030-01-10T12:00Z")
    cfg = service_setup(tmp_path, real_data, planned=issued + pd.Timedelta(hours=12))
    forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
    db, marker = tmp_path / "w.duckdb", tmp_path / "killed_here"
    (tmp_path / "driver.py").write_text(KILL_DRIVER)
    env = {
        **os.environ,
        "PYTHONPATH": str(REPO),
        "WXOPS_KILL_AT": kill_at,
        "WXOPS_KILL_MARKER": str(marker),
    }
    proc = subprocess.Popen(
        [
            sys.executable,
            str(tmp_path / "driver.py"),
            "--db",
            str(db),
            "run-job",
            "nightly",
            "--config",
            str(cfg),
            "--now",
            "2030-01-10T14:00Z",
        ],
        cwd=REPO,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        t0 = time.monotonic()
        while not marker.exists() and proc.poll() is None and time.monotonic() - t0 < 30:
            time.sleep(0.05)
        assert marker.exists(), (
            f"never reached {kill_at!r}: {proc.stderr.read() if proc.poll() is not None else ''}"
        )
    finally:
        proc.kill()  # SIGKILL: no handler, no rollback, no close
        proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL
    with Store(db, read_only=True) as s:  # the store opens (DuckDB replays its WAL)
        assert s.one("SELECT count(*) FROM runs")[0] == 0  # the run is recorded whole or not at all
        assert s.one("SELECT count(*) FROM decisions")[0] == 0
        assert s.one("SELECT count(*) FROM ingested_files")[0] == int(remembered)
        n_issues = s.one("SELECT count(*) FROM datasets WHERE kind = 'forecast'")[0]
        assert n_issues == int(committed_samples)  # ingest is one transaction: all or nothing
        assert s.one("SELECT count(DISTINCT dataset_id) FROM samples")[0] == int(committed_samples)
    r = run_job(
        load_service_config(cfg), "nightly", db=db, now="2030-01-10T14:00Z"
    )  # the re-run succeeds
    assert r.status == "ok", r.error
    # a file ingested but not remembered is read again: the ingest sees its sha256 and changes nothing
    assert [f["status"] for f in r.files] == (
        [] if remembered else ["unchanged" if committed_samples else "ingested"]
    )
    assert (
        r.decisions[0]["decision"] == "NO-GO"
        and r.decisions[0]["earliest_go"] == "2030-01-11T03:00:00Z"
    )
    with Store(db, read_only=True) as s:
        assert s.one("SELECT count(*), min(status) FROM runs") == (1, "ok")
        assert s.one("SELECT count(*) FROM decisions")[0] == 1
        assert len(s.forecast_issues("field")) == 1


def test_missed_runs_after_a_restart(tmp_path, real_data):
    from wxops.service.scheduler import missed_runs

    cfg = service_setup(
        tmp_path,
        real_data,
        planned=pd.Timestamp("2030-01-01T00:00Z"),  # nightly: cron 0 18 * * *
        extra_job='[[job]]\nname = "fast"\ninterval_s = 600\nsite = "field"\n'
        'operations = ["ops/lift.toml"]\noutput_dir = "out2"\n',
    )
    config, db = load_service_config(cfg), tmp_path / "w.duckdb"
    now = pd.Timestamp("2030-01-10T18:40Z")
    assert missed_runs(config, db=db, now=now) == {}  # no store yet: nothing was missed
    _record(db, "nightly", "2030-01-09T18:00:02Z")  # yesterday's run; today's 18:00 was missed
    _record(
        db, "fast", "2030-01-01T00:00Z"
    )  # interval jobs have no wall-clock schedule: never caught up
    assert missed_runs(config, db=db, now=now) == {"nightly": pd.Timestamp("2030-01-10T18:00Z")}
    assert missed_runs(config, db=db, now="2030-01-10T19:00Z") == {
        "nightly": pd.Timestamp("2030-01-10T18:00Z")
    }
    assert missed_runs(config, db=db, now="2030-01-10T19:00:01Z") == {}  # 3600 s grace exceeded
    assert missed_runs(config, db=db, now="2030-01-10T17:59Z") == {}  # yesterday's 18:00 ran
    _record(db, "nightly", "2030-01-10T18:30Z")  # e.g. a manual run-job after the missed time
    assert missed_runs(config, db=db, now=now) == {}


@pytest.mark.slow
def test_real_service_catches_up_a_run_missed_while_down(tmp_path, real_data):
    fire = pd.Timestamp.now(tz="UTC").floor("min") - pd.Timedelta(minutes=5)
    cfg = service_setup(tmp_path, real_data, planned=pd.Timestamp("2030-01-01T00:00Z"))
    cfg.write_text(
        cfg.read_text().replace('cron = "0 18 * * *"', f'cron = "{fire.minute} {fire.hour} * * *"')
    )
    db = tmp_path / "w.duckdb"
    _record(db, "nightly", str(fire - pd.Timedelta(days=1)))  # the last run was the day before
    proc = serve(cfg, db)
    try:
        lines = []
        t0 = time.monotonic()
        while not any("job nightly: done" in x for x in lines) and time.monotonic() - t0 < 30:
            lines.append(proc.stderr.readline())
    finally:
        proc.send_signal(signal.SIGTERM)
        _, rest = proc.communicate(timeout=30)
    log_text = "".join(lines) + rest
    assert proc.returncode == 0, log_text
    assert (
        f"the run scheduled at {fire:%Y-%m-%dT%H:%M:%SZ} was missed while the service was down"
        in log_text
    )
    assert "job nightly: start (catch-up)" in log_text
    with Store(db, read_only=True) as s:
        rows = s.con.execute("SELECT trigger, status FROM runs ORDER BY run_id").fetchall()
    # the catch-up ran once (no forecast in the store: the decision is NO-GO "cannot decide", the run ok)
    assert rows == [("schedule", "ok"), ("catch-up", "ok")]


@pytest.mark.slow
def test_sigterm_mid_job_waits_for_the_run_to_finish(tmp_path, real_data):
    h = nora10(real_data)
    issued = pd.Timestamp.now(tz="UTC").floor("h") - pd.Timedelta(hours=1)
    cfg = service_setup(tmp_path, real_data, planned=issued + pd.Timedelta(hours=12), interval=3600)
    forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
    db, marker = tmp_path / "w.duckdb", tmp_path / "inside"
    (tmp_path / "driver.py").write_text(KILL_DRIVER)
    kill = {
        "WXOPS_KILL_AT": r"INSERT INTO decisions",
        "WXOPS_KILL_MARKER": str(marker),
        "WXOPS_HANG_S": "1",
    }
    proc = serve(cfg, db, driver=tmp_path / "driver.py", extra_env=kill)
    try:
        t0 = time.monotonic()
        while not marker.exists() and proc.poll() is None and time.monotonic() - t0 < 30:
            time.sleep(0.05)
        assert marker.exists(), "the job never reached its decisions"
    finally:
        proc.send_signal(signal.SIGTERM)  # while the run's transaction is open
        _, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert (
        err.index("SIGTERM received")
        < err.index("job nightly: done, run 1")
        < err.index("service stopped")
    )
    with Store(db, read_only=True) as s:  # the running job finished and was recorded whole
        assert s.one("SELECT count(*), min(status), min(trigger) FROM runs") == (
            1,
            "ok",
            "schedule",
        )
        assert s.one("SELECT count(*) FROM decisions")[0] == 1
    assert json.loads((tmp_path / "out" / "spool_lift.json").read_text())["decision"] == "NO-GO"


@pytest.mark.parametrize(
    ("stuck_at", "committed_samples", "remembered"),
    [
        # stuck inside the ingest transaction
        pytest.param(r"INSERT INTO samples", False, False, marks=pytest.mark.slow),
        # stuck inside the record's transaction
        pytest.param(r"INSERT INTO decisions", True, True, marks=pytest.mark.slow),
    ],
)
def test_sigterm_stops_within_10_s_even_with_a_job_stuck_mid_transaction(
    tmp_path, real_data, stuck_at, committed_samples, remembered
):
    """A job stuck for 120 s inside a write (the kill driver's hang): SIGTERM still stops the
    service within 10 s (STOP_TIMEOUT_S = 6 s, then exit without the job), exit 0, and the store
    holds what was committed before: no run, no decision, the ingest all or nothing. A later run
    succeeds."""
    from wxops.service.scheduler import STOP_TIMEOUT_S

    h = nora10(real_data)
    issued = pd.Timestamp.now(tz="UTC").floor("h") - pd.Timedelta(hours=1)
    cfg = service_setup(tmp_path, real_data, planned=issued + pd.Timedelta(hours=12), interval=3600)
    forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
    db, marker = tmp_path / "w.duckdb", tmp_path / "inside"
    (tmp_path / "driver.py").write_text(KILL_DRIVER)
    kill = {"WXOPS_KILL_AT": stuck_at, "WXOPS_KILL_MARKER": str(marker), "WXOPS_HANG_S": "120"}
    proc = serve(cfg, db, driver=tmp_path / "driver.py", extra_env=kill)
    try:
        t0 = time.monotonic()
        while not marker.exists() and proc.poll() is None and time.monotonic() - t0 < 30:
            time.sleep(0.05)
        assert marker.exists(), "the job never got stuck"
        t_sig = time.monotonic()
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
        stop_s = time.monotonic() - t_sig
    finally:
        if proc.poll() is None:
            proc.kill()
    print(f"SIGTERM with a job stuck at {stuck_at!r}: stopped in {stop_s:.2f} s")
    assert proc.returncode == 0, err
    assert STOP_TIMEOUT_S <= stop_s < 10.0
    assert "job nightly did not reach a step within 6 s: stopping without it" in err
    assert err.count("service stopped (SIGTERM)") == 1
    with Store(db, read_only=True) as s:
        assert s.one("SELECT count(*) FROM runs")[0] == 0
        assert s.one("SELECT count(*) FROM decisions")[0] == 0
        assert s.one("SELECT count(*) FROM ingested_files")[0] == int(remembered)
        assert s.one("SELECT count(DISTINCT dataset_id) FROM samples")[0] == int(committed_samples)
    r = run_job(load_service_config(cfg), "nightly", db=db)
    assert r.status == "ok", r.error
    with Store(db, read_only=True) as s:
        assert s.one("SELECT count(*), min(status) FROM runs") == (1, "ok")
        assert len(s.forecast_issues("field")) == 1


@pytest.mark.slow
def test_sigterm_between_steps_ends_the_run_at_its_next_step(tmp_path, real_data):
    """A job slowed (2 s) at its decision inputs: SIGTERM there ends the run at its next step
    (before deciding the operation), before the hard stop; the run is not recorded, its ingest
    is; exit 0."""
    h = nora10(real_data)
    issued = pd.Timestamp.now(tz="UTC").floor("h") - pd.Timedelta(hours=1)
    cfg = service_setup(tmp_path, real_data, planned=issued + pd.Timedelta(hours=12), interval=3600)
    forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
    db, marker = tmp_path / "w.duckdb", tmp_path / "inside"
    (tmp_path / "driver.py").write_text(KILL_DRIVER)
    slow = {
        "WXOPS_KILL_AT": r"SELECT dataset_id, member FROM datasets",
        "WXOPS_KILL_MARKER": str(marker),
    }
    proc = serve(cfg, db, driver=tmp_path / "driver.py", extra_env={**slow, "WXOPS_HANG_S": "2"})
    try:
        t0 = time.monotonic()
        while not marker.exists() and proc.poll() is None and time.monotonic() - t0 < 30:
            time.sleep(0.05)
        assert marker.exists()
        t_sig = time.monotonic()
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
        stop_s = time.monotonic() - t_sig
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert "did not reach a step" not in err  # the job's own stop, before the hard one
    assert "job nightly: the service is stopping: run ended before deciding spool lift" in err
    assert stop_s < 10.0, err
    with Store(db, read_only=True) as s:
        assert s.one("SELECT count(*) FROM runs")[0] == 0
        assert s.one("SELECT count(*), min(status) FROM ingested_files") == (1, "ingested")
