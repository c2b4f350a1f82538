"""A grid run speaks in a log and starts no cluster it does not need (the first hour).

- Without a terminal, progress is a line at every further 10 % of the blocks (or 30 s): a
  14-minute run is never silent. The oracle is the count: a run of 16 blocks prints its
  lines at the completions that cross each 10 % step, the last at 16/16.
- A re-run whose blocks are all on disk starts no cluster: the cluster factory is never
  called (it would fail the test), and the blocks are all reused.
"""

from __future__ import annotations

import contextlib
import re

import numpy as np
import pandas as pd

PARAMS = {"criteria": ["hs < 1.5"], "durations_h": [12], "by": "all"}


def _grid():
    from wxops.grid.source import synthetic_grid

    idx = pd.date_range("2001-01-01", periods=24 * 60, freq="h", tz="UTC", name="time")
    rng = np.random.default_rng(5)
    hs = 1.5 + np.sin(np.arange(idx.size) / 40.0) + rng.normal(0, 0.2, idx.size)
    base = pd.DataFrame({"hs": np.clip(hs, 0.05, None)}, index=idx)
    return synthetic_grid(base, (8, 8), seed=4, chunks=(2, 2))  # 16 blocks of 4 points


def test_lines_without_a_terminal_and_no_cluster_for_a_complete_rerun(cluster, tmp_path, capsys):
    from distributed import Client

    from wxops.grid.engine import run_grid

    src = _grid()
    with Client(cluster) as client:
        first = run_grid(src, "windows", PARAMS, tmp_path, client, progress="lines")
    assert first.n_computed == 16 and first.n_reused == 0
    lines = [line for line in capsys.readouterr().err.splitlines() if line.startswith("grid: ")]
    done = [int(re.match(r"grid: (\d+)/16 blocks", line).group(1)) for line in lines]
    assert done[-1] == 16 and done == sorted(done)
    # a line at each completion crossing a further 10 % (2 of 16 = 12.5 %, ...), fewer than 16
    assert 6 <= len(done) <= 11

    def no_cluster():
        raise AssertionError("a re-run with every block present started a cluster")

    again = run_grid(src, "windows", PARAMS, tmp_path, no_cluster, progress="lines")
    assert again.n_computed == 0 and again.n_reused == 16

    calls = []

    @contextlib.contextmanager
    def factory():
        calls.append(1)
        with Client(cluster) as c:
            yield c

    (next(tmp_path.glob("*/block_*.parquet"))).unlink()
    third = run_grid(src, "windows", PARAMS, tmp_path, factory)
    assert calls == [1] and third.n_computed == 1 and third.n_reused == 15
