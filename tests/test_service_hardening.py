"""The service cannot be turned against its host (issue 15): symlinks, paths, content leaks, signals, settling."""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import pandas as pd
import pytest
from click.testing import CliRunner
from service_helpers import forecast_file, nora10, serve, service_setup

from wxops.cli import cli
from wxops.service import run_job
from wxops.service_config import load_service_config
from wxops.service_files import (
    Candidate,
    output_path,
    redact,
    regular_files,
    settled,
    write_replace,
)
from wxops.weather.errors import ConfigError
from wxops.weather.store import Store

ISSUED = pd.Timestamp("2030-01-10T12:00Z")
NOW = ISSUED + pd.Timedelta(hours=2)


def _wait(cond, timeout: float = 30.0) -> bool:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if cond():
            return True
        time.sleep(0.05)
    return False


# ------------------------------------------------------------------ writing: exclusive temp files, confinement


def test_a_planted_symlink_is_never_written_through(tmp_path, real_data):
    """Symlinks at the old predictable temp name and at the report name itself: the victim stays intact."""
    h = nora10(real_data)
    cfg = service_setup(tmp_path, real_data, planned=ISSUED + pd.Timedelta(hours=12))
    forecast_file(h, "1979-12-15T12:00Z", ISSUED, tmp_path / "incoming" / "a.csv")
    out = tmp_path / "out"
    out.mkdir()
    victim_tmp, victim_json = tmp_path / "victim_tmp.txt", tmp_path / "victim_json.txt"
    victim_tmp.write_text("precious 1")
    victim_json.write_text("precious 2")
    (out / ".spool_lift.json.tmp").symlink_to(victim_tmp)  # where the old code wrote its temp file
    (out / ".spool_lift.html.tmp").symlink_to(victim_tmp)
    (out / "spool_lift.json").symlink_to(victim_json)  # the report's own name
    r = run_job(load_service_config(cfg), "nightly", db=tmp_path / "w.duckdb", now=NOW)
    assert r.status == "ok", r.error
    assert victim_tmp.read_text() == "precious 1" and victim_json.read_text() == "precious 2"
    report = out / "spool_lift.json"
    assert not report.is_symlink() and json.loads(report.read_text())["decision"] == "NO-GO"
    assert (out / ".spool_lift.json.tmp").is_symlink()  # left alone, not followed, not reused
    assert sorted(p.name for p in out.iterdir()) == [
        ".spool_lift.html.tmp",
        ".spool_lift.json.tmp",
        "index.html",
        "spool_lift.html",
        "spool_lift.json",
    ]  # no stray temp files


def test_an_output_dir_swapped_for_a_symlink_after_load_is_refused(tmp_path, real_data):
    cfg = service_setup(tmp_path, real_data, planned=ISSUED)
    config = load_service_config(cfg)  # out/ resolved here (it does not exist yet)
    outside = tmp_path.parent / f"{tmp_path.name}-victim"
    outside.mkdir()
    (tmp_path / "out").symlink_to(outside)  # planted afterwards
    r = run_job(config, "nightly", db=tmp_path / "w.duckdb", now=NOW)
    assert r.status == "failed" and "refusing to write reports through a symlink" in r.error
    assert list(outside.iterdir()) == []
    with pytest.raises(OSError):  # and the writer itself refuses a symlinked folder
        write_replace(tmp_path / "out" / "x.json", "{}")
    assert list(outside.iterdir()) == []


def test_write_replace_is_atomic_and_cleans_up(tmp_path):
    target = tmp_path / "r.json"
    write_replace(target, "one")
    umask = os.umask(0o022)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask  # not mkstemp's 0600
    write_replace(target, "two")
    assert target.read_text() == "two" and [p.name for p in tmp_path.iterdir()] == ["r.json"]
    with pytest.raises(TypeError):
        write_replace(target, 123)  # type: ignore[arg-type]  # fails after the temp file exists
    assert target.read_text() == "two" and [p.name for p in tmp_path.iterdir()] == ["r.json"]


@pytest.mark.parametrize(
    "name, why",
    [
        (".", "not a file name"),
        ("..", "not a file name"),
        ("a/b", "path separator"),
        ("..\\x", "path separator"),
        (".hidden", "starts with a dot"),
        ("", "is empty"),
        ("bell\x07", "control character"),
        ("x" * 121, "longer than 120"),
    ],
)
def test_operation_names_that_are_not_safe_file_names_are_refused(tmp_path, name, why):
    with pytest.raises(ConfigError, match=why):
        output_path(tmp_path, name, ".json")


def test_operation_name_dot_is_a_config_error(tmp_path, real_data):
    cfg = service_setup(tmp_path, real_data, planned=ISSUED)
    op = tmp_path / "ops" / "lift.toml"
    op.write_text(op.read_text().replace('name = "spool lift"', 'name = "."'))
    with pytest.raises(ConfigError) as e:
        load_service_config(cfg)
    assert "job[0] ('nightly').operations[0] (lift.toml).name: '.' '.' is not a file name" in str(
        e.value
    )
    assert output_path(tmp_path, "spool lift", ".json") == tmp_path / "spool_lift.json"


@pytest.mark.parametrize("out_dir", ["../elsewhere", "/tmp/wxops-outside", "out/../../x"])
def test_output_dir_outside_the_output_root_is_refused(tmp_path, real_data, out_dir):
    cfg = service_setup(tmp_path, real_data, planned=ISSUED)
    cfg.write_text(cfg.read_text().replace('output_dir = "out"', f'output_dir = "{out_dir}"'))
    with pytest.raises(ConfigError) as e:
        load_service_config(cfg)
    msg = str(e.value)
    assert msg.startswith("1 problem in service config ")
    assert "job[0] ('nightly').output_dir:" in msg and "outside the output root" in msg


def test_output_dir_symlink_is_resolved_once_and_confined(tmp_path, real_data):
    cfg = service_setup(tmp_path, real_data, planned=ISSUED)
    outside = tmp_path.parent / f"{tmp_path.name}-outside"
    outside.mkdir()
    (tmp_path / "out").symlink_to(outside)  # "out" looks inside, points outside
    with pytest.raises(ConfigError, match="outside the output root"):
        load_service_config(cfg)
    cfg.write_text(f'output_root = "{tmp_path.parent}"\n' + cfg.read_text())  # explicitly allowed
    job = load_service_config(cfg).job("nightly")
    assert job.output_dir == outside.resolve()


# ------------------------------------------------------------------ reading: regular files, no content leaks


def test_glob_takes_regular_files_only(tmp_path, real_data):
    h = nora10(real_data)
    cfg = service_setup(tmp_path, real_data, planned=ISSUED + pd.Timedelta(hours=12))
    real = forecast_file(h, "1979-12-15T12:00Z", ISSUED, tmp_path / "elsewhere.csv")
    (tmp_path / "incoming" / "link.csv").symlink_to(real)
    os.mkfifo(tmp_path / "incoming" / "fifo.csv")  # opening it would block the job for ever
    files, skipped = regular_files(str(tmp_path / "incoming" / "*.csv"))
    assert files == [] and sorted(p.name for p in skipped) == ["fifo.csv", "link.csv"]
    r = run_job(load_service_config(cfg), "nightly", db=tmp_path / "w.duckdb", now=NOW)
    assert r.status == "ok" and r.files == []
    assert r.decisions[0]["reason"].startswith(
        "cannot decide"
    )  # nothing was ingested through the link


SECRET = (
    "root:$6$Zq9SECRETSALT$Wv1tThisIsAHashThatMustNeverLeakIntoAnyLog0123456789:19000:0:99999:7:::\n"
    "daemon:*:19000:0:99999:7:::\nwxops-api-token=sk_live_ABCDEF123456\n"
)


def test_errors_never_quote_a_foreign_file(tmp_path, real_data, caplog):
    """A glob matching files that are not forecasts: each is named, with a reason, never quoted."""
    cfg = service_setup(tmp_path, real_data, planned=ISSUED)
    cfg.write_text(cfg.read_text().replace('glob = "incoming/*.csv"', 'glob = "incoming/*"'))
    (tmp_path / "incoming" / "shadow").write_text(SECRET)
    (tmp_path / "incoming" / "shadow.csv").write_text("time,hs\n" + SECRET)
    (tmp_path / "incoming" / "bad.nc").write_bytes(b"\x89HDF\r\n" + SECRET.encode())
    db = tmp_path / "w.duckdb"
    with caplog.at_level("INFO"):
        r = run_job(load_service_config(cfg), "nightly", db=db, now=NOW)
    assert r.status == "ok" and {f["status"] for f in r.files} == {"failed"} and len(r.files) == 3
    with Store(db, read_only=True) as s:
        stored = json.dumps(
            s.con.execute("SELECT * FROM runs").fetchall(), default=str
        ) + json.dumps(s.con.execute("SELECT * FROM ingested_files").fetchall(), default=str)
    for text in (stored, caplog.text, json.dumps(r.files)):
        for piece in (
            "SECRETSALT",
            "Wv1tThisIsAHash",
            "sk_live",
            "ABCDEF123456",
            "19000:0:99999",
            "daemon",
        ):
            assert piece not in text, (piece, text[:2000])
    assert all(Path(f["file"]).name in f["error"] for f in r.files)  # named, with a reason


def test_etc_glob_stores_no_line_of_a_system_file(tmp_path, real_data):
    """The issue's case: ingest.glob = "/etc/*" (whatever /etc holds here), history holds no line of it."""
    cfg = service_setup(tmp_path, real_data, planned=ISSUED)
    cfg.write_text(cfg.read_text().replace('glob = "incoming/*.csv"', 'glob = "/etc/*"'))
    db = tmp_path / "w.duckdb"
    r = run_job(load_service_config(cfg), "nightly", db=db, now=NOW)
    assert r.status == "ok"
    with Store(db, read_only=True) as s:
        stored = json.dumps(
            s.con.execute("SELECT * FROM runs").fetchall(), default=str
        ) + json.dumps(
            s.con.execute("SELECT path, error FROM ingested_files").fetchall(), default=str
        )
    for f in r.files:
        try:
            lines = Path(f["file"]).read_text(errors="replace").splitlines()
        except OSError:
            continue
        for line in lines[:200]:
            line = line.strip()
            if len(line) >= 12 and not line.startswith("#"):
                assert line not in stored, (f["file"], line)


def test_redact_keeps_the_name_and_the_reason():
    import tempfile

    with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
        f.write("date;wave\n2020-01-01;1.5\n")
    p = Path(f.name)
    try:
        msg = redact(f"{p}: line 2: field 'date;wave' is not a time: '2020-01-01;1.5'", p)
        assert msg.startswith(f"{p}: line 2: field") and "is not a time" in msg
        assert "2020-01-01" not in msg and "wave" not in msg
        assert (
            redact("no data rows (header 'date;wave;x' only)", p)
            == "no data rows (header '[...]' only)"
        )
        assert len(redact("x" * 5000, p)) <= 500 and "\n" not in redact("a\nb", p)
    finally:
        p.unlink()


from hypothesis import given, settings
from hypothesis import strategies as st


@settings(max_examples=40, deadline=None)
@given(
    lines=st.lists(
        st.text(
            alphabet=st.characters(min_codepoint=33, max_codepoint=126), min_size=3, max_size=40
        ),
        min_size=1,
        max_size=5,
    ),
    picks=st.lists(st.integers(0, 4), min_size=1, max_size=4),
)
def test_redact_leaves_no_piece_of_the_file_under_hypothesis(tmp_path_factory, lines, picks):
    """Whatever the file holds and however a message quotes it, no word of 3+ characters survives."""
    p = tmp_path_factory.mktemp("r") / "f.txt"
    p.write_text("\n".join(lines))
    quoted = [lines[i % len(lines)] for i in picks]
    msg = f"{p}: line 3: " + "; ".join(f"field {q!r} is not a number" for q in quoted)
    out = redact(msg, p)
    assert out.startswith(f"{p}: line 3: ")
    import re as _re

    for word in _re.findall(r"[^\s'\"`:,;=()\[\]{}<>|]{3,}", out[len(str(p)) :]):
        assert word.encode() not in p.read_bytes() or word in ("[...]", "..."), (word, out)


# ------------------------------------------------------------------ settle time and replacement


def test_a_file_still_changing_waits_for_its_settle_time(tmp_path, real_data):
    h = nora10(real_data)
    cfg = service_setup(tmp_path, real_data, planned=ISSUED + pd.Timedelta(hours=12), settle_s=30)
    f = forecast_file(h, "1979-12-15T12:00Z", ISSUED, tmp_path / "incoming" / "a.csv")
    config, db = load_service_config(cfg), tmp_path / "w.duckdb"
    assert config.job("nightly").settle_s == 30
    r = run_job(config, "nightly", db=db, now=NOW)
    assert r.status == "ok" and r.files == []  # written just now: not yet
    old = time.time() - 31
    os.utime(f, (old, old))
    r = run_job(config, "nightly", db=db, now=NOW)
    assert [x["status"] for x in r.files] == ["ingested"]
    st = os.lstat(f)
    c = Candidate(f, st.st_size, st.st_mtime_ns)
    assert settled(c, 30) and not settled(c, 30, now_s=old + 29)
    with open(f, "a") as fh:  # appended to after the listing: not stable, whatever its age
        fh.write("\n")
    assert not settled(c, 0)


@pytest.mark.slow
def test_a_file_that_changes_after_ingest_replaces_its_earlier_version(tmp_path, real_data):
    """The truncated-then-complete forecast: re-ingested as a replacement, both versions in provenance."""
    h = nora10(real_data)
    cfg = service_setup(tmp_path, real_data, planned=ISSUED + pd.Timedelta(hours=12))
    f = forecast_file(h, "1979-12-15T12:00Z", ISSUED, tmp_path / "incoming" / "a.csv")
    full = f.read_text().splitlines(keepends=True)
    cut = full[:12]
    cut[-1] = (
        cut[-1].rsplit(",", 2)[0] + ",9.9,9.9\n"
    )  # the half-written last row, differing values
    f.write_text("".join(cut))
    config, db = load_service_config(cfg), tmp_path / "w.duckdb"
    r1 = run_job(config, "nightly", db=db, now=NOW)
    assert [x["status"] for x in r1.files] == ["ingested"]
    f.write_text("".join(full))  # the writer finishes: the same file, now complete
    r2 = run_job(config, "nightly", db=db, now=NOW)
    assert r2.status == "ok" and [x["status"] for x in r2.files] == ["replaced"], r2.files
    with Store(db, read_only=True) as s:
        n = s.one("SELECT count(*) FROM samples")[0]
        srcs = s.con.execute(
            "SELECT file_path, sha256 FROM sources ORDER BY ingested_at"
        ).fetchall()
        files = s.con.execute(
            "SELECT status, error FROM ingested_files ORDER BY ingested_at"
        ).fetchall()
        notes = s.one("SELECT notes FROM runs ORDER BY run_id DESC LIMIT 1")[0]
    assert n == len(full) - 1  # every row of the complete file
    assert len(srcs) == 2 and srcs[0][0] == srcs[1][0] == str(f) and srcs[0][1] != srcs[1][1]
    assert [x[0] for x in files] == ["ingested", "replaced"] and srcs[0][1][:12] in files[1][1]
    assert "replaces the earlier version" in notes
    fc = r2.decisions[0]
    assert (
        fc["decision"] == "NO-GO" and fc["earliest_go"] == "2030-01-11T03:00:00Z"
    )  # the complete forecast
    r3 = run_job(config, "nightly", db=db, now=NOW)
    assert r3.files == []  # and then nothing more to do


# ------------------------------------------------------------------ the store must be explicit


def test_run_job_and_serve_refuse_an_implicit_store(tmp_path, real_data, monkeypatch):
    cfg = service_setup(tmp_path, real_data, planned=ISSUED)
    monkeypatch.delenv("WXOPS_DB", raising=False)
    monkeypatch.chdir(tmp_path)
    for cmd in (["run-job", "nightly"], ["serve"]):
        r = CliRunner().invoke(cli, [*cmd, "--config", str(cfg)])
        assert r.exit_code == 1, r.output
        assert r.output.startswith(
            f"error: {cmd[0]} needs an explicit store: give --db FILE, set $WXOPS_DB"
        )
        assert not (tmp_path / "wxops.duckdb").exists()
    monkeypatch.setenv("WXOPS_DB", str(tmp_path / "env.duckdb"))
    r = CliRunner().invoke(cli, ["run-job", "nightly", "--config", str(cfg), "--now", str(NOW)])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "env.duckdb").exists() and not (tmp_path / "wxops.duckdb").exists()


# ------------------------------------------------------------------ signals


@pytest.mark.slow
def test_repeated_sigterm_while_stopping_exits_0_once(tmp_path, real_data):
    from service_helpers import KILL_DRIVER

    h = nora10(real_data)
    issued = pd.Timestamp.now(tz="UTC").floor("h") - pd.Timedelta(hours=1)
    cfg = service_setup(tmp_path, real_data, planned=issued + pd.Timedelta(hours=12), interval=3600)
    forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
    marker = tmp_path / "inside"
    (tmp_path / "driver.py").write_text(KILL_DRIVER)
    proc = serve(
        cfg,
        tmp_path / "w.duckdb",
        tmp_path / "driver.py",
        {
            "WXOPS_KILL_AT": r"INSERT INTO decisions",
            "WXOPS_KILL_MARKER": str(marker),
            "WXOPS_HANG_S": "2",
        },
    )
    try:
        assert _wait(marker.exists), "the job never reached its decisions"
        for _ in range(3):  # a first SIGTERM, then more while the running job finishes
            proc.send_signal(signal.SIGTERM)
            time.sleep(0.2)
        line, t0 = "", time.monotonic()
        err = []
        while "service stopped" not in line and time.monotonic() - t0 < 30:
            line = proc.stderr.readline()
            err.append(line)
        for _ in range(3):  # and more after "service stopped", while the interpreter exits
            try:
                proc.send_signal(signal.SIGTERM)
            except ProcessLookupError:
                break
        _, rest = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    text = "".join(err) + rest
    assert proc.returncode == 0, text
    assert text.count("service stopped") == 1 and text.count("SIGTERM received") == 1
    assert "more stop signal(s) received while stopping: ignored" in text
    assert text.index("job nightly: done, run 1") < text.index("service stopped (SIGTERM)")


@pytest.mark.slow
def test_sighup_reloads_the_config_or_keeps_the_old_one(tmp_path, real_data):
    cfg = service_setup(
        tmp_path, real_data, planned=pd.Timestamp("2030-01-01T00:00Z"), interval=3600
    )
    db, log = tmp_path / "w.duckdb", tmp_path / "s.log"
    proc = serve(cfg, db, log=log)
    try:
        assert _wait(lambda: log.exists() and "job nightly: done" in log.read_text()), (
            "no first run"
        )
        cfg.write_text(cfg.read_text().replace('name = "nightly"', 'name = "renamed"'))
        proc.send_signal(signal.SIGHUP)
        assert _wait(lambda: "job renamed: done" in log.read_text()), log.read_text()
        cfg.write_text(cfg.read_text().replace('site = "field"', 'site = ""'))  # now invalid
        proc.send_signal(signal.SIGHUP)
        assert _wait(lambda: "not reloaded" in log.read_text()), log.read_text()
        assert proc.poll() is None  # still serving the previous config
    finally:
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    text = log.read_text()
    assert "SIGHUP received: reloading config" in text and "config reloaded: 1 job(s)" in text
    assert "service keeps running the previous one: 1 problem in service config" in text
    assert "job[0] ('renamed').site: must not be empty" in text
    assert text.count("service stopped (SIGTERM)") == 1
    with Store(db, read_only=True) as s:
        assert [r[0] for r in s.con.execute("SELECT job FROM runs ORDER BY run_id").fetchall()] == [
            "nightly",
            "renamed",
        ]


# ------------------------------------------------------------------ the real service on a file being written


@pytest.mark.slow
def test_forecast_written_slowly_while_the_service_runs(tmp_path, real_data):
    """Rows appended over ~4 s while the service polls every second: ingested once, complete, no conflict."""
    h = nora10(real_data)
    issued = pd.Timestamp.now(tz="UTC").floor("h") - pd.Timedelta(hours=1)
    cfg = service_setup(
        tmp_path, real_data, planned=issued + pd.Timedelta(hours=12), interval=1, settle_s=2
    )
    staging = forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "staging.csv")
    rows = staging.read_text().splitlines(keepends=True)
    db, log = tmp_path / "w.duckdb", tmp_path / "s.log"
    proc = serve(cfg, db, log=log)
    target = tmp_path / "incoming" / "a.csv"
    try:
        assert _wait(lambda: log.exists() and "job nightly: done" in log.read_text()), (
            "no first run"
        )
        with open(target, "w") as f:
            for _i, row in enumerate(rows):
                # half a row, a pause, the rest: the service sees partial lines, as from a slow writer
                f.write(row[: len(row) // 2])
                f.flush()
                time.sleep(4.0 / len(rows) / 2)
                f.write(row[len(row) // 2 :])
                f.flush()
                time.sleep(4.0 / len(rows) / 2)
        assert _wait(lambda: "ingested a.csv" in log.read_text(), timeout=20), log.read_text()
        _wait(lambda: log.read_text().count("job nightly: done") >= 8, timeout=10)
    finally:
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    text = log.read_text()
    assert "a.csv is still changing (settle time 2 s): not ingested yet" in text
    with Store(db, read_only=True) as s:
        files = s.con.execute("SELECT status FROM ingested_files").fetchall()
        n = s.one("SELECT count(*) FROM samples")[0]
        failed = s.one("SELECT count(*) FROM runs WHERE status <> 'ok'")[0]
    assert files == [("ingested",)] and n == len(rows) - 1 and failed == 0


def test_service_config_problems_are_listed_at_once(tmp_path):
    (tmp_path / "op.toml").write_text('name = "lift"\nt_pop_h = 12\n[limits.hs]\nop_lim = 2.0\n')
    cfg = tmp_path / "service.toml"
    cfg.write_text(
        "settle_s = -1\ncolour = 1\n"
        '[[job]]\nname = "a"\ninterval_s = nan\nsite = "field"\n'
        'ingest = [{ glob = "in/*", kind = "forcast" }, { glob = "" }]\n'
        'operations = ["op.toml"]\noutput_dir = "out"\nmisfire_grace_s = 0\n'
        '[[job]]\nname = "a"\ncron = "* * *"\nsite = "field"\noperations = []\noutput_dir = "out"\n'
    )
    with pytest.raises(ConfigError) as e:
        load_service_config(cfg)
    lines = str(e.value).splitlines()
    assert lines[0] == f"9 problems in service config {cfg}:"
    assert lines[1:] == [
        "  settle_s: must be a number of seconds in [0, 3600] (got -1)",
        "  colour: unknown field (known: db, job, misfire_grace_s, output_root, settle_s)",
        "  job[0] ('a').interval_s: must be a finite number (got nan)",
        "  job[0] ('a').ingest[0].kind: Input should be 'hindcast', 'measured', 'nrt' or 'forecast'",
        "  job[0] ('a').ingest[1].glob: must not be empty",
        "  job[0] ('a').misfire_grace_s: must be a number of seconds in [1, 604800] (got 0)",
        "  job[1] ('a').operations: must list 1 to 100 operation files (got 0)",
        "  job[1] ('a').cron: '* * *' is not a five-field cron expression (minute hour day month day-of-week)",
        "  job: duplicate job name 'a'",
    ]
    cfg.write_text(
        'settle_s = 12.5\n[[job]]\nname = "a"\ninterval_s = 60\nsite = "field"\n'
        'ingest = { glob = "in/*" }\noperations = ["op.toml"]\noutput_dir = "out"\n'
    )
    job = load_service_config(cfg).job("a")
    assert (
        job.settle_s == 12.5
        and job.ingest[0].kind == "forecast"
        and job.output_dir == tmp_path / "out"
    )


def test_an_operation_named_index_is_refused():
    from wxops.service_files import name_problem

    assert "index page" in name_problem("index")
    assert "index page" in name_problem("Index!")
    assert name_problem("index lift") is None
