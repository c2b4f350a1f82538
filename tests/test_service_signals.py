"""The service cannot be turned against its host (issue 15): the real service under repeated
stop signals, SIGHUP reloads, and a forecast written slowly while it runs.
"""

from __future__ import annotations

import signal
import time

import pandas as pd
import pytest
from service_helpers import forecast_file, nora10, serve, service_setup

from wxops.weather.store import Store


def _wait(cond, timeout: float = 30.0) -> bool:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if cond():
            return True
        time.sleep(0.05)
    return False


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
