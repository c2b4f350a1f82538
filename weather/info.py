"""What a site holds: span, native step, per-variable counts and missing, gaps, QC flags, provenance.

Computed in DuckDB SQL, so that a 40-year hourly site summarises in well under a second.
"""

from __future__ import annotations

import json
from typing import Any

import pandas as pd

from wxops.weather.store import Store
from wxops.weather.timeaxis import iso_utc
from wxops.weather.variables import CANONICAL, VARIABLES

__all__ = ["site_info"]


def site_info(
    store: Store,
    site: str,
    *,
    kind: str | None = None,
    dataset: str | None = None,
    issued: Any = None,
    n_gaps: int = 5,
) -> dict[str, Any]:
    """Summary of one dataset of a site.

    Returns
    -------
    dict with ``site``, ``dataset``, ``kind``, ``start``/``end`` (ISO 8601 UTC),
    ``step_h``, ``n_steps`` (regular steps in the span), ``n_samples`` (stored
    time steps), ``variables`` (per canonical variable: ``count`` valid values,
    ``missing`` regular steps without a valid value, ``qc_flagged`` values outside
    the QC range, ``units``), ``gaps`` (the largest runs of absent steps),
    ``years`` (span in years), for a spliced dataset ``spliced_from`` (its sources) and per
    variable ``from`` (stored steps per source dataset), ``datasets`` (every dataset of the site, forecast
    issues included) and ``sources`` (provenance of every file of this dataset).
    """
    with store.reading():
        return _site_info(store, site, kind=kind, dataset=dataset, issued=issued, n_gaps=n_gaps)


def _site_info(
    store: Store, site: str, *, kind: str | None, dataset: str | None, issued: Any, n_gaps: int
) -> dict[str, Any]:
    ds = store.resolve_dataset(site, kind=kind, dataset=dataset, issued=issued)
    did = ds["dataset_id"]
    exprs = ", ".join(
        f"count({v}) FILTER (WHERE {VARIABLES[v].qc_sql(v)}), count({v}) FILTER (WHERE NOT {VARIABLES[v].qc_sql(v)})"
        for v in CANONICAL
    )
    row = store.row(
        f"SELECT min(time), max(time), count(*), {exprs} FROM samples WHERE dataset_id = ?", [did]
    )
    start, end, n_samples = row[0], row[1], int(row[2])
    step_s = ds["step_s"]
    if start is not None and step_s:
        n_steps = int(round((pd.Timestamp(end) - pd.Timestamp(start)).total_seconds() / step_s)) + 1
    else:
        n_steps = n_samples
    variables: dict[str, dict[str, Any]] = {}
    for i, v in enumerate(CANONICAL):
        valid, flagged = int(row[3 + 2 * i]), int(row[4 + 2 * i])
        if valid or flagged:
            variables[v] = {
                "count": valid,
                "missing": n_steps - valid,
                "qc_flagged": flagged,
                "units": VARIABLES[v].units,
            }
    from wxops.weather.splice import splice_origins

    origins = splice_origins(store, did)
    if origins is not None:
        for v, d in variables.items():
            d["from"] = origins.get(v, {})
    gaps = []
    if step_s:
        gap_rows = store.con.execute(
            """
            SELECT prev, time, date_diff('second', prev, time) AS d FROM (
                SELECT lag(time) OVER (ORDER BY time) AS prev, time FROM samples WHERE dataset_id = ?)
            WHERE date_diff('second', prev, time) > ? ORDER BY d DESC, prev LIMIT ?
        """,
            [did, step_s, n_gaps],
        ).fetchall()
        gaps = [
            {
                "after": iso_utc(a),
                "before": iso_utc(b),
                "missing_steps": int(round(d / step_s)) - 1,
                "length_h": (d - step_s) / 3600.0,
            }
            for a, b, d in gap_rows
        ]
    sources = store.con.execute(
        """
        SELECT file_name, size_bytes, sha256, format, ingested_at, n_records, n_inserted, n_merged,
               first_time, last_time, variables, qc_flags
        FROM sources WHERE dataset_id = ? ORDER BY source_id""",
        [did],
    ).fetchall()
    site_row = ds["site"]
    others = store.datasets(site)
    return {
        "site": site,
        "lat": site_row["lat"],
        "lon": site_row["lon"],
        "depth_m": site_row["depth_m"],
        "dataset": ds["name"],
        "kind": ds["kind"],
        "provider": ds["provider"],
        "issued": iso_utc(ds["issued"]),
        "start": iso_utc(start),
        "end": iso_utc(end),
        "step_h": (step_s / 3600.0) if step_s else None,
        "n_steps": n_steps,
        "n_samples": n_samples,
        "years": ((pd.Timestamp(end) - pd.Timestamp(start)).total_seconds() / (365.25 * 86400))
        if start
        else 0.0,
        "variables": variables,
        "spliced_from": sorted({k for d in (origins or {}).values() for k in d})
        if origins is not None
        else None,
        "gaps": gaps,
        "datasets": [
            {
                "dataset": r.dataset,
                "kind": r.kind,
                "provider": r.provider,
                "issued": iso_utc(r.issued),
                "start": iso_utc(r.start),
                "end": iso_utc(r.end),
                "step_h": r.step_h,
                "n_samples": int(r.n_samples),
            }
            for r in others.itertuples()
        ],
        "sources": [
            {
                "file": s[0],
                "size_bytes": s[1],
                "sha256": s[2],
                "format": s[3],
                "ingested_at": iso_utc(s[4]),
                "records": s[5],
                "inserted": s[6],
                "merged": s[7],
                "first": iso_utc(s[8]),
                "last": iso_utc(s[9]),
                "variables": json.loads(s[10]) if s[10] else {},
                "qc_flags": json.loads(s[11]) if s[11] else {},
            }
            for s in sources
        ],
    }
