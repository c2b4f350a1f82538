"""The store's schema as named, transactional migrations.

Each entry of :data:`MIGRATIONS` is ``(version, name, sql)``; a store records
what it has applied in ``schema_migrations`` and applies the rest, each in its
own transaction, when it is opened for writing. Append new steps; never edit
an applied one. These are the data layer's steps (namespace ``"data"`` in
``schema_migrations``); a layer above keeps its own tables under its own namespace
(:func:`wxops.weather.store.register_migrations`), so this file names none of them.

Times are stored as ``TIMESTAMP`` holding UTC (naive in DuckDB, made tz-aware
UTC on the way out). Sample values are stored as delivered (in canonical
units); QC ranges are applied on read (see :mod:`wxops.weather.variables`), so a
flagged value is excluded from statistics but never lost.
"""

from __future__ import annotations

__all__ = ["MIGRATIONS", "SCHEMA_VERSION"]

#: the variables migration 1 created columns for (frozen: a store never re-runs an applied
#: migration); variables added to the registry later get their columns in a later migration.
_V1_VARIABLES = (
    "hs",
    "tp",
    "tz",
    "tm01",
    "wave_dir",
    "wind_speed",
    "wind_dir",
    "current_speed",
    "current_dir",
    "swell_hs",
    "swell_tp",
    "wind_sea_hs",
)
#: the variables migration 5 added (frozen likewise)
_V5_VARIABLES = ("wind_speed_50m", "wind_speed_80m", "wind_speed_100m", "wind_speed_150m")
_sample_columns = ",\n    ".join(f"{name} DOUBLE" for name in _V1_VARIABLES)

MIGRATIONS: list[tuple[int, str, str]] = [
    (
        1,
        "sites, datasets, sources and samples",
        f"""
CREATE SEQUENCE site_id_seq START 1;
CREATE TABLE sites (
    site_id    INTEGER PRIMARY KEY DEFAULT nextval('site_id_seq'),
    name       VARCHAR NOT NULL UNIQUE,
    lat        DOUBLE,
    lon        DOUBLE,
    depth_m    DOUBLE,
    notes      VARCHAR,
    created_at TIMESTAMP NOT NULL DEFAULT (now() AT TIME ZONE 'UTC')
);
CREATE SEQUENCE dataset_id_seq START 1;
CREATE TABLE datasets (
    dataset_id INTEGER PRIMARY KEY DEFAULT nextval('dataset_id_seq'),
    site_id    INTEGER NOT NULL REFERENCES sites (site_id),
    name       VARCHAR NOT NULL,
    kind       VARCHAR NOT NULL CHECK (kind IN ('hindcast', 'measured', 'nrt', 'forecast')),
    provider   VARCHAR,
    issued     TIMESTAMP,          -- forecast issue time (UTC); NULL for other kinds
    step_s     DOUBLE,             -- native step, inferred from the data [s]
    created_at TIMESTAMP NOT NULL DEFAULT (now() AT TIME ZONE 'UTC')
);
CREATE SEQUENCE source_id_seq START 1;
CREATE TABLE sources (
    source_id   INTEGER PRIMARY KEY DEFAULT nextval('source_id_seq'),
    dataset_id  INTEGER NOT NULL REFERENCES datasets (dataset_id),
    file_name   VARCHAR NOT NULL,
    file_path   VARCHAR,
    size_bytes  BIGINT,
    sha256      VARCHAR NOT NULL,
    format      VARCHAR,
    ingested_at TIMESTAMP NOT NULL,
    n_records   BIGINT,
    n_inserted  BIGINT,
    n_merged    BIGINT,
    first_time  TIMESTAMP,
    last_time   TIMESTAMP,
    variables   JSON,              -- canonical -> {{"source": name, "units": units}}
    ignored     JSON,              -- source columns not mapped
    qc_flags    JSON               -- canonical -> number of values outside the QC range
);
CREATE TABLE samples (
    dataset_id INTEGER NOT NULL,
    time       TIMESTAMP NOT NULL,
    {_sample_columns}
);
""",
    ),
    (
        2,
        "runs and decisions (moved to the service namespace)",
        # The go/no-go service's tables moved to the service layer's own namespace
        # (wxops.service.store, service migration 1, the same SQL): a new store gets them only
        # when the service uses it. The step stays, a no-op, so that stores written before
        # keep it recorded and versions 3.. keep their numbers; such stores already hold the
        # tables, and the service namespace records them as present instead of re-creating them.
        "-- moved to the service namespace (wxops.service_store)\n",
    ),
]

MIGRATIONS.append(
    (
        3,
        "unique sample key; splice provenance",
        """
-- A store written before this key existed may hold repeated (dataset, time) rows: say so, change nothing.
SELECT CASE WHEN count(*) > 0 THEN error(
    'the samples hold ' || count(*) || ' repeated (dataset, time) pairs (first: dataset ' || min(dataset_id)
    || ' at ' || strftime(min(time), '%Y-%m-%dT%H:%M:%SZ') || '); remove the repeats or re-ingest into a new store')
    END
FROM (SELECT dataset_id, time FROM samples GROUP BY dataset_id, time HAVING count(*) > 1);
CREATE UNIQUE INDEX samples_key ON samples (dataset_id, time);
CREATE TABLE splices (
    dataset_id   INTEGER PRIMARY KEY,  -- the derived dataset
    primary_id   INTEGER NOT NULL,     -- the measured series it completes
    fill_id      INTEGER NOT NULL,     -- the hindcast its gaps are filled from
    variables    JSON NOT NULL,
    overlap      JSON,                 -- per variable: n, mean difference, correlation on the overlap
    created_at   TIMESTAMP NOT NULL
);
-- which dataset each stored value of a derived dataset came from, per time step and variable
CREATE TABLE sample_origins (
    dataset_id   INTEGER NOT NULL,
    time         TIMESTAMP NOT NULL,
    variable     VARCHAR NOT NULL,
    origin_id    INTEGER NOT NULL
);
""",
    )
)

MIGRATIONS.append(
    (
        4,
        "forecast ensemble members",
        """
-- An ensemble issue is one datasets row per member (same site, name and issued), so that
-- (dataset_id, time) stays the key of samples; NULL = a deterministic forecast.
ALTER TABLE datasets ADD COLUMN IF NOT EXISTS member INTEGER;
""",
    )
)

MIGRATIONS.append(
    (
        5,
        "wind at 50, 80, 100 and 150 m",
        "\n".join(
            f"ALTER TABLE samples ADD COLUMN IF NOT EXISTS {name} DOUBLE;" for name in _V5_VARIABLES
        ),
    )
)

MIGRATIONS.append(
    (
        6,
        "grid point of a dataset",
        """
-- A series taken from a grid (nearest sea point) records the grid point it came from and its
-- distance from the site's position (the site keeps the requested position); NULL for a series
-- of a point file.
ALTER TABLE datasets ADD COLUMN IF NOT EXISTS grid_lat DOUBLE;
ALTER TABLE datasets ADD COLUMN IF NOT EXISTS grid_lon DOUBLE;
ALTER TABLE datasets ADD COLUMN IF NOT EXISTS grid_distance_km DOUBLE;
""",
    )
)

#: the variables migration 7 added (frozen: a variable registered later gets its column in a
#: later migration of its own)
_V7_VARIABLES = ("water_level", "tide", "surge")
MIGRATIONS.append(
    (
        7,
        "water level, tide and surge",
        "\n".join(
            f"ALTER TABLE samples ADD COLUMN IF NOT EXISTS {name} DOUBLE;" for name in _V7_VARIABLES
        ),
    )
)
#: every variable a migration gave a column (tests/test_schema_columns.py: all of the registry)
MIGRATED_VARIABLES = _V1_VARIABLES + _V5_VARIABLES + _V7_VARIABLES

MIGRATIONS.append(
    (
        8,
        "dataset kind synthetic",
        # DuckDB can neither drop nor alter a CHECK constraint, nor a table another references:
        # the kind check is widened by rebuilding datasets (and sources, which references it) with
        # their rows, ids and the id sequence unchanged. CREATE OR REPLACE and TEMP: the
        # store's reconciliation of lost records (Store._reconcile) reads only plain CREATE
        # TABLE, which here is dataset_kinds alone.
        """
CREATE TEMP TABLE datasets_v8 AS SELECT * FROM datasets;
CREATE TEMP TABLE sources_v8 AS SELECT * FROM sources;
DROP TABLE sources;
DROP TABLE datasets;
CREATE OR REPLACE TABLE datasets (
    dataset_id INTEGER PRIMARY KEY DEFAULT nextval('dataset_id_seq'),
    site_id    INTEGER NOT NULL REFERENCES sites (site_id),
    name       VARCHAR NOT NULL,
    kind       VARCHAR NOT NULL CHECK (kind IN ('hindcast', 'measured', 'nrt', 'forecast', 'synthetic')),
    provider   VARCHAR,
    issued     TIMESTAMP,
    step_s     DOUBLE,
    created_at TIMESTAMP NOT NULL DEFAULT (now() AT TIME ZONE 'UTC'),
    member     INTEGER,
    grid_lat   DOUBLE,
    grid_lon   DOUBLE,
    grid_distance_km DOUBLE
);
INSERT INTO datasets SELECT * FROM datasets_v8;
CREATE OR REPLACE TABLE sources (
    source_id   INTEGER PRIMARY KEY DEFAULT nextval('source_id_seq'),
    dataset_id  INTEGER NOT NULL REFERENCES datasets (dataset_id),
    file_name   VARCHAR NOT NULL,
    file_path   VARCHAR,
    size_bytes  BIGINT,
    sha256      VARCHAR NOT NULL,
    format      VARCHAR,
    ingested_at TIMESTAMP NOT NULL,
    n_records   BIGINT,
    n_inserted  BIGINT,
    n_merged    BIGINT,
    first_time  TIMESTAMP,
    last_time   TIMESTAMP,
    variables   JSON,
    ignored     JSON,
    qc_flags    JSON
);
INSERT INTO sources SELECT * FROM sources_v8;
DROP TABLE datasets_v8;
DROP TABLE sources_v8;
-- the kinds the check allows, as data (and the object that tells a store whose record of this
-- step was lost that it has been applied)
CREATE TABLE dataset_kinds (kind VARCHAR PRIMARY KEY, since INTEGER NOT NULL);
INSERT INTO dataset_kinds VALUES ('hindcast', 1), ('measured', 1), ('nrt', 1), ('forecast', 1),
    ('synthetic', 8);
""",
    )
)

MIGRATIONS.append(
    (
        9,
        "sample key kept by the writers",
        # DuckDB's unique index checked the (dataset, time) key row by row in every insert (bulk
        # inserts of millions of rows 2-8x slower than without it, issue 25). The key is kept by
        # the one path every writer takes instead (Store.insert_samples): a vectorised check of
        # the batch and of the stored rows in its time range, before the insert, under a claim on
        # the dataset's row here, which makes two transactions writing one dataset at once
        # conflict (an update or a repeated primary key), so one of them fails and changes nothing.
        """
DROP INDEX IF EXISTS samples_key;
-- one row per dataset whose samples were written: how many transactions wrote them
CREATE TABLE sample_writes (dataset_id INTEGER PRIMARY KEY, writes BIGINT NOT NULL);
INSERT INTO sample_writes SELECT DISTINCT dataset_id, 0 FROM samples;
""",
    )
)

SCHEMA_VERSION: int = MIGRATIONS[-1][0]
