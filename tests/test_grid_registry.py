"""The grid registry's tables as the store's migration namespace ``grid``.

A store where no grid was ever registered has no grid tables, also after ``grid list`` or
``grid info`` (read-only or not); the first registration creates them as grid migration 1; a
store written before the namespace (the tables made by ``CREATE TABLE IF NOT EXISTS`` at first
use) only records that migration and keeps its rows, also when opened read-only; ``wxops grid
add|list|info`` work on all of them.
"""

from __future__ import annotations

import json
from pathlib import Path

import duckdb
import pytest
from click.testing import CliRunner

from wxops.cli import cli
from wxops.grid.registry import (
    GRID,
    GRID_MIGRATIONS,
    grid_row,
    list_grids,
    load_grid,
    register_grid,
)
from wxops.weather.errors import DataError
from wxops.weather.store import Store

EXCERPT = Path(__file__).parent / "data" / "era_interim_excerpt.nc"  # 4 x 4 points, 10 days
GRID_TABLES = {"grids", "grid_files"}

#: what wxops.grid.registry ran at every registration before the namespace (commit 328d74d),
#: word for word: the tables of a store written then
OLD_DDL = """
CREATE TABLE IF NOT EXISTS grids (
    name         VARCHAR PRIMARY KEY,
    data_format  VARCHAR NOT NULL,      -- 'netcdf' or 'zarr'
    location     JSON NOT NULL,         -- the files (absolute paths), in order
    chunks       JSON NOT NULL,         -- points per block {latitude, longitude}
    variables    JSON NOT NULL,         -- canonical -> {source, units}
    mapping      JSON,                  -- --map given at registration
    n_times      BIGINT NOT NULL,
    n_latitude   INTEGER NOT NULL,
    n_longitude  INTEGER NOT NULL,
    n_sea        BIGINT,                -- points with any value
    lat_min DOUBLE, lat_max DOUBLE, lon_min DOUBLE, lon_max DOUBLE,
    start_time   TIMESTAMP NOT NULL,    -- UTC
    end_time     TIMESTAMP NOT NULL,
    step_h       DOUBLE NOT NULL,
    created_at   TIMESTAMP NOT NULL DEFAULT (now() AT TIME ZONE 'UTC')
);
CREATE TABLE IF NOT EXISTS grid_files (
    grid        VARCHAR NOT NULL,
    path        VARCHAR NOT NULL,
    size_bytes  BIGINT,
    sha256      VARCHAR,
    PRIMARY KEY (grid, path)
);
"""


def run(db: Path, *args: str, ok: bool = True):
    res = CliRunner().invoke(cli, ["--db", str(db), *args], catch_exceptions=False)
    if ok:
        assert res.exit_code == 0, res.output
    return res


def _query(path: Path, sql: str) -> list[tuple]:
    con = duckdb.connect(str(path), read_only=True)
    try:
        return con.execute(sql).fetchall()
    finally:
        con.close()


def tables(path: Path) -> set[str]:
    return {r[0] for r in _query(path, "SELECT table_name FROM information_schema.tables")}


def grid_records(path: Path) -> list[tuple]:
    """The ``grid`` rows of ``schema_migrations`` as ``(version, name)``."""
    return _query(
        path,
        f"SELECT version, name FROM schema_migrations WHERE namespace = '{GRID}' ORDER BY 1",
    )


def columns(path: Path) -> list[tuple]:
    """The grid tables' columns as DuckDB describes them (name, type, nullability, default, key)."""
    return _query(
        path,
        "SELECT table_name, column_name, data_type, is_nullable, column_default "
        "FROM information_schema.columns WHERE table_name IN ('grids', 'grid_files') ORDER BY ALL",
    ) + _query(
        path,
        "SELECT table_name, constraint_type, constraint_column_names::VARCHAR "
        "FROM duckdb_constraints() WHERE table_name IN ('grids', 'grid_files') ORDER BY ALL",
    )


def rows(path: Path) -> dict[str, list[tuple]]:
    return {t: _query(path, f"SELECT * FROM {t} ORDER BY ALL") for t in sorted(GRID_TABLES)}


def old_store(path: Path) -> Path:
    """A data store with the grid tables made the old way and one grid registered in them.

    The rows are those a registration of the excerpt wrote (one grid, one file), typed in
    as SQL so that the store holds exactly what the old code left: tables, rows, no record.
    """
    Store(path).close()
    con = duckdb.connect(str(path))
    try:
        con.execute(OLD_DDL)
        con.execute(
            "INSERT INTO grids (name, data_format, location, chunks, variables, mapping, n_times, "
            "n_latitude, n_longitude, n_sea, lat_min, lat_max, lon_min, lon_max, start_time, "
            "end_time, step_h, created_at) VALUES ('old', 'netcdf', ?, "
            """'{"latitude": 2, "longitude": 2}', """
            """'{"hs": {"source": "swh", "units": "m"}}', """
            "'{}', 10, 4, 4, 8, 42.25, 44.5, -5.0, -2.75, TIMESTAMP '2018-09-01', "
            "TIMESTAMP '2018-09-10', 24.0, TIMESTAMP '2026-06-01 12:00')",
            [json.dumps([str(EXCERPT.resolve())])],
        )
        con.execute(
            "INSERT INTO grid_files VALUES ('old', ?, ?, 'abc')",
            [str(EXCERPT.resolve()), EXCERPT.stat().st_size],
        )
    finally:
        con.close()
    return path


def test_migration_1_is_the_old_tables_column_for_column(tmp_path):
    old = old_store(tmp_path / "old.duckdb")
    new = tmp_path / "new.duckdb"
    with Store(new) as s:
        register_grid(s, "g", [EXCERPT], chunks=(2, 2))
    assert columns(old) == columns(new)
    assert [m[0] for m in GRID_MIGRATIONS] == [1]


def test_a_data_store_gets_no_grid_tables_until_a_grid_is_registered(tmp_path):
    path = tmp_path / "s.duckdb"
    with Store(path) as s:
        assert list_grids(s).empty
        with pytest.raises(DataError, match="unknown grid 'g' in .*register one with wxops grid"):
            grid_row(s, "g")
        assert GRID not in s.schema_versions
    assert not tables(path) & GRID_TABLES
    assert grid_records(path) == []
    with Store(path) as s:
        row = register_grid(s, "g", [EXCERPT], chunks=(2, 2))
        assert s.schema_versions[GRID] == 1
    assert row["n_latitude"] == 4 and row["n_times"] == 10 and row["n_sea"] == 8
    assert tables(path) >= GRID_TABLES
    assert grid_records(path) == [(1, "grids and grid_files")]
    with Store(path) as s:  # a second registration applies nothing again
        register_grid(s, "h", [EXCERPT])
        assert list_grids(s)["grid"].tolist() == ["g", "h"]
    assert grid_records(path) == [(1, "grids and grid_files")]


def test_a_store_with_the_old_tables_records_version_1_and_keeps_its_rows(tmp_path):
    path = old_store(tmp_path / "old.duckdb")
    before = rows(path)
    assert grid_records(path) == []
    with Store(path) as s:
        got = list_grids(s)
        assert s.schema_versions[GRID] == 1
    assert got["grid"].tolist() == ["old"] and got["variables"].tolist() == ["hs"]
    assert grid_records(path) == [(1, "grids and grid_files (record repaired)")]
    assert rows(path) == before
    with Store(path) as s:  # and it takes new grids beside the old one
        register_grid(s, "new", [EXCERPT], chunks=(2, 2))
        assert grid_row(s, "old")["files"] == [
            {"path": str(EXCERPT.resolve()), "size_bytes": EXCERPT.stat().st_size, "sha256": "abc"}
        ]
    after = rows(path)
    assert [r for r in after["grids"] if r[0] == "old"] == before["grids"]
    assert [r[0] for r in after["grids"]] == ["new", "old"]
    assert grid_records(path) == [(1, "grids and grid_files (record repaired)")]


def test_read_only_lookups_write_nothing_on_a_store_without_grids(tmp_path):
    path = tmp_path / "s.duckdb"
    Store(path).close()
    before = path.read_bytes()
    with Store(path, read_only=True) as s:
        assert list_grids(s).empty
        with pytest.raises(DataError, match="unknown grid 'g'"):
            grid_row(s, "g")
        assert s.read_only
    assert path.read_bytes() == before
    assert not tables(path) & GRID_TABLES


def test_read_only_open_of_an_old_store_records_once_and_reads(tmp_path):
    path = old_store(tmp_path / "old.duckdb")
    before = rows(path)
    with Store(path, read_only=True) as s:
        row = grid_row(s, "old")
        assert s.read_only
        assert s.schema_versions[GRID] == 1
        src = load_grid(s, "old")
    assert row["variables"] == {"hs": {"source": "swh", "units": "m"}}
    assert src.latitude.size == 4 and src.times.size == 10 and src.chunks[0][0] == 2
    assert grid_records(path) == [(1, "grids and grid_files (record repaired)")]
    assert rows(path) == before
    recorded = path.read_bytes()
    with Store(path, read_only=True) as s:  # recorded: the next read-only open writes nothing
        assert list_grids(s)["grid"].tolist() == ["old"]
    assert path.read_bytes() == recorded


def test_read_only_open_of_a_registered_grid(tmp_path):
    path = tmp_path / "s.duckdb"
    with Store(path) as s:
        register_grid(s, "g", [EXCERPT], chunks=(2, 2))
    before = path.read_bytes()
    with Store(path, read_only=True) as s:
        assert grid_row(s, "g")["data_format"] == "netcdf"
        assert load_grid(s, "g", check=True).latitude.size == 4
    assert path.read_bytes() == before


def test_cli_add_list_info_on_a_new_store(tmp_path):
    db = tmp_path / "w.duckdb"
    Store(db).close()  # a data store (grid list opens it read-only)
    assert json.loads(run(db, "grid", "list", "--format", "json").stdout) == []
    assert not tables(db) & GRID_TABLES
    res = run(db, "grid", "add", "e", str(EXCERPT), "--chunks", "2,2", "--format", "json")
    added = json.loads(res.stdout)[0]
    assert added["points"] == "4 x 4" and added["sea_points"] == 8 and added["step_h"] == 24.0
    assert added["variables"] == "hs" and added["files"] == 1 and added["chunks"] == "2 x 2"
    listed = json.loads(run(db, "grid", "list", "--format", "json").stdout)
    assert [(g["grid"], g["n_latitude"], g["n_sea"]) for g in listed] == [("e", 4, 8)]
    info = json.loads(run(db, "grid", "info", "e", "--format", "json").stdout)
    assert info["files"][0]["path"] == str(EXCERPT.resolve())
    assert grid_records(db) == [(1, "grids and grid_files")]
    res = run(db, "grid", "add", "e", str(EXCERPT), ok=False)
    assert res.exit_code != 0 and "grid 'e' is already registered" in res.output


def test_cli_zarr_rechunk_opens_the_files_as_registration_does(tmp_path):
    """``--zarr`` reads the files with the same open call as ``open_grid``: same values."""
    import numpy as np
    import xarray as xr

    db = tmp_path / "w.duckdb"
    target = tmp_path / "e.zarr"
    res = run(db, "grid", "add", "z", str(EXCERPT), "--chunks", "2,2", "--zarr", str(target))
    assert "registered grid 'z'" in res.output
    with Store(db, read_only=True) as s:
        row = grid_row(s, "z")
    assert row["data_format"] == "zarr" and row["files"][0]["path"] == str(EXCERPT.resolve())
    with xr.open_zarr(target, consolidated=False) as z, xr.open_dataset(EXCERPT) as nc:
        assert z["swh"].chunks == ((10,), (2, 2), (2, 2))
        np.testing.assert_array_equal(z["swh"].values, nc["swh"].values)


def test_cli_list_on_an_old_store(tmp_path):
    db = old_store(tmp_path / "old.duckdb")
    listed = json.loads(run(db, "grid", "list", "--format", "json").stdout)
    assert [g["grid"] for g in listed] == ["old"]
    assert grid_records(db) == [(1, "grids and grid_files (record repaired)")]


def test_real_era_interim_added_to_an_old_store(real_data, tmp_path):
    files = [str(real_data / "era-interim" / f) for f in ("test.nc", "ecmwf.nc")]
    db = old_store(tmp_path / "old.duckdb")
    row = json.loads(run(db, "grid", "add", "erai", *files, "--format", "json").stdout)[0]
    assert row["points"] == "87 x 107" and row["sea_points"] == 3434 and row["times"] == 60
    listed = json.loads(run(db, "grid", "list", "--format", "json").stdout)
    assert [g["grid"] for g in listed] == ["erai", "old"]
    assert grid_records(db) == [(1, "grids and grid_files (record repaired)")]
