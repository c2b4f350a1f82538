"""Gridded inputs read lazily: canonical variables per point, exactly as a site would see them.

A :class:`GridSource` holds the mapped variables of a gridded hindcast as dask
arrays ``(time, latitude, longitude)`` chunked by space with the whole time
axis in one chunk (docs/methods.md 12), plus what is needed to turn one block of them
into canonical per-point series:

- variable mapping and unit conversion come from the NetCDF reader's grid
  logic (:mod:`wxops.weather.readers.netcdf`), itself built on the one
  registry :mod:`wxops.weather.variables`; u/v components become speed and
  direction there;
- :func:`point_frame` then does what ``wxops ingest`` + ``Store.series`` do
  for a site (``finish``: float64, 360 -> 0, sorted; QC ranges on read;
  regular native step), so that the series handed to a kernel at a grid
  point is the series a site ingested from that point would give. The
  short-gap rule (docs/methods.md 1.3) is applied by the kernels themselves, as for a
  site.

Synthetic grids (:func:`synthetic_grid`) are built lazily from a real series.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from wxops.weather.errors import InputError
from wxops.weather.readers.common import _DIRECTIONS, finish, localize
from wxops.weather.readers.netcdf import _check_classic, _Grid, _time_name, _utc_index
from wxops.weather.readers.quiet import quiet_libraries
from wxops.weather.timeaxis import infer_step, regularize, step_hours, utc_naive
from wxops.weather.variables import CANONICAL, VARIABLES

if TYPE_CHECKING:
    import xarray as xr

__all__ = [
    "BLOCK_BYTES",
    "Converter",
    "GridSource",
    "PointFrames",
    "default_chunks",
    "open_grid",
    "open_netcdf_files",
    "parse_chunks",
    "point_frame",
    "synthetic_grid",
]

#: target size of one block of raw values (all variables, float64) [bytes]
BLOCK_BYTES = 64 * 2**20
#: fewest points in a block (memory permitting) [-]: a block's own cost (reading its slab,
#: writing its part file, its task) is about that of 10-20 points' kernels, so a 99-point grid
#: cut into 32 blocks of 4 spent more on blocks than on points (benchmarks/compare/grid.py:
#: 3.1 CPU s in 25 blocks against 2.0-2.6 s in one, the plain loop 2.8 s)
MIN_BLOCK_POINTS = 64
_SPACE = ("latitude", "longitude")


class _Plain:
    """A numpy array behind the ``a[sl].values`` interface the reader's grid uses."""

    def __init__(self, a: np.ndarray):
        self.values = a

    def __getitem__(self, key):
        return _Plain(self.values[key])


@dataclass
class Converter:
    """Raw mapped columns of one block -> canonical variables (the reader's own conversion)."""

    source: str
    res: Any = None  # the reader's column resolution (None: already canonical)
    units: dict[str, str | None] = field(default_factory=dict)

    def canonical(self, raw: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        if self.res is None:
            return {k: np.asarray(v, dtype=np.float64) for k, v in raw.items()}
        shim = SimpleNamespace(
            source=self.source,
            res=self.res,
            units=self.units,
            arrays={c: _Plain(a) for c, a in raw.items()},
        )
        return _Grid.block(shim, ())  # type: ignore[arg-type]


@dataclass
class GridSource:
    """A gridded dataset, lazily: raw mapped columns as dask arrays (time, lat, lon).

    Attributes
    ----------
    name : label used in results (the registered grid's name).
    raw : source column -> dask array ``(time, latitude, longitude)``, time in one chunk.
    converter : turns a block of raw columns into canonical variables.
    times : UTC time axis (tz-aware).
    latitude, longitude : 1-D coordinates [deg].
    variables : canonical variables the grid provides.
    """

    name: str
    raw: dict[str, Any]
    converter: Converter
    times: pd.DatetimeIndex
    latitude: np.ndarray
    longitude: np.ndarray
    variables: list[str]
    attrs: dict[str, Any] = field(default_factory=dict)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.latitude.size, self.longitude.size)

    @property
    def chunks(self) -> tuple[tuple[int, ...], tuple[int, ...]]:
        a = next(iter(self.raw.values()))
        return a.chunks[1], a.chunks[2]

    @property
    def step(self) -> pd.Timedelta:
        return infer_step(self.times)

    def select_time(self, start: Any = None, end: Any = None) -> GridSource:
        """The grid restricted to ``start <= time <= end`` (as ``Store.series`` filters a site)."""
        if start is None and end is None:
            return self
        keep = np.ones(self.times.size, dtype=bool)
        if start is not None:
            keep &= self.times >= pd.Timestamp(utc_naive(start)).tz_localize("UTC")
        if end is not None:
            keep &= self.times <= pd.Timestamp(utc_naive(end)).tz_localize("UTC")
        if keep.sum() < 2:
            raise InputError(
                f"grid {self.name!r} has no data between {start or 'the start'} and "
                f"{end or 'the end'} (empty period)"
            )
        idx = np.flatnonzero(keep)
        raw = {c: a[idx[0] : idx[-1] + 1] for c, a in self.raw.items()}
        return GridSource(
            self.name,
            raw,
            self.converter,
            self.times[idx[0] : idx[-1] + 1],
            self.latitude,
            self.longitude,
            self.variables,
            dict(self.attrs),
        )


def parse_chunks(text: str | None) -> tuple[int, int] | None:
    """``"10,20"`` or ``"latitude=10,longitude=20"`` -> (10, 20) points per block; None -> None."""
    if text is None:
        return None
    parts = [p.strip() for p in text.split(",") if p.strip()]
    vals: dict[str, int] = {}
    try:
        for k, p in enumerate(parts):
            key, _, v = p.rpartition("=")
            name = key.strip() or _SPACE[k]
            name = {"lat": "latitude", "lon": "longitude"}.get(name, name)
            if name not in _SPACE:
                raise ValueError
            vals[name] = int(v)
    except (ValueError, IndexError):
        raise InputError(
            f"--chunks {text!r}: write points per block as LAT,LON (e.g. 10,10) or "
            "latitude=10,longitude=10"
        ) from None
    if len(vals) != 2 or min(vals.values()) < 1:
        raise InputError(f"--chunks {text!r}: give both latitude and longitude, each >= 1")
    return vals["latitude"], vals["longitude"]


def default_chunks(
    n_times: int, n_vars: int, shape: tuple[int, int], *, min_blocks: int = 32
) -> tuple[int, int]:
    """Points per block: about :data:`BLOCK_BYTES` of raw values, and at least ``min_blocks`` blocks
    of at least :data:`MIN_BLOCK_POINTS` points (a small grid is a few blocks, not 32 tiny ones).

    Memory per task is one block (times x points x variables x 8 bytes) plus
    the kernel's per-point arrays, independent of the grid's size.
    """
    ny, nx = shape
    by_memory = max(1, BLOCK_BYTES // max(1, n_times * 8 * max(1, n_vars)))
    pts = max(1, min(by_memory, max(MIN_BLOCK_POINTS, math.ceil(ny * nx / min_blocks))))
    cx = min(nx, max(1, int(math.sqrt(pts))))
    cy = min(ny, max(1, pts // cx))
    return cy, cx


def open_netcdf_files(paths: Sequence[str | Path]) -> xr.Dataset:
    """NetCDF files of one grid, split along time, as one lazy Dataset (dask, the files' chunks).

    The one way wxops opens a grid's files (:func:`open_grid`, and ``wxops grid add --zarr``
    rechunking them): combined by their coordinates, what does not vary along the
    concatenated axis taken from the first file (``minimal``/``override``), the other
    indexes joined outer. Errors are xarray's (``ValueError``, ``OSError``, ``TypeError``).
    """
    import xarray as xr

    files = [str(p) for p in paths]
    return xr.open_mfdataset(
        files,
        engine=_netcdf_engine(files),
        combine="by_coords",
        chunks={},
        data_vars="minimal",
        coords="minimal",
        compat="override",
        join="outer",
    )


def _netcdf_engine(files: Sequence[str]) -> str | None:
    """``netcdf4`` when that backend opens every file (xarray's own first choice for them),
    else None (xarray guesses, as before).

    Named, xarray takes its built-in backend directly; unnamed, it first loads every installed
    backend's plugin to ask each (cfgrib's loads eccodes: 0.3-0.6 s of a small grid's process,
    issue 25). The same backend either way: xarray tries ``netcdf4`` first.
    """
    try:
        import netCDF4  # noqa: F401  (the backend's library: without it xarray guesses)
        from xarray.backends.netCDF4_ import NetCDF4BackendEntrypoint
    except ImportError:
        return None
    nc4 = NetCDF4BackendEntrypoint()
    return "netcdf4" if all(nc4.guess_can_open(f) for f in files) else None


def open_grid(
    paths: Sequence[str | Path],
    *,
    name: str = "grid",
    chunks: tuple[int, int] | None = None,
    mapping: dict[str, str] | None = None,
    tz: str | None = None,
) -> GridSource:
    """Open NetCDF files (one grid, split along time) or one Zarr store, lazily with dask.

    Raises :class:`InputError` naming the file for what the reader would reject (a NetCDF file
    cut short, latitudes outside [-90, 90], longitudes outside [-180, 360]), for times that
    repeat or go backwards, and for grids whose latitude/longitude are not 1-D axes.
    """
    import xarray as xr

    paths = [Path(p) for p in paths]
    for p in paths:
        if not p.exists():
            raise InputError(f"{p}: no such file")
    source = str(paths[0]) if len(paths) == 1 else f"{paths[0]} (+{len(paths) - 1} files)"
    zarr = len(paths) == 1 and (paths[0].suffix == ".zarr" or paths[0].is_dir())
    with quiet_libraries():  # the libraries' warnings and logging go to the log
        if not zarr:
            for p in paths:  # a NetCDF-3 file cut short reads as zeros: check each file's layout
                _check_classic(str(p), Path(p))
        try:
            if zarr:
                ds = xr.open_zarr(paths[0], chunks={}, consolidated=False)
            else:
                ds = open_netcdf_files(paths)
        except (ValueError, OSError, TypeError, RuntimeError) as exc:
            failing = _failing_file([Path(p) for p in paths], source)
            raise InputError(f"{failing}: {_open_problem(exc)}") from None
    tname = _time_name(ds)
    if tname is None:
        raise InputError(f"{source}: no time coordinate found")
    grid = _Grid(source, ds, tname, mapping)
    if len(grid.dims) != 2 or any(ds[d].ndim != 1 for d in grid.dims if d in ds.coords):
        raise InputError(
            f"{source}: a grid over {grid.dims}: wxops grid needs 1-D latitude and longitude axes"
        )
    times = localize(source, _utc_index(ds.indexes[tname], source, tname), tz)
    times = times.as_unit("ns").rename("time")
    if times.size < 2:
        raise InputError(f"{source}: fewer than two time steps")
    _check_increasing(source, tname, times)
    lats = np.asarray(grid.lats[:, 0], dtype=float)
    lons = np.asarray(grid.lons[0, :], dtype=float)
    _check_axis(source, "latitude", lats)
    _check_axis(source, "longitude", lons)
    nvars = len(grid.arrays)
    cy, cx = chunks or default_chunks(times.size, nvars, grid.shape)
    import dask

    # the task-graph rechunk (what dask picks anyway with no cluster running while the graph is
    # built): dask's "auto" imports distributed to look for one, a second in a small run
    with dask.config.set({"array.rechunk.method": "tasks"}):
        raw = {
            c: a.data.rechunk({0: -1, 1: cy, 2: cx})
            if hasattr(a.data, "rechunk")
            else _as_dask(a.values).rechunk({0: -1, 1: cy, 2: cx})
            for c, a in grid.arrays.items()
        }
    variables = [v for v in CANONICAL if v in grid.info()]
    conv = Converter(source, grid.res, dict(grid.units))
    return GridSource(
        name,
        raw,
        conv,
        times,
        lats,
        lons,
        variables,
        {"source_variables": grid.info(), "files": [str(p) for p in paths]},
    )


def _failing_file(paths: Sequence[Path], source: str) -> str:
    """The first of ``paths`` that does not open on its own (the whole set when each does)."""
    import xarray as xr

    if len(paths) == 1:
        return str(paths[0])
    for p in paths:
        try:
            xr.open_dataset(p).close()
        except Exception:
            return str(p)
    return source


def _open_problem(exc: Exception) -> str:
    """What went wrong opening a grid's files, without the library's text (which may quote them)."""
    text = str(exc)
    if "HDF error" in text or "NetCDF: " in text or isinstance(exc, OSError):
        return (
            "unreadable NetCDF file: truncated or corrupt (the NetCDF/HDF5 library cannot open it)"
        )
    if "dimension coordinates" in text or "monotonic" in text or "concatenat" in text:
        return (
            "cannot combine the files into one grid along time: each must hold its own span of "
            "the same grid, with a time coordinate"
        )
    return f"cannot open as one grid ({type(exc).__name__} from the xarray library)"


def _check_increasing(source: str, name: str, times: pd.DatetimeIndex) -> None:
    """InputError unless the grid's times strictly increase (no repeat, nothing backwards)."""
    i8 = times.asi8
    bad = np.flatnonzero(i8[1:] <= i8[:-1])
    if bad.size:
        k = int(bad[0]) + 1  # 0-based position of the first time not after the one before
        how = "repeats" if i8[k] == i8[k - 1] else "goes back before"
        raise InputError(
            f"{source}: variable {name!r}: time #{k + 1} ({times[k]:%Y-%m-%dT%H:%MZ}) {how} "
            f"time #{k} ({times[k - 1]:%Y-%m-%dT%H:%MZ}); {bad.size} such step(s): a grid's "
            f"times must increase (split or overlapping files?)"
        )


def _check_axis(source: str, what: str, values: np.ndarray) -> None:
    """InputError unless a grid axis is finite and strictly monotonic: a missing (NaN) or
    repeated latitude would make two columns of the grid one place, or a place nowhere."""
    missing = np.flatnonzero(~np.isfinite(values))
    if missing.size:
        raise InputError(
            f"{source}: the {what} axis has {missing.size} missing value(s) of {values.size} "
            f"(#{missing[0] + 1} first): every row and column of a grid needs its position"
        )
    # longitudes may cross the meridian where they wrap (350, 355, 0, 5 in 0..360)
    step = np.diff(np.unwrap(values, period=360.0) if what == "longitude" else values)
    if values.size > 1 and not ((step > 0).all() or (step < 0).all()):
        k = int(np.flatnonzero(step == 0)[0] if (step == 0).any() else np.flatnonzero(step)[0]) + 1
        raise InputError(
            f"{source}: the {what} axis is not strictly increasing or decreasing (value #{k + 1} "
            f"{'repeats' if step[k - 1] == 0 else 'turns back from'} #{k}): a grid's axes must be "
            f"monotonic, each position once"
        )


def _as_dask(values: np.ndarray):
    import dask.array as da

    return da.from_array(values)


def point_frame(
    times: pd.DatetimeIndex,
    data: dict[str, np.ndarray],
    *,
    step: pd.Timedelta,
    source: str,
    attrs: dict[str, Any],
) -> pd.DataFrame | None:
    """One point's canonical series, as ``Store.series`` returns a site ingested from it.

    ``data``: canonical variable -> values along ``times``. Variables without
    any value are absent (as a site's); ``None`` when no variable has one (land).
    Then: the reader's ``finish`` (float64, 360 -> 0, sorted), QC ranges as
    missing (:mod:`wxops.weather.variables`), the regular native step.
    A block of points shares one :class:`PointFrames` (the time axis is worked out once).
    """
    return PointFrames(times, step=step, source=source).frame(data, attrs)


class PointFrames:
    """:func:`point_frame` for the many points of one block, sharing what depends only on time.

    Every point of a grid has the same time axis, so what the reader's ``finish`` and
    ``regularize`` do to it (check, round, sort; the regular axis and where each time falls
    on it) is done once here, and each point then costs a few numpy operations and one
    DataFrame: at 60 daily steps that was most of the engine's own time per point. A time
    axis ``finish`` would reorder (never for a grid: :func:`open_grid` refuses one that does
    not increase) is handled point by point the reader's own way.
    """

    def __init__(self, times: pd.DatetimeIndex, *, step: pd.Timedelta, source: str):
        self.source, self.times = source, times
        # finish() on no variables: the index every point's frame gets (checked, rounded, named)
        probe, _ = finish(source, times, {}, None)
        self.index = pd.DatetimeIndex(probe.index)
        i8 = self.index.asi8
        self.fast = i8.size < 2 or bool((i8[1:] > i8[:-1]).all())
        self.step = step
        self.grid = self.index
        self.pos: np.ndarray | None = None
        if self.fast and len(self.index) > 1:  # regularize(): the regular axis, built once
            self.grid = pd.date_range(
                self.index[0], self.index[-1], freq=step, name=self.index.name or "time"
            )
            self.pos = self.grid.get_indexer(self.index)
        self.meta = {
            "step_h": step_hours(step),
            "start": self.grid[0],
            "end": self.grid[-1],
        }

    def frame(self, data: dict[str, np.ndarray], attrs: dict[str, Any]) -> pd.DataFrame | None:
        """One point's frame (``None``: no variable has a value); see :func:`point_frame`."""
        present = {v: a for v, a in data.items() if not np.isnan(a).all()}
        if not present:
            return None
        if not self.fast:
            return self._slow(present, attrs)
        names = tuple(k for k in VARIABLES if k in present)
        cols = []
        for k in names:
            x = np.asarray(present[k], dtype=np.float64)
            if k in _DIRECTIONS:
                x = np.where(x == 360.0, 0.0, x)
            cols.append(np.where(VARIABLES[k].valid(x), x, np.nan))
        values = np.column_stack(cols)
        if self.pos is not None:  # onto the regular axis; samples off it are dropped
            out = np.full((self.grid.size, len(names)), np.nan)
            on = self.pos >= 0
            out[self.pos[on]] = values[on]
            values = out
        frame = pd.DataFrame(values, index=self.grid, columns=pd.Index(names), copy=False)
        frame.attrs.update(
            dict(attrs) | self.meta | {"units": {v: VARIABLES[v].units for v in names}}
        )
        return frame

    def _slow(self, present: dict[str, np.ndarray], attrs: dict[str, Any]) -> pd.DataFrame:
        frame, _ = finish(self.source, self.times, present, None)
        for v in frame.columns:
            x = frame[v].to_numpy()
            frame[v] = np.where(VARIABLES[str(v)].valid(x), x, np.nan)
        if len(frame) > 1:
            frame = regularize(frame, self.step)
        frame.attrs = dict(attrs) | {
            "step_h": step_hours(self.step),
            "start": frame.index[0],
            "end": frame.index[-1],
            "units": {str(v): VARIABLES[str(v)].units for v in frame.columns},
        }
        return frame


def synthetic_grid(
    base: pd.DataFrame,
    shape: tuple[int, int],
    *,
    seed: int = 1,
    chunks: tuple[int, int] | None = None,
    scale: tuple[float, float] = (0.7, 1.3),
    name: str = "synthetic",
) -> GridSource:
    """A lazily generated grid from one real series, with seeded variation between points.

    Point ``p`` holds ``a_p * x(t + s_p)`` for every variable that scales
    (heights, speeds) and ``x(t + s_p)`` for the others (periods, directions),
    where ``a_p`` is uniform in ``scale`` and ``s_p`` a circular shift by a
    uniform whole number of days within one year (so each point keeps the
    real series' seasons roughly, but its storms arrive on other dates). Both
    come from ``numpy.random.default_rng(seed)``; blocks are generated on the
    workers by :func:`dask.array.map_blocks`, never written to disk.
    """
    import dask.array as da

    ny, nx = shape
    nt = len(base)
    rng = np.random.default_rng(seed)
    a = rng.uniform(scale[0], scale[1], size=shape)
    s = rng.integers(0, 365, size=shape) * int(round(pd.Timedelta(days=1) / infer_step(base.index)))
    cy, cx = chunks or default_chunks(nt, base.shape[1], shape)
    raw = {}
    for v in base.columns:
        x = base[v].to_numpy(dtype=np.float64)
        scales = VARIABLES[str(v)].units in ("m", "m s-1")
        raw[str(v)] = da.map_blocks(
            _synthetic_block,
            x=x,
            a=a,
            s=s,
            scales=scales,
            chunks=((nt,), _split(ny, cy), _split(nx, cx)),
            dtype=np.float64,
            name=f"synthetic-{v}-{seed}",
        )
    lats = np.linspace(50.0, 60.0, ny)
    lons = np.linspace(0.0, 10.0, nx)
    return GridSource(
        name,
        raw,
        Converter(name),
        pd.DatetimeIndex(base.index).rename("time"),
        lats,
        lons,
        [str(v) for v in base.columns],
        {"synthetic": f"seed {seed}, scale {scale}, shift 0-364 d"},
    )


def _split(n: int, c: int) -> tuple[int, ...]:
    return tuple(min(c, n - i) for i in range(0, n, c))


def _synthetic_block(
    x: np.ndarray, a: np.ndarray, s: np.ndarray, scales: bool, block_info: dict | None = None
) -> np.ndarray:
    (_, _), (y0, y1), (x0, x1) = block_info[None]["array-location"]
    idx = (np.arange(x.size)[:, None, None] + s[None, y0:y1, x0:x1]) % x.size
    out = x[idx]
    return out * a[None, y0:y1, x0:x1] if scales else out
