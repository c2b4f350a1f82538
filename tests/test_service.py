"""The scheduler service: config validation, run-job and its records, the scheduler's policy.

The real service as a subprocess (signals, kill -9, missed runs): test_service_process.py.
"""

from __future__ import annotations

import json

import pandas as pd
import pytest
from click.testing import CliRunner
from service_helpers import forecast_file, nora10, service_setup

from wxops.cli import cli
from wxops.service.config import load_service_config
from wxops.service.job import run_job
from wxops.weather.store import Store


def test_config_errors_listed_before_start(tmp_path):
    (tmp_path / "no_tpop.toml").write_text('name = "a"\n[limits.hs]\nop_lim = 2.0\n')
    (tmp_path / "range.toml").write_text(
        'name = "b"\nt_pop_h = 30\n[limits.hs]\nop_lim = 2.0\nalpha = "os-h101-4-5"\n'
    )
    cfg = tmp_path / "service.toml"
    cfg.write_text(
        '[[job]]\nname = "nightly"\ncron = "0 25 * * *"\nsite = "field"\ncolour = "red"\n'
        'operations = ["no_tpop.toml", "range.toml"]\noutput_dir = "out"\n'
    )
    res = CliRunner().invoke(
        cli, ["--db", str(tmp_path / "w.duckdb"), "serve", "--config", str(cfg)]
    )
    assert res.exit_code == 1
    msg = res.output
    assert msg.startswith("error: 4 problems in service config")
    assert "job[0] ('nightly').colour: unknown field" in msg
    assert "job[0] ('nightly').cron: bad cron expression '0 25 * * *'" in msg
    assert "\n  job[0] ('nightly').operations[0] (no_tpop.toml): t_pop_h: missing" in msg
    assert (
        "\n  job[0] ('nightly').operations[1] (range.toml): limits.hs.alpha: outside the alpha table's range"
        in msg
    )
    assert len(msg.strip().splitlines()) == 5  # the header and one line per problem
    assert not (tmp_path / "w.duckdb").exists()  # nothing started
    cfg.write_text(
        '[[job]]\nname = "x"\ninterval_s = 5\ncron = "* * * * *"\nsite = "s"\n'
        'operations = ["missing.toml"]\noutput_dir = "o"\n'
    )
    res = CliRunner().invoke(
        cli, ["--db", str(tmp_path / "w.duckdb"), "run-job", "x", "--config", str(cfg)]
    )
    assert res.exit_code == 1 and "exactly one of cron" in res.output and "not found" in res.output


def test_example_config_and_help(repo_root):
    cfg = load_service_config(repo_root / "data" / "examples" / "service.toml")
    assert [j.name for j in cfg.jobs] == ["nightly", "hourly-nrt"]
    assert cfg.jobs[0].cron == "0 18 * * *" and cfg.jobs[1].interval_s == 3600
    assert cfg.jobs[0].output_dir == (repo_root / "data" / "examples" / "out").resolve()
    for cmd in (
        ["serve"],
        ["run-job"],
        ["history"],
        ["gonogo"],
        ["forecasts"],
        ["alpha"],
        ["alpha", "fit"],
    ):
        r = CliRunner().invoke(cli, [*cmd, "--help"])
        assert r.exit_code == 0 and "Example" in r.output, cmd


def test_unwritable_log_file_is_an_error_before_start(tmp_path, real_data):
    cfg = service_setup(tmp_path, real_data, planned=pd.Timestamp("2030-01-01T00:00Z"))
    r = CliRunner().invoke(
        cli,
        [
            "--db",
            str(tmp_path / "w.duckdb"),
            "serve",
            "--config",
            str(cfg),
            "--log-file",
            str(tmp_path / "no" / "such" / "dir" / "x.log"),
        ],
    )
    assert (
        r.exit_code == 1
        and r.output.startswith("error: log file ")
        and "cannot open it for writing" in r.output
    )
    assert not (tmp_path / "w.duckdb").exists()


def test_run_job_ingests_once_decides_and_records(tmp_path, real_data):
    h = nora10(real_data)
    issued = pd.Timestamp("2030-01-10T12:00Z")
    cfg = service_setup(tmp_path, real_data, planned=issued + pd.Timedelta(hours=12))
    forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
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
    res = CliRunner().invoke(
        cli, ["--db", str(db), "history", "--job", "nightly", "--format", "json"]
    )
    rows = json.loads(res.output)
    assert res.exit_code == 0 and len(rows) == 2 and rows[0]["decision"] == "NO-GO"
    assert rows[0]["earliest_go"] == "2030-01-11T03:00:00Z"


def test_run_is_all_or_nothing(tmp_path):
    from wxops.service.store import record_run

    with Store(tmp_path / "w.duckdb") as s:
        good = {"decision": "GO", "now": "2030-01-01T00:00:00Z", "reason": "ok"}
        bad = {"decision": "MAYBE", "now": "2030-01-01T00:00:00Z"}  # violates the CHECK constraint
        with pytest.raises(Exception):
            record_run(
                s,
                job="j",
                site="s",
                trigger="manual",
                started_at=pd.Timestamp.now(tz="UTC"),
                status="ok",
                decisions=[("a", "a.toml", good), ("b", "b.toml", bad)],
            )
        assert s.one("SELECT count(*) FROM runs")[0] == 0
        assert s.one("SELECT count(*) FROM decisions")[0] == 0


@pytest.mark.slow
def test_run_job_cli_and_history_runs(tmp_path, real_data):
    h = nora10(real_data)
    issued = pd.Timestamp("2030-01-10T12:00Z")
    cfg = service_setup(tmp_path, real_data, planned=issued + pd.Timedelta(hours=15))
    forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
    db = str(tmp_path / "w.duckdb")
    r = CliRunner().invoke(
        cli,
        [
            "--db",
            db,
            "run-job",
            "nightly",
            "--config",
            str(cfg),
            "--now",
            "2030-01-10T13:00Z",
            "--format",
            "json",
        ],
    )
    assert r.exit_code == 0, r.output
    d = json.loads(r.output[r.output.index("[") :])
    assert d[0]["decision"] == "GO" and d[0]["planned_start"] == "2030-01-11T03:00:00Z"
    r = CliRunner().invoke(cli, ["--db", db, "history", "--runs", "--format", "json"])
    runs = json.loads(r.output)
    assert len(runs) == 1 and runs[0]["status"] == "ok" and runs[0]["n_decisions"] == 1
    r = CliRunner().invoke(cli, ["--db", db, "run-job", "nope", "--config", str(cfg)])
    assert r.exit_code == 1 and "no job named 'nope'" in r.output


def test_scheduler_policy_and_triggers(tmp_path, real_data):
    cfg = service_setup(
        tmp_path,
        real_data,
        planned=pd.Timestamp("2030-01-01T00:00Z"),
        extra_job='[[job]]\nname = "fast"\ninterval_s = 600\nsite = "field"\n'
        'operations = ["ops/lift.toml"]\noutput_dir = "out2"\nmisfire_grace_s = 60\n',
    )
    from wxops.service.scheduler import build_scheduler

    sched = build_scheduler(load_service_config(cfg), db=tmp_path / "w.duckdb")
    jobs = {j.id: j for j in sched.get_jobs()}
    assert set(jobs) == {"nightly", "fast"}
    for j in jobs.values():
        assert j.max_instances == 1 and j.coalesce is True
    assert jobs["nightly"].misfire_grace_time == 3600 and jobs["fast"].misfire_grace_time == 60
    assert str(jobs["nightly"].trigger).startswith("cron[") and "hour='18'" in str(
        jobs["nightly"].trigger
    )
    assert jobs["fast"].trigger.interval.total_seconds() == 600
