"""The scheduler service: config validation, run-job, and the REAL service as a subprocess."""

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
from click.testing import CliRunner

from weather.hindcast_forecast import hindcast_as_forecast
from weather.store import Store
from wxops.cli import cli
from wxops.service import run_job
from wxops.service_config import load_service_config

REPO = Path(__file__).resolve().parents[1]


def _nora10(real_data: Path) -> pd.DataFrame:
    raw = pd.read_csv(real_data / "nora10" / "NORA_test.txt", sep=r"\s+", skiprows=4, header=None,
                      usecols=[0, 1, 2, 3, 8, 16, 17], names=["y", "m", "d", "h", "wind_speed", "hs", "tp"])
    t = pd.to_datetime(dict(year=raw.y, month=raw.m, day=raw.d, hour=raw.h), utc=True)
    return raw[["hs", "tp", "wind_speed"]].set_index(pd.DatetimeIndex(t, name="time"))


def _forecast_file(h: pd.DataFrame, hind_issue: str, issued: pd.Timestamp, path: Path) -> Path:
    """A NORA10 slice issued at ``hind_issue``, re-stamped so that it is issued at ``issued``."""
    fc = hindcast_as_forecast(h, [hind_issue], horizon_h=84)
    shift = issued - pd.Timestamp(hind_issue)
    fc["time"] = fc["time"] + shift
    fc["issued"] = fc["issued"] + shift
    fc.to_csv(path, index=False)
    return path


def _setup(tmp: Path, real_data: Path, *, planned: pd.Timestamp, interval: float | None = None,
           extra_job: str = "") -> Path:
    (tmp / "incoming").mkdir()
    (tmp / "ops").mkdir()
    (tmp / "ops" / "lift.toml").write_text(
        f'name = "spool lift"\nt_pop_h = 12\nt_c_h = 6\nplanned_start = "{planned.isoformat()}"\n'
        '[limits.hs]\nop_lim = 2.5\nalpha = "os-h101-4-1"\n[limits.wind_speed]\nop_lim = 15\nalpha = 0.85\n')
    sched = f"interval_s = {interval}\nrun_at_start = true" if interval else 'cron = "0 18 * * *"'
    cfg = tmp / "service.toml"
    cfg.write_text(f'[[job]]\nname = "nightly"\n{sched}\nsite = "field"\n'
                   'ingest = { glob = "incoming/*.csv", kind = "forecast", dataset = "met" }\n'
                   'operations = ["ops/lift.toml"]\noutput_dir = "out"\n' + extra_job)
    return cfg


def test_config_errors_listed_before_start(tmp_path):
    (tmp_path / "no_tpop.toml").write_text('name = "a"\n[limits.hs]\nop_lim = 2.0\n')
    (tmp_path / "range.toml").write_text('name = "b"\nt_pop_h = 30\n[limits.hs]\nop_lim = 2.0\n'
                                         'alpha = "os-h101-4-5"\n')
    cfg = tmp_path / "service.toml"
    cfg.write_text('[[job]]\nname = "nightly"\ncron = "0 25 * * *"\nsite = "field"\ncolour = "red"\n'
                   'operations = ["no_tpop.toml", "range.toml"]\noutput_dir = "out"\n')
    res = CliRunner().invoke(cli, ["--db", str(tmp_path / "w.duckdb"), "serve", "--config", str(cfg)])
    assert res.exit_code == 1
    msg = res.output
    assert msg.startswith("error: 4 problems in service config")
    assert "job[0] ('nightly').colour: unknown job field" in msg
    assert "job[0] ('nightly').cron: bad cron expression '0 25 * * *'" in msg
    assert "operations[0]" in msg and "t_pop_h: missing" in msg
    assert "operations[1]" in msg and "outside the alpha table's range" in msg
    assert not (tmp_path / "w.duckdb").exists()  # nothing started
    cfg.write_text('[[job]]\nname = "x"\ninterval_s = 5\ncron = "* * * * *"\nsite = "s"\n'
                   'operations = ["missing.toml"]\noutput_dir = "o"\n')
    res = CliRunner().invoke(cli, ["--db", str(tmp_path / "w.duckdb"), "run-job", "x", "--config", str(cfg)])
    assert res.exit_code == 1 and "exactly one of cron" in res.output and "not found" in res.output


def test_run_job_ingests_once_decides_and_records(tmp_path, real_data):
    h = _nora10(real_data)
    issued = pd.Timestamp("2030-01-10T12:00Z")
    cfg = _setup(tmp_path, real_data, planned=issued + pd.Timedelta(hours=12))
    _forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
    config = load_service_config(cfg)
    db = tmp_path / "w.duckdb"
    now = issued + pd.Timedelta(hours=2)
    r1 = run_job(config, "nightly", db=db, now=now)
    assert r1.status == "ok" and [f["status"] for f in r1.files] == ["ingested"]
    d = r1.decisions[0]
    # NORA10 1979-12-16 00:00 Hs 2.2 m >= OP_WF 1.92 m; 03:00 .. 21:00 all below (18 h, both ends)
    assert d["decision"] == "NO-GO" and d["earliest_go"] == "2030-01-11T03:00:00Z"
    assert "hs forecast 2.2 m at 2030-01-11T00:00:00Z" in d["reason"]
    out = json.loads((tmp_path / "out" / "spool_lift.json").read_text())
    assert out == d
    assert "NO-GO" in (tmp_path / "out" / "spool_lift.html").read_text()
    r2 = run_job(config, "nightly", db=db, now=now)  # same file: not ingested again
    assert r2.status == "ok" and r2.files == []
    with Store(db, read_only=True) as s:
        assert s.one("SELECT count(*) FROM ingested_files")[0] == 1
        assert s.one("SELECT count(*), count(DISTINCT run_id) FROM decisions")[0] == 2
        assert s.one("SELECT list(status ORDER BY run_id) FROM runs")[0] == ["ok", "ok"]
    res = CliRunner().invoke(cli, ["--db", str(db), "history", "--job", "nightly", "--format", "json"])
    rows = json.loads(res.output)
    assert res.exit_code == 0 and len(rows) == 2 and rows[0]["decision"] == "NO-GO"
    assert rows[0]["earliest_go"] == "2030-01-11T03:00:00Z"


def test_real_service_subprocess(tmp_path, real_data):
    h = _nora10(real_data)
    issued_a = pd.Timestamp.now(tz="UTC").floor("h") - pd.Timedelta(hours=1)
    planned = issued_a + pd.Timedelta(hours=12)
    (tmp_path / "blocker").write_text("a file where a folder should be")
    broken = ('[[job]]\nname = "broken"\ninterval_s = 1\nrun_at_start = true\nsite = "field"\n'
              'operations = ["ops/lift.toml"]\noutput_dir = "blocker"\n')
    cfg = _setup(tmp_path, real_data, planned=planned, interval=1, extra_job=broken)
    _forecast_file(h, "1979-12-15T12:00Z", issued_a, tmp_path / "incoming" / "a.csv")
    db, log = tmp_path / "w.duckdb", tmp_path / "service.log"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.Popen([sys.executable, "-m", "wxops.cli", "--db", str(db), "serve", "--config",
                             str(cfg), "--log-file", str(log)], cwd=REPO, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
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
        _forecast_file(h, "1979-12-15T15:00Z", issued_b, tmp_path / "incoming" / "b.csv")
        assert wait_for(lambda: issued_now() == issued_b.strftime("%Y-%m-%dT%H:%M:%SZ")), "b never decided"
        n_lines = len(log.read_text().splitlines())
        assert wait_for(lambda: log.read_text().count("job nightly: done") >= 4), "too few cycles"
    finally:
        proc.send_signal(signal.SIGTERM)
        stdout, stderr = proc.communicate(timeout=30)
    assert proc.returncode == 0, stderr
    assert "SIGTERM received: stopping after the running job" in stderr
    assert "service stopped (SIGTERM)" in stderr
    assert "job broken failed: FileExistsError" in stderr  # logged with its error; service carried on
    assert n_lines > 0 and "INFO wxops.service: job nightly: start (schedule)" in log.read_text()
    with Store(db, read_only=True) as s:
        runs = s.con.execute("SELECT job, status, error FROM runs ORDER BY run_id").df()
        dec = s.con.execute("SELECT issued, decision, earliest_go FROM decisions ORDER BY run_id").df()
        files = s.con.execute("SELECT path, status FROM ingested_files ORDER BY path").df()
    ok = runs[runs["job"] == "nightly"]
    assert len(ok) >= 4 and (ok["status"] == "ok").all()
    bad = runs[runs["job"] == "broken"]
    assert len(bad) >= 1 and (bad["status"] == "failed").all() and bad["error"].str.contains("FileExistsError").all()
    assert [Path(p).name for p in files["path"]] == ["a.csv", "b.csv"]  # each file ingested once
    assert (files["status"] == "ingested").all()
    assert set(dec["decision"]) == {"NO-GO"}
    iss = pd.to_datetime(dec["issued"]).dt.tz_localize("UTC")
    assert iss.iloc[0] == issued_a and iss.iloc[-1] == issued_b
    # issue a (hindcast 1979-12-15 12:00): earliest GO 15 h after its issue (hindcast 12-16 03:00)
    first_go = pd.Timestamp(dec["earliest_go"].iloc[0]).tz_localize("UTC")
    assert first_go == issued_a + pd.Timedelta(hours=15)


def test_scheduler_policy_and_triggers(tmp_path, real_data):
    cfg = _setup(tmp_path, real_data, planned=pd.Timestamp("2030-01-01T00:00Z"),
                 extra_job='[[job]]\nname = "fast"\ninterval_s = 600\nsite = "field"\n'
                           'operations = ["ops/lift.toml"]\noutput_dir = "out2"\nmisfire_grace_s = 60\n')
    from wxops.service import build_scheduler

    sched = build_scheduler(load_service_config(cfg), db=tmp_path / "w.duckdb")
    jobs = {j.id: j for j in sched.get_jobs()}
    assert set(jobs) == {"nightly", "fast"}
    for j in jobs.values():
        assert j.max_instances == 1 and j.coalesce is True
    assert jobs["nightly"].misfire_grace_time == 3600 and jobs["fast"].misfire_grace_time == 60
    assert str(jobs["nightly"].trigger).startswith("cron[") and "hour='18'" in str(jobs["nightly"].trigger)
    assert jobs["fast"].trigger.interval.total_seconds() == 600


def test_run_is_all_or_nothing(tmp_path):
    from wxops.service_store import record_run

    with Store(tmp_path / "w.duckdb") as s:
        good = {"decision": "GO", "now": "2030-01-01T00:00:00Z", "reason": "ok"}
        bad = {"decision": "MAYBE", "now": "2030-01-01T00:00:00Z"}  # violates the CHECK constraint
        with pytest.raises(Exception):
            record_run(s, job="j", site="s", trigger="manual", started_at=pd.Timestamp.now(tz="UTC"),
                       status="ok", decisions=[("a", "a.toml", good), ("b", "b.toml", bad)])
        assert s.one("SELECT count(*) FROM runs")[0] == 0
        assert s.one("SELECT count(*) FROM decisions")[0] == 0


def test_run_job_cli_and_history_runs(tmp_path, real_data):
    h = _nora10(real_data)
    issued = pd.Timestamp("2030-01-10T12:00Z")
    cfg = _setup(tmp_path, real_data, planned=issued + pd.Timedelta(hours=15))
    _forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
    db = str(tmp_path / "w.duckdb")
    r = CliRunner().invoke(cli, ["--db", db, "run-job", "nightly", "--config", str(cfg), "--now",
                                 "2030-01-10T13:00Z", "--format", "json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.output[r.output.index("["):])
    assert d[0]["decision"] == "GO" and d[0]["planned_start"] == "2030-01-11T03:00:00Z"
    r = CliRunner().invoke(cli, ["--db", db, "history", "--runs", "--format", "json"])
    runs = json.loads(r.output)
    assert len(runs) == 1 and runs[0]["status"] == "ok" and runs[0]["n_decisions"] == 1
    r = CliRunner().invoke(cli, ["--db", db, "run-job", "nope", "--config", str(cfg)])
    assert r.exit_code == 1 and "no job named 'nope'" in r.output


def test_example_config_and_help(repo_root):
    cfg = load_service_config(repo_root / "data" / "examples" / "service.toml")
    assert [j.name for j in cfg.jobs] == ["nightly", "hourly-nrt"]
    assert cfg.jobs[0].cron == "0 18 * * *" and cfg.jobs[1].interval_s == 3600
    assert cfg.jobs[0].output_dir == (repo_root / "data" / "examples" / "out").resolve()
    for cmd in (["serve"], ["run-job"], ["history"], ["gonogo"], ["forecasts"], ["alpha"], ["alpha", "fit"]):
        r = CliRunner().invoke(cli, [*cmd, "--help"])
        assert r.exit_code == 0 and "Example" in r.output, cmd


def test_sigint_stops_idle_service(tmp_path, real_data):
    cfg = _setup(tmp_path, real_data, planned=pd.Timestamp("2030-01-01T00:00Z"))  # cron: never due here
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.Popen([sys.executable, "-m", "wxops.cli", "--db", str(tmp_path / "w.duckdb"), "serve",
                             "--config", str(cfg)], cwd=REPO, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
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
