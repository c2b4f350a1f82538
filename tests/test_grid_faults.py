"""Faults: a worker killed mid-run loses and corrupts nothing (docs/methods.md 12, issue 17).

A synthetic grid (one seeded series, lazily varied per point) is run on a
LocalCluster of two worker processes; one worker is killed with SIGKILL
while blocks are being computed.

- With the scheduler's default retries the run finishes on the remaining
  (and restarted) workers, and the result equals an undisturbed run.
- With no retries allowed the run stops with one clear error, the finished
  blocks stay valid on disk, and a re-run computes only the missing blocks.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading
import time
from collections.abc import Iterator

import numpy as np
import pandas as pd
import pytest

pytestmark = pytest.mark.slow

PARAMS = {"criteria": ["hs < 1.5"], "durations_h": [12, 24], "by": "month"}


def _grid():
    from wxops.grid.source import synthetic_grid

    idx = pd.date_range("2001-01-01", periods=24 * 365, freq="h", tz="UTC", name="time")
    rng = np.random.default_rng(3)
    hs = 1.5 + np.sin(np.arange(idx.size) / 40.0) + rng.normal(0, 0.2, idx.size)
    base = pd.DataFrame({"hs": np.clip(hs, 0.05, None)}, index=idx)
    return synthetic_grid(base, (16, 16), seed=4, chunks=(2, 2))  # 64 blocks of 4 points


@contextlib.contextmanager
def _two_worker_processes() -> Iterator:
    """A client on a LocalCluster of two worker processes (one of which a test kills)."""
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.CRITICAL,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


def _kill_one_worker_when(client, parts_root, n_parts: int, done: threading.Event) -> dict:
    """Wait until ``n_parts`` blocks are written, then SIGKILL one worker process."""
    pids = client.run(os.getpid)
    info = {"killed": None}
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not done.is_set():
        if len(list(parts_root.glob("*/block_*.parquet"))) >= n_parts:
            pid = next(iter(pids.values()))
            os.kill(pid, signal.SIGKILL)
            info["killed"] = pid
            return info
        time.sleep(0.02)
    return info


def _run_with_kill(client, src, root):
    from wxops.grid.engine import run_grid

    done = threading.Event()
    box: dict = {}

    def work():
        try:
            box["stats"] = run_grid(src, "windows", PARAMS, root, client)
        except Exception as exc:
            box["error"] = exc
        finally:
            done.set()

    t = threading.Thread(target=work)
    t.start()
    info = _kill_one_worker_when(client, root, 8, done)
    t.join(120)
    assert info["killed"] is not None, "the run finished before a worker could be killed"
    return box


def _parts_valid(root):
    files = sorted(root.glob("*/block_*.parquet"))
    for f in files:
        pd.read_parquet(
            f
        )  # each finished block is whole: written to a temporary name, then renamed
    return files


def test_killed_worker_run_finishes_and_equals_an_undisturbed_run(tmp_path):
    from wxops.grid.engine import assemble, run_grid

    src = _grid()
    with _two_worker_processes() as client:
        box = _run_with_kill(client, src, tmp_path / "a")
        assert "error" not in box, box.get("error")
        stats = box["stats"]
        assert stats.n_computed == 64 and len(_parts_valid(tmp_path / "a")) == 64
        ref = run_grid(src, "windows", PARAMS, tmp_path / "b", client)
    got, _ = assemble(src, "windows", PARAMS, stats.parts_dir)
    want, _ = assemble(src, "windows", PARAMS, ref.parts_dir)
    for v in want.data_vars:
        np.testing.assert_array_equal(got[v].values, want[v].values)


def test_killed_worker_without_retries_fails_clearly_and_rerun_computes_the_rest(tmp_path):
    import dask

    from wxops.grid.engine import GridRunError, run_grid

    src = _grid()
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        with _two_worker_processes() as client:
            box = _run_with_kill(client, src, tmp_path)
            err = box.get("error")
            assert isinstance(err, GridRunError), box
            text = str(err)
            assert "workers died" in text and "run the command again" in text and "\n" not in text
            kept = _parts_valid(tmp_path)
            assert 8 <= len(kept) < 64
            again = run_grid(src, "windows", PARAMS, tmp_path, client)
    assert again.n_reused == len(kept) and again.n_computed == 64 - len(kept)
    assert len(_parts_valid(tmp_path)) == 64


def test_local_cluster_workers_get_the_raised_mmap_threshold():
    """make_client's workers keep dask's environment and add MALLOC_MMAP_THRESHOLD_ (engine docs)."""
    import dask
    import distributed  # loads its defaults into dask.config

    from wxops.grid.engine import MMAP_THRESHOLD_BYTES, make_client

    defaults = dask.config.get("distributed.nanny.pre-spawn-environ")
    with make_client(workers=1, memory_limit="1GB") as client:
        (env,) = client.run(lambda: dict(os.environ)).values()
    assert env["MALLOC_MMAP_THRESHOLD_"] == str(MMAP_THRESHOLD_BYTES)
    for key, value in defaults.items():  # dask's own settings are kept
        assert env[key] == str(value)
    # and the setting does not leak into this process's dask config or environment
    assert "MALLOC_MMAP_THRESHOLD_" not in dask.config.get("distributed.nanny.pre-spawn-environ")
    assert os.environ.get("MALLOC_MMAP_THRESHOLD_") is None
