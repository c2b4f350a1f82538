"""Ingest metocean files into the store: read, map, QC, merge, record provenance.

A whole call of :func:`ingest_files` is one transaction: a bad file (or a
killed process) leaves the store exactly as it was. Re-ingesting a file that
is already recorded for the dataset (same sha256) changes nothing; files that
overlap in time merge; conflicting values for the same time raise
:class:`~wxops.weather.errors.ConflictError` naming the first timestamps, unless
``on_conflict`` is ``"replace"`` (the new file wins) or ``"keep"`` (the store wins).
"""

from __future__ import annotations

import hashlib
import json
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pandas as pd
import pyarrow as pa
from tqdm import tqdm

from wxops.weather.choices import ON_CONFLICT, check_choice
from wxops.weather.errors import ConflictError, InputError
from wxops.weather.readers import ReadResult, iter_read
from wxops.weather.store import KINDS, Store
from wxops.weather.timeaxis import infer_step, utc_naive
from wxops.weather.variables import VARIABLES

__all__ = [
    "ingest_files",
    "IngestReport",
    "qc_counts",
    "qc_advice",
    "ingest_advice",
    "check_name",
    "check_position",
]

OnConflict = Literal["error", "replace", "keep"]

#: relative tolerance under which two stored values count as the same
_SAME = 1e-9


@dataclass
class IngestReport:
    """What one file (or one grid point / forecast issue of it) did to the store."""

    file: str
    site: str
    dataset: str
    kind: str
    status: Literal["ingested", "unchanged"]
    issued: pd.Timestamp | None = None
    n_records: int = 0
    n_inserted: int = 0
    n_merged: int = 0
    start: pd.Timestamp | None = None
    end: pd.Timestamp | None = None
    variables: dict[str, dict[str, Any]] = field(default_factory=dict)
    ignored: list[str] = field(default_factory=list)
    qc_flags: dict[str, int] = field(default_factory=dict)
    member: int | None = None
    point: dict[str, Any] | None = None
    #: QC findings worth a warning (:func:`qc_advice`), one sentence each
    qc_notes: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        extra: dict[str, Any] = {}
        if self.kind == "forecast" and self.point:  # the grid point a forecast was taken at
            extra["point"] = (
                f"{self.point['lat']:.4f},{self.point['lon']:.4f}"
                f" ({self.point.get('distance_km', 0):g} km)"
            )
        if self.member is not None:
            extra["member"] = self.member
        return {
            "file": self.file,
            "site": self.site,
            "dataset": self.dataset,
            "kind": self.kind,
            "issued": self.issued,
            "status": self.status,
            "records": self.n_records,
            "inserted": self.n_inserted,
            "merged": self.n_merged,
            "start": self.start,
            "end": self.end,
            "variables": ",".join(self.variables),
            "qc_flagged": sum(self.qc_flags.values()),
        } | extra


def sha256_of(path: Path) -> str:
    """Hex sha256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def qc_counts(frame: pd.DataFrame) -> dict[str, int]:
    """Number of present values outside each variable's QC range (flagged, kept in the store)."""
    out = {}
    for v in frame.columns:
        values = frame[v].to_numpy(dtype=float)
        present = ~np.isnan(values)
        out[v] = int(np.count_nonzero(present & ~VARIABLES[v].valid(values)))
    return out


#: share of a variable's present values flagged by QC above which ingest warns [-]
QC_WARN_SHARE = 0.01
#: share of values that must fall in the QC range once converted for a unit to be suggested [-]
UNIT_HINT_SHARE = 0.99
#: units a file may have used instead of the canonical ones, most likely first: (name, the
#: spelling a header takes in brackets, factor to canonical)
_UNIT_SUSPECTS: dict[str, tuple[tuple[str, str, float], ...]] = {
    "m": (("centimetres", "cm", 0.01), ("feet", "ft", 0.3048), ("millimetres", "mm", 0.001)),
    "m s-1": (
        ("knots", "kn", 0.514444),
        ("km/h", "km/h", 1 / 3.6),
        ("cm/s", "cm/s", 0.01),
    ),
    "s": (("tenths of a second", "ds", 0.1),),
}


def qc_advice(frame: pd.DataFrame, flags: dict[str, int]) -> list[str]:
    """A sentence for each variable with more than :data:`QC_WARN_SHARE` of its values flagged.

    Flagged values stay in the store and are left out of the analyses, which would then call
    them missing; a share this large usually means a unit, so the sentence names the unit that
    brings at least :data:`UNIT_HINT_SHARE` of the values into the QC range, if one does, and how
    to state it (a header ``hs [cm]`` is converted on reading).
    """
    notes = []
    for v, n in flags.items():
        values = frame[v].to_numpy(dtype=float)
        present = values[~np.isnan(values)]
        if not present.size or n <= QC_WARN_SHARE * present.size:
            continue
        var = VARIABLES[v]
        note = (
            f"{v}: {n} of {present.size} values ({100.0 * n / present.size:.1f} %) lie outside "
            f"the QC range {var.valid_min:g}..{var.valid_max:g} {var.units}; they are flagged "
            "(kept in the store, left out of the analyses)"
        )
        for name, spelling, factor in _UNIT_SUSPECTS.get(var.units, ()):
            if np.count_nonzero(var.valid(present * factor)) >= UNIT_HINT_SHARE * present.size:
                note += (
                    f"; the values look like {name}: state the unit in the header "
                    f"('{v} [{spelling}]') or convert them"
                )
                break
        notes.append(note)
    return notes


#: the variables that are a wave height (the analyses need one)
WAVE_HEIGHTS = ("hs", "swell_hs", "wind_sea_hs")
#: the variables of a water-level record (a tide gauge, a tidal prediction)
WATER_LEVELS = ("water_level", "tide")


def ingest_advice(reports: Sequence[IngestReport]) -> list[str]:
    """What a newcomer should be told after an ingest: unmapped columns, no wave height, QC.

    One sentence per finding (the CLI prints them as warnings): the columns of each file that
    mapped to no variable, with the ``--map`` that takes one; a dataset that ends up with no
    wave height at all; and the QC findings of :func:`qc_advice`. Column names are shown
    sanitised (:func:`wxops.weather.readers.common.safe_name`); values never are.
    """
    from wxops.weather.readers.common import list_names, safe_name

    out: list[str] = []
    seen_files: set[str] = set()
    for r in reports:
        if r.ignored and r.file not in seen_files:
            seen_files.add(r.file)
            example = safe_name(r.ignored[0])
            out.append(
                f"{r.file}: {len(r.ignored)} column(s) mapped to no variable and not stored: "
                f"{list_names(r.ignored)}; if one holds a variable, name it: "
                f"--map hs={example!r} (canonical name = column)"
            )
        out += [f"{r.file}: {note}" for note in r.qc_notes]
    by_dataset: dict[tuple[str, str], set[str]] = {}
    for r in reports:
        by_dataset.setdefault((r.site, r.dataset), set()).update(r.variables)
    for (site, dataset), variables in by_dataset.items():
        # a tide gauge's water level is a record of its own (docs/methods.md 15): no wave height
        # is expected there
        if variables and not variables & {*WAVE_HEIGHTS, *WATER_LEVELS}:
            out.append(
                f"the files ingested into site {site!r} dataset {dataset!r} hold no wave height "
                f"({', '.join(WAVE_HEIGHTS)}): analyses of hs will find no data there; if a "
                "column holds it, re-ingest with --map hs=COLUMN"
            )
    return out


#: longest site or dataset name [characters]
MAX_NAME = 100


def check_name(what: str, name: Any) -> str:
    """A site or dataset name: non-empty, printable, at most :data:`MAX_NAME` characters, no outer blanks."""
    text = "" if name is None else str(name)
    if not text.strip():
        raise InputError(f"{what} name is empty: give a name such as 'field' or 'ndbc44007'")
    if text != text.strip() or not text.isprintable() or len(text) > MAX_NAME:
        raise InputError(
            f"{what} name {text[:MAX_NAME]!r} is not usable: printable characters, no leading or "
            f"trailing blanks, at most {MAX_NAME} characters"
        )
    return text


def check_position(
    source: str, lat: float | None, lon: float | None, depth_m: float | None
) -> None:
    """InputError unless latitude is in [-90, 90], longitude in [-180, 360] and depth finite and >= 0."""
    for label, v, lo, hi in (
        ("latitude", lat, -90.0, 90.0),
        ("longitude", lon, -180.0, 360.0),
        ("water depth", depth_m, 0.0, 11_000.0),
    ):
        if v is not None and not (np.isfinite(v) and lo <= v <= hi):
            where = f"{source}: " if source else ""
            raise InputError(f"{where}{label} {v:g} out of range ({lo:g} .. {hi:g})")


def _ensure_site(
    store: Store,
    name: str,
    lat: float | None,
    lon: float | None,
    depth_m: float | None,
    source: str,
    notes: str | None = None,
) -> int:
    check_position(source, lat, lon, depth_m)
    row = store.one("SELECT site_id, lat, lon, depth_m FROM sites WHERE name = ?", [name])
    if row is None:
        return store.row(
            "INSERT INTO sites (name, lat, lon, depth_m, notes) VALUES (?, ?, ?, ?, ?) RETURNING site_id",
            [name, lat, lon, depth_m, notes],
        )[0]
    site_id, old_lat, old_lon, old_depth = row
    for label, old, new in (
        ("lat", old_lat, lat),
        ("lon", old_lon, lon),
        ("depth", old_depth, depth_m),
    ):
        if new is not None and old is not None and abs(old - new) > 1e-4:
            raise InputError(
                f"{source}: site {name!r} is at {label} {old:g} in the store, the file says {new:g}; "
                f"use another --site name for another position"
            )
    store.con.execute(
        "UPDATE sites SET lat = coalesce(lat, ?), lon = coalesce(lon, ?), depth_m = coalesce(depth_m, ?), "
        "notes = coalesce(?, notes) WHERE site_id = ?",
        [lat, lon, depth_m, notes, site_id],
    )
    return site_id


def _ensure_dataset(
    store: Store,
    site_id: int,
    name: str,
    kind: str,
    provider: str | None,
    issued: pd.Timestamp | None,
    member: int | None = None,
    point: dict[str, Any] | None = None,
) -> tuple[int, bool]:
    """The dataset's id, and whether it was created just now (an ensemble member is its own row).

    ``point``: the grid point a series was taken at (``lat``, ``lon``, ``distance_km``), recorded
    on the dataset beside the site's own position.
    """
    row = store.one(
        "SELECT dataset_id, kind FROM datasets WHERE site_id = ? AND name = ? "
        "AND issued IS NOT DISTINCT FROM ? AND member IS NOT DISTINCT FROM ?",
        [site_id, name, issued, member],
    )
    if row is not None:
        if row[1] != kind:
            raise InputError(
                f"dataset {name!r} of this site is of kind {row[1]!r}, not {kind!r}: "
                f"choose another --dataset name"
            )
        if point is not None:
            store.con.execute(
                "UPDATE datasets SET grid_lat = coalesce(grid_lat, ?), grid_lon = coalesce(grid_lon, ?), "
                "grid_distance_km = coalesce(grid_distance_km, ?) WHERE dataset_id = ?",
                [point["lat"], point["lon"], point.get("distance_km"), row[0]],
            )
        return row[0], False
    g = point or {}
    new_id = store.row(
        "INSERT INTO datasets (site_id, name, kind, provider, issued, member, grid_lat, grid_lon, "
        "grid_distance_km) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?) RETURNING dataset_id",
        [
            site_id,
            name,
            kind,
            provider,
            issued,
            member,
            g.get("lat"),
            g.get("lon"),
            g.get("distance_km"),
        ],
    )[0]
    return new_id, True


def _first_conflicts(store: Store, dataset_id: int, columns: Sequence[str], view: str) -> list[str]:
    differ = " OR ".join(
        f"(e.{v} IS NOT NULL AND s.{v} IS NOT NULL AND abs(e.{v} - s.{v}) > {_SAME} * greatest(1, abs(e.{v})))"
        for v in columns
    )
    rows = store.con.execute(
        f"""
        SELECT s.time, {", ".join(f"e.{v}, s.{v}" for v in columns)}
        FROM {view} s JOIN samples e ON e.dataset_id = ? AND e.time = s.time
        WHERE {differ} ORDER BY s.time LIMIT 3
    """,
        [dataset_id],
    ).fetchall()
    out = []
    for r in rows:
        diffs = [
            f"{v} {r[1 + 2 * i]:g} in store vs {r[2 + 2 * i]:g}"
            for i, v in enumerate(columns)
            if r[1 + 2 * i] is not None
            and r[2 + 2 * i] is not None
            and abs(r[1 + 2 * i] - r[2 + 2 * i]) > _SAME * max(1, abs(r[1 + 2 * i]))
        ]
        out.append(f"{pd.Timestamp(r[0]).isoformat()}Z ({'; '.join(diffs)})")
    return out


def write_samples(
    store: Store,
    dataset_id: int,
    frame: pd.DataFrame,
    *,
    on_conflict: OnConflict,
    source: str,
    fresh: bool = False,
) -> tuple[int, int]:
    """Merge ``frame`` into a dataset's samples (inside the caller's transaction).

    ``fresh``: the dataset was created in this transaction, so nothing can overlap (saves the
    merge's queries; the rows are still checked against the store by
    :meth:`~wxops.weather.store.Store.insert_samples`, which keeps the (dataset, time) key).

    Returns ``(inserted, merged)``: new time steps, and existing steps that gained
    or (with ``replace``) changed values.
    """
    columns = [c for c in frame.columns if c in VARIABLES]
    times = pd.DatetimeIndex(frame.index).tz_convert("UTC").tz_localize(None).as_unit("us")
    if not times.is_monotonic_increasing:
        raise InputError(f"{source}: times are not in order (internal: sort before writing)")
    # An Arrow table, not a pandas frame: DuckDB scans it without converting it (a pandas scan of
    # 2 million rows cost ~100 MB more peak memory). ``from_pandas``: NaN is a missing value (NULL),
    # as DuckDB reads NaN of a pandas float column; the values are not copied.
    staging = pa.table(
        {
            "time": pa.array(times.to_numpy()),
            **{c: pa.array(frame[c].to_numpy(dtype=float), from_pandas=True) for c in columns},
        }
    )
    if fresh:
        return store.insert_samples(staging, dataset_id, source=source), 0
    merged: list[int] = []

    def merge(view: str) -> None:  # the rows of times the store holds: merged, not inserted
        merged.append(_merge(store, dataset_id, columns, view, on_conflict, source))

    inserted = store.insert_samples(
        staging, dataset_id, source=source, existing="skip", on_stored=merge
    )
    return inserted, sum(merged)


def _merge(
    store: Store,
    dataset_id: int,
    columns: Sequence[str],
    view: str,
    on_conflict: OnConflict,
    source: str,
) -> int:
    """Merge the values of ``view`` into the stored rows of the same times; how many changed."""
    if on_conflict == "error":
        first = _first_conflicts(store, dataset_id, columns, view)
        if first:
            raise ConflictError(
                f"{source}: values differ from those in the store at {', '.join(first)}"
                f"{' ...' if len(first) == 3 else ''}; use --on-conflict replace|keep"
            )
    new_wins = on_conflict == "replace"
    changes = " OR ".join(
        (
            f"(s.{v} IS NOT NULL AND (e.{v} IS NULL OR e.{v} <> s.{v}))"
            if new_wins
            else f"(e.{v} IS NULL AND s.{v} IS NOT NULL)"
        )
        for v in columns
    )
    merged = store.row(
        f"""
        SELECT count(*) FROM {view} s JOIN samples e ON e.dataset_id = ? AND e.time = s.time
        WHERE {changes}""",
        [dataset_id],
    )[0]
    if merged:
        sets = ", ".join(
            (
                f"{v} = coalesce(s.{v}, samples.{v})"
                if new_wins
                else f"{v} = coalesce(samples.{v}, s.{v})"
            )
            for v in columns
        )
        store.con.execute(
            f"""
            UPDATE samples SET {sets} FROM {view} s
            WHERE samples.dataset_id = ? AND samples.time = s.time""",
            [dataset_id],
        )
    return int(merged)


def _frame_step_s(frame: pd.DataFrame) -> float | None:
    """Native step of a frame [s] (the most common spacing), None for a single row.

    A regular series (the usual input: sorted, one spacing) costs one array of differences;
    :func:`~wxops.weather.timeaxis.infer_step` sorts copies of the times and of their
    differences (~100 MB at 2 million rows, kept by the C allocator while DuckDB commits).
    """
    if len(frame) < 2:
        return None
    gaps = np.diff(pd.DatetimeIndex(frame.index).as_unit("ns").asi8)
    if gaps[0] > 0 and gaps.min() == gaps.max():
        return pd.Timedelta(int(gaps[0]), unit="ns").total_seconds()
    del gaps
    return infer_step(pd.DatetimeIndex(frame.index)).total_seconds()


def _update_step(store: Store, dataset_id: int, step_s: float | None = None) -> None:
    """Set a dataset's native step: ``step_s`` when known, else the most common spacing of its samples."""
    if step_s is not None:
        store.con.execute(
            "UPDATE datasets SET step_s = ? WHERE dataset_id = ?", [step_s, dataset_id]
        )
        return
    store.con.execute(
        """
        UPDATE datasets SET step_s = (
            SELECT d FROM (
                SELECT date_diff('second', lag(time) OVER (ORDER BY time), time) AS d
                FROM samples WHERE dataset_id = ?)
            WHERE d > 0 GROUP BY d ORDER BY count(*) DESC, d LIMIT 1)
        WHERE dataset_id = ?""",
        [dataset_id, dataset_id],
    )


def _split_issues(
    result: ReadResult, issued: pd.Timestamp | None
) -> Iterable[tuple[pd.Timestamp | None, pd.DataFrame]]:
    """Yield (issue time, frame) pairs: one per forecast issue the file holds."""
    if issued is not None:
        yield issued, result.frame
        return
    if isinstance(result.issued, pd.Series):
        keys = pd.DatetimeIndex(result.issued)
        for t in keys.unique().sort_values():
            yield utc_naive(t), result.frame[np.asarray(keys == t)]
        return
    yield (utc_naive(result.issued) if result.issued is not None else None), result.frame


def _series_label(issue: pd.Timestamp | None, member: int | None) -> str:
    """How a message names one series of a file (``issue 2020-01-01T00:00Z member 3``)."""
    parts = []
    if issue is not None:
        parts.append(f"issue {pd.Timestamp(issue).strftime('%Y-%m-%dT%H:%MZ')}")
    if member is not None:
        parts.append(f"member {member}")
    return " ".join(parts) or "one series"


def _check_issued(path: Path, result: ReadResult, issued: pd.Timestamp | None) -> None:
    """``--issued`` must not relabel the issue times a file states (its series would collapse)."""
    if issued is None or result.issued is None:
        return
    stated = (
        pd.DatetimeIndex(result.issued).unique()
        if isinstance(result.issued, pd.Series)
        else pd.DatetimeIndex([result.issued])
    )
    stated = stated.tz_convert("UTC").tz_localize(None) if stated.tz is not None else stated
    if len(stated) > 1 or stated[0] != issued:
        raise InputError(
            f"{path}: the file states its own issue time{'s' if len(stated) > 1 else ''} "
            f"({stated[0].strftime('%Y-%m-%dT%H:%MZ')}{', ...' if len(stated) > 1 else ''}) "
            f"and --issued gives "
            f"{pd.Timestamp(issued).strftime('%Y-%m-%dT%H:%MZ')}: leave --issued out for a file "
            f"that states its issue times"
        )


def _record_source(
    store: Store,
    dataset_id: int,
    path: Path,
    sha: str,
    result: ReadResult,
    frame: pd.DataFrame,
    inserted: int,
    merged: int,
    flags: dict[str, int],
) -> None:
    store.con.execute(
        """
        INSERT INTO sources (dataset_id, file_name, file_path, size_bytes, sha256, format, ingested_at,
                             n_records, n_inserted, n_merged, first_time, last_time, variables, ignored, qc_flags)
        VALUES (?, ?, ?, ?, ?, ?, now() AT TIME ZONE 'UTC', ?, ?, ?, ?, ?, ?, ?, ?)
    """,
        [
            dataset_id,
            path.name,
            str(path.resolve()),
            path.stat().st_size,
            sha,
            result.format,
            len(frame),
            inserted,
            merged,
            utc_naive(frame.index[0]),
            utc_naive(frame.index[-1]),
            json.dumps(result.variables),
            json.dumps(list(result.ignored)),
            json.dumps(flags),
        ],
    )


def ingest_files(
    store: Store,
    paths: Sequence[str | Path],
    *,
    site: str,
    kind: str = "hindcast",
    dataset: str | None = None,
    provider: str | None = None,
    issued: Any = None,
    fmt: str = "auto",
    mapping: dict[str, str] | None = None,
    time_format: str | None = None,
    lat: float | None = None,
    lon: float | None = None,
    depth_m: float | None = None,
    all_points: bool = False,
    on_conflict: OnConflict = "error",
    tz: str | None = None,
    notes: str | None = None,
    progress: bool | None = None,
    max_distance_km: float | None = None,
) -> list[IngestReport]:
    """Ingest files into ``site`` in one transaction.

    Parameters
    ----------
    store : an open, writable store.
    paths : files to read (CSV, NetCDF, NDBC; see :mod:`wxops.weather.readers`).
    site : site name (with ``all_points``, the prefix of one site per grid point).
    kind : ``hindcast``, ``measured``, ``nrt`` or ``forecast``.
    dataset : dataset name within the site (default: the kind), so that files of
        the same source merge into one series.
    issued : forecast issue time; else read from the file (column ``issued``,
        NetCDF ``forecast_reference_time``).
    lat, lon : site position; for a NetCDF grid, the point to take (nearest sea point).
    on_conflict : ``error`` (default), ``replace`` or ``keep``.
    tz : time zone of naive timestamps in the files (default UTC).
    notes : free-text notes on the site (replace the stored notes when given).
    progress : show a progress bar (default: when stderr is a terminal).
    max_distance_km : grids: farthest the nearest sea point may be from ``lat``/``lon`` [km]
        (default one grid cell's diagonal there); the point taken is recorded on the dataset.

    A file whose series map twice onto one dataset (one forecast issue and member stated twice)
    is a :class:`~wxops.weather.errors.ConflictError`: the second would otherwise be skipped as
    "already ingested". ``issued`` must agree with the issue times a file states.

    Returns
    -------
    One :class:`IngestReport` per file, grid point and forecast issue.
    """
    if kind not in KINDS:
        raise InputError(f"unknown kind {kind!r}: one of {', '.join(KINDS)}")
    site = check_name("site", site)
    if dataset is not None:
        dataset = check_name("dataset", dataset)
    check_position("", lat, lon, depth_m)
    check_choice("on_conflict", on_conflict, ON_CONFLICT)
    issued_ts = utc_naive(issued) if issued is not None else None
    if issued_ts is not None and kind != "forecast":
        raise InputError("an issue time only applies to --kind forecast")
    dataset = dataset or kind
    show = sys.stderr.isatty() if progress is None else progress
    reports: list[IngestReport] = []
    steps: dict[int, float | None] = {}
    with store.transaction():
        # forecast datasets of this name that exist: (site_id, issued, member) -> dataset id
        known = _known_datasets(store, dataset) if kind == "forecast" else {}
        sites: dict[tuple, int] = {}  # one check of a site per position, not one per series
        for raw in tqdm(paths, desc="ingest", unit="file", disable=not show or len(paths) < 2):
            path = Path(raw)
            if not path.is_file():
                raise InputError(f"{path}: no such file")
            sha = sha256_of(path)
            results = iter_read(
                path,
                format=fmt,
                mapping=mapping,
                time_format=time_format,
                lat=lat,
                lon=lon,
                all_points=all_points,
                tz=tz,
                max_distance_km=max_distance_km,
            )
            written: dict[tuple, int] = {}  # (site, issue, member) -> its index in this file
            batch = _NewForecasts(path, sha, dataset, kind, provider)
            for result in tqdm(
                results, desc=path.name, unit="point", disable=not (show and all_points)
            ):
                site_name = (
                    f"{site}_{result.point['name']}" if all_points and result.point else site
                )
                plat = (
                    result.point["lat"]
                    if result.point
                    else (lat if lat is not None else result.lat)
                )
                plon = (
                    result.point["lon"]
                    if result.point
                    else (lon if lon is not None else result.lon)
                )
                if kind == "forecast" and not all_points and lat is not None and lon is not None:
                    plat, plon = (
                        lat,
                        lon,
                    )  # a forecast's grid point serves the site; the site stays put
                depth = depth_m if depth_m is not None else result.depth_m
                where = (site_name, plat, plon, depth)
                if where not in sites:
                    sites[where] = _ensure_site(
                        store, site_name, plat, plon, depth, str(path), notes
                    )
                site_id = sites[where]
                _check_issued(path, result, issued_ts)
                for issue, frame in _split_issues(result, issued_ts):
                    if issue is not None and kind != "forecast":
                        raise InputError(
                            f"{path}: the file states forecast issue times: ingest it with --kind forecast"
                        )
                    if kind == "forecast" and issue is None:
                        raise InputError(
                            f"{path}: a forecast needs its issue time: give --issued ISO or an "
                            f"'issued' column"
                        )
                    key = (site_id, issue, result.member)
                    if key in written:
                        raise ConflictError(
                            f"{path}: the file holds {_series_label(issue, result.member)} "
                            f"twice (series #{written[key] + 1} of the file and a later one); "
                            f"each forecast issue and member must appear once"
                        )
                    written[key] = len(written)
                    if kind == "forecast" and key not in known:
                        reports.append(batch.add(site_id, site_name, issue, result, frame))
                        if batch.n_rows >= _BATCH_ROWS:
                            known.update(batch.flush(store))
                        continue
                    report, dataset_id, fresh = _ingest_frame(
                        store,
                        site_id,
                        site_name,
                        dataset,
                        kind,
                        provider,
                        issue,
                        path,
                        sha,
                        result,
                        frame,
                        on_conflict,
                    )
                    reports.append(report)
                    if report.status == "ingested":
                        # A new dataset's step is its frame's; a merged one's comes from all its samples.
                        steps[dataset_id] = _frame_step_s(frame) if fresh else None
            known.update(batch.flush(store))
        for dataset_id, step_s in steps.items():
            _update_step(store, dataset_id, step_s)
    return reports


#: rows of new forecast series gathered before they are written in one statement per table
_BATCH_ROWS = 1_000_000


def _known_datasets(store: Store, name: str) -> dict[tuple, int]:
    """``(site_id, issued, member) -> dataset_id`` of the datasets named ``name``."""
    rows = store.con.execute(
        "SELECT site_id, issued, member, dataset_id FROM datasets WHERE name = ?", [name]
    ).fetchall()
    return {(r[0], None if r[1] is None else pd.Timestamp(r[1]), r[2]): r[3] for r in rows}


def _us(times: Sequence[pd.Timestamp | None]) -> np.ndarray:
    """Naive UTC times as ``datetime64[us]`` (None: NaT), as the store's TIMESTAMP columns hold."""
    return np.array(
        [np.datetime64("NaT") if t is None else pd.Timestamp(t).to_datetime64() for t in times],
        dtype="datetime64[us]",
    )


class _NewForecasts:
    """Forecast series of one file for datasets that do not exist yet, written together.

    A forecast archive holds up to thousands of (issue, member) series, each its own dataset:
    written one by one they cost several statements each (most of the time of an archive's
    ingest). Gathered here, they are written with one statement per table (datasets, samples,
    sources) in the caller's transaction; the result is row for row what one
    :func:`_ingest_frame` per series writes (a new dataset: every row inserted, nothing merged).
    """

    def __init__(self, path: Path, sha: str, name: str, kind: str, provider: str | None):
        self.path, self.sha, self.name, self.kind, self.provider = path, sha, name, kind, provider
        self.items: list[tuple[int, pd.Timestamp | None, ReadResult, pd.DataFrame]] = []
        self.reports: list[IngestReport] = []
        self.n_rows = 0

    def add(
        self,
        site_id: int,
        site_name: str,
        issue: pd.Timestamp | None,
        result: ReadResult,
        frame: pd.DataFrame,
    ) -> IngestReport:
        if frame.empty:
            raise InputError(f"{self.path}: no data rows")
        report = IngestReport(
            file=str(self.path),
            site=site_name,
            dataset=self.name,
            kind=self.kind,
            status="ingested",
            issued=None if issue is None else pd.Timestamp(issue).tz_localize("UTC"),
            n_records=len(frame),
            n_inserted=len(frame),
            variables=dict(result.variables),
            ignored=list(result.ignored),
            member=result.member,
            point=result.point,
            start=frame.index[0],
            end=frame.index[-1],
            qc_flags=qc_counts(frame),
        )
        self.items.append((site_id, issue, result, frame))
        self.reports.append(report)
        self.n_rows += len(frame)
        return report

    def flush(self, store: Store) -> dict[tuple, int]:
        """Write what was gathered; the new datasets' keys and ids."""
        if not self.items:
            return {}
        n = len(self.items)
        ids = [
            int(r[0])
            for r in store.con.execute(
                "SELECT nextval('dataset_id_seq') FROM range(?)", [n]
            ).fetchall()
        ]
        pts = [it[2].point or {} for it in self.items]
        datasets = pa.table(
            {
                "dataset_id": pa.array(ids, pa.int32()),
                "site_id": pa.array([it[0] for it in self.items], pa.int32()),
                "issued": pa.array(
                    _us([None if it[1] is None else pd.Timestamp(it[1]) for it in self.items]),
                    from_pandas=True,
                ),
                "member": pa.array([it[2].member for it in self.items], pa.int32()),
                "step_s": pa.array([_frame_step_s(it[3]) for it in self.items], pa.float64()),
                "grid_lat": pa.array([p.get("lat") for p in pts], pa.float64()),
                "grid_lon": pa.array([p.get("lon") for p in pts], pa.float64()),
                "grid_distance_km": pa.array([p.get("distance_km") for p in pts], pa.float64()),
            }
        )
        columns = [v for v in VARIABLES if any(v in it[3].columns for it in self.items)]
        lengths = np.array([len(it[3]) for it in self.items])
        times = np.concatenate(
            [
                pd.DatetimeIndex(it[3].index)
                .tz_convert("UTC")
                .tz_localize(None)
                .as_unit("us")
                .to_numpy()
                for it in self.items
            ]
        )
        values = {
            v: np.concatenate(
                [
                    it[3][v].to_numpy(dtype=float)
                    if v in it[3].columns
                    else np.full(len(it[3]), np.nan)
                    for it in self.items
                ]
            )
            for v in columns
        }
        samples = pa.table(
            {
                "dataset_id": pa.array(np.repeat(np.array(ids, np.int32), lengths)),
                "time": pa.array(times),
                **{v: pa.array(values[v], from_pandas=True) for v in columns},
            }
        )
        stat = self.path.stat()
        sources = pa.table(
            {
                "dataset_id": pa.array(ids, pa.int32()),
                "n_records": pa.array(lengths, pa.int64()),
                "first_time": pa.array(_us([utc_naive(it[3].index[0]) for it in self.items])),
                "last_time": pa.array(_us([utc_naive(it[3].index[-1]) for it in self.items])),
                "format": pa.array([it[2].format for it in self.items], pa.string()),
                "variables": pa.array([json.dumps(it[2].variables) for it in self.items]),
                "ignored": pa.array([json.dumps(list(it[2].ignored)) for it in self.items]),
                "qc_flags": pa.array([json.dumps(r.qc_flags) for r in self.reports]),
            }
        )
        con = store.con
        for view, table in (("new_datasets", datasets), ("new_sources", sources)):
            con.register(view, table)
        try:
            con.execute(
                "INSERT INTO datasets (dataset_id, site_id, name, kind, provider, issued, member, "
                "step_s, grid_lat, grid_lon, grid_distance_km) SELECT dataset_id, site_id, ?, ?, ?, "
                "issued, member, step_s, grid_lat, grid_lon, grid_distance_km FROM new_datasets",
                [self.name, self.kind, self.provider],
            )
            store.insert_samples(samples, source=str(self.path))
            con.execute(
                """
                INSERT INTO sources (dataset_id, file_name, file_path, size_bytes, sha256, format,
                    ingested_at, n_records, n_inserted, n_merged, first_time, last_time, variables,
                    ignored, qc_flags)
                SELECT dataset_id, ?, ?, ?, ?, format, now() AT TIME ZONE 'UTC', n_records,
                    n_records, 0, first_time, last_time, variables, ignored, qc_flags
                FROM new_sources""",
                [self.path.name, str(self.path.resolve()), stat.st_size, self.sha],
            )
        finally:
            for view in ("new_datasets", "new_sources"):
                con.unregister(view)
        keys = {(it[0], it[1], it[2].member): i for it, i in zip(self.items, ids)}
        self.items, self.reports, self.n_rows = [], [], 0
        return keys


def _ingest_frame(
    store: Store,
    site_id: int,
    site_name: str,
    dataset: str,
    kind: str,
    provider: str | None,
    issue: pd.Timestamp | None,
    path: Path,
    sha: str,
    result: ReadResult,
    frame: pd.DataFrame,
    on_conflict: OnConflict,
) -> tuple[IngestReport, int, bool]:
    """Write one frame into its dataset: ``(report, dataset_id, whether the dataset is new)``."""
    dataset_id, fresh = _ensure_dataset(
        store, site_id, dataset, kind, provider, issue, result.member, result.point
    )
    report = IngestReport(
        file=str(path),
        site=site_name,
        dataset=dataset,
        kind=kind,
        status="unchanged",
        issued=None if issue is None else pd.Timestamp(issue).tz_localize("UTC"),
        n_records=len(frame),
        variables=dict(result.variables),
        ignored=list(result.ignored),
        member=result.member,
        point=result.point,
    )
    if len(frame):
        report.start, report.end = frame.index[0], frame.index[-1]
    seen = (
        not fresh
        and store.row(
            "SELECT count(*) FROM sources WHERE dataset_id = ? AND sha256 = ?", [dataset_id, sha]
        )[0]
        > 0
    )
    if seen and on_conflict != "replace":
        return (
            report,
            dataset_id,
            fresh,
        )  # already ingested: nothing to do (an explicit replace re-applies it)
    if frame.empty:
        raise InputError(f"{path}: no data rows")
    report.qc_flags = qc_counts(frame)
    report.qc_notes = qc_advice(frame, report.qc_flags)
    report.n_inserted, report.n_merged = write_samples(
        store, dataset_id, frame, on_conflict=on_conflict, source=str(path), fresh=fresh
    )
    if not seen:
        _record_source(
            store,
            dataset_id,
            path,
            sha,
            result,
            frame,
            report.n_inserted,
            report.n_merged,
            report.qc_flags,
        )
    report.status = "ingested"
    return report, dataset_id, fresh
