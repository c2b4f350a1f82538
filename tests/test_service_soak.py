"""A bounded soak of the REAL service: a job every second plus a failing one, for ~75 s (slow tier).

Checks that resident memory and open file descriptors stay flat once warm, and that every
failed run is recorded. ``WXOPS_SOAK_S`` sets the length (seconds, default 75).
"""

from __future__ import annotations

import os
import signal
import statistics
import subprocess
import time
from pathlib import Path

import pandas as pd
import pytest
from service_helpers import forecast_file, serve, with_a_failing_job

from wxops.weather.store import Store

SOAK_S = float(os.environ.get("WXOPS_SOAK_S", "75"))
WARM_S = 15.0
#: allowed growth of the resident set between the warm start and the end [MiB]
RSS_GROWTH_MIB = 25.0


def _rss_mib(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise AssertionError("no VmRSS")


def _fds(pid: int) -> int:
    return len(os.listdir(f"/proc/{pid}/fd"))


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs /proc (Linux)")
def test_soak_memory_and_descriptors_stay_flat(tmp_path, real_data):
    h, issued, cfg = with_a_failing_job(tmp_path, real_data)
    db, log = tmp_path / "w.duckdb", tmp_path / "soak.log"
    proc = serve(cfg, db, log=log, output=subprocess.DEVNULL)
    samples: list[tuple[float, float, int]] = []
    t0 = time.monotonic()
    try:
        while time.monotonic() - t0 < SOAK_S:
            time.sleep(2.0)
            assert proc.poll() is None, "the service died"
            samples.append((time.monotonic() - t0, _rss_mib(proc.pid), _fds(proc.pid)))
            if len(samples) % 10 == 5:  # a new forecast now and then: ingest stays in the loop
                k = len(samples)
                forecast_file(
                    h,
                    "1979-12-15T15:00Z",
                    issued + pd.Timedelta(minutes=k),
                    tmp_path / "incoming" / f"b{k}.csv",
                )
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=60)
    assert proc.returncode == 0
    warm = [s for s in samples if s[0] >= WARM_S]
    third = max(1, len(warm) // 3)
    rss_start = statistics.median(s[1] for s in warm[:third])
    rss_end = statistics.median(s[1] for s in warm[-third:])
    fd_start, fd_end = max(s[2] for s in warm[:third]), max(s[2] for s in warm[-third:])
    print(
        f"soak {SOAK_S:.0f} s: RSS {rss_start:.1f} -> {rss_end:.1f} MiB (peak {max(s[1] for s in samples):.1f}), "
        f"fds {fd_start} -> {fd_end}"
    )
    assert rss_end - rss_start <= RSS_GROWTH_MIB, samples
    assert fd_end <= fd_start + 2, samples
    text = log.read_text()
    with Store(db, read_only=True) as s:
        runs = s.con.execute(
            "SELECT job, status, count(*) FROM runs GROUP BY ALL ORDER BY ALL"
        ).fetchall()
        n_files = s.one("SELECT count(*) FROM ingested_files WHERE status = 'ingested'")[0]
    by = {(j, st): n for j, st, n in runs}
    n_failed_logged = text.count("job broken failed:")
    # every failed run is recorded (a run takes 1-2 s with its plots, so some 1 s ticks are skipped
    # while the previous run of the job is still going: logged, not run)
    assert by.get(("broken", "failed"), 0) == n_failed_logged >= 0.1 * SOAK_S
    assert ("broken", "ok") not in by and ("nightly", "failed") not in by
    assert "Error notifying listener" not in text
    assert (
        text.count("Traceback") == n_failed_logged
    )  # the failing job's own tracebacks, nothing else
    assert by[("nightly", "ok")] >= 0.1 * SOAK_S
    assert n_files == 1 + sum(1 for k in range(1, len(samples) + 1) if k % 10 == 5)
