"""The metocean store: one DuckDB file holding sites, datasets, provenance and samples.

Other packages read data only through :class:`Store` (``series`` for pandas,
``dataset`` for xarray). Writes go through :mod:`wxops.weather.ingest`, inside one
transaction per ingest, so a failing or killed ingest leaves the store as it was; every row of
``samples`` goes in through :meth:`Store.insert_samples`, which keeps ``(dataset_id, time)``
unique (the table has no index: data migration 9).

Migrations are kept per namespace in ``schema_migrations (namespace, version, ...)``:
``store`` (this table's own shape), ``data`` (:data:`wxops.weather.schema.MIGRATIONS`, applied
at every open) and those a layer above registers with :func:`register_migrations` and applies
with :meth:`Store.require` (the go/no-go service's ``service``), so this package names none of
their tables.
"""

from __future__ import annotations

import functools
import re
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import duckdb
import numpy as np
import pandas as pd
import pyarrow as pa

from wxops.weather.choices import (  # the dataset kinds, light for the CLI
    DATASET_KINDS,
    KINDS,
    OBSERVED_KINDS,
)
from wxops.weather.errors import (
    ConflictError,
    DataError,
    InputError,
    StoreError,
    StoreLockedError,
)
from wxops.weather.schema import MIGRATIONS
from wxops.weather.timeaxis import regularize, utc_naive
from wxops.weather.variables import CANONICAL, VARIABLES

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["Store", "KINDS", "OBSERVED_KINDS", "register_migrations", "DATA_NAMESPACE"]

_LOCK_RE = re.compile(r"lock", re.IGNORECASE)
#: a reader that finds the store write-locked tries again this often [s]: a writer's gaps between
#: its write sessions (the service's, docs/reliability.md) are seen within this time
READ_RETRY_S = 0.02
#: a read-only store drops its connection (and its shared lock) after this long without a read [s]
IDLE_RELEASE_S = 0.25


def _reads(method):
    """Release a read-only connection when the outermost read returns (see :meth:`Store.release`)."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        with self.reading():
            return method(self, *args, **kwargs)

    return wrapper


def _check_unique_keys(ids: np.ndarray | int, times: np.ndarray, source: str) -> pd.DataFrame:
    """InputError naming the first ``(dataset_id, time)`` that ``ids``/``times`` hold twice; else
    each dataset's first and last time (columns ``lo``, ``hi``, indexed by dataset id).

    ``ids``: the dataset of each row, or one dataset's id for all. Rows in key order (what the
    readers and writers produce) cost one pass of differences; any other order is sorted first.
    """
    t = times.astype("datetime64[us]", copy=False).view(np.int64)
    if isinstance(ids, (int, np.integer)):  # one dataset: the times alone
        if len(t) > 1 and not bool((np.diff(t) > 0).all()):
            t = np.sort(t)
            twice = np.flatnonzero(np.diff(t) == 0)
            if twice.size:
                when = pd.Timestamp(int(t[twice[0]]), unit="us")
                raise InputError(
                    f"{source}: time {when:%Y-%m-%dT%H:%M:%SZ} appears twice: one row per "
                    "dataset and time"
                )
        ids, starts, ends = np.array([ids]), np.array([0]), np.array([len(t) - 1])
    else:
        step_id, step_t = np.diff(ids), np.diff(t)
        if not bool(((step_id > 0) | ((step_id == 0) & (step_t > 0))).all()):
            order = np.lexsort((t, ids))
            ids, t = ids[order], t[order]
            step_id, step_t = np.diff(ids), np.diff(t)
            twice = np.flatnonzero((step_id == 0) & (step_t == 0))
            if twice.size:
                i = twice[0]
                when = pd.Timestamp(int(t[i]), unit="us")
                raise InputError(
                    f"{source}: time {when:%Y-%m-%dT%H:%M:%SZ} appears twice for dataset "
                    f"{ids[i]}: one row per dataset and time"
                )
        starts = np.flatnonzero(np.r_[True, step_id != 0])
        ends = np.r_[starts[1:] - 1, len(t) - 1]
    return pd.DataFrame(
        {"lo": t[starts].astype("datetime64[us]"), "hi": t[ends].astype("datetime64[us]")},
        index=pd.Index(ids[starts], name="dataset_id"),
    )


def _first_line(msg: str) -> str:
    return (msg.strip().splitlines() or [""])[0][:300]


def _process_name(pid: int) -> str:
    """The command of a local process (``wxops report``), or "" when it cannot be known."""
    try:
        argv = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
    except OSError:
        return ""
    words = [a.decode(errors="replace") for a in argv if a]
    if not words:
        return ""
    words[0] = Path(words[0]).name
    if words[0].startswith("python") and len(words) > 1 and not words[1].startswith("-"):
        words = [
            Path(words[1]).name,
            *words[2:],
        ]  # python /usr/bin/wxops report ... -> wxops report ...
    text = " ".join(w for w in words[:3] if w.isprintable())
    return text[:60]


def _created_objects(sql: str) -> set[str]:
    """Tables, sequences, indexes and added columns (``table.column``) a migration creates (lower case)."""
    made = {
        m.lower()
        for m in re.findall(
            r"CREATE\s+(?:UNIQUE\s+)?(?:TABLE|SEQUENCE|INDEX)\s+(?:IF\s+NOT\s+EXISTS\s+)?(\w+)",
            sql,
            re.I,
        )
    }
    made |= {
        f"{t}.{c}".lower()
        for t, c in re.findall(
            r"ALTER\s+TABLE\s+(\w+)\s+ADD\s+COLUMN\s+(?:IF\s+NOT\s+EXISTS\s+)?(\w+)", sql, re.I
        )
    }
    return made


_OBJECT_RE = re.compile(
    r"\b(CREATE|DROP)\s+(?:OR\s+REPLACE\s+)?(?:UNIQUE\s+)?(?:TABLE|SEQUENCE|INDEX)\s+"
    r"(?:IF\s+(?:NOT\s+)?EXISTS\s+)?(\w+)",
    re.I,
)


def _dropped_after(migrations: Sequence[tuple[int, str, str]], version: int) -> set[str]:
    """Tables, sequences and indexes (lower case) that the steps after ``version`` drop and do
    not create again, in statement order (data migration 8 drops and re-creates ``datasets``)."""
    gone: set[str] = set()
    for v, _, sql in migrations:
        if v <= version:
            continue
        for verb, name in _OBJECT_RE.findall(sql):
            (gone.add if verb.upper() == "DROP" else gone.discard)(name.lower())
    return gone


#: one migration: ``(version, name, sql)``; versions run 1..n within a namespace
Migration = tuple[int, str, str]

#: the store's own bookkeeping (the shape of ``schema_migrations``)
STORE_NAMESPACE = "store"
#: the data layer's migrations, :data:`wxops.weather.schema.MIGRATIONS`
DATA_NAMESPACE = "data"

_BOOKKEEPING_TABLE = (
    "CREATE TABLE {table} (namespace VARCHAR NOT NULL, version INTEGER NOT NULL, "
    "name VARCHAR NOT NULL, applied_at TIMESTAMP NOT NULL, PRIMARY KEY (namespace, version))"
)
#: the SQL of store migration 1 by the shape the file's ``schema_migrations`` has (Store._applied)
_BOOKKEEPING_SQL = {
    "none": _BOOKKEEPING_TABLE.format(table="schema_migrations"),
    # one transaction: copy the rows (all the data layer's) into the keyed table, then swap
    "single": _BOOKKEEPING_TABLE.format(table="schema_migrations_keyed")
    + f""";
INSERT INTO schema_migrations_keyed SELECT '{DATA_NAMESPACE}', version, name, applied_at FROM schema_migrations;
DROP TABLE schema_migrations;
ALTER TABLE schema_migrations_keyed RENAME TO schema_migrations;""",
}
#: the bookkeeping table's own steps (Store._migrate picks version 1's SQL by the shape found)
_STORE_MIGRATIONS: tuple[Migration, ...] = (
    (1, "schema_migrations keyed by (namespace, version)", _BOOKKEEPING_SQL["none"]),
)

#: the migrations other layers registered, by namespace (the data layer's are MIGRATIONS)
_REGISTRY: dict[str, tuple[Migration, ...]] = {}


def register_migrations(namespace: str, migrations: Sequence[Migration]) -> None:
    """Make a layer's own migrations known to the store, under its own namespace.

    The data layer never imports the layers above it: a layer that keeps tables in the store
    (the go/no-go service: ``"service"``) registers them here and calls :meth:`Store.require`
    before using them, so a store gets those tables only when that layer uses it. Versions are
    1..n per namespace and recorded in ``schema_migrations`` with the namespace. Registering the
    same list again is a no-op.

    Raises
    ------
    ValueError : a reserved or malformed namespace, versions not 1..n, or a namespace already
        registered with other migrations.
    """
    if namespace in (STORE_NAMESPACE, DATA_NAMESPACE) or not re.fullmatch(
        r"[a-z][a-z0-9_]*", namespace
    ):
        raise ValueError(f"cannot register migrations under the namespace {namespace!r}")
    steps = tuple((int(v), str(name), str(sql)) for v, name, sql in migrations)
    if [m[0] for m in steps] != list(range(1, len(steps) + 1)):
        raise ValueError(
            f"the migrations of namespace {namespace!r} must be numbered 1..n in order"
        )
    if _REGISTRY.get(namespace, steps) != steps:
        raise ValueError(f"the namespace {namespace!r} is already registered with other migrations")
    _REGISTRY[namespace] = steps


def _migrations_of(namespace: str) -> Sequence[Migration]:
    if namespace == DATA_NAMESPACE:
        return MIGRATIONS  # looked up at call time (tests substitute the list)
    if namespace == STORE_NAMESPACE:
        return _STORE_MIGRATIONS
    try:
        return _REGISTRY[namespace]
    except KeyError:
        raise ValueError(
            f"no migrations are registered under the namespace {namespace!r}"
        ) from None


@dataclass(frozen=True)
class _Step:
    """A pending migration: applied, or only recorded when its objects already exist."""

    namespace: str
    version: int
    name: str
    sql: str
    record_only: bool = False


def _replay_wal(path: Path) -> bool:
    """Replay the write-ahead log a killed writer left, with the functions it needs loaded.

    DuckDB replays the log while it opens the file, before any extension is loaded; the log of
    a transaction that created a table whose default is ``now() AT TIME ZONE 'UTC'`` then needs
    ``core_functions`` and ``icu``, which DuckDB tries to download (offline: the store would not
    open at all). Attaching the file from a connection that has them loaded replays the log
    (committed transactions kept, the open one rolled back, as on any open), and a checkpoint
    folds it into the file. True when the log was replayed.
    """
    try:
        con = duckdb.connect()
        try:
            for ext in ("core_functions", "icu"):
                con.execute(f"LOAD {ext}")
            con.execute(f"ATTACH '{str(path).replace(chr(39), chr(39) * 2)}' AS killed")
            con.execute("CHECKPOINT killed")
            con.execute("DETACH killed")
        finally:
            con.close()
    except duckdb.Error:
        return False
    return True


class Store:
    """A DuckDB metocean store.

    Parameters
    ----------
    path : the DuckDB file; created (with the current schema) on first use.
    read_only : open without write access (several readers may share the file).
    lock_timeout_s : how long to wait for another process' write lock before
        failing with :class:`~wxops.weather.errors.StoreLockedError` [s].

    Examples
    --------
    >>> store = Store("wxops.duckdb")                       # doctest: +SKIP
    >>> df = store.series("field", variables=["hs", "tp"])  # doctest: +SKIP
    """

    def __init__(self, path: str | Path, *, read_only: bool = False, lock_timeout_s: float = 10.0):
        self.path = Path(path)
        self.read_only = read_only
        self.lock_timeout_s = lock_timeout_s
        self._con: duckdb.DuckDBPyConnection | None = None
        self._depth = (
            0  # nesting of public reads (a read-only connection is released after the outermost)
        )
        self._lock = threading.RLock()
        self._idle: threading.Timer | None = None
        self._generation = (
            0  # bumped whenever the connection is used: a pending idle release is stale
        )
        if read_only and not self.path.exists():
            raise StoreError(
                f"no store at {self.path}: ingest data first (wxops ingest FILE --site NAME)"
            )
        if not read_only and self.path.parent and not self.path.parent.exists():
            raise StoreError(
                f"cannot create the store {self.path}: folder {self.path.parent} does not exist"
            )
        if self.path.exists() and self.path.is_dir():
            raise StoreError(f"{self.path} is a directory, not a store file")
        self._con = self._connect(read_only, lock_timeout_s)
        #: namespaces known to be up to date on this store (the data layer's at every open)
        self._current: set[str] = set()
        self._bring_up_to_date((DATA_NAMESPACE,))

    # -- connection, locking, migrations ---------------------------------------------------

    @property
    def con(self) -> duckdb.DuckDBPyConnection:
        """The DuckDB connection, reopened on demand after :meth:`release`.

        Used directly (outside :meth:`reading`), a read-only connection is kept until the next
        managed read ends or the store is closed.
        """
        with self._lock:
            self._cancel_idle()
            if self._con is None:
                self._con = self._connect(self.read_only, self.lock_timeout_s)
            return self._con

    @con.setter
    def con(self, value: duckdb.DuckDBPyConnection) -> None:
        self._con = value  # tests wrap the connection (fault injection)

    def release(self) -> None:
        """Drop a read-only connection now (the next read reconnects).

        A reader's shared lock keeps the nightly writer out. Reads through :meth:`series` and
        friends (or :meth:`reading`) release it by themselves once the store has been idle for
        :data:`IDLE_RELEASE_S`, so consecutive reads share one connection and a report that
        renders for a minute does not hold the file meanwhile.
        """
        with self._lock:
            self._cancel_idle()
            if self.read_only and self._con is not None:
                self._con.close()
                self._con = None

    def _cancel_idle(self) -> None:
        self._generation += 1
        if self._idle is not None:
            self._idle.cancel()
            self._idle = None

    def _schedule_idle_release(self) -> None:
        self._cancel_idle()
        generation = self._generation

        def fire() -> None:
            with self._lock:
                if self._generation == generation and self._depth == 0:
                    self.release()

        self._idle = threading.Timer(IDLE_RELEASE_S, fire)
        self._idle.daemon = True
        self._idle.start()

    def _connect(self, read_only: bool, lock_timeout_s: float) -> duckdb.DuckDBPyConnection:
        deadline = time.monotonic() + lock_timeout_s
        delay = 0.05
        replayed = False
        while True:
            try:
                con = duckdb.connect(str(self.path), read_only=read_only)
                con.execute("SET enable_progress_bar = false")  # library code never prints
                return con
            except duckdb.IOException as exc:
                msg = str(exc)
                if not _LOCK_RE.search(msg):
                    raise StoreError(
                        f"cannot open the store {self.path}: {_first_line(msg)}"
                    ) from None
                if time.monotonic() >= deadline:
                    raise StoreLockedError(
                        f"the store {self.path} is in use by {self._holder(msg, read_only)}; "
                        f"gave up after {lock_timeout_s:g} s: try again when it has finished"
                    ) from None
                time.sleep(READ_RETRY_S if read_only else delay)
                delay = min(delay * 2, 0.5)
            except duckdb.Error as exc:
                if "replaying WAL" in str(exc) and not replayed and _replay_wal(self.path):
                    replayed = True  # the log of a killed writer, replayed: open it again
                    continue
                raise StoreError(
                    f"cannot open the store {self.path}: {_first_line(str(exc))} (not a wxops "
                    f"store, or a damaged one: restore it from a backup)"
                ) from None

    def _holder(self, msg: str, read_only: bool) -> str:
        """Who holds the lock: a writer, or readers (a write lock conflicts with any; a read lock only with a writer)."""
        pid = re.search(r"PID (\d+)", msg)
        if read_only:
            who = "a writer"
        elif "read-only mode" in msg:
            who = "a reader"  # DuckDB says the file could be opened read-only: only shared locks are held
        else:
            try:
                duckdb.connect(str(self.path), read_only=True).close()
                who = "a reader"
            except duckdb.Error:
                who = "a writer"
        if pid:
            name = _process_name(int(pid.group(1)))
            who += f" (process {pid.group(1)}{f': {name}' if name else ''})"
        return who

    def require(self, namespace: str) -> None:
        """Bring a registered namespace's tables up to date on this store (see :func:`register_migrations`).

        Cheap after the first call on a store. A read-only store migrates once with write access,
        as at open. Call it before starting a transaction.
        """
        if namespace in self._current:
            return
        _migrations_of(namespace)  # an unregistered namespace is a programming error
        with self._lock:
            self._cancel_idle()
            self._bring_up_to_date((namespace,))

    def _bring_up_to_date(self, namespaces: Sequence[str]) -> None:
        """Apply the pending migrations of the bookkeeping table and of ``namespaces``."""
        pending = self._checked_pending(namespaces)
        if pending and self.read_only:
            # Migrate once with write access, then return to read-only.
            if self._con is not None:
                self._con.close()
            self._con = self._connect(False, self.lock_timeout_s)
            self.read_only = False
            try:
                self._migrate(self._checked_pending(namespaces))
            finally:
                self.read_only = True
                self._con.close()
            self._con = self._connect(True, self.lock_timeout_s)
        elif pending:
            self._migrate(pending)
        self._current.update((STORE_NAMESPACE, *namespaces))

    def _checked_pending(self, namespaces: Sequence[str]) -> list[_Step]:
        try:
            return self._pending_migrations(namespaces)
        except duckdb.Error as exc:
            raise StoreError(
                f"cannot read the store {self.path}: {_first_line(str(exc))} (a damaged or "
                f"foreign file: restore it from a backup)"
            ) from None

    def _applied(self) -> tuple[str, set[tuple[str, int]]]:
        """The shape of ``schema_migrations`` and its ``(namespace, version)`` rows.

        Shapes: ``"namespaced"`` (current), ``"single"`` (before namespaces: every row is the data
        layer's) or ``"none"`` (a new file, or one that lost the table, see :meth:`_reconcile`).
        """
        try:  # cheaper than asking the catalog first (this runs at every open)
            rows = self.con.execute("SELECT namespace, version FROM schema_migrations").fetchall()
            return "namespaced", {(str(n), int(v)) for n, v in rows}
        except duckdb.CatalogException:
            return "none", set()
        except duckdb.BinderException:  # no namespace column: written by wxops before namespaces
            rows = self.con.execute("SELECT version FROM schema_migrations").fetchall()
            return "single", {(DATA_NAMESPACE, int(v)) for (v,) in rows}

    def _pending_migrations(self, namespaces: Sequence[str]) -> list[_Step]:
        shape, applied = self._applied()
        steps: list[_Step] = []
        have: set[str] | None = None  # the file's objects, read once when something is pending
        for ns in (STORE_NAMESPACE, *namespaces):
            known = _migrations_of(ns)
            done = {v for n, v in applied if n == ns}
            if newer := done - {m[0] for m in known}:
                raise StoreError(
                    f"the store {self.path} has {ns} schema version {max(newer)}, newer than this "
                    f"wxops knows (up to {max((m[0] for m in known), default=0)}): upgrade wxops "
                    f"to use it"
                )
            todo = [m for m in known if m[0] not in done]
            if not todo:
                continue
            if ns == STORE_NAMESPACE:  # the bookkeeping table itself: create, convert or re-record
                steps.append(_Step(ns, *todo[0], record_only=shape == "namespaced"))
                continue
            if have is None:  # a file that lost schema_migrations still holds its tables
                have = self._objects()
            steps += self._reconcile(ns, todo, have)
        return steps

    def _objects(self) -> set[str]:
        """Names of the tables, sequences, indexes and columns (``table.column``) the file holds (lower case)."""
        rows = self.con.execute(
            "SELECT table_name FROM information_schema.tables UNION ALL "
            "SELECT sequence_name FROM duckdb_sequences() UNION ALL SELECT index_name FROM duckdb_indexes() "
            "UNION ALL SELECT table_name || '.' || column_name FROM information_schema.columns"
        ).fetchall()
        return {str(r[0]).lower() for r in rows}

    def _reconcile(
        self, namespace: str, pending: Sequence[tuple[int, str, str]], have: set[str]
    ) -> list[_Step]:
        """Pending migrations of ``namespace`` as steps: to apply, or only to record.

        A migration whose every object the store already holds is only recorded (its row of
        ``schema_migrations`` was lost, or, for the service tables of a store written before
        namespaces, made by data migration 2); one with only some of them is refused (a damaged
        store); one with none (or creating nothing) is applied.
        """
        steps = []
        known = _migrations_of(namespace)
        for version, name, sql in pending:
            # what a later step dropped is not looked for (data migration 9 drops 3's index)
            made = _created_objects(sql) - _dropped_after(known, version)
            present = made & have
            if made and present == made:
                steps.append(_Step(namespace, version, name, sql, record_only=True))
            elif present:
                raise StoreError(
                    f"the store {self.path} lacks the record of {namespace} migration {version} "
                    f"({name}) but holds part of it ({', '.join(sorted(present))}; missing "
                    f"{', '.join(sorted(made - present))}): restore it from a backup"
                )
            else:
                steps.append(_Step(namespace, version, name, sql))
        return steps

    def _migrate(self, pending: Sequence[_Step]) -> None:
        """Apply (or only record) each step in its own transaction, the record with it."""
        shape = self._applied()[0] if pending else "namespaced"
        try:
            for step in pending:
                with self.transaction():
                    sql = step.sql
                    if step.namespace == STORE_NAMESPACE and not step.record_only:
                        sql = _BOOKKEEPING_SQL[shape]
                    try:
                        if not step.record_only:
                            self.con.execute(sql)
                    except duckdb.Error as exc:
                        raise StoreError(
                            f"cannot bring the store {self.path} to {step.namespace} schema version "
                            f"{step.version} ({step.name}): "
                            f"{_first_line(str(exc)).removeprefix('Invalid Input Error: ')}; the store "
                            f"was not changed"
                        ) from None
                    self.con.execute(
                        "INSERT INTO schema_migrations VALUES (?, ?, ?, now() AT TIME ZONE 'UTC')",
                        [
                            step.namespace,
                            step.version,
                            step.name + (" (record repaired)" if step.record_only else ""),
                        ],
                    )
        except duckdb.Error as exc:
            raise StoreError(
                f"cannot bring the store {self.path} up to date: {_first_line(str(exc))}"
            ) from None

    def one(self, sql: str, params: Sequence[Any] = ()) -> tuple | None:
        """First row of a query (or ``None``), with the result fully consumed."""
        rows = self.con.execute(sql, list(params)).fetchall()
        return rows[0] if rows else None

    def row(self, sql: str, params: Sequence[Any] = ()) -> tuple:
        """The row of a query that always returns one: an aggregate, ``INSERT ... RETURNING``.

        Unlike :meth:`one`, never ``None``: no row means the query is wrong, not the data, so
        that is a ``StoreError`` here rather than a ``TypeError`` at the caller's ``[0]``.
        """
        rows = self.con.execute(sql, list(params)).fetchall()
        if not rows:
            raise StoreError(f"internal: a one-row query returned no row: {_first_line(sql)}")
        return rows[0]

    # -- writing samples -------------------------------------------------------------------

    def insert_samples(
        self,
        rows: pa.Table,
        dataset_id: int | None = None,
        *,
        source: str,
        existing: Literal["refuse", "skip"] = "refuse",
        on_stored: Callable[[str], None] | None = None,
    ) -> int:
        """Append sample rows, keeping ``(dataset_id, time)`` unique: the path every writer takes.

        Inside the caller's transaction. The key has no index (data migration 9: DuckDB's checked
        it row by row in the insert, several times slower than the insert itself); it is kept
        here, before the insert, by

        1. the batch: one row per ``(dataset_id, time)``, one vectorised pass (a sort only when the
           rows are not in key order);
        2. a claim on each dataset's row of ``sample_writes``: two transactions writing one dataset
           at once conflict (one fails and changes nothing), so neither misses the other's rows;
        3. the stored rows: counted in the batch's time range of each dataset (zero for a new
           dataset or an appended period); only if some lie there, their times are matched.

        Parameters
        ----------
        rows : ``time`` (naive UTC) and variable columns, with a ``dataset_id`` column unless
            ``dataset_id`` is given (then every row is that dataset's).
        dataset_id : the one dataset of every row.
        source : how an error names what was written (a file, ``tide fit 3``).
        existing : ``"refuse"``: a time the store holds is a :class:`ConflictError` naming it;
            ``"skip"``: such rows are left out (the caller merged their values).
        on_stored : with ``"skip"``, called before the insert when the store holds rows in the
            batch's time range, with the name ``rows`` are readable under (a merge of their
            values into the stored rows: :func:`wxops.weather.ingest.write_samples`).

        Returns
        -------
        The number of rows inserted.

        Raises
        ------
        InputError : the batch holds one ``(dataset_id, time)`` twice (named).
        ConflictError : with ``existing="refuse"``, the store holds one of its keys (named).
        StoreError : another transaction is writing one of the datasets at the same time.
        """
        if rows.num_rows == 0:
            return 0
        times = rows.column("time").to_numpy()
        ids: np.ndarray | int = (
            int(dataset_id)
            if dataset_id is not None
            else rows.column("dataset_id").to_numpy().astype(np.int64)
        )
        ranges = _check_unique_keys(ids, times, source)
        columns = [c for c in rows.column_names if c not in ("dataset_id", "time")]
        view = f"insert_samples_{id(rows)}"
        with self.registered(view, rows):
            self._claim(ranges.index.to_numpy(), source)
            key = "?" if dataset_id is not None else "s.dataset_id"
            params: list[Any] = [] if dataset_id is None else [int(dataset_id)]
            where = ""
            if self._stored_in(ranges):
                if existing == "refuse":
                    self._refuse_stored(view, key, params, source)
                elif on_stored is not None:
                    on_stored(view)
                where = (
                    f" WHERE NOT EXISTS (SELECT 1 FROM samples e WHERE e.dataset_id = {key} "
                    "AND e.time = s.time)"
                )
                params = params * 2
            names = ", ".join(columns)
            row = self.one(
                f"INSERT INTO samples (dataset_id, time{', ' if columns else ''}{names}) "
                f"SELECT {key}, s.time{''.join(', s.' + c for c in columns)} FROM {view} s{where}",
                params,
            )
        return int(row[0]) if row else 0

    @contextmanager
    def registered(self, name: str, table: pa.Table) -> Iterator[str]:
        """``with store.registered("view", table):`` an Arrow table readable as ``view`` inside.

        Unregistered on the way out; when a DuckDB error has aborted the transaction (DuckDB
        then refuses even that until the rollback), the error that did is the one raised.
        """
        self.con.register(name, table)
        failed = False
        try:
            yield name
        except BaseException:
            failed = True
            raise
        finally:
            try:
                self.con.unregister(name)
            except duckdb.Error:
                if not failed:
                    raise

    def _claim(self, dataset_ids: np.ndarray, source: str) -> None:
        """Mark the datasets as written by this transaction (see :meth:`insert_samples`)."""
        ids = dataset_ids.tolist()
        try:
            # an update, then an insert of the rows it did not find: half the time of an upsert
            if len(ids) == 1:
                row = self.one(
                    "UPDATE sample_writes SET writes = writes + 1 WHERE dataset_id = ?", ids
                )
                if not (row and row[0]):
                    self.con.execute("INSERT INTO sample_writes VALUES (?, 1)", ids)
                return
            self.con.execute(
                "UPDATE sample_writes SET writes = writes + 1 "
                "WHERE dataset_id IN (SELECT unnest(?::INTEGER[]))",
                [ids],
            )
            self.con.execute(
                "INSERT INTO sample_writes SELECT id, 1 FROM unnest(?::INTEGER[]) t(id) "
                "ANTI JOIN sample_writes w ON w.dataset_id = t.id",
                [ids],
            )
        except (duckdb.TransactionException, duckdb.ConstraintException):
            which = ", ".join(str(i) for i in dataset_ids[:3]) + (
                " ..." if len(dataset_ids) > 3 else ""
            )
            raise StoreError(
                f"{source}: another writer is writing the samples of dataset {which} of the store "
                f"{self.path} at the same time; nothing was changed: try again when it has finished"
            ) from None

    def _stored_in(self, ranges: pd.DataFrame) -> bool:
        """Whether the store holds samples of a dataset in that dataset's time range of ``ranges``."""
        if len(ranges) == 1:
            sql = "SELECT count(*) FROM samples WHERE dataset_id = ? AND time BETWEEN ? AND ?"
            lo, hi = ranges["lo"].to_numpy()[0], ranges["hi"].to_numpy()[0]
            row = self.one(sql, [int(ranges.index[0]), lo, hi])
            return bool(row and row[0])
        spans = pa.table(
            {
                "dataset_id": pa.array(ranges.index.to_numpy(), pa.int32()),
                "lo": pa.array(ranges["lo"].to_numpy()),
                "hi": pa.array(ranges["hi"].to_numpy()),
            }
        )
        with self.registered("sample_spans", spans):
            row = self.one(
                "SELECT count(*) FROM samples e JOIN sample_spans r ON e.dataset_id = r.dataset_id "
                "AND e.time BETWEEN r.lo AND r.hi"
            )
        return bool(row and row[0])

    def _refuse_stored(self, view: str, key: str, params: list[Any], source: str) -> None:
        """ConflictError naming the first rows of ``view`` whose key the store holds (if any)."""
        rows = self.con.execute(
            f"SELECT {key} AS dataset_id, s.time FROM {view} s JOIN samples e "
            f"ON e.dataset_id = {key} AND e.time = s.time ORDER BY 1, 2 LIMIT 3",
            params * 2 if key == "?" else params,
        ).fetchall()
        if rows:
            first = ", ".join(
                f"dataset {d} at {pd.Timestamp(t):%Y-%m-%dT%H:%M:%SZ}" for d, t in rows
            )
            raise ConflictError(
                f"{source}: the store already holds samples for {first}"
                f"{' ...' if len(rows) == 3 else ''}: one row per dataset and time"
            )

    @property
    def schema_version(self) -> int:
        """Highest applied migration of the data layer (:data:`wxops.weather.schema.MIGRATIONS`)."""
        return self.schema_versions[DATA_NAMESPACE]

    @property
    def schema_versions(self) -> dict[str, int]:
        """Highest applied migration per namespace (``store``, ``data``, ``service``, ...)."""
        rows = self.con.execute(
            "SELECT namespace, max(version) FROM schema_migrations GROUP BY namespace ORDER BY 1"
        ).fetchall()
        return {str(n): int(v) for n, v in rows}

    @contextmanager
    def transaction(self) -> Iterator[duckdb.DuckDBPyConnection]:
        """``with store.transaction() as con:`` commits on success, rolls back on any error.

        A DuckDB error inside (disk full, I/O) becomes a :class:`StoreError`; the store is left as
        it was before the transaction.
        """
        con = self.con
        con.execute("BEGIN TRANSACTION")
        try:
            yield con
        except BaseException as exc:
            try:
                con.execute("ROLLBACK")
            except duckdb.Error:
                pass  # a failed commit or a lost connection already ended the transaction
            if isinstance(exc, duckdb.Error):
                raise StoreError(
                    f"could not write to the store {self.path}: {_first_line(str(exc))}; "
                    f"nothing was changed"
                ) from exc
            raise
        else:
            try:
                con.execute("COMMIT")
            except duckdb.Error as exc:
                try:
                    con.execute("ROLLBACK")
                except duckdb.Error:
                    pass
                if isinstance(exc, duckdb.TransactionException) and re.search(
                    r"conflict|constraint", str(exc), re.I
                ):  # another transaction of this process committed the same rows first
                    raise StoreError(
                        f"could not write to the store {self.path}: another writer wrote the same "
                        f"rows at the same time ({_first_line(str(exc))}); nothing was changed: "
                        f"try again"
                    ) from exc
                raise StoreError(
                    f"could not write to the store {self.path} ({_first_line(str(exc))}; disk full?): "
                    f"nothing was changed"
                ) from exc

    def close(self) -> None:
        """Close the connection (safe to call twice)."""
        with self._lock:
            self._cancel_idle()
        if self._con is None:
            return
        try:
            self._con.close()
        except duckdb.Error:  # pragma: no cover - already closed
            pass
        self._con = None

    @contextmanager
    def reading(self) -> Iterator[Store]:
        """``with store.reading():`` several queries on one connection; a read-only one is released
        when the store has then been idle for :data:`IDLE_RELEASE_S`."""
        with self._lock:
            self._cancel_idle()
            self._depth += 1
        try:
            yield self
        except (duckdb.IOException, duckdb.InternalException, duckdb.SerializationException) as exc:
            raise StoreError(
                f"cannot read the store {self.path}: {_first_line(str(exc))} (a damaged file, e.g. "
                f"cut short: restore it from a backup)"
            ) from exc
        finally:
            with self._lock:
                self._depth -= 1
                if self._depth == 0 and self.read_only and self._con is not None:
                    self._schedule_idle_release()

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- sites and datasets --------------------------------------------------------------

    @_reads
    def sites(self) -> pd.DataFrame:
        """Every site with its position and what it holds (datasets, kinds, span)."""
        return self.con.execute("""
            SELECT s.name AS site, s.lat, s.lon, s.depth_m,
                   count(DISTINCT d.dataset_id) AS datasets,
                   string_agg(DISTINCT d.kind, ',' ORDER BY d.kind) AS kinds,
                   s.notes
            FROM sites s LEFT JOIN datasets d USING (site_id)
            GROUP BY ALL ORDER BY s.name
        """).df()

    @_reads
    def site(self, name: str) -> dict[str, Any]:
        """One site as a dict (``site_id``, ``name``, ``lat``, ``lon``, ``depth_m``, ``notes``)."""
        row = self.one(
            "SELECT site_id, name, lat, lon, depth_m, notes FROM sites WHERE name = ?", [name]
        )
        if row is None:
            known = [
                r[0] for r in self.con.execute("SELECT name FROM sites ORDER BY name").fetchall()
            ]
            hint = (
                f"; sites in {self.path}: {', '.join(known)}"
                if known
                else f"; {self.path} holds no site yet"
            )
            raise DataError(f"unknown site {name!r}{hint}")
        return dict(zip(("site_id", "name", "lat", "lon", "depth_m", "notes"), row))

    @_reads
    def datasets(self, site: str | None = None) -> pd.DataFrame:
        """Datasets (one row each, forecasts one per issue) with their span and sample count.

        ``grid_lat``, ``grid_lon``, ``grid_distance_km``: the grid point a dataset was taken at
        (nearest sea point) and its distance from the site's position; NaN for a point file.
        """
        where, params = ("WHERE s.name = ?", [site]) if site else ("", [])
        df = self.con.execute(
            f"""
            SELECT s.name AS site, d.dataset_id, d.name AS dataset, d.kind, d.provider, d.issued,
                   d.step_s / 3600.0 AS step_h, min(x.time) AS start, max(x.time) AS "end",
                   count(x.time) AS n_samples, d.grid_lat, d.grid_lon, d.grid_distance_km
            FROM datasets d JOIN sites s USING (site_id)
            LEFT JOIN samples x ON x.dataset_id = d.dataset_id
            {where}
            GROUP BY ALL ORDER BY s.name, d.kind, d.name, d.issued
        """,
            params,
        ).df()
        for col in ("issued", "start", "end"):
            df[col] = pd.to_datetime(df[col]).dt.tz_localize("UTC")
        return df

    @_reads
    def resolve_dataset(
        self,
        site: str,
        *,
        kind: str | None = None,
        dataset: str | None = None,
        issued: str | pd.Timestamp | None = None,
    ) -> dict[str, Any]:
        """The one dataset a request means (with its site's row under ``"site"``), or a
        :class:`DataError` that lists the choices.

        ``kind=None`` chooses among hindcast and measured datasets; forecasts
        and NRT are asked for by kind. For forecasts ``issued`` is ``"latest"``
        (default), or an issue time (the latest issue at or before it).
        """
        info = self.site(site)
        if kind is not None and kind not in DATASET_KINDS:
            raise DataError(f"unknown kind {kind!r}: one of {', '.join(DATASET_KINDS)}")
        rows = self.con.execute(
            "SELECT dataset_id, name, kind, provider, issued, step_s FROM datasets WHERE site_id = ?"
            " ORDER BY issued NULLS FIRST, member DESC NULLS LAST",
            [info["site_id"]],  # an ensemble: member 0 last
        ).fetchall()
        cands = [
            dict(zip(("dataset_id", "name", "kind", "provider", "issued", "step_s"), r))
            for r in rows
        ]
        if dataset is not None:
            cands = [c for c in cands if c["name"] == dataset]
        # a synthetic record (docs/methods.md 14) is chosen by its name, like an observed one
        named = OBSERVED_KINDS + (("synthetic",) if dataset is not None else ())
        cands = [c for c in cands if (c["kind"] == kind if kind else c["kind"] in named)]
        if not cands:
            have = ", ".join(sorted({f"{r[2]} '{r[1]}'" for r in rows})) or "nothing"
            want = " ".join(
                x for x in (kind or "hindcast/measured", f"'{dataset}'" if dataset else "") if x
            )
            raise DataError(f"site {site!r} has no {want} dataset (it has: {have})")
        if any(c["kind"] == "forecast" for c in cands):
            # None, "latest" and a missing time (NaT, which utc_naive reads as None) mean the
            # latest issue; NaT used to reach the comparison below and fail with a TypeError
            t = None if str(issued) == "latest" else utc_naive(issued)
            if t is None:
                chosen = [cands[-1]]
            else:
                older = [c for c in cands if c["issued"] is not None and c["issued"] <= t]
                if not older:
                    raise DataError(
                        f"site {site!r} has no forecast issued at or before {t.isoformat()}Z"
                    )
                chosen = [older[-1]]
            cands = chosen
        if len(cands) > 1:
            names = ", ".join(f"{c['kind']} '{c['name']}'" for c in cands)
            raise DataError(
                f"site {site!r} has several datasets ({names}): choose one with kind= or dataset="
            )
        return cands[0] | {"site": info}

    # -- reading ---------------------------------------------------------------------------

    def _present_variables(self, dataset_id: int) -> list[str]:
        counts = self.row(
            "SELECT "
            + ", ".join(f"count({v})" for v in CANONICAL)
            + " FROM samples WHERE dataset_id = ?",
            [dataset_id],
        )
        return [v for v, n in zip(CANONICAL, counts) if n]

    @_reads
    def series(
        self,
        site: str,
        variables: Sequence[str] | None = None,
        start: Any = None,
        end: Any = None,
        *,
        kind: str | None = None,
        dataset: str | None = None,
        issued: Any = None,
        regular: bool = True,
        qc: bool = True,
    ) -> pd.DataFrame:
        """A site's series as a DataFrame on a UTC DatetimeIndex named ``time``.

        Parameters
        ----------
        site : site name.
        variables : canonical names (default: every variable the dataset holds).
        start, end : inclusive bounds (UTC; naive values are taken as UTC).
        kind, dataset, issued : which dataset (see :meth:`resolve_dataset`).
        regular : reindex onto the dataset's native step, absent steps as NaN rows.
        qc : replace values outside the QC range (:mod:`wxops.weather.variables`) by NaN.

        Returns
        -------
        DataFrame with canonical float64 columns in canonical units; ``attrs``
        holds ``site``, ``dataset``, ``kind``, ``issued``, ``step_h`` [h],
        ``start``, ``end``, ``lat``, ``lon``, ``units`` and ``qc_flagged`` (per variable, the
        number of stored values outside the QC range, now NaN; only non-zero counts).
        """
        ds = self.resolve_dataset(site, kind=kind, dataset=dataset, issued=issued)
        return self._series_of(ds, site, variables, start, end, regular, qc)

    def _series_of(
        self,
        ds: dict[str, Any],
        site: str,
        variables: Sequence[str] | None,
        start: Any,
        end: Any,
        regular: bool,
        qc: bool,
    ) -> pd.DataFrame:
        """:meth:`series` of one resolved dataset row."""
        present = self._present_variables(ds["dataset_id"])
        if variables is None:
            variables = present
        else:
            variables = list(variables)
            unknown = [v for v in variables if v not in VARIABLES]
            if unknown:
                raise DataError(
                    f"unknown variable(s) {', '.join(unknown)}: canonical ones are {', '.join(CANONICAL)}"
                )
            lacking = [v for v in variables if v not in present]
            if lacking:
                raise DataError(
                    f"site {site!r} ({ds['kind']} '{ds['name']}') has no {', '.join(lacking)}; "
                    f"it has {', '.join(present) or 'no values'}"
                )
        cols = ", ".join(
            (f"CASE WHEN {VARIABLES[v].qc_sql(v)} THEN {v} END AS {v}" if qc else v)
            for v in variables
        )
        sql = f"SELECT time{', ' if cols else ''}{cols} FROM samples WHERE dataset_id = ?"
        params: list[Any] = [ds["dataset_id"]]
        if start is not None:
            sql += " AND time >= ?"
            params.append(utc_naive(start))
        if end is not None:
            sql += " AND time <= ?"
            params.append(utc_naive(end))
        flagged: dict[str, int] = {}
        if qc and variables:
            # values present in the store but outside the QC range: the analyses count them
            # as missing, and say so (a unit mistake shows up here first)
            counts = ", ".join(
                f"count(*) FILTER (WHERE {v} IS NOT NULL AND NOT ({VARIABLES[v].qc_sql(v)}))"
                for v in variables
            )
            where = sql[sql.index(" FROM samples") :]
            row = self.con.execute(f"SELECT {counts}{where}", params).fetchone() or ()
            flagged = {v: int(n) for v, n in zip(variables, row) if n}
        df = self.con.execute(sql + " ORDER BY time", params).df()
        idx = pd.DatetimeIndex(df.pop("time")).tz_localize("UTC").as_unit("ns")
        df.index = idx.rename("time")
        df = df.astype("float64")
        if regular and len(df) > 1 and ds["step_s"]:
            df = regularize(df, pd.Timedelta(seconds=ds["step_s"]))
        info = ds["site"]
        df.attrs = {
            "site": site,
            "dataset": ds["name"],
            "kind": ds["kind"],
            "issued": None
            if ds["issued"] is None
            else pd.Timestamp(ds["issued"]).tz_localize("UTC"),
            "step_h": (ds["step_s"] or np.nan) / 3600.0,
            "start": df.index[0] if len(df) else None,
            "end": df.index[-1] if len(df) else None,
            "lat": info["lat"],
            "lon": info["lon"],
            "units": {v: VARIABLES[v].units for v in variables},
            "qc_flagged": flagged,
        }
        return df

    @_reads
    def dataset(
        self,
        site: str,
        variables: Sequence[str] | None = None,
        start: Any = None,
        end: Any = None,
        **kwargs: Any,
    ) -> xr.Dataset:
        """:meth:`series` as an xarray Dataset with CF attributes (time in UTC)."""
        import xarray as xr

        df = self.series(site, variables, start, end, **kwargs)
        attrs = df.attrs
        frame = df.copy()
        frame.index = frame.index.tz_localize(None)
        ds = xr.Dataset.from_dataframe(frame)
        for v in ds.data_vars:
            var = VARIABLES[str(v)]
            ds[v].attrs = {
                "standard_name": var.standard_name,
                "long_name": var.long_name,
                "units": var.units,
            }
        ds["time"].attrs = {"standard_name": "time", "long_name": "time (UTC)"}
        ds.attrs = {
            "Conventions": "CF-1.8",
            "title": f"wxops series for site {attrs['site']}",
            "site": attrs["site"],
            "dataset": attrs["dataset"],
            "kind": attrs["kind"],
            "time_step_hours": attrs["step_h"],
            "source": "wxops store",
        }
        if attrs.get("issued") is not None:
            ds.attrs["forecast_reference_time"] = attrs["issued"].strftime("%Y-%m-%dT%H:%M:%SZ")
        if attrs.get("lat") is not None:
            ds.attrs.update(latitude=attrs["lat"], longitude=attrs["lon"])
        return ds

    # -- forecasts -------------------------------------------------------------------------

    @_reads
    def forecast_issues(self, site: str, dataset: str | None = None) -> pd.DataFrame:
        """Forecast issues of a site: ``dataset``, ``issued``, ``start``, ``end``, ``horizon_h``, ``step_h``,
        ``n_steps`` and ``members`` (1 for a deterministic forecast; an ensemble's members are its rows)."""
        df = self.datasets(site)
        df = df[df["kind"] == "forecast"]
        if dataset is not None:
            df = df[df["dataset"] == dataset]
        out = df.groupby(["dataset", "issued"], as_index=False, sort=False).agg(
            start=("start", "min"),
            end=("end", "max"),
            step_h=("step_h", "min"),
            n_steps=("n_samples", "max"),
            members=("dataset_id", "size"),
        )
        out = out.assign(horizon_h=(out["end"] - out["issued"]).dt.total_seconds() / 3600.0)
        return out.sort_values("issued").reset_index(drop=True)

    @_reads
    def forecast_members(
        self,
        site: str,
        issued: Any,
        variables: Sequence[str] | None = None,
        dataset: str | None = None,
        qc: bool = True,
    ) -> list[pd.DataFrame]:
        """Every member of one forecast issue (the issue at or before ``issued``; ``latest``), each as
        :meth:`series` returns it, in member order (one frame for a deterministic forecast)."""
        ds = self.resolve_dataset(site, kind="forecast", dataset=dataset, issued=issued)
        rows = self.con.execute(
            "SELECT dataset_id, member FROM datasets WHERE site_id = ? AND name = ? AND issued = ? "
            "AND kind = 'forecast' ORDER BY member NULLS FIRST",
            [ds["site"]["site_id"], ds["name"], ds["issued"]],
        ).fetchall()
        out = []
        for dataset_id, member in rows:
            f = self._series_of(
                ds | {"dataset_id": dataset_id}, site, variables, None, None, True, qc
            )
            f.attrs["member"] = member
            out.append(f)
        return out

    @_reads
    def forecast_archive(
        self,
        site: str,
        variables: Sequence[str] | None = None,
        dataset: str | None = None,
        qc: bool = True,
    ) -> pd.DataFrame:
        """Every archived forecast value of a site, long by issue: ``issued``, ``time``, ``lead_h`` and variables."""
        info = self.site(site)
        asked = variables is not None
        variables = list(variables or CANONICAL)
        cols = ", ".join(
            (f"CASE WHEN {VARIABLES[v].qc_sql('x.' + v)} THEN x.{v} END AS {v}" if qc else f"x.{v}")
            for v in variables
        )
        params: list[Any] = [info["site_id"]]
        extra = ""
        if dataset is not None:
            extra = " AND d.name = ?"
            params.append(dataset)
        df = self.con.execute(
            f"""
            SELECT d.issued, d.member, x.time, date_diff('second', d.issued, x.time) / 3600.0 AS lead_h, {cols}
            FROM samples x JOIN datasets d USING (dataset_id)
            WHERE d.site_id = ? AND d.kind = 'forecast'{extra}
            ORDER BY d.issued, d.member NULLS FIRST, x.time
        """,
            params,
        ).df()
        for c in ("issued", "time"):
            df[c] = pd.to_datetime(df[c]).dt.tz_localize("UTC")
        return df if asked else df.dropna(axis=1, how="all")
