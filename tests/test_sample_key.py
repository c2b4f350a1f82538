"""One sample row per (dataset, time) without a unique index (issue 25, data migration 9).

The key is kept by :meth:`wxops.weather.store.Store.insert_samples`, the path every writer
takes. The oracle is a plain pandas check of the samples table read with DuckDB alone: no
repeated ``(dataset_id, time)``, and the stored times and values are those a plain merge of the
inputs gives.
"""

from __future__ import annotations

import gzip
import shutil
import threading
from pathlib import Path

import duckdb
import numpy as np
import pandas as pd
import pyarrow as pa
import pytest

from wxops.weather.errors import ConflictError, InputError, StoreError
from wxops.weather.ingest import ingest_files, write_samples
from wxops.weather.schema import SCHEMA_VERSION
from wxops.weather.store import Store

ROOT = Path(__file__).resolve().parents[1]
FIXTURE = ROOT / "tests" / "data" / "store_before_namespaces.duckdb.gz"


def samples_of(path: Path) -> pd.DataFrame:
    """The samples table as plain DuckDB reads it (the store closed)."""
    con = duckdb.connect(str(path), read_only=True)
    try:
        return con.execute("SELECT * FROM samples ORDER BY dataset_id, time").df()
    finally:
        con.close()


def repeats(df: pd.DataFrame) -> int:
    """The oracle: rows whose (dataset_id, time) an earlier row has."""
    return int(df.duplicated(["dataset_id", "time"]).sum())


def hourly(start: str, n: int) -> pd.DatetimeIndex:
    return pd.date_range(start, periods=n, freq="h", tz="UTC", name="time")


def hs_at(t: pd.DatetimeIndex) -> np.ndarray:
    """The value every file holds for a time (so overlapping files agree)."""
    return 1.0 + (t.asi8 // 3_600_000_000_000 % 97) / 10.0


def csv(path: Path, t: pd.DatetimeIndex, **columns: np.ndarray) -> Path:
    pd.DataFrame({"time": t.strftime("%Y-%m-%dT%H:%M:%SZ"), **columns}).to_csv(path, index=False)
    return path


def rows(t: pd.DatetimeIndex, ids: np.ndarray | None = None, **columns: np.ndarray) -> pa.Table:
    data: dict[str, pa.Array] = {}
    if ids is not None:
        data["dataset_id"] = pa.array(ids, pa.int32())
    data["time"] = pa.array(t.tz_localize(None).as_unit("us").to_numpy())
    return pa.table(data | {k: pa.array(v) for k, v in columns.items()})


@pytest.fixture
def two_datasets(tmp_path) -> Path:
    """A store with site ``s`` and two empty datasets (ids 1 and 2)."""
    path = tmp_path / "k.duckdb"
    with Store(path) as s, s.transaction():
        s.con.execute("INSERT INTO sites (name) VALUES ('s')")
        for name in ("a", "b"):
            s.con.execute(
                "INSERT INTO datasets (site_id, name, kind) VALUES (1, ?, 'hindcast')", [name]
            )
    return path


def test_new_store_has_no_index_on_the_samples(tmp_path):
    with Store(tmp_path / "n.duckdb") as s:
        assert s.schema_version == SCHEMA_VERSION >= 9
        names = s.con.execute(
            "SELECT index_name FROM duckdb_indexes() WHERE table_name = 'samples'"
        )
        assert names.fetchall() == []


def test_a_repeated_time_within_a_batch_is_refused_naming_it(two_datasets):
    t = hourly("2000-01-01", 6)
    t = t.append(t[[2]])  # 02:00 twice, not in order
    with Store(two_datasets) as s:
        with pytest.raises(InputError, match=r"^f\.csv: time 2000-01-01T02:00:00Z appears twice"):
            with s.transaction():
                s.insert_samples(rows(t, hs=np.ones(7)), 1, source="f.csv")
        # the same time in two datasets is two keys; twice in one of them is refused
        ids = np.array([1, 2, 1, 2])
        four = t[[0, 0, 1, 1]]
        with s.transaction():
            assert s.insert_samples(rows(four, ids, hs=np.ones(4)), source="g") == 4
        with pytest.raises(
            InputError, match=r"time 2000-01-01T05:00:00Z appears twice for dataset 2"
        ):
            with s.transaction():
                s.insert_samples(
                    rows(t[[5, 4, 5, 0]], np.array([2, 2, 2, 1]), hs=np.ones(4)),
                    source="h",
                )
    got = samples_of(two_datasets)
    assert len(got) == 4 and repeats(got) == 0


def test_a_repeated_time_in_a_frame_is_refused_and_changes_nothing(two_datasets):
    t = hourly("2000-01-01", 4)
    t = t.insert(2, t[1])
    frame = pd.DataFrame({"hs": np.arange(5.0)}, index=t)
    with Store(two_datasets) as s:
        for fresh in (True, False):
            with pytest.raises(InputError, match="time 2000-01-01T01:00:00Z appears twice"):
                with s.transaction():
                    write_samples(s, 1, frame, on_conflict="error", source="f", fresh=fresh)
    assert samples_of(two_datasets).empty


def test_rows_the_store_holds_are_refused_or_skipped(two_datasets):
    t = hourly("2000-01-01", 10)
    with Store(two_datasets) as s:
        with s.transaction():
            s.insert_samples(rows(t[:6], hs=hs_at(t[:6])), 1, source="first")
        with pytest.raises(
            ConflictError,
            match=r"^second: the store already holds samples for dataset 1 at "
            r"2000-01-01T04:00:00Z, dataset 1 at 2000-01-01T05:00:00Z: one row per dataset",
        ):
            with s.transaction():
                s.insert_samples(rows(t[4:], hs=hs_at(t[4:])), 1, source="second")
        with s.transaction():  # skip: only the times not stored go in
            assert (
                s.insert_samples(rows(t[4:], hs=hs_at(t[4:])), 1, source="x", existing="skip") == 4
            )
        with s.transaction():  # another dataset's rows of the same times are its own
            assert s.insert_samples(rows(t, hs=hs_at(t)), 2, source="y") == 10
    got = samples_of(two_datasets)
    assert repeats(got) == 0
    assert got.groupby("dataset_id").size().to_dict() == {1: 10, 2: 10}


@pytest.mark.parametrize("seed", range(3))
def test_overlapping_files_never_repeat_a_time(tmp_path, seed):
    """Random overlapping periods, some files twice, two variables from two files: the store
    equals the plain union (each time once, its value the one every file gives)."""
    rng = np.random.default_rng(seed)
    path = tmp_path / "o.duckdb"
    want: set[pd.Timestamp] = set()
    tp_times: set[pd.Timestamp] = set()
    files = []
    for i in range(5):
        start = pd.Timestamp("2001-01-01", tz="UTC") + pd.Timedelta(hours=int(rng.integers(0, 200)))
        t = hourly(str(start), int(rng.integers(1, 120)))
        cols = {"hs": hs_at(t)}
        if i % 2:
            cols["tp"] = hs_at(t) + 5
            tp_times |= set(t)
        files.append(csv(tmp_path / f"f{i}.csv", t, **cols))
        want |= set(t)
    with Store(path) as s:
        for f in files + files[:2]:  # the first two again (unchanged: same sha256)
            ingest_files(s, [f], site="x", progress=False)
        ingest_files(s, files[-1:], site="x", progress=False, on_conflict="replace")
        ingest_files(s, [files[0]], site="x", kind="measured", progress=False)  # a second source
    got = samples_of(path)
    assert repeats(got) == 0
    hind = got[got["dataset_id"] == 1].set_index("time")
    assert set(pd.DatetimeIndex(hind.index).tz_localize("UTC")) == want
    np.testing.assert_allclose(hind["hs"], hs_at(pd.DatetimeIndex(hind.index)))
    has_tp = hind["tp"].notna()
    assert set(pd.DatetimeIndex(hind.index[has_tp]).tz_localize("UTC")) == tp_times
    assert (got["dataset_id"] == 2).sum() == len(pd.read_csv(files[0]))


def test_a_concurrent_writer_of_one_dataset_fails_and_changes_nothing(two_datasets):
    """Two transactions of one process (DuckDB's only concurrent writers) never both write a
    dataset: without the claim each would insert times the other's snapshot does not show."""
    t = hourly("2000-01-01", 72)

    def part(i: int, j: int) -> pa.Table:
        return rows(t[i:j], hs=hs_at(t[i:j]))

    with Store(two_datasets) as a, Store(two_datasets) as b:
        # a dataset never written: both open at once, the second to commit fails
        with pytest.raises(StoreError, match="another writer wrote the same rows"):
            with a.transaction():
                a.insert_samples(part(0, 24), 1, source="a")
                with b.transaction():
                    b.insert_samples(part(0, 48), 1, source="b")
        # b's snapshot taken before a commits, its write after: a's rows are not in b's view
        with b.transaction():
            assert b.one("SELECT count(*) FROM samples")[0] == 48
            with a.transaction():
                assert a.insert_samples(part(48, 60), 1, source="a", existing="skip") == 12
            with pytest.raises(StoreError, match="^b: another writer is writing the samples of "):
                b.insert_samples(part(48, 72), 1, source="b", existing="skip")
        # b holds the dataset: a fails at once
        with b.transaction():
            assert b.insert_samples(part(60, 66), 1, source="b") == 6
            with pytest.raises(StoreError, match="^a: another writer is writing the samples of "):
                with a.transaction():
                    a.insert_samples(part(60, 72), 1, source="a", existing="skip")
        # writers of different datasets do not hold each other up
        with a.transaction(), b.transaction():
            a.insert_samples(part(66, 72), 1, source="a")
            b.insert_samples(part(0, 72), 2, source="b")
    got = samples_of(two_datasets)
    assert repeats(got) == 0
    assert got.groupby("dataset_id").size().to_dict() == {1: 72, 2: 72}


def test_ingests_in_threads_never_repeat_a_time(tmp_path):
    path = tmp_path / "t.duckdb"
    t = hourly("2000-01-01", 3000)
    spans = {tmp_path / f"{i}.csv": t[i * 500 : i * 500 + 2000] for i in range(3)}
    files = [csv(f, span, hs=hs_at(span)) for f, span in spans.items()]
    with Store(path) as s:
        ingest_files(
            s, [csv(tmp_path / "seed.csv", t[:1], hs=hs_at(t[:1]))], site="x", progress=False
        )
    outcome: dict[Path, str] = {}
    go = threading.Barrier(len(files))

    def ingest(f: Path) -> None:
        with Store(path) as s:
            go.wait()
            try:
                ingest_files(s, [f], site="x", progress=False)
                outcome[f] = "ok"
            except StoreError as exc:
                outcome[f] = str(exc)

    threads = [threading.Thread(target=ingest, args=(f,)) for f in files]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    said = list(outcome.values())
    assert "ok" in said and all(o == "ok" or "another writer" in o for o in said), said
    got = samples_of(path)
    assert repeats(got) == 0
    # the oracle: the union of the seed's time and those of the files that went in
    want = {t[0]}.union(*(set(spans[f]) for f in files if outcome[f] == "ok"))
    assert set(pd.DatetimeIndex(got["time"]).tz_localize("UTC")) == want
    assert len(got) == len(want)


def _as_version_8(path: Path) -> None:
    """Turn a current store back into what data migration 8 left: the unique index, no
    ``sample_writes``, no record of 9."""
    con = duckdb.connect(str(path))
    try:
        con.execute("DROP TABLE sample_writes")
        con.execute("CREATE UNIQUE INDEX samples_key ON samples (dataset_id, time)")
        con.execute("DELETE FROM schema_migrations WHERE namespace = 'data' AND version = 9")
    finally:
        con.close()


def test_a_store_of_version_8_drops_its_index_and_keeps_the_key(tmp_path):
    path = tmp_path / "v8.duckdb"
    t = hourly("2000-01-01", 100)
    with Store(path) as s:
        ingest_files(
            s, [csv(tmp_path / "a.csv", t[:60], hs=hs_at(t[:60]))], site="x", progress=False
        )
    _as_version_8(path)
    before = samples_of(path)
    with Store(path) as s:
        assert s.schema_version == 9
        assert (
            s.con.execute(
                "SELECT count(*) FROM duckdb_indexes() WHERE table_name = 'samples'"
            ).fetchone()[0]
            == 0
        )
        assert s.con.execute("SELECT * FROM sample_writes").fetchall() == [(1, 0)]
        pd.testing.assert_frame_equal(
            s.con.execute("SELECT * FROM samples ORDER BY time").df(), before
        )
        (r,) = ingest_files(
            s, [csv(tmp_path / "b.csv", t[40:], hs=hs_at(t[40:]))], site="x", progress=False
        )
        assert (r.n_inserted, r.n_merged) == (40, 0)
    got = samples_of(path)
    assert len(got) == 100 and repeats(got) == 0


def test_the_store_before_namespaces_upgrades_and_keeps_the_key(tmp_path):
    """The fixture wxops wrote at data migration 5 (tests/data/make_store_before_namespaces.py)."""
    path = tmp_path / "old.duckdb"
    with gzip.open(FIXTURE, "rb") as src, open(path, "wb") as dst:
        shutil.copyfileobj(src, dst)
    n_old = len(samples_of(path))
    t = hourly("2000-01-01", 72)  # the fixture holds 48 hours from 2000-01-01 of site "old"
    with Store(path) as s:
        assert s.schema_version == SCHEMA_VERSION
        assert (
            s.con.execute(
                "SELECT count(*) FROM duckdb_indexes() WHERE table_name = 'samples'"
            ).fetchone()[0]
            == 0
        )
        old = s.series("old", ["hs"])
        f = csv(tmp_path / "more.csv", t, hs=np.r_[old["hs"].to_numpy(), np.full(24, 2.0)])
        (r,) = ingest_files(s, [f], site="old", progress=False)
        assert (r.n_inserted, r.n_merged) == (24, 0)
    got = samples_of(path)
    assert len(got) == n_old + 24 and repeats(got) == 0


def test_only_the_store_inserts_samples():
    """Every writer takes Store.insert_samples: no other code inserts into (or copies to) samples."""
    import re

    writes = re.compile(r"(INSERT\s+(OR\s+\w+\s+)?INTO|COPY)\s+samples\b", re.I)
    packages = ("weather", "operability", "activities", "reports", "data", "wxops")
    found = [
        str(f.relative_to(ROOT))
        for top in packages
        for f in sorted((ROOT / top).rglob("*.py"))
        if writes.search(f.read_text(errors="replace"))
    ]
    assert found == ["weather/store.py"]


@pytest.mark.parametrize("seed", range(40))
def test_the_batch_check_against_pandas(seed):
    """``_check_unique_keys`` refuses exactly the batches pandas finds a repeated key in, and
    otherwise gives each dataset's first and last time (sorted or not, one dataset or several)."""
    from wxops.weather.store import _check_unique_keys

    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 60))
    one = seed % 3 == 0
    ids = np.full(n, 7, np.int64) if one else rng.integers(1, 4, n).astype(np.int64)
    hours = rng.choice(200 if seed % 2 else n, size=n, replace=bool(seed % 2))
    if seed % 5 == 0:
        order = np.lexsort((hours, ids))
        ids, hours = ids[order], hours[order]
    times = np.datetime64("2000-01-01T00:00", "us") + hours.astype("timedelta64[h]")
    frame = pd.DataFrame({"dataset_id": ids, "time": times})
    if frame.duplicated().any():
        with pytest.raises(InputError, match="appears twice"):
            _check_unique_keys(7 if one else ids, times, "b")
        return
    got = _check_unique_keys(7 if one else ids, times, "b")
    want = frame.groupby("dataset_id")["time"].agg(lo="min", hi="max")
    pd.testing.assert_frame_equal(got, want, check_dtype=False, check_index_type=False)
