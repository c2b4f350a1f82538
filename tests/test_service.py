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

from wxops.cli import cli
from wxops.service import run_job
from wxops.service_config import load_service_config
from wxops.weather.hindcast_forecast import hindcast_as_forecast
from wxops.weather.store import Store

REPO = Path(__file__).resolve().parents[1]


def _serve(
    cfg: Path,
    db: Path,
    driver: Path | None = None,
    extra_env: dict | None = None,
    log: Path | None = None,
    output: int = subprocess.PIPE,
) -> subprocess.Popen:
    """``wxops --db DB serve --config CFG`` in a child process (the real service, its own pid).

    ``driver``: a script run instead of ``-m wxops.cli`` (the kill driver); ``output``: where its
    stdout and stderr go (``subprocess.DEVNULL`` for a long run nobody reads).
    """
    head = [sys.executable, str(driver)] if driver else [sys.executable, "-m", "wxops.cli"]
    cmd = [*head, "--db", str(db), "serve", "--config", str(cfg)] + (
        ["--log-file", str(log)] if log else []
    )
    return subprocess.Popen(
        cmd,
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO), **(extra_env or {})},
        stdout=output,
        stderr=output,
        text=True,
    )


def _nora10(real_data: Path) -> pd.DataFrame:
    raw = pd.read_csv(
        real_data / "nora10" / "NORA_test.txt",
        sep=r"\s+",
        skiprows=4,
        header=None,
        usecols=[0, 1, 2, 3, 8, 16, 17],
        names=["y", "m", "d", "h", "wind_speed", "hs", "tp"],
    )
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


def _setup(
    tmp: Path,
    real_data: Path,
    *,
    planned: pd.Timestamp,
    interval: float | None = None,
    extra_job: str = "",
    settle_s: float = 0,
) -> Path:
    (tmp / "incoming").mkdir()
    (tmp / "ops").mkdir()
    (tmp / "ops" / "lift.toml").write_text(
        f'name = "spool lift"\nt_pop_h = 12\nt_c_h = 6\nplanned_start = "{planned.isoformat()}"\n'
        '[limits.hs]\nop_lim = 2.5\nalpha = "os-h101-4-1"\n[limits.wind_speed]\nop_lim = 15\nalpha = 0.85\n'
    )
    sched = f"interval_s = {interval}\nrun_at_start = true" if interval else 'cron = "0 18 * * *"'
    cfg = tmp / "service.toml"
    cfg.write_text(
        f'settle_s = {settle_s}\n[[job]]\nname = "nightly"\n{sched}\nsite = "field"\n'
        'ingest = { glob = "incoming/*.csv", kind = "forecast", dataset = "met" }\n'
        'operations = ["ops/lift.toml"]\noutput_dir = "out"\n' + extra_job
    )
    return cfg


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
    res = CliRunner().invoke(
        cli, ["--db", str(db), "history", "--job", "nightly", "--format", "json"]
    )
    rows = json.loads(res.output)
    assert res.exit_code == 0 and len(rows) == 2 and rows[0]["decision"] == "NO-GO"
    assert rows[0]["earliest_go"] == "2030-01-11T03:00:00Z"


def _with_a_failing_job(tmp_path: Path, real_data: Path) -> tuple[pd.DataFrame, pd.Timestamp, Path]:
    """The set-up of :func:`_setup` with its job every second, on a forecast issued an hour ago,
    beside a job ``broken`` that fails every second (its output folder is a file).

    Returns the NORA10 series, the issue time and the config file.
    """
    h = _nora10(real_data)
    issued = pd.Timestamp.now(tz="UTC").floor("h") - pd.Timedelta(hours=1)
    (tmp_path / "blocker").write_text("a file where the failing job's output folder should be")
    broken = (
        '[[job]]\nname = "broken"\ninterval_s = 1\nrun_at_start = true\nsite = "field"\n'
        'operations = ["ops/lift.toml"]\noutput_dir = "blocker"\n'
    )
    cfg = _setup(
        tmp_path, real_data, planned=issued + pd.Timedelta(hours=12), interval=1, extra_job=broken
    )
    _forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
    return h, issued, cfg


@pytest.mark.slow
def test_real_service_subprocess(tmp_path, real_data):
    h, issued_a, cfg = _with_a_failing_job(tmp_path, real_data)
    db, log = tmp_path / "w.duckdb", tmp_path / "service.log"
    proc = _serve(cfg, db, log=log)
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
        assert wait_for(lambda: issued_now() == issued_b.strftime("%Y-%m-%dT%H:%M:%SZ")), (
            "b never decided"
        )
        n_lines = len(log.read_text().splitlines())
        assert wait_for(lambda: log.read_text().count("job nightly: done") >= 4), "too few cycles"
    finally:
        proc.send_signal(signal.SIGTERM)
        _stdout, stderr = proc.communicate(timeout=30)
    assert proc.returncode == 0, stderr
    assert "SIGTERM received: stopping after the running job" in stderr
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


def test_scheduler_policy_and_triggers(tmp_path, real_data):
    cfg = _setup(
        tmp_path,
        real_data,
        planned=pd.Timestamp("2030-01-01T00:00Z"),
        extra_job='[[job]]\nname = "fast"\ninterval_s = 600\nsite = "field"\n'
        'operations = ["ops/lift.toml"]\noutput_dir = "out2"\nmisfire_grace_s = 60\n',
    )
    from wxops.service import build_scheduler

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


def test_run_is_all_or_nothing(tmp_path):
    from wxops.service_store import record_run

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


def test_run_job_cli_and_history_runs(tmp_path, real_data):
    h = _nora10(real_data)
    issued = pd.Timestamp("2030-01-10T12:00Z")
    cfg = _setup(tmp_path, real_data, planned=issued + pd.Timedelta(hours=15))
    _forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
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


@pytest.mark.slow
def test_sigint_stops_idle_service(tmp_path, real_data):
    cfg = _setup(
        tmp_path, real_data, planned=pd.Timestamp("2030-01-01T00:00Z")
    )  # cron: never due here
    proc = _serve(cfg, tmp_path / "w.duckdb")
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


_KILL_DRIVER = r'''
"""Run the wxops CLI with the store's connection wrapped: after the first statement matching
$WXOPS_KILL_AT, touch $WXOPS_KILL_MARKER and hang ($WXOPS_HANG_S, default 120 s), so the test can
kill -9 (or SIGTERM) the process there."""
import os, re, sys, time
from pathlib import Path
from wxops.weather import store as st

pattern, marker = re.compile(os.environ["WXOPS_KILL_AT"]), Path(os.environ["WXOPS_KILL_MARKER"])
hang_s = float(os.environ.get("WXOPS_HANG_S", "120"))


class Con:
    def __init__(self, con):
        self._con = con

    def __getattr__(self, k):
        return getattr(self._con, k)

    def execute(self, sql, *a, **k):
        r = self._con.execute(sql, *a, **k)
        if pattern.search(sql) and not marker.exists():
            marker.write_text("here")
            time.sleep(hang_s)
        return r


_init = st.Store.__init__


def init(self, *a, **k):
    _init(self, *a, **k)
    self.con = Con(self.con)


st.Store.__init__ = init
from wxops.cli import main
sys.argv = ["wxops", *sys.argv[1:]]
main()
'''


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
    h = _nora10(real_data)
    issued = pd.Timestamp("2030-01-10T12:00Z")
    cfg = _setup(tmp_path, real_data, planned=issued + pd.Timedelta(hours=12))
    _forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
    db, marker = tmp_path / "w.duckdb", tmp_path / "killed_here"
    (tmp_path / "driver.py").write_text(_KILL_DRIVER)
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


def _record(db: Path, job: str, started: str) -> None:
    from wxops.service_store import record_run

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


def test_missed_runs_after_a_restart(tmp_path, real_data):
    from wxops.service import missed_runs

    cfg = _setup(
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
    cfg = _setup(tmp_path, real_data, planned=pd.Timestamp("2030-01-01T00:00Z"))
    cfg.write_text(
        cfg.read_text().replace('cron = "0 18 * * *"', f'cron = "{fire.minute} {fire.hour} * * *"')
    )
    db = tmp_path / "w.duckdb"
    _record(db, "nightly", str(fire - pd.Timedelta(days=1)))  # the last run was the day before
    proc = _serve(cfg, db)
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
    h = _nora10(real_data)
    issued = pd.Timestamp.now(tz="UTC").floor("h") - pd.Timedelta(hours=1)
    cfg = _setup(tmp_path, real_data, planned=issued + pd.Timedelta(hours=12), interval=3600)
    _forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
    db, marker = tmp_path / "w.duckdb", tmp_path / "inside"
    (tmp_path / "driver.py").write_text(_KILL_DRIVER)
    kill = {
        "WXOPS_KILL_AT": r"INSERT INTO decisions",
        "WXOPS_KILL_MARKER": str(marker),
        "WXOPS_HANG_S": "1",
    }
    proc = _serve(cfg, db, driver=tmp_path / "driver.py", extra_env=kill)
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


def test_unwritable_log_file_is_an_error_before_start(tmp_path, real_data):
    cfg = _setup(tmp_path, real_data, planned=pd.Timestamp("2030-01-01T00:00Z"))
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
