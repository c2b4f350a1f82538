"""The DuckDB store: schema and migrations, idempotent ingest, merging, conflicts, QC, locking, series."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import time

import numpy as np
import pandas as pd
import pytest

from wxops.weather.errors import ConflictError, DataError, InputError, StoreError, StoreLockedError
from wxops.weather.info import site_info
from wxops.weather.ingest import ingest_files
from wxops.weather.schema import MIGRATIONS, SCHEMA_VERSION
from wxops.weather.store import Store


def write_csv(path, times, **cols):
    df = pd.DataFrame({"time": pd.DatetimeIndex(times).strftime("%Y-%m-%dT%H:%M:%SZ"), **cols})
    df.to_csv(path, index=False)
    return path


def hourly(start, n):
    return pd.date_range(start, periods=n, freq="h", tz="UTC")


def test_new_store_has_current_schema(tmp_path):
    with Store(tmp_path / "s.duckdb") as s:
        assert s.schema_version == SCHEMA_VERSION
        applied = s.con.execute(
            "SELECT version, name FROM schema_migrations WHERE namespace = 'data' ORDER BY version"
        ).fetchall()
        assert [a[0] for a in applied] == [m[0] for m in MIGRATIONS]


def test_migration_path_applies_only_missing_steps(tmp_path, monkeypatch):
    import wxops.weather.store as store_mod

    path = tmp_path / "s.duckdb"
    monkeypatch.setattr(store_mod, "MIGRATIONS", MIGRATIONS[:1])
    Store(path).close()
    extra = (999, "test column", "ALTER TABLE sites ADD COLUMN test_col INTEGER")
    monkeypatch.setattr(store_mod, "MIGRATIONS", MIGRATIONS[:1] + [extra])
    with Store(path, read_only=True) as s:  # a reader migrates once, then reads
        assert s.schema_version == 999
        cols = [r[0] for r in s.con.execute("DESCRIBE sites").fetchall()]
        assert "test_col" in cols


def test_read_only_store_must_exist(tmp_path):
    with pytest.raises(StoreError, match="no store"):
        Store(tmp_path / "missing.duckdb", read_only=True)


def test_ingest_roundtrip_values_and_attrs(store, tmp_path):
    t = hourly("2020-01-01", 48)
    hs = np.linspace(0.5, 3.0, 48)
    f = write_csv(tmp_path / "a.csv", t, hs=hs, tp=np.full(48, 8.0))
    (r,) = ingest_files(store, [f], site="x", kind="measured")
    assert (r.status, r.n_inserted, r.n_merged) == ("ingested", 48, 0)
    df = store.series("x")
    assert list(df.columns) == ["hs", "tp"]
    assert str(df.index.tz) == "UTC" and df.index.name == "time"
    np.testing.assert_allclose(df["hs"].to_numpy(), hs)
    assert df.attrs["step_h"] == 1.0 and df.attrs["kind"] == "measured"
    ds = store.dataset("x")
    assert ds["hs"].attrs["standard_name"] == "sea_surface_wave_significant_height"
    assert ds["hs"].attrs["units"] == "m"
    np.testing.assert_allclose(ds["hs"].values, hs)


def test_reingest_same_file_changes_nothing(store, tmp_path):
    f = write_csv(tmp_path / "a.csv", hourly("2020-01-01", 24), hs=np.arange(24) / 10 + 0.1)
    ingest_files(store, [f], site="x")
    before = store.con.execute("SELECT count(*) FROM samples").fetchone()[0]
    (r,) = ingest_files(store, [f], site="x")
    assert r.status == "unchanged"
    assert store.con.execute("SELECT count(*) FROM samples").fetchone()[0] == before == 24
    assert store.con.execute("SELECT count(*) FROM sources").fetchone()[0] == 1


def test_overlapping_files_merge(store, tmp_path):
    t = hourly("2020-01-01", 30)
    hs = np.arange(30) / 10 + 0.1
    a = write_csv(tmp_path / "a.csv", t[:20], hs=hs[:20])
    b = write_csv(tmp_path / "b.csv", t[10:], hs=hs[10:], tp=np.full(20, 7.0))
    ingest_files(store, [a], site="x")
    (r,) = ingest_files(store, [b], site="x")
    assert (r.n_inserted, r.n_merged) == (10, 10)  # 10 new steps; 10 old steps gain tp
    df = store.series("x")
    assert len(df) == 30
    np.testing.assert_allclose(df["hs"].to_numpy(), hs)
    assert df["tp"].isna().sum() == 10 and (df["tp"].dropna() == 7.0).all()


def test_conflicting_values_raise_naming_first_timestamp(store, tmp_path):
    t = hourly("2020-01-01", 10)
    a = write_csv(tmp_path / "a.csv", t, hs=np.full(10, 1.0))
    hs_b = np.full(10, 1.0)
    hs_b[4] = 2.0
    b = write_csv(tmp_path / "b.csv", t, hs=hs_b)
    ingest_files(store, [a], site="x")
    with pytest.raises(ConflictError, match=r"2020-01-01T04:00:00Z.*hs 1 in store vs 2"):
        ingest_files(store, [b], site="x")
    assert store.series("x")["hs"].iloc[4] == 1.0
    ingest_files(store, [b], site="x", on_conflict="keep")
    assert store.series("x")["hs"].iloc[4] == 1.0
    c = write_csv(tmp_path / "c.csv", t, hs=hs_b + 0.0)
    (r,) = ingest_files(store, [c], site="x", on_conflict="replace")
    assert r.n_merged == 1
    assert store.series("x")["hs"].iloc[4] == 2.0


def test_failed_ingest_leaves_store_unchanged(store, tmp_path):
    good = write_csv(tmp_path / "good.csv", hourly("2020-01-01", 5), hs=np.ones(5))
    bad = tmp_path / "bad.csv"
    bad.write_text("time,hs\n2020-01-02T00:00:00Z,1.0\nnot-a-date,2.0\n")
    with pytest.raises(InputError, match="bad.csv"):
        ingest_files(store, [good, bad], site="x")
    assert store.con.execute("SELECT count(*) FROM samples").fetchone()[0] == 0
    assert store.con.execute("SELECT count(*) FROM sites").fetchone()[0] == 0


def test_qc_flags_exclude_but_keep_values(store, tmp_path):
    hs = np.array([1.0, -0.5, 31.0, 2.0])
    tp = np.array([8.0, 0.0, 41.0, 8.0])
    f = write_csv(
        tmp_path / "a.csv", hourly("2020-01-01", 4), hs=hs, tp=tp, wave_dir=[10, 360, 400, -1]
    )
    (r,) = ingest_files(store, [f], site="x")
    assert r.qc_flags == {
        "hs": 2,
        "tp": 2,
        "wave_dir": 2,
    }  # 360 becomes 0 (north), 400 and -1 flagged
    df = store.series("x")
    assert df["hs"].isna().tolist() == [False, True, True, False]
    raw = store.series("x", qc=False)
    np.testing.assert_allclose(raw["hs"].to_numpy(), hs)
    info = site_info(store, "x")
    assert info["variables"]["hs"] == {"count": 2, "missing": 2, "qc_flagged": 2, "units": "m"}


def test_series_regular_grid_and_window(store, tmp_path):
    t = hourly("2020-01-01", 10).delete([3, 4, 5])
    f = write_csv(tmp_path / "a.csv", t, hs=np.arange(7.0) + 1)
    ingest_files(store, [f], site="x")
    df = store.series("x")
    assert len(df) == 10 and df["hs"].isna().sum() == 3
    assert len(store.series("x", regular=False)) == 7
    sub = store.series("x", start="2020-01-01T06:00", end="2020-01-01 08:00Z")
    assert list(sub["hs"]) == [4.0, 5.0, 6.0]
    info = site_info(store, "x")
    assert info["n_steps"] == 10 and info["gaps"][0]["missing_steps"] == 3
    assert info["gaps"][0]["after"] == "2020-01-01T02:00:00Z"


def test_series_errors_name_what_exists(store, tmp_path):
    f = write_csv(tmp_path / "a.csv", hourly("2020-01-01", 3), hs=[1.0, 2.0, 3.0])
    ingest_files(store, [f], site="x")
    with pytest.raises(DataError, match="unknown site 'y'.*x"):
        store.series("y")
    with pytest.raises(DataError, match="has no tp; it has hs"):
        store.series("x", ["hs", "tp"])
    with pytest.raises(DataError, match="no forecast"):
        store.series("x", kind="forecast")
    g = write_csv(tmp_path / "b.csv", hourly("2020-01-01", 3), hs=[1.0, 2.0, 3.0])
    ingest_files(store, [g], site="x", kind="measured")
    with pytest.raises(DataError, match="several datasets"):
        store.series("x")
    assert store.series("x", kind="measured").attrs["kind"] == "measured"


def test_forecast_issues_coexist(store, tmp_path):
    valid = hourly("2020-01-01T06:00", 6)
    for k, issued in enumerate(["2020-01-01T00:00Z", "2020-01-01T06:00Z"]):
        f = write_csv(tmp_path / f"fc{k}.csv", valid, hs=np.full(6, 1.0 + k))
        ingest_files(store, [f], site="x", kind="forecast", issued=pd.Timestamp(issued))
    issues = store.forecast_issues("x")
    assert len(issues) == 2 and issues["horizon_h"].tolist() == [11.0, 5.0]
    assert store.series("x", kind="forecast")["hs"].iloc[0] == 2.0  # latest
    assert store.series("x", kind="forecast", issued="2020-01-01T03:00Z")["hs"].iloc[0] == 1.0
    arch = store.forecast_archive("x", ["hs"])
    assert len(arch) == 12 and arch["lead_h"].min() == 0.0 and arch["lead_h"].max() == 11.0


def test_forecast_issued_nat_means_latest(store, tmp_path):
    # a missing issue time (NaT, as a frame's empty cell reads) is "latest", like None; it used
    # to reach the ``issued <= t`` comparison as None and fail with a TypeError
    valid = hourly("2020-01-01T06:00", 6)
    for k, issued in enumerate(["2020-01-01T00:00Z", "2020-01-01T06:00Z"]):
        f = write_csv(tmp_path / f"fc{k}.csv", valid, hs=np.full(6, 1.0 + k))
        ingest_files(store, [f], site="x", kind="forecast", issued=pd.Timestamp(issued))
    for issued in (None, "latest", pd.NaT):
        assert store.resolve_dataset("x", kind="forecast", issued=issued)["issued"] == (
            pd.Timestamp("2020-01-01T06:00")
        )
    assert store.series("x", kind="forecast", issued=pd.NaT)["hs"].iloc[0] == 2.0
    with pytest.raises(DataError, match="no forecast issued at or before 2019-12-31T00:00:00Z"):
        store.resolve_dataset("x", kind="forecast", issued="2019-12-31T00:00Z")


def test_row_is_never_none(store):
    assert store.row("SELECT count(*), 7 FROM sites") == (0, 7)
    assert store.one("SELECT 1 WHERE false") is None
    with pytest.raises(StoreError, match="one-row query returned no row: SELECT 1 WHERE false"):
        store.row("\n  SELECT 1 WHERE false")


@pytest.mark.slow  # a few seconds: the slow tier (CI runs it)
def test_second_writer_waits_then_fails_clearly(tmp_path):
    path = tmp_path / "s.duckdb"
    Store(path).close()
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            textwrap.dedent(f"""
        import duckdb, sys, time
        con = duckdb.connect({str(path)!r})
        print("locked", flush=True)
        time.sleep(30)
    """),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(
            StoreLockedError,
            match=rf"in use by a writer \(process {holder.pid}: python -c\)"
            r".*gave up after 0.5 s",
        ):
            Store(path, lock_timeout_s=0.5)
    finally:
        holder.kill()
        holder.wait()
    Store(path).close()  # free again


@pytest.mark.slow  # a few seconds: the slow tier (CI runs it)
def test_lock_message_names_a_reader_and_readers_let_the_writer_in(tmp_path):
    path = tmp_path / "s.duckdb"
    Store(path).close()
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            textwrap.dedent(f"""
        import duckdb, time
        con = duckdb.connect({str(path)!r}, read_only=True)
        print("reading", flush=True)
        time.sleep(30)
    """),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "reading"
        with pytest.raises(StoreLockedError, match=rf"in use by a reader \(process {holder.pid}"):
            Store(path, lock_timeout_s=0.2)
    finally:
        holder.kill()
        holder.wait()
    # a wxops reader releases its connection once idle: a writer gets in between reads
    from wxops.weather.store import IDLE_RELEASE_S

    reader = Store(path, read_only=True)
    reader.sites()
    time.sleep(2 * IDLE_RELEASE_S)
    writer = Store(path, lock_timeout_s=0.5)
    writer.close()
    assert reader.sites().empty  # and the reader reconnects on its next read
    reader.close()


@pytest.mark.slow
def test_kill_9_mid_ingest_leaves_store_consistent(tmp_path):
    path = tmp_path / "s.duckdb"
    n = 400_000
    big = write_csv(
        tmp_path / "big.csv", hourly("1980-01-01", n), hs=np.full(n, 1.5), tp=np.full(n, 9.0)
    )
    small = write_csv(tmp_path / "small.csv", hourly("1970-01-01", 10), hs=np.ones(10))
    with Store(path) as s:
        ingest_files(s, [small], site="x")
    code = textwrap.dedent(f"""
        import sys
        from wxops.weather.store import Store
        from wxops.weather.ingest import ingest_files
        import wxops.weather.ingest as ing
        orig = ing.write_samples
        def slow(*a, **k):
            out = orig(*a, **k)
            print("written", flush=True)
            import time; time.sleep(30)
            return out
        ing.write_samples = slow
        ingest_files(Store({str(path)!r}), [{str(big)!r}], site="x")
    """)
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "written"  # rows inserted, transaction still open
    finally:
        p.kill()
        p.wait()
    with Store(path) as s:
        assert s.con.execute("SELECT count(*) FROM samples").fetchone()[0] == 10
        assert s.con.execute("SELECT count(*) FROM sources").fetchone()[0] == 1
        (r,) = ingest_files(s, [big], site="x")  # and the same file ingests cleanly afterwards
        assert r.n_inserted == n


def test_file_ending_half_way_through_a_line_is_refused_whole(store, tmp_path):
    good = write_csv(
        tmp_path / "good.csv", hourly("2020-01-01", 5), hs=np.ones(5), tp=np.full(5, 8.0)
    )
    ingest_files(store, [good], site="x")
    cut = tmp_path / "cut.csv"
    full = write_csv(
        tmp_path / "full.csv", hourly("2020-02-01", 5), hs=np.ones(5), tp=np.full(5, 8.0)
    )
    text = full.read_text()
    cut.write_text(text[: text.rindex(",")])  # the last line loses its last field, no newline
    with pytest.raises(InputError, match=r"cut.csv.*line 6"):
        ingest_files(store, [cut], site="x")
    assert store.con.execute("SELECT count(*) FROM samples").fetchone()[0] == 5
    assert store.con.execute("SELECT count(*) FROM sources").fetchone()[0] == 1
