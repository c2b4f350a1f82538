"""Store lifecycle (issue 15): foreign, damaged, newer and half-migrated stores; I/O errors; the key.

Every case ends in a :class:`StoreError` with a message that says what is wrong and what to do,
or in a repaired store; never in a DuckDB traceback, and a failed write changes nothing.
"""

from __future__ import annotations

import errno
import shutil

import duckdb
import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from wxops.cli import cli
from wxops.weather.errors import ConflictError, StoreError
from wxops.weather.ingest import ingest_files
from wxops.weather.schema import MIGRATIONS, SCHEMA_VERSION
from wxops.weather.store import Store


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    """A small store with one site (5,000 hourly steps)."""
    d = tmp_path_factory.mktemp("lifecycle")
    t = pd.date_range("2000-01-01", periods=5000, freq="h")
    csv = d / "a.csv"
    pd.DataFrame({"time": t.strftime("%Y-%m-%dT%H:%M"), "hs": np.linspace(0.5, 3, t.size)}).to_csv(
        csv, index=False
    )
    path = d / "base.duckdb"
    with Store(path) as s:
        ingest_files(s, [csv], site="x", progress=False)
    return path


def copy(base, tmp_path, name="s.duckdb"):
    return shutil.copy(base, tmp_path / name)


def sql(path, *statements):
    con = duckdb.connect(str(path))
    for s in statements:
        con.execute(s)
    con.close()


def test_store_newer_than_the_code_is_refused(base, tmp_path):
    p = copy(base, tmp_path)
    sql(p, f"INSERT INTO schema_migrations VALUES ('data', {SCHEMA_VERSION + 1}, 'future', now())")
    for ro in (False, True):
        with pytest.raises(
            StoreError,
            match=rf"has data schema version {SCHEMA_VERSION + 1}, newer than this wxops knows "
            rf"\(up to {SCHEMA_VERSION}\): upgrade wxops",
        ):
            Store(p, read_only=ro)


def test_lost_migration_rows_are_repaired(base, tmp_path):
    p = copy(base, tmp_path)
    sql(p, "DROP TABLE schema_migrations")
    with Store(p, read_only=True) as s:  # a reader repairs it (with write access, once)
        assert s.schema_version == SCHEMA_VERSION
        assert len(s.series("x")) == 5000
        names = [
            r[0]
            for r in s.con.execute(
                "SELECT name FROM schema_migrations WHERE namespace = 'data' ORDER BY version"
            ).fetchall()
        ]
    # data migration 2 creates nothing (its tables moved to the service namespace): re-applied
    assert names == [m[1] if m[0] == 2 else f"{m[1]} (record repaired)" for m in MIGRATIONS]


def test_half_applied_migration_without_its_row_is_refused(base, tmp_path):
    p = copy(base, tmp_path)
    sql(p, "DELETE FROM schema_migrations WHERE version = 3", "DROP TABLE splices")
    with pytest.raises(
        StoreError,
        match=r"lacks the record of data migration 3 \(unique sample key; splice provenance\) but "
        # data migration 9 dropped 3's index: not looked for
        r"holds part of it \(sample_origins; missing splices\): restore it from a backup",
    ):
        Store(p)


def test_duplicates_found_while_migrating_are_a_clear_error(base, tmp_path):
    p = copy(base, tmp_path)
    # the store as a wxops before data migration 3 left it, with a repeated row
    sql(
        p,
        "DROP TABLE sample_writes",
        "DROP TABLE splices",
        "DROP TABLE sample_origins",
        "DELETE FROM schema_migrations WHERE namespace = 'data' AND version IN (3, 9)",
        "INSERT INTO samples (dataset_id, time, hs) SELECT dataset_id, time, hs FROM samples ORDER BY time LIMIT 1",
    )
    with pytest.raises(
        StoreError,
        match=r"cannot bring the store .* to data schema version 3 \(unique sample key; "
        r"splice provenance\): the samples hold 1 repeated \(dataset, time\) pairs "
        r"\(first: dataset 1 at 2000-01-01T00:00:00Z\).*the store was not changed",
    ):
        Store(p)
    con = duckdb.connect(str(p), read_only=True)
    assert (
        con.execute("SELECT count(*) FROM schema_migrations WHERE version = 3").fetchone()[0] == 0
    )
    con.close()


@pytest.mark.parametrize("fraction", [0.1, 0.5])
def test_cut_store_file_is_a_clear_error(base, tmp_path, fraction):
    p = tmp_path / "cut.duckdb"
    data = base.read_bytes()
    p.write_bytes(data[: int(len(data) * fraction)])
    with pytest.raises(
        StoreError, match=r"(cannot (open|read) the store .*cut\.duckdb).*(damaged|backup)"
    ):
        with Store(p, read_only=True) as s:
            s.series("x")


def test_foreign_file_is_a_clear_error(tmp_path):
    p = tmp_path / "notes.duckdb"
    p.write_text("hello\n" * 1000)
    with pytest.raises(
        StoreError, match=r"cannot open the store .*notes\.duckdb.*not a valid DuckDB database"
    ):
        Store(p)
    r = CliRunner().invoke(cli, ["--db", str(p), "sites"])
    assert (
        r.exit_code == 1
        and r.stderr.count("\n") == 1
        and r.stderr.startswith("error: cannot open the store")
    )


class FailingCommit:
    """A connection whose COMMIT fails as a full disk makes it fail."""

    def __init__(self, con):
        self._con = con

    def execute(self, q, *a):
        if q.strip().upper() == "COMMIT":
            raise duckdb.IOException("IO Error: Could not write file: No space left on device")
        return self._con.execute(q, *a)

    def __getattr__(self, name):
        return getattr(self._con, name)


def test_disk_full_at_commit_changes_nothing(base, tmp_path):
    p = copy(base, tmp_path)
    csv = tmp_path / "b.csv"
    csv.write_text("time,hs\n2010-01-01T00:00,1\n2010-01-01T01:00,2\n")
    s = Store(p)
    before = s.one("SELECT count(*) FROM samples")[0]
    real = s._con
    s._con = FailingCommit(real)
    with pytest.raises(
        StoreError,
        match=r"could not write to the store .*No space left on device; disk full\?\): "
        r"nothing was changed",
    ):
        ingest_files(s, [csv], site="x", progress=False)
    s._con = real
    assert s.one("SELECT count(*) FROM samples")[0] == before
    s.close()


def test_conflict_keeps_its_own_error(base, tmp_path):
    p = copy(base, tmp_path)
    csv = tmp_path / "c.csv"
    csv.write_text("time,hs\n2000-01-01T00:00,9\n2000-01-01T01:00,9\n")
    with Store(p) as s, pytest.raises(ConflictError):
        ingest_files(s, [csv], site="x", progress=False)


def test_export_to_a_missing_folder_or_a_full_disk(base, tmp_path, monkeypatch):
    p = copy(base, tmp_path)
    runner = CliRunner()
    r = runner.invoke(
        cli, ["--db", str(p), "export", "x", "--to", str(tmp_path / "nope" / "x.csv")]
    )
    assert (
        r.exit_code == 1
        and r.stderr
        == f"error: {tmp_path / 'nope' / 'x.csv'}: folder {tmp_path / 'nope'} does not exist\n"
    )

    def full(self, path, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(pd.DataFrame, "to_csv", full)
    target = tmp_path / "x.csv"
    r = runner.invoke(cli, ["--db", str(p), "export", "x", "--to", str(target)])
    assert (
        r.exit_code == 1
        and r.stderr
        == f"error: {target}: cannot write: no space left on device (disk full); nothing was written\n"
    )
    assert list(tmp_path.glob("*x.csv*")) == []  # no half-written file, no temporary left behind


def test_info_on_a_one_sample_site(tmp_path):
    f = tmp_path / "one.csv"
    f.write_text("time,hs\n2020-01-01T00:00,1.5\n")
    db = str(tmp_path / "s.duckdb")
    runner = CliRunner()
    assert runner.invoke(cli, ["--db", db, "ingest", str(f), "--site", "one"]).exit_code == 0
    r = runner.invoke(cli, ["--db", db, "info", "one"])
    assert r.exit_code == 0 and "step unknown (one sample)  steps 1  stored 1" in r.stdout


def test_unexpected_exception_is_one_line_and_debug_shows_the_traceback(tmp_path, monkeypatch):
    import wxops.weather.info as info

    def boom(*a, **k):
        raise ValueError("secret content of a file")

    monkeypatch.setattr(info, "site_info", boom)
    f = tmp_path / "a.csv"
    f.write_text("time,hs\n2020-01-01T00:00,1.5\n2020-01-01T01:00,1.5\n")
    db = str(tmp_path / "s.duckdb")
    runner = CliRunner()
    runner.invoke(cli, ["--db", db, "ingest", str(f), "--site", "a"])
    r = runner.invoke(cli, ["--db", db, "info", "a"])
    assert r.exit_code == 1
    assert (
        r.stderr
        == "error: unexpected ValueError in wxops.commands.data.info; run with `--debug` for the traceback\n"
    )
    r = runner.invoke(cli, ["--db", db, "--debug", "info", "a"])
    assert isinstance(r.exception, ValueError)


@pytest.mark.slow  # a writer process killed (about 5 s)
def test_a_store_a_killed_writer_left_opens(tmp_path):
    """A writer killed before its checkpoint leaves a write-ahead log whose replay needs
    core_functions and icu (the tables' ``now() AT TIME ZONE 'UTC'`` defaults); DuckDB would
    try to download them and, offline, refuse the store. It opens, with what was committed."""
    import subprocess
    import sys

    from wxops.weather.store import Store

    db = tmp_path / "k.duckdb"
    code = (
        "import os, sys\n"
        "from wxops.weather.store import Store\n"
        "s = Store(sys.argv[1])\n"
        "s.con.execute('CREATE TABLE extra (x INTEGER)')\n"
        "os._exit(9)\n"  # no close, no checkpoint: the log stays beside the file
    )
    subprocess.run([sys.executable, "-c", code, str(db)], check=False, timeout=120)
    assert db.with_suffix(".duckdb.wal").exists()
    with Store(db, read_only=True) as s:
        assert s.sites().empty
