"""The store's write path against a plain insert without the (dataset, time) key (issue 25).

Goal: writing 8.76 million sample rows through wxops (:func:`wxops.weather.ingest.write_samples`,
the path every ingest, splice and tide writer takes, with the one-row-per-(dataset, time)
guarantee) within 1.5x of a plain ``INSERT ... SELECT`` of the same Arrow frames into a samples
table of the same shape with no key at all.

Shape: 100 grid points x 10 years hourly (87,600 steps) x 6 variables, one dataset per point,
written in one transaction and committed (what ``wxops ingest --all-points`` does after reading
a 100-point grid); ``--series`` writes the same rows as one dataset of 1,000 years instead.
Then an append of one more year to every dataset of the store (the nightly case: the rows are
checked against those stored) and, for the record, the cost of DuckDB's own unique index on the
same insert. Each case runs ``--repeat`` times interleaved with its reference (the machine is
shared: the best of each is compared); wall and CPU seconds are printed.

Run: ``python benchmarks/compare/ingest.py`` (876,000 rows, < 60 s) or ``--full`` (8.76 M rows).
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import duckdb
import numpy as np
import pandas as pd
import pyarrow as pa

from wxops.weather.ingest import write_samples
from wxops.weather.store import Store
from wxops.weather.variables import CANONICAL

VARS = ["hs", "tp", "tz", "wave_dir", "wind_speed", "wind_dir"]
STEPS = 87_600  # 10 years hourly
GOAL = 1.5


def frames(n_datasets: int, steps: int, start: str = "2000-01-01") -> list[pd.DataFrame]:
    """One hourly frame per dataset, as a reader returns it (UTC index, canonical columns)."""
    rng = np.random.default_rng(7)
    t = pd.date_range(start, periods=steps, freq="h", tz="UTC", name="time")
    base = rng.gamma(2.0, 0.8, steps)
    return [
        pd.DataFrame(
            {v: base * (1 + 0.01 * i) + j for j, v in enumerate(VARS)},
            index=t,
        )
        for i in range(n_datasets)
    ]


def arrow_of(frame: pd.DataFrame) -> pa.Table:
    """The frame as the Arrow table a plain insert reads (NaN as NULL, times naive UTC [us])."""
    times = frame.index.tz_convert("UTC").tz_localize(None).as_unit("us")
    return pa.table(
        {
            "time": pa.array(times.to_numpy()),
            **{v: pa.array(frame[v].to_numpy(float), from_pandas=True) for v in frame.columns},
        }
    )


def plain_db(path: Path, index: bool = False) -> duckdb.DuckDBPyConnection:
    """A samples table of the store's shape (every variable a column), no key unless ``index``."""
    con = duckdb.connect(str(path))
    cols = ", ".join(f"{v} DOUBLE" for v in CANONICAL)
    con.execute(
        f"CREATE TABLE samples (dataset_id INTEGER NOT NULL, time TIMESTAMP NOT NULL, {cols})"
    )
    if index:
        con.execute("CREATE UNIQUE INDEX samples_key ON samples (dataset_id, time)")
    return con


def plain_insert(con: duckdb.DuckDBPyConnection, batch: list[pd.DataFrame], first_id: int) -> None:
    """The reference: one ``INSERT ... SELECT`` per frame from its Arrow table, one transaction."""
    con.execute("BEGIN TRANSACTION")
    for i, frame in enumerate(batch):
        table = arrow_of(frame)
        con.register("frame", table)
        con.execute(
            f"INSERT INTO samples (dataset_id, time, {', '.join(VARS)}) "
            f"SELECT ?, time, {', '.join(VARS)} FROM frame",
            [first_id + i],
        )
        con.unregister("frame")
    con.execute("COMMIT")


def new_datasets(store: Store, n: int) -> list[int]:
    """``n`` datasets of one site, committed (their samples are written by the timed part)."""
    with store.transaction():
        store.con.execute("INSERT INTO sites (name) VALUES ('bench')")
        return [
            store.one(
                "INSERT INTO datasets (site_id, name, kind) VALUES (1, ?, 'hindcast') "
                "RETURNING dataset_id",
                [f"p{i}"],
            )[0]
            for i in range(n)
        ]


def wxops_write(store: Store, ids: list[int], batch: list[pd.DataFrame], fresh: bool) -> int:
    """The wxops path: :func:`write_samples` per dataset in one transaction; rows inserted."""
    n = 0
    with store.transaction():
        for dataset_id, frame in zip(ids, batch):
            n += write_samples(
                store, dataset_id, frame, on_conflict="error", source="bench", fresh=fresh
            )[0]
    return n


def timed(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> tuple[float, float, Any]:
    """``(wall [s], CPU [s], result)`` of one call."""
    w0, c0 = time.perf_counter(), time.process_time()
    out = fn(*args, **kwargs)
    return time.perf_counter() - w0, time.process_time() - c0, out


def run(n_datasets: int, steps: int, repeat: int, tmp: Path) -> None:
    rows = n_datasets * steps
    batch = frames(n_datasets, steps)
    more = frames(n_datasets, 8_760, start=str(batch[0].index[-1] + pd.Timedelta(hours=1)))
    best: dict[str, tuple[float, float]] = {}

    def keep(name: str, t: tuple[float, float, Any]) -> Any:
        old = best.get(name, (np.inf, np.inf))
        best[name] = (min(old[0], t[0]), min(old[1], t[1]))
        return t[2]

    for r in range(repeat):
        d = tmp / f"r{r}"
        d.mkdir()
        con = plain_db(d / "plain.duckdb")
        keep("plain", timed(plain_insert, con, batch, 1))
        keep("plain append", timed(plain_insert, con, more, 1))
        con.close()
        with Store(d / "wxops.duckdb") as store:
            ids = new_datasets(store, n_datasets)
            n_new = keep("wxops", timed(wxops_write, store, ids, batch, fresh=True))
            n_more = keep("wxops append", timed(wxops_write, store, ids, more, fresh=False))
            n_stored, n_keys = store.one(
                "SELECT count(*), count(DISTINCT (dataset_id, time)) FROM samples"
            )
        assert (n_new, n_more) == (rows, n_datasets * 8_760)
        assert n_stored == n_keys == rows + n_datasets * 8_760
        con = plain_db(d / "index.duckdb", index=True)
        keep("unique index", timed(plain_insert, con, batch, 1))
        con.close()
        shutil.rmtree(d)

    def line(label: str, name: str, ref: str | None = None, goal: float | None = None) -> None:
        wall, cpu = best[name]
        text = f"  {label:44s} {wall:7.2f} s wall {cpu:7.2f} s CPU"
        if ref:
            rw, rc = best[ref]
            text += f"   {wall / rw:5.2f}x wall {cpu / rc:5.2f}x CPU"
            if goal:
                text += f" (goal <= {goal:g}x: {'met' if wall / rw <= goal else 'NOT met'})"
        print(text)

    print(
        f"{rows:,} sample rows: {n_datasets} datasets x {steps:,} hourly steps x {len(VARS)} "
        f"variables, one transaction (best of {repeat})"
    )
    line("plain INSERT, no key (reference)", "plain")
    line("wxops write_samples, (dataset, time) kept", "wxops", "plain", GOAL)
    line("plain INSERT into a UNIQUE INDEX (for the record)", "unique index", "plain")
    print(
        f"append of {n_datasets * 8_760:,} rows (one more year per dataset, checked against the store)"
    )
    line("plain INSERT, no key (reference)", "plain append")
    line("wxops write_samples", "wxops append", "plain append", GOAL)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="8.76 M rows (default 876,000)")
    ap.add_argument("--series", action="store_true", help="one dataset instead of 100 points")
    ap.add_argument("--repeat", type=int, default=2, help="runs of each case (best kept)")
    args = ap.parse_args()
    n_datasets = 100 if args.full else 10
    steps = STEPS
    if args.series:
        n_datasets, steps = 1, STEPS * n_datasets
    with tempfile.TemporaryDirectory() as d:
        run(n_datasets, steps, args.repeat, Path(d))


if __name__ == "__main__":
    main()
