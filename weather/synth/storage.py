"""The synthetic-record models and runs of a site in the store (namespace ``synth``).

Tables (their own migrations, :func:`wxops.weather.store.register_migrations`, applied by
``store.require("synth")`` before use): ``synth_models`` (one fitted model per row: the site, the
record it was fitted on, variables, order, parameters, fit record, residuals) and
``synth_runs`` (one synthetic dataset per row: model, seed, years, residuals). A synthetic
dataset is an ordinary ``datasets`` row of kind ``synthetic`` with a ``sources`` row naming the
model and the seed, so every analysis reads it as it reads a record.
"""

from __future__ import annotations

import hashlib
import io
import json
from dataclasses import dataclass
from typing import Any

import duckdb
import numpy as np
import pyarrow as pa

from wxops.weather.errors import DataError, InputError
from wxops.weather.ingest import check_name
from wxops.weather.store import Store, register_migrations
from wxops.weather.synth.model import SynthModel
from wxops.weather.synth.simulate import simulate_blocks, synthetic_axis

__all__ = [
    "SYNTH",
    "SYNTH_MIGRATIONS",
    "save_model",
    "load_model",
    "run_synthetic",
    "synthetic_run",
    "RunReport",
    "read_blocks",
]

SYNTH = "synth"
#: steps written per transaction of a run (DuckDB keeps a transaction's rows in memory)
COMMIT_STEPS = 1_000_000
SYNTH_MIGRATIONS = [
    (
        1,
        "synthetic-record models and runs",
        """
CREATE SEQUENCE synth_model_id_seq START 1;
CREATE TABLE synth_models (
    model_id    INTEGER PRIMARY KEY DEFAULT nextval('synth_model_id_seq'),
    site_id     INTEGER NOT NULL,
    dataset_id  INTEGER NOT NULL,     -- the record it was fitted on
    variables   JSON NOT NULL,
    var_order   INTEGER NOT NULL,
    params      JSON NOT NULL,        -- marginals, VAR, steepness limit, record facts
    fit         JSON NOT NULL,        -- the fit record: stretches, equations, BIC per order
    residuals   BLOB,                 -- the VAR's residuals (.npy), for --residuals resample
    created_at  TIMESTAMP NOT NULL
);
CREATE TABLE synth_runs (
    dataset_id  INTEGER PRIMARY KEY,  -- the synthetic dataset
    model_id    INTEGER NOT NULL,
    seed        BIGINT NOT NULL,
    years       INTEGER NOT NULL,
    residuals   VARCHAR NOT NULL,
    block_steps BIGINT NOT NULL,      -- the record's length [steps]: the check's blocks
    created_at  TIMESTAMP NOT NULL
);
""",
    )
]
register_migrations(SYNTH, SYNTH_MIGRATIONS)


def _npy(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.ascontiguousarray(a, dtype=np.float64), allow_pickle=False)
    return buf.getvalue()


def save_model(store: Store, site: str, model: SynthModel, dataset_id: int) -> int:
    """Store a fitted model with its site; its ``model_id``."""
    store.require(SYNTH)
    info = store.site(site)
    with store.transaction():
        row = store.one(
            "INSERT INTO synth_models (site_id, dataset_id, variables, var_order, params, fit, "
            "residuals, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, now() AT TIME ZONE 'UTC') "
            "RETURNING model_id",
            [
                info["site_id"],
                dataset_id,
                json.dumps(model.variables),
                model.var.order,
                model.params_json(),
                json.dumps(model.fit),
                _npy(model.var.residuals),
            ],
        )
    assert row is not None
    return int(row[0])


def load_model(store: Store, site: str, model_id: int | None = None) -> tuple[int, SynthModel]:
    """A site's model (the latest fitted when ``model_id`` is None) and its id."""
    store.require(SYNTH)
    info = store.site(site)
    sql = "SELECT model_id, params, fit, residuals FROM synth_models WHERE site_id = ?"
    params: list[Any] = [info["site_id"]]
    if model_id is not None:
        sql += " AND model_id = ?"
        params.append(model_id)
    row = store.one(sql + " ORDER BY model_id DESC LIMIT 1", params)
    if row is None:
        which = f"model {model_id}" if model_id is not None else "synthetic-record model"
        raise DataError(f"site {site!r} has no {which}: fit one first (wxops synth fit {site})")
    resid = np.load(io.BytesIO(row[3]), allow_pickle=False) if row[3] is not None else None
    return int(row[0]), SynthModel.from_params(json.loads(row[1]), json.loads(row[2]), resid)


@dataclass(frozen=True)
class RunReport:
    """What ``synth run`` wrote: dataset, model, seed, years, steps, span."""

    site: str
    dataset: str
    dataset_id: int
    model_id: int
    seed: int
    years: int
    residuals: str
    n_steps: int
    start: str
    end: str
    step_h: float
    variables: list[str]

    def to_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


def run_synthetic(
    store: Store,
    site: str,
    *,
    years: int,
    seed: int,
    dataset: str,
    model_id: int | None = None,
    residuals: str = "gaussian",
    block_steps: int | None = None,
) -> RunReport:
    """Simulate ``years`` synthetic years and store them as dataset ``dataset`` of kind
    ``synthetic``, block by block (memory bounded: a commit every :data:`COMMIT_STEPS` steps).

    A run that fails removes what it wrote; the run's record (``synth_runs``, the ``sources``
    row) is written last, with the last block, so a dataset without it is not a finished run.
    """
    check_name("--dataset", dataset)
    if not 0 <= seed < 2**63:
        raise InputError(f"--seed {seed}: between 0 and 2^63 - 1")
    mid, model = load_model(store, site, model_id)
    info = store.site(site)
    if store.one(
        "SELECT 1 FROM datasets WHERE site_id = ? AND name = ?", [info["site_id"], dataset]
    ):
        raise InputError(
            f"site {site!r} already has a dataset {dataset!r}: choose another --dataset name"
        )
    start, n = synthetic_axis(model, years)
    step_s = model.step_h * 3600.0
    cols = list(model.variables)
    kw = {} if block_steps is None else {"block_steps": block_steps}
    with store.transaction():
        row = store.one(
            "INSERT INTO datasets (site_id, name, kind, provider, step_s) "
            "VALUES (?, ?, 'synthetic', ?, ?) RETURNING dataset_id",
            [info["site_id"], dataset, f"wxops synth model {mid}, seed {seed}", step_s],
        )
    assert row is not None
    did = int(row[0])
    last = None
    try:
        pending = 0
        store.con.execute("BEGIN TRANSACTION")
        for block in simulate_blocks(model, years, seed, residuals=residuals, **kw):
            table = pa.table(
                {"time": pa.array(block.time), **{c: pa.array(block.values[c]) for c in cols}}
            )
            store.insert_samples(table, did, source=f"synthetic dataset {dataset!r}")
            last = block.time[-1]
            pending += block.time.size
            if pending >= COMMIT_STEPS:  # bounded memory: DuckDB holds a transaction's rows
                store.con.execute("COMMIT")
                store.con.execute("BEGIN TRANSACTION")
                pending = 0
        sha = hashlib.sha256(model.params_json().encode()).hexdigest()
        store.con.execute(
            "INSERT INTO sources (dataset_id, file_name, sha256, format, ingested_at, n_records, "
            "n_inserted, n_merged, first_time, last_time, variables, ignored, qc_flags) "
            "VALUES (?, ?, ?, 'synthetic', now() AT TIME ZONE 'UTC', ?, ?, 0, ?, ?, ?, '[]', '{}')",
            [
                did,
                f"synthetic: model {mid}, seed {seed}, {years} years, {residuals} residuals",
                sha,
                n,
                n,
                start.astype(object),
                last.astype(object) if last is not None else None,
                json.dumps({v: {"source": f"synth model {mid}"} for v in cols}),
            ],
        )
        store.con.execute(
            "INSERT INTO synth_runs VALUES (?, ?, ?, ?, ?, ?, now() AT TIME ZONE 'UTC')",
            [did, mid, seed, years, residuals, int(model.record["n_steps"])],
        )
        store.con.execute("COMMIT")
    except BaseException:
        _discard(store, did)
        raise
    t0, t1 = _iso(start), _iso(last)
    return RunReport(site, dataset, did, mid, seed, years, residuals, n, t0, t1, model.step_h, cols)


def _discard(store: Store, dataset_id: int) -> None:
    """Remove a synthetic dataset that could not be written whole (its committed parts too)."""
    try:
        store.con.execute("ROLLBACK")
    except duckdb.Error:
        pass  # no transaction open
    with store.transaction():
        for table in ("synth_runs", "sources", "samples", "sample_writes", "datasets"):
            store.con.execute(f"DELETE FROM {table} WHERE dataset_id = ?", [dataset_id])


def _iso(t: np.datetime64 | None) -> str:
    return "" if t is None else str(np.datetime_as_string(t, unit="s")) + "Z"


def synthetic_run(store: Store, site: str, dataset: str) -> dict[str, Any]:
    """The run behind a synthetic dataset: ``dataset_id``, ``model_id``, ``seed``, ``years``,
    ``residuals``, ``block_steps``, ``step_s`` (a DataError when it is not one)."""
    store.require(SYNTH)
    ds = store.resolve_dataset(site, kind="synthetic", dataset=dataset)
    row = store.one(
        "SELECT model_id, seed, years, residuals, block_steps FROM synth_runs WHERE dataset_id = ?",
        [ds["dataset_id"]],
    )
    if row is None:
        raise DataError(f"dataset {dataset!r} of site {site!r} has no synthetic run record")
    keys = ("model_id", "seed", "years", "residuals", "block_steps")
    return {"dataset_id": ds["dataset_id"], "step_s": ds["step_s"], **dict(zip(keys, row))}


def read_blocks(
    store: Store,
    dataset_id: int,
    variables: list[str],
    *,
    block_steps: int,
    blocks_per_read: int = 8,
) -> Any:
    """The samples of a dataset as ``(time [datetime64[us]], values (n, k))`` chunks of whole
    blocks of ``block_steps`` steps (any calendar length: pandas is not involved)."""
    total = store.one("SELECT count(*) FROM samples WHERE dataset_id = ?", [dataset_id])
    n = int(total[0]) if total else 0
    chunk = block_steps * blocks_per_read
    cols = ", ".join(variables)
    for off in range(0, n - n % block_steps, chunk):
        m = min(chunk, n - n % block_steps - off)
        got = store.con.execute(
            f"SELECT time, {cols} FROM samples WHERE dataset_id = ? ORDER BY time "
            f"LIMIT {m} OFFSET {off}",
            [dataset_id],
        ).fetchnumpy()
        t = np.asarray(got["time"]).astype("datetime64[us]")
        x = np.column_stack([np.asarray(got[v], dtype=float) for v in variables])
        yield t, x.astype(float)
