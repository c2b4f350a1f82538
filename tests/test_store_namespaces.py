"""Migration namespaces (issue 11): the data layer's, the store's bookkeeping and the service's.

A new data store holds no service tables; the service adds them through
:func:`wxops.service.store.ready`; a store written before the namespaces (data migrations 1-5,
the service tables from data migration 2) opens without loss; lost records are repaired per
namespace; a namespace newer than the code is refused by name; two processes opening one store
at once are safe.
"""

from __future__ import annotations

import gzip
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import duckdb
import pandas as pd
import pytest

import wxops.weather.store as store_mod
from wxops.service.store import SERVICE_MIGRATIONS, history, ready, record_run, remember_file
from wxops.weather.errors import StoreError
from wxops.weather.schema import MIGRATIONS, SCHEMA_VERSION
from wxops.weather.store import Store, register_migrations

FIXTURE = Path(__file__).parent / "data" / "store_before_namespaces.duckdb.gz"
SERVICE_OBJECTS = {"runs", "decisions", "ingested_files", "run_id_seq"}
GO = {"decision": "GO", "now": "2030-01-01T00:00:00Z", "reason": "window found", "t_r_h": 6.0}


def objects(path) -> set[str]:
    con = duckdb.connect(str(path), read_only=True)
    try:
        rows = con.execute(
            "SELECT table_name FROM information_schema.tables UNION ALL "
            "SELECT sequence_name FROM duckdb_sequences()"
        ).fetchall()
    finally:
        con.close()
    return {r[0] for r in rows}


def records(path) -> list[tuple]:
    """``schema_migrations`` as ``(namespace, version, name)``, in order."""
    con = duckdb.connect(str(path), read_only=True)
    try:
        return con.execute(
            "SELECT namespace, version, name FROM schema_migrations ORDER BY ALL"
        ).fetchall()
    finally:
        con.close()


def sql(path, *statements):
    con = duckdb.connect(str(path))
    try:
        for s in statements:
            con.execute(s)
    finally:
        con.close()


def dump(path) -> dict[str, list[tuple]]:
    """Every table's rows (sorted), read with plain DuckDB."""
    con = duckdb.connect(str(path), read_only=True)
    try:
        tables = [
            r[0] for r in con.execute("SELECT table_name FROM information_schema.tables").fetchall()
        ]
        return {t: con.execute(f"SELECT * FROM {t} ORDER BY ALL").fetchall() for t in tables}
    finally:
        con.close()


def one_run(store: Store, job: str = "j") -> int:
    """Record a run with one GO decision; its run_id."""
    return record_run(
        store,
        job=job,
        site="old",
        trigger="manual",
        started_at=pd.Timestamp.now(tz="UTC"),
        status="ok",
        decisions=[("lift", "lift.toml", GO)],
    )


def old_store_from_sql(path: Path) -> Path:
    """A store as wxops wrote it before namespaces, made from the SQL of the migrations.

    The bookkeeping table without a namespace, data migrations 1-5 recorded, and data
    migration 2's SQL being what service migration 1 now is (word for word).
    """
    old_sql = {m[0]: m[2] for m in MIGRATIONS} | {2: SERVICE_MIGRATIONS[0][2]}
    sql(
        path,
        "CREATE TABLE schema_migrations (version INTEGER PRIMARY KEY, name VARCHAR NOT NULL, "
        "applied_at TIMESTAMP NOT NULL)",
        *[old_sql[v] for v in sorted(old_sql)],
        *[
            f"INSERT INTO schema_migrations VALUES ({v}, 'step {v}', TIMESTAMP '2026-01-0{v} 00:00')"
            for v in sorted(old_sql)
        ],
        "INSERT INTO sites (name) VALUES ('old')",
        "INSERT INTO runs (job, trigger, started_at, finished_at, status) VALUES "
        "('nightly', 'manual', TIMESTAMP '2026-01-01', TIMESTAMP '2026-01-01', 'ok')",
        "INSERT INTO decisions (run_id, job, operation, decided_at, decision) VALUES "
        "(1, 'nightly', 'lift', TIMESTAMP '2026-01-01', 'NO-GO')",
        "INSERT INTO ingested_files VALUES ('/in/a.csv', 'ab', 'nightly', 'old', 'hindcast', "
        "'ingested', NULL, TIMESTAMP '2026-01-01')",
    )
    return path


def old_store_from_fixture(path: Path) -> Path:
    """The store wxops (commit bd196e5) wrote: tests/data/make_store_before_namespaces.py."""
    with gzip.open(FIXTURE, "rb") as src, open(path, "wb") as dst:
        shutil.copyfileobj(src, dst)
    return path


@pytest.fixture(params=["fixture", "sql"])
def old_store(request, tmp_path) -> Path:
    make = old_store_from_fixture if request.param == "fixture" else old_store_from_sql
    return make(tmp_path / "old.duckdb")


def test_new_data_store_has_no_service_tables(tmp_path):
    path = tmp_path / "s.duckdb"
    with Store(path) as s:
        assert s.schema_versions == {"data": SCHEMA_VERSION, "store": 1}
    assert not objects(path) & SERVICE_OBJECTS
    assert {r[0] for r in records(path)} == {"store", "data"}


def test_service_use_adds_its_tables_once(tmp_path):
    path = tmp_path / "s.duckdb"
    Store(path).close()
    # a reader (wxops history) migrates once, with write access
    with Store(path, read_only=True) as s:
        assert history(s).empty
        assert s.read_only
    assert objects(path) >= SERVICE_OBJECTS
    assert ("service", 1, "runs and decisions") in records(path)
    with Store(path) as s:
        assert one_run(s) == 1
        assert s.schema_versions == {"data": SCHEMA_VERSION, "service": 1, "store": 1}
        assert list(history(s).decision) == ["GO"]
    assert [r for r in records(path) if r[0] == "service"] == [("service", 1, "runs and decisions")]


def test_history_on_a_store_without_the_service_is_empty_not_a_traceback(tmp_path):
    from click.testing import CliRunner

    from wxops.cli import cli

    path = tmp_path / "s.duckdb"
    Store(path).close()
    r = CliRunner().invoke(cli, ["--db", str(path), "history", "--format", "json"])
    assert r.exit_code == 0, r.output
    assert r.output.strip() == "[]"


def test_old_store_opens_without_loss(old_store):
    before = dump(old_store)
    assert {len(r) for r in before["schema_migrations"]} == {3}  # the old shape: no namespace
    # data-only code: converts the bookkeeping, leaves the service tables alone
    with Store(old_store) as s:
        assert s.schema_versions == {"data": SCHEMA_VERSION, "store": 1}
    after = dump(old_store)
    # every table but the bookkeeping is untouched, row for row; columns a later data migration
    # added (samples' water level, tide, surge) are appended, and empty
    width = {t: len(v[0]) for t, v in before.items() if v}
    # (newer data migrations may also add tables: only the old ones are compared)
    assert {
        t: [r[: width.get(t, len(r))] for r in v]
        for t, v in after.items()
        if t in before and t != "schema_migrations"
    } == {t: v for t, v in before.items() if t != "schema_migrations"}
    assert all(
        x is None for t, v in after.items() for r in v if t == "samples" for x in r[width[t] :]
    )
    # the old records are kept as the data layer's (version, name, applied_at as they were)
    # (and the data migrations written since the fixture are applied after them)
    data_records = [r[1:] for r in after["schema_migrations"] if r[0] == "data"]
    assert data_records[: len(before["schema_migrations"])] == before["schema_migrations"]
    assert [r[0] for r in data_records] == list(range(1, SCHEMA_VERSION + 1))
    with Store(old_store, read_only=True) as s:
        # the service recognises its tables (made by data migration 2): recorded, not re-run
        ready(s)
        old_runs = history(s, runs=True)
    assert ("service", 1, "runs and decisions (record repaired)") in records(old_store)
    assert len(old_runs) == 1
    with Store(old_store) as s:
        assert one_run(s, job="nightly") == 2  # the old sequence continues
        remember_file(
            s,
            Path("/in/new.csv"),
            "cd",
            job="nightly",
            site="old",
            kind="hindcast",
            status="ingested",
        )
        assert list(history(s).run_id) == [2, 1]
        assert s.one("SELECT count(*) FROM ingested_files")[0] == 2
    final = dump(old_store)
    for t in ("sites", "datasets", "sources", "samples", "runs", "decisions", "ingested_files"):
        assert set(before[t]) <= {r[: width.get(t, len(r))] for r in final[t]}, t


def test_bookkeeping_conversion_is_one_transaction(tmp_path, monkeypatch):
    path = old_store_from_sql(tmp_path / "old.duckdb")
    before = dump(path)
    broken = dict(store_mod._BOOKKEEPING_SQL)
    broken["single"] += ";\nSELECT error('disk gone')"
    monkeypatch.setattr(store_mod, "_BOOKKEEPING_SQL", broken)
    with pytest.raises(
        StoreError, match=r"to store schema version 1 .*disk gone; the store was not changed"
    ):
        Store(path)
    assert dump(path) == before  # the old table, its rows, no half-made copy
    monkeypatch.undo()
    Store(path).close()
    assert [r[:2] for r in records(path) if r[0] != "data"] == [("store", 1)]


@pytest.mark.parametrize(
    "lost, repaired",
    [
        ("namespace = 'service'", [("service", 1, "runs and decisions (record repaired)")]),
        (
            "namespace = 'data' AND version IN (1, 3)",
            [
                ("data", 1, "sites, datasets, sources and samples (record repaired)"),
                ("data", 3, "unique sample key; splice provenance (record repaired)"),
            ],
        ),
        (
            "namespace = 'store'",
            [("store", 1, "schema_migrations keyed by (namespace, version) (record repaired)")],
        ),
    ],
)
def test_lost_records_are_repaired_per_namespace(tmp_path, lost, repaired):
    path = tmp_path / "s.duckdb"
    with Store(path) as s:
        ready(s)
    full = records(path)
    sql(path, f"DELETE FROM schema_migrations WHERE {lost}")
    with Store(path, read_only=True) as s:
        ready(s)
    now = records(path)
    assert sorted(set(now) - set(full)) == repaired
    assert {r[:2] for r in now} == {r[:2] for r in full}


def test_lost_bookkeeping_table_is_rebuilt_for_every_namespace(tmp_path):
    path = tmp_path / "s.duckdb"
    with Store(path) as s:
        ready(s)
    full = {r[:2] for r in records(path)}
    sql(path, "DROP TABLE schema_migrations")
    with Store(path) as s:
        ready(s)
    assert {r[:2] for r in records(path)} == full
    assert ("service", 1, "runs and decisions (record repaired)") in records(path)


def test_half_present_service_tables_without_their_record_are_refused(tmp_path):
    path = tmp_path / "s.duckdb"
    with Store(path) as s:
        ready(s)
    sql(path, "DELETE FROM schema_migrations WHERE namespace = 'service'", "DROP TABLE decisions")
    with Store(path) as s:  # the data layer does not look at the service's tables
        with pytest.raises(
            StoreError,
            match=r"lacks the record of service migration 1 \(runs and decisions\) but holds part of "
            r"it \(ingested_files, run_id_seq, runs; missing decisions\): restore it from a backup",
        ):
            ready(s)


@pytest.mark.parametrize(
    "namespace, known", [("data", SCHEMA_VERSION), ("store", 1), ("service", 1)]
)
@pytest.mark.parametrize("read_only", [False, True])
def test_namespace_newer_than_the_code_is_refused_by_name(tmp_path, namespace, known, read_only):
    path = tmp_path / "s.duckdb"
    with Store(path) as s:
        ready(s)
    sql(path, f"INSERT INTO schema_migrations VALUES ('{namespace}', {known + 1}, 'future', now())")
    message = (
        rf"has {namespace} schema version {known + 1}, newer than this wxops knows "
        rf"\(up to {known}\): upgrade wxops to use it"
    )
    if namespace == "service":
        with Store(path, read_only=read_only) as s:  # data-only use is not affected
            assert len(s.sites()) == 0
            with pytest.raises(StoreError, match=message):
                ready(s)
    else:
        with pytest.raises(StoreError, match=message):
            Store(path, read_only=read_only)


def test_register_migrations_checks_its_input(store):
    register_migrations("service", SERVICE_MIGRATIONS)  # the same list again: a no-op
    with pytest.raises(ValueError, match="already registered with other migrations"):
        register_migrations("service", [(1, "other", "CREATE TABLE other (x INTEGER)")])
    for reserved in ("data", "store", "Bad-Name"):
        with pytest.raises(ValueError, match="cannot register migrations under the namespace"):
            register_migrations(reserved, [])
    with pytest.raises(ValueError, match=r"numbered 1\.\.n in order"):
        register_migrations("gaps", [(2, "x", "SELECT 1")])
    with pytest.raises(ValueError, match="no migrations are registered under the namespace 'nope'"):
        store.require("nope")


def test_a_registered_namespace_migrates_in_order(tmp_path, monkeypatch):
    monkeypatch.setattr(store_mod, "_REGISTRY", dict(store_mod._REGISTRY))
    path = tmp_path / "s.duckdb"
    register_migrations("extra", [(1, "t", "CREATE TABLE extra_t (x INTEGER)")])
    with Store(path) as s:
        s.require("extra")
    monkeypatch.setattr(store_mod, "_REGISTRY", dict(store_mod._REGISTRY))
    del store_mod._REGISTRY["extra"]
    register_migrations(
        "extra",
        [
            (1, "t", "CREATE TABLE extra_t (x INTEGER)"),
            (2, "y", "ALTER TABLE extra_t ADD COLUMN y INTEGER"),
        ],
    )
    with Store(path, read_only=True) as s:
        s.require("extra")
        assert [r[0] for r in s.con.execute("DESCRIBE extra_t").fetchall()] == ["x", "y"]
    assert [r for r in records(path) if r[0] == "extra"] == [("extra", 1, "t"), ("extra", 2, "y")]


_OPENER = textwrap.dedent("""
    import sys, time
    import pandas as pd
    from wxops.service.store import ready, record_run
    from wxops.weather.store import Store
    path, start = sys.argv[1], float(sys.argv[2])
    time.sleep(max(0.0, start - time.time()))
    with Store(path, lock_timeout_s=30.0) as s:
        ready(s)
        record_run(s, job=sys.argv[3], site=None, trigger="manual",
                   started_at=pd.Timestamp.now(tz="UTC"), status="ok", decisions=[])
    print("ok", flush=True)
""")


@pytest.mark.slow  # about 3 s each (two interpreters): the slow tier, as the other lock tests
@pytest.mark.parametrize("kind", ["new", "old"])
def test_two_processes_opening_one_store_at_once(tmp_path, kind):
    import time

    path = tmp_path / "s.duckdb"
    if kind == "old":
        old_store_from_sql(path)
    start = time.time() + 1.5  # both past their imports, then at the same moment
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", _OPENER, str(path), str(start), f"job{i}"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for i in range(2)
    ]
    outs = [p.communicate(timeout=60) for p in procs]
    assert [o[0].strip() for o in outs] == ["ok", "ok"], [o[1][-500:] for o in outs]
    rec = [r[:2] for r in records(path)]
    assert len(rec) == len(set(rec))  # each step recorded once
    assert {("store", 1), ("service", 1)} <= set(rec)
    con = duckdb.connect(str(path), read_only=True)
    jobs = sorted(r[0] for r in con.execute("SELECT job FROM runs").fetchall())
    con.close()
    assert jobs == (["job0", "job1"] if kind == "new" else ["job0", "job1", "nightly"])
