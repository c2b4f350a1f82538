"""Registered grids in the DuckDB store: metadata and provenance; the values stay in their files.

The tables ``grids`` and ``grid_files`` belong to this module: their migrations are
:data:`GRID_MIGRATIONS`, registered under the store namespace ``"grid"`` and applied by
:func:`ensure_tables` (:meth:`Store.require <wxops.weather.store.Store.require>`) before any
use, so the data layer names none of them and a store where no grid was ever registered gets
none. Stores written before the namespace hold the tables made by ``CREATE TABLE IF NOT
EXISTS`` at first registration: grid migration 1 is those tables, so the store only records it
(see ``docs/grid.md``). The readers (:func:`list_grids`, :func:`grid_row`) bring a store that
holds the tables up to date (once, with write access on a read-only store, as at open) and
answer "no grids" from one that does not, without writing.

``grids`` keeps one row per grid: the location of its data (NetCDF files or a
Zarr store), chunking, canonical variables with their source names and
units, dimensions, time span and step, and the number of sea points;
``grid_files`` the provenance of every file (size, sha256).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from wxops.grid.source import GridSource, open_grid
from wxops.weather.errors import DataError, InputError
from wxops.weather.ingest import sha256_of
from wxops.weather.paths import resolved
from wxops.weather.store import Store, register_migrations

__all__ = [
    "GRID",
    "GRID_MIGRATIONS",
    "ensure_tables",
    "grid_row",
    "list_grids",
    "load_grid",
    "register_grid",
]

#: the grid registry's namespace in the store's ``schema_migrations``
GRID = "grid"

#: the grid tables, versions 1..n of their own namespace (append; never edit an applied one).
#: Version 1 is the tables this module made with ``CREATE TABLE IF NOT EXISTS`` before the
#: namespace, column for column, so a store that has them only records it.
GRID_MIGRATIONS: list[tuple[int, str, str]] = [
    (
        1,
        "grids and grid_files",
        """
CREATE TABLE grids (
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
CREATE TABLE grid_files (
    grid        VARCHAR NOT NULL,
    path        VARCHAR NOT NULL,
    size_bytes  BIGINT,
    sha256      VARCHAR,
    PRIMARY KEY (grid, path)
);
""",
    ),
]

register_migrations(GRID, GRID_MIGRATIONS)


def ensure_tables(store: Store) -> None:
    """Create the grid tables or bring them up to date (cheap once done on a store).

    The one place this module makes sure of its tables: a writer calls it before its
    transaction; a reader through :func:`_ready`, only when the store holds grid tables.
    """
    store.require(GRID)


def _ready(store: Store) -> bool:
    """Whether the store holds grid tables; if so they are brought up to date first.

    A store where no grid was ever registered has none and gets none (a lookup on it,
    read-only or not, writes nothing); one with the tables, recorded or made before the
    namespace (``CREATE TABLE IF NOT EXISTS``), is brought up to date as a writer would.
    """
    found = bool(
        store.one("SELECT count(*) FROM information_schema.tables WHERE table_name = 'grids'")[0]
    )
    if found:
        ensure_tables(store)
    return found


def register_grid(
    store: Store,
    name: str,
    paths: Sequence[str | Path],
    *,
    chunks: tuple[int, int] | None = None,
    mapping: dict[str, str] | None = None,
    replace: bool = False,
    sources: Sequence[str | Path] | None = None,
) -> dict[str, Any]:
    """Open ``paths`` as one grid (checks it reads) and record it under ``name``.

    ``sources``: the files a Zarr store was made from (their size and sha256 are the
    provenance recorded; default: ``paths`` themselves).

    Returns the stored row as a dict. The sea mask is computed once here (one
    lazy pass over the data) to report the number of sea points.
    """
    if not name or any(c in name for c in "/\\ "):
        raise InputError(f"grid name {name!r}: use letters, digits, '-' or '_'")
    paths = [resolved(p, "grid file") for p in paths]  # a symlink loop is named, not a RuntimeError
    src = open_grid(paths, name=name, chunks=chunks, mapping=mapping)
    sea = int(sea_mask(src).sum())
    ensure_tables(store)
    if store.one("SELECT count(*) FROM grids WHERE name = ?", [name])[0] and not replace:
        raise InputError(
            f"grid {name!r} is already registered in {store.path}: choose another name "
            "or give --replace"
        )
    fmt = (
        "zarr"
        if len(paths) == 1 and (paths[0].suffix == ".zarr" or paths[0].is_dir())
        else "netcdf"
    )
    files = [Path(p).resolve() for p in (sources or paths) if Path(p).is_file()]
    cy, cx = src.chunks[0][0], src.chunks[1][0]
    with store.transaction() as con:
        con.execute("DELETE FROM grids WHERE name = ?", [name])
        con.execute("DELETE FROM grid_files WHERE grid = ?", [name])
        con.execute(
            """INSERT INTO grids (name, data_format, location, chunks, variables, mapping, n_times,
                       n_latitude, n_longitude, n_sea, lat_min, lat_max, lon_min, lon_max, start_time,
                       end_time, step_h) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)""",
            [
                name,
                fmt,
                json.dumps([str(p) for p in paths]),
                json.dumps({"latitude": cy, "longitude": cx}),
                json.dumps(src.attrs.get("source_variables", {})),
                json.dumps(mapping or {}),
                src.times.size,
                src.latitude.size,
                src.longitude.size,
                sea,
                float(src.latitude.min()),
                float(src.latitude.max()),
                float(src.longitude.min()),
                float(src.longitude.max()),
                src.times[0].tz_localize(None),
                src.times[-1].tz_localize(None),
                src.step / pd.Timedelta(hours=1),
            ],
        )
        for p in files:
            con.execute(
                "INSERT INTO grid_files VALUES (?, ?, ?, ?)",
                [name, str(p), p.stat().st_size, sha256_of(p)],
            )
    return grid_row(store, name)


def sea_mask(src: GridSource) -> np.ndarray:
    """Points where any mapped variable has a value at any time (computed lazily, block by block)."""
    import dask.array as da

    masks = [da.isfinite(a).any(axis=0) for a in src.raw.values()]
    return np.asarray(da.stack(masks).any(axis=0).compute(scheduler="threads"))


def list_grids(store: Store) -> pd.DataFrame:
    """Registered grids, one row each."""
    if not _ready(store):
        return pd.DataFrame(
            columns=[
                "grid",
                "data_format",
                "n_latitude",
                "n_longitude",
                "n_sea",
                "start",
                "end",
                "step_h",
                "variables",
            ]
        )
    df = store.con.execute("""SELECT name AS grid, data_format, n_latitude, n_longitude, n_sea,
                              start_time AS start, end_time AS "end", step_h, variables
                              FROM grids ORDER BY name""").df()
    df["variables"] = [",".join(json.loads(v)) for v in df["variables"]]
    return df


def grid_row(store: Store, name: str) -> dict[str, Any]:
    """A registered grid's row, JSON columns decoded, with its files; DataError if unknown."""
    row = None
    if _ready(store):
        cur = store.con.execute("SELECT * FROM grids WHERE name = ?", [name])
        cols = [d[0] for d in cur.description]
        vals = cur.fetchone()
        row = dict(zip(cols, vals)) if vals else None
    if row is None:
        known = list_grids(store)["grid"].tolist()
        hint = (
            f"; registered: {', '.join(known)}"
            if known
            else "; register one with wxops grid add NAME FILES"
        )
        raise DataError(f"unknown grid {name!r} in {store.path}{hint}")
    for k in ("location", "chunks", "variables", "mapping"):
        row[k] = json.loads(row[k]) if row[k] else None
    files = store.con.execute(
        "SELECT path, size_bytes, sha256 FROM grid_files WHERE grid = ? ORDER BY path", [name]
    ).df()
    row["files"] = files.to_dict(orient="records")
    return row


def load_grid(
    store: Store, name: str, *, chunks: tuple[int, int] | None = None, check: bool = False
) -> GridSource:
    """Open a registered grid lazily (its stored chunking unless ``chunks``).

    ``check``: verify each file's size and sha256 against the registration
    (sizes are always checked: a file replaced under the same name is an error).
    """
    row = grid_row(store, name)
    if row["data_format"] == "zarr" and not Path(row["location"][0]).exists():
        raise DataError(f"grid {name!r}: Zarr store {row['location'][0]} is gone")
    for f in row["files"] if row["data_format"] == "netcdf" else []:
        p = Path(f["path"])
        if not p.exists():
            raise DataError(
                f"grid {name!r}: file {p} is gone (registered {row['created_at']:%Y-%m-%d})"
            )
        if p.stat().st_size != f["size_bytes"] or (check and sha256_of(p) != f["sha256"]):
            raise DataError(
                f"grid {name!r}: file {p} changed since it was registered; "
                "register it again (wxops grid add --replace)"
            )
    ch = chunks or (row["chunks"]["latitude"], row["chunks"]["longitude"])
    return open_grid(row["location"], name=name, chunks=ch, mapping=row["mapping"] or None)
