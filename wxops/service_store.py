"""Store side of go/no-go and the service: pick the forecast issue, record runs and decisions.

Tables ``runs``, ``decisions`` and ``ingested_files`` come from migration 2
of :mod:`wxops.weather.schema`. A run and all its decisions are written in one
transaction, so a job killed mid-way leaves either the whole run or nothing.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from wxops.output import to_jsonable
from wxops.weather.store import Store
from wxops.weather.timeaxis import utc_naive

__all__ = ["record_run", "history", "known_files", "remember_file", "ingested_versions"]


def known_files(store: Store) -> set[tuple[str, str]]:
    """``(path, sha256)`` of every file a job has already handled."""
    return {
        (r[0], r[1])
        for r in store.con.execute("SELECT path, sha256 FROM ingested_files").fetchall()
    }


def ingested_versions(store: Store) -> dict[str, str]:
    """``{path: sha256}`` of the latest version of each file that a job put into the store.

    Failed files do not count: a file that never got in has no earlier version to replace.
    """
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
    """Past decisions (default) or runs, newest first."""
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
            f" reason FROM decisions{w} ORDER BY run_id DESC, operation LIMIT {int(limit)}"
        )
    df = store.con.execute(sql, params).df()
    for c in df.columns:
        if pd.api.types.is_datetime64_any_dtype(df[c]):
            df[c] = pd.to_datetime(df[c]).dt.tz_localize("UTC")
    return df
