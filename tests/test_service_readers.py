"""Readers never fail because the service writes (issue 23): the service holds the store's write
lock only in short sessions (each file's ingest, a run's decision inputs, its record) and a reader
that finds it locked retries every 20 ms (``READ_RETRY_S``) for up to its lock timeout (10 s).

The default tier runs a short in-process writer (the real ``run_job`` in a loop) against reader
processes; the slow tier soaks the real service (a job every second and a failing one) with
concurrent readers and the ``wxops history`` CLI, then stops it with SIGTERM.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time

import pandas as pd
import pytest
from service_helpers import (
    REPO,
    forecast_file,
    nora10,
    readers,
    serve,
    service_setup,
    with_a_failing_job,
)

from wxops.service.config import load_service_config
from wxops.service.job import run_job
from wxops.weather.store import Store

SOAK_S = float(os.environ.get("WXOPS_READER_SOAK_S", "120"))


def _results(procs) -> list[dict]:
    out = []
    for p in procs:
        stdout, stderr = p.communicate(timeout=120)
        assert p.returncode == 0, stderr
        out.append(json.loads(stdout.strip().splitlines()[-1]))
    return out


@pytest.mark.slow
def test_a_run_holds_no_store_connection_while_it_decides_and_renders(
    tmp_path, real_data, monkeypatch
):
    """Oracle: every Store object alive while a page renders has no open connection, so
    another process can take the lock (the long part of a run is deciding and rendering)."""
    import weakref

    from wxops.reports.sections import gonogo as pages
    from wxops.weather import store as store_mod

    h = nora10(real_data)
    issued = pd.Timestamp.now(tz="UTC").floor("h") - pd.Timedelta(hours=1)
    cfg = service_setup(tmp_path, real_data, planned=issued + pd.Timedelta(hours=12), interval=1)
    forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
    alive: weakref.WeakSet = weakref.WeakSet()
    init, render, index = store_mod.Store.__init__, pages.render_gonogo_page, None
    held: list[bool] = []

    def tracked_init(self, *a, **k):
        init(self, *a, **k)
        alive.add(self)

    def tracked_render(*a, **k):
        held.append(any(s._con is not None for s in alive))
        return render(*a, **k)

    import wxops.service.index as index_mod

    index = index_mod.render_index

    def tracked_index(*a, **k):
        held.append(any(s._con is not None for s in alive))
        return index(*a, **k)

    monkeypatch.setattr(store_mod.Store, "__init__", tracked_init)
    monkeypatch.setattr(pages, "render_gonogo_page", tracked_render)
    monkeypatch.setattr(index_mod, "render_index", tracked_index)
    res = run_job(load_service_config(cfg), "nightly", db=tmp_path / "w.duckdb")
    assert res.status == "ok", res.error
    assert held == [False, False]  # the operation's page, then the index page
    assert all(s._con is None for s in alive)  # and nothing is left open after the run


@pytest.mark.slow
def test_readers_succeed_while_jobs_run_back_to_back(tmp_path, real_data):
    h = nora10(real_data)
    issued = pd.Timestamp.now(tz="UTC").floor("h") - pd.Timedelta(hours=1)
    cfg = service_setup(tmp_path, real_data, planned=issued + pd.Timedelta(hours=12), interval=1)
    forecast_file(h, "1979-12-15T12:00Z", issued, tmp_path / "incoming" / "a.csv")
    db = tmp_path / "w.duckdb"
    config = load_service_config(cfg)
    assert run_job(config, "nightly", db=db).status == "ok"  # the store and its tables exist
    stop, runs = threading.Event(), []

    def writer() -> None:  # the service's job, back to back, as fast as it goes
        while not stop.is_set():
            runs.append(run_job(config, "nightly", db=db).status)

    t = threading.Thread(target=writer)
    procs = readers(db, 2, 20.0, tmp_path / "reader.py", every_s=0.05)
    t.start()
    try:
        res = _results(procs)
    finally:
        stop.set()
        t.join(timeout=60)
    print(f"back to back: {len(runs)} runs, readers {res}")
    assert runs and set(runs) == {"ok"}
    assert all(r["failures"] == 0 for r in res), res
    assert sum(r["calls"] for r in res) >= 20


@pytest.mark.slow
@pytest.mark.skipif(not hasattr(signal, "SIGUSR1"), reason="POSIX signals")
def test_soak_readers_never_fail_and_sigterm_stops_in_10_s(tmp_path, real_data):
    """The real service for SOAK_S seconds (default 120, ``WXOPS_READER_SOAK_S``): a job every
    second plus a failing one every second, new forecasts dropped in; 3 reader processes read the
    history every 0.1 s, and ``wxops history`` runs as a CLI every 2 s. Every read succeeds; the
    final SIGTERM arrives mid-job (a job runs most of the time) and stops the service in < 10 s."""
    h, issued, cfg = with_a_failing_job(tmp_path, real_data)
    db, log = tmp_path / "w.duckdb", tmp_path / "soak.log"
    proc = serve(cfg, db, log=log, output=subprocess.DEVNULL)
    t0 = time.monotonic()
    while not (log.exists() and "job nightly: done" in log.read_text()):
        assert time.monotonic() - t0 < 60, "no first run"
        time.sleep(0.2)
    procs = readers(db, 3, SOAK_S, tmp_path / "reader.py", every_s=0.1)
    cli = {"calls": 0, "failures": 0, "errors": [], "max_s": 0.0}
    t0, k = time.monotonic(), 0
    try:
        while time.monotonic() - t0 < SOAK_S:
            t1 = time.monotonic()
            r = subprocess.run(
                [sys.executable, "-m", "wxops.cli", "--db", str(db), "history", "--runs"],
                cwd=REPO,
                env={**os.environ, "PYTHONPATH": str(REPO)},
                capture_output=True,
                text=True,
                timeout=60,
            )
            cli["calls"] += 1
            cli["max_s"] = max(cli["max_s"], round(time.monotonic() - t1, 2))
            if r.returncode != 0:
                cli["failures"] += 1
                cli["errors"].append(r.stderr.strip()[:300])
            k += 1
            if k % 10 == 0:  # a new forecast now and then: ingest stays in the loop
                forecast_file(
                    h,
                    "1979-12-15T15:00Z",
                    issued + pd.Timedelta(minutes=k),
                    tmp_path / "incoming" / f"b{k}.csv",
                )
            time.sleep(max(0.0, 2.0 - (time.monotonic() - t1)))
        res = _results(procs)
        # the final SIGTERM: wait until a job is inside its run, then stop
        text = log.read_text()
        while text.count(": start (") <= text.count(": done") + text.count(" failed: "):
            time.sleep(0.01)
            text = log.read_text()
        t_sig = time.monotonic()
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
        stop_s = time.monotonic() - t_sig
    finally:
        if proc.poll() is None:
            proc.kill()
    calls = sum(r["calls"] for r in res)
    failures = sum(r["failures"] for r in res)
    worst = max(r["max_s"] for r in res)
    with Store(db, read_only=True) as s:
        n_runs = s.one("SELECT count(*) FROM runs")[0]
    print(
        f"reader soak {SOAK_S:.0f} s: {n_runs} runs; reader processes {calls} calls, {failures} "
        f"failures, slowest {worst:.2f} s; wxops history CLI {cli['calls']} calls, "
        f"{cli['failures']} failures, slowest {cli['max_s']:.2f} s; SIGTERM mid-job stopped in "
        f"{stop_s:.2f} s"
    )
    assert failures == 0, [r["errors"] for r in res]
    assert cli["failures"] == 0, cli["errors"]
    # (how many calls fit depends on the machine's load; every one of them must succeed)
    assert calls >= SOAK_S and cli["calls"] >= 3
    assert proc.returncode == 0 and stop_s < 10.0
    assert log.read_text().count("service stopped (SIGTERM)") == 1
