"""A longer soak of the real service with concurrent read commands (issue 23, slow tier).

``wxops serve`` runs a job every second and a failing one every second for LONG_SOAK_S seconds
(default 240, ``WXOPS_LONG_SOAK_S``) while new forecasts are dropped in; two reader processes
read the history every 0.1 s and the read commands a user runs beside the service (``history``,
``history --runs``, ``sites``, ``info``, ``forecasts``) run one after another as CLI processes.
Half way, SIGUSR1 asks for the status (logged; the service goes on). The oracle: every read
succeeds (none fails with "in use by a writer"), the status line is logged, the service keeps
running jobs after it, and the final SIGTERM, sent while a job is inside its run, stops the
service in under 10 s with exit 0 and one ``service stopped (SIGTERM)``.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
from service_helpers import REPO, forecast_file, readers, serve, with_a_failing_job
from test_service_readers import _results

LONG_SOAK_S = float(os.environ.get("WXOPS_LONG_SOAK_S", "240"))
#: the read commands run beside the service, in turn (after ``wxops --db DB``)
READ_COMMANDS = (
    ["history"],
    ["history", "--runs", "--limit", "5"],
    ["sites"],
    ["info", "field", "--kind", "forecast"],  # the site holds a forecast dataset only
    ["forecasts", "field"],
)


def _wxops(db, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "wxops.cli", "--db", str(db), *args],
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        capture_output=True,
        text=True,
        timeout=60,
    )


@pytest.mark.slow
@pytest.mark.skipif(not hasattr(signal, "SIGUSR1"), reason="POSIX signals")
def test_long_soak_with_read_commands_sigusr1_and_a_final_sigterm(tmp_path, real_data):
    h, issued, cfg = with_a_failing_job(tmp_path, real_data)
    db, log = tmp_path / "w.duckdb", tmp_path / "soak.log"
    proc = serve(cfg, db, log=log, output=subprocess.DEVNULL)
    t0 = time.monotonic()
    while not (log.exists() and "job nightly: done" in log.read_text()):
        assert time.monotonic() - t0 < 90, "no first run"
        time.sleep(0.2)
    procs = readers(db, 2, LONG_SOAK_S, tmp_path / "reader.py", every_s=0.1)
    calls: dict[str, int] = {}
    failures: list[str] = []
    usr1_at = None
    t0, k = time.monotonic(), 0
    try:
        while time.monotonic() - t0 < LONG_SOAK_S:
            args = READ_COMMANDS[k % len(READ_COMMANDS)]
            r = _wxops(db, *args)
            name = " ".join(args[:2])
            calls[name] = calls.get(name, 0) + 1
            if r.returncode != 0:
                failures.append(f"{name}: exit {r.returncode}: {r.stderr.strip()[:300]}")
            k += 1
            if k % 8 == 0:  # a new forecast now and then: the ingest stays in the loop
                forecast_file(
                    h,
                    "1979-12-15T15:00Z",
                    issued + pd.Timedelta(minutes=k),
                    tmp_path / "incoming" / f"b{k}.csv",
                )
            if usr1_at is None and time.monotonic() - t0 > LONG_SOAK_S / 2:
                proc.send_signal(signal.SIGUSR1)
                usr1_at = log.read_text().count(": done")
        res = _results(procs)
        text = log.read_text()
        assert proc.poll() is None, "the service stopped during the soak"
        # the final SIGTERM while a job is inside its run
        while text.count(": start (") <= text.count(": done") + text.count(" failed: "):
            time.sleep(0.01)
            text = log.read_text()
        t_sig = time.monotonic()
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=60)
        stop_s = time.monotonic() - t_sig
    finally:
        if proc.poll() is None:
            proc.kill()
    text = log.read_text()
    n_reads = sum(r["calls"] for r in res)
    print(
        f"long soak {LONG_SOAK_S:.0f} s: {text.count(': done')} runs done; reader processes "
        f"{n_reads} calls, {sum(r['failures'] for r in res)} failures; read commands {calls}, "
        f"{len(failures)} failures; SIGTERM mid-job stopped in {stop_s:.2f} s"
    )
    assert not failures, failures
    assert all(r["failures"] == 0 for r in res), [r["errors"] for r in res]
    assert n_reads >= LONG_SOAK_S and sum(calls.values()) >= len(READ_COMMANDS)
    assert "status (SIGUSR1): up" in text  # SIGUSR1 logged the status
    assert usr1_at is not None and text.count(": done") > usr1_at  # and jobs went on after it
    assert proc.returncode == 0 and stop_s < 10.0
    assert text.count("service stopped (SIGTERM)") == 1
