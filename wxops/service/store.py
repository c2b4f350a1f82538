"""Store side of go/no-go and the service: record runs, decisions and handled files.

Tables ``runs``, ``decisions`` and ``ingested_files`` belong to the service layer: their
migrations are :data:`SERVICE_MIGRATIONS`, registered under the store namespace ``"service"``
and applied by :func:`ready`, which every function here calls first, so a store gets them when
the service first uses it and a data-only store never does. (Stores written before the
namespaces got them from data migration 2; the store records them as present, see
``docs/reliability.md``.) A run and all its decisions are written in one transaction, so a job
killed mid-way leaves either the whole run or nothing.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from wxops.output import to_jsonable
from wxops.weather.store import Store, register_migrations
from wxops.weather.timeaxis import utc_naive

__all__ = [
    "SERVICE",
    "SERVICE_MIGRATIONS",
    "ready",
    "record_run",
    "history",
    "last_runs",
    "known_files",
    "remember_file",
    "ingested_versions",
]

#: the service layer's namespace in the store's ``schema_migrations``
SERVICE = "service"

#: the service's tables, versions 1..n of its own namespace (append; never edit an applied one).
#: Version 1 is, word for word, what data migration 2 created before the namespaces.
SERVICE_MIGRATIONS: list[tuple[int, str, str]] = [
    (
        1,
        "runs and decisions",
        """
CREATE SEQUENCE run_id_seq START 1;
CREATE TABLE runs (
    run_id      BIGINT PRIMARY KEY DEFAULT nextval('run_id_seq'),
    job         VARCHAR NOT NULL,
    site        VARCHAR,
    trigger     VARCHAR NOT NULL,      -- 'schedule', 'manual' or 'catch-up'
    started_at  TIMESTAMP NOT NULL,
    finished_at TIMESTAMP NOT NULL,
    status      VARCHAR NOT NULL CHECK (status IN ('ok', 'failed')),
    n_files     INTEGER NOT NULL DEFAULT 0,
    n_decisions INTEGER NOT NULL DEFAULT 0,
    error       VARCHAR,
    notes       JSON,
    config_path VARCHAR
);
CREATE TABLE decisions (
    run_id         BIGINT NOT NULL,
    job            VARCHAR NOT NULL,
    site           VARCHAR,
    operation      VARCHAR NOT NULL,
    operation_file VARCHAR,
    decided_at     TIMESTAMP NOT NULL,  -- the decision's 'now' (UTC)
    issued         TIMESTAMP,
    planned_start  TIMESTAMP,
    decision       VARCHAR NOT NULL CHECK (decision IN ('GO', 'NO-GO')),
    reason         VARCHAR,
    earliest_go    TIMESTAMP,
    t_r_h          DOUBLE,
    result         JSON                 -- the whole decision as written to the JSON report
);
CREATE TABLE ingested_files (
    path        VARCHAR NOT NULL,
    sha256      VARCHAR NOT NULL,
    job         VARCHAR,
    site        VARCHAR,
    kind        VARCHAR,
    status      VARCHAR NOT NULL,       -- 'ingested', 'unchanged' or 'failed'
    error       VARCHAR,
    ingested_at TIMESTAMP NOT NULL,
    PRIMARY KEY (path, sha256)
);
""",
    ),
]

register_migrations(SERVICE, SERVICE_MIGRATIONS)


def ready(store: Store) -> Store:
    """The store with the service's tables created or brought up to date (cheap once done).

    The one place the service layer makes sure of its tables: every reader and writer of
    ``runs``, ``decisions`` and ``ingested_files`` calls it before its query or transaction.
    """
    store.require(SERVICE)
    return store


def known_files(store: Store) -> set[tuple[str, str]]:
    """``(path, sha256)`` of every file a job has already handled."""
    ready(store)
    return {
        (r[0], r[1])
        for r in store.con.execute("SELECT path, sha256 FROM ingested_files").fetchall()
    }


def ingested_versions(store: Store) -> dict[str, str]:
    """``{path: sha256}`` of the latest version of each file that a job put into the store.

    Failed files do not count: a file that never got in has no earlier version to replace.
    """
    ready(store)
    rows = store.con.execute(
        "SELECT path, arg_max(sha256, ingested_at) FROM ingested_files"
        " WHERE status IN ('ingested', 'replaced', 'unchanged') GROUP BY path"
    ).fetchall()
    return {r[0]: r[1] for r in rows}


def remember_file(
    store: Store,
    path: Path,
    sha: str,
    *,
    job: str,
    site: str,
    kind: str,
    status: str,
    error: str | None = None,
) -> None:
    """Record that a job handled a file (its path, content hash and outcome)."""
    ready(store)
    with store.transaction() as con:
        con.execute(
            "INSERT OR REPLACE INTO ingested_files VALUES (?, ?, ?, ?, ?, ?, ?, now() AT TIME ZONE 'UTC')",
            [str(path), sha, job, site, kind, status, error],
        )


def record_run(
    store: Store,
    *,
    job: str,
    site: str | None,
    trigger: str,
    started_at: pd.Timestamp,
    status: str,
    decisions: list[tuple[str, str, dict]],
    n_files: int = 0,
    error: str | None = None,
    notes: list[str] | None = None,
    config_path: str | None = None,
) -> int:
    """Insert a run and its decisions ``(operation, operation_file, result dict)`` in one transaction."""
    ready(store)
    finished = pd.Timestamp.now(tz="UTC")
    with store.transaction() as con:
        run_id = con.execute(
            "INSERT INTO runs (job, site, trigger, started_at, finished_at, status, n_files, n_decisions,"
            " error, notes, config_path) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) RETURNING run_id",
            [
                job,
                site,
                trigger,
                utc_naive(started_at),
                utc_naive(finished),
                status,
                n_files,
                len(decisions),
                error,
                json.dumps(notes or []),
                config_path,
            ],
        ).fetchone()[0]
        for name, file, r in decisions:
            con.execute(
                "INSERT INTO decisions VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                [
                    run_id,
                    job,
                    site,
                    name,
                    file,
                    utc_naive(r.get("now")),
                    utc_naive(r.get("issued")),
                    utc_naive(r.get("planned_start")),
                    r["decision"],
                    r.get("reason"),
                    utc_naive(r.get("earliest_go")),
                    r.get("t_r_h"),
                    json.dumps(to_jsonable(r)),
                ],
            )
    return int(run_id)


def history(
    store: Store,
    *,
    job: str | None = None,
    operation: str | None = None,
    runs: bool = False,
    limit: int = 50,
) -> pd.DataFrame:
    """Past decisions (default) or runs, newest first (empty on a store the service never used)."""
    ready(store)
    where, params = [], []
    if job:
        where.append("job = ?")
        params.append(job)
    if operation and not runs:
        where.append("operation = ?")
        params.append(operation)
    w = (" WHERE " + " AND ".join(where)) if where else ""
    if runs:
        sql = (
            "SELECT run_id, job, site, trigger, started_at, finished_at, status, n_files, n_decisions,"
            f" error FROM runs{w} ORDER BY run_id DESC LIMIT {int(limit)}"
        )
    else:
        sql = (
            "SELECT run_id, job, operation, decided_at, issued, planned_start, decision, earliest_go,"
            f" reason, result FROM decisions{w} ORDER BY run_id DESC, operation LIMIT {int(limit)}"
        )
    df = store.con.execute(sql, params).df()
    if "result" in df.columns:  # the forecast each decision used (docs/methods.md 11)
        res = [json.loads(r) if isinstance(r, str) else {} for r in df.pop("result")]
        df.insert(4, "forecast_dataset", [r.get("forecast_dataset") for r in res])
    for c in df.columns:
        if pd.api.types.is_datetime64_any_dtype(df[c]):
            df[c] = pd.to_datetime(df[c]).dt.tz_localize("UTC")
    return df


def last_runs(store: Store) -> dict[str, pd.Timestamp]:
    """Start time (UTC) of each job's latest recorded run."""
    ready(store)
    rows = store.con.execute("SELECT job, max(started_at) FROM runs GROUP BY job").fetchall()
    return {job: pd.Timestamp(t).tz_localize("UTC") for job, t in rows}
