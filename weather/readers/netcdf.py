"""NetCDF series through xarray: point files, and grids (nearest sea point, or every sea point).

- Decoding: xarray applies ``scale_factor``/``add_offset`` and turns
  ``_FillValue``/``missing_value`` into NaN (ERA-Interim int16 packing).
- Variables map by name, then by CF ``standard_name``
  (:func:`wxops.weather.variables.canonical_name`): ERA5 ``swh``, ``pp1d``, ``mwp``,
  ``mwd``, ``u10``/``v10``; CMEMS ``VHM0``, ``VTPK``, ``VTM02``, ``VMDR``,
  ``uo``/``vo``. CMEMS ``VTM10`` is the energy period Tm-1,0, not Tm01 nor Tz,
  so it maps to nothing unless ``--map`` names it. ``units`` attributes are converted.
- Time: the coordinate named ``time``/``valid_time`` or with ``standard_name``
  ``time`` / ``axis`` ``T``; CF times are UTC (``tz`` only for naive files that
  say otherwise).
- Grid: the dimensions besides time (and a depth dimension, taken at the level
  nearest the surface; size-1 dimensions are dropped). A point is "sea" when any
  mapped variable has a value there at any time. ``lat``/``lon`` selects the
  nearest sea point by great-circle distance; ``all_points`` yields every sea
  point, reading the grid in blocks of rows so memory stays bounded.
- Issue time: a ``forecast_reference_time`` coordinate (scalar or along time)
  or a global attribute ``forecast_reference_time``/``issued``/``issue_time``.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from wxops.weather.errors import InputError
from wxops.weather.readers.common import (
    YEAR_RANGE,
    ReadResult,
    convert,
    finish,
    localize,
    resolve_columns,
    safe_name,
    uv_to_speed_dir,
)
from wxops.weather.readers.gridpoint import cell_diagonal_km, check_coordinates, check_distance

__all__ = ["iter_netcdf", "BLOCK_BYTES", "MAX_VALUES", "MAX_GRID_POINTS"]

#: memory for one block of grid rows (all mapped variables, float64)
BLOCK_BYTES = 128 * 2**20
_TIME = ("time", "valid_time", "t", "times")
_LAT = ("latitude", "lat", "nav_lat", "y_lat")
_LON = ("longitude", "lon", "nav_lon", "x_lon")
_DEPTH = ("depth", "deptht", "lev", "level", "z", "elevation")
_ISSUED = ("forecast_reference_time", "issued", "issue_time")
_EARTH_KM = 6371.0


def _check_classic(source: str, path: Path) -> None:
    """NetCDF-3 files cut short read as zeros through the C library: check the layout fits the size."""
    with open(path, "rb") as f:
        if f.read(4) not in (b"CDF\x01", b"CDF\x02"):
            return
    from scipy.io import netcdf_file

    why = None
    try:
        f = netcdf_file(path, mmap=True)
        # drop the variables (views of the map) before closing, or scipy warns at close
        f.variables.clear()
        f.close()
    except Exception as exc:  # scipy maps every variable: a short file cannot hold them
        why = safe_name(exc, 120)
    if why is not None:
        # the half-built file object warns when it is collected: collect it here, quietly
        import gc

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            gc.collect()
        raise InputError(f"{source}: truncated or corrupt NetCDF-3 file ({why})")


#: what the NetCDF/HDF5 libraries raise on a damaged file: netCDF4 reports its C library's
#: errors ("NetCDF: Invalid argument", "NetCDF: HDF error") as RuntimeError
_LIBRARY_ERRORS = (ValueError, OSError, RuntimeError)


def _values(source: str, name: str, a: Any) -> np.ndarray:
    """The values of a variable, read now: a damaged file's read error is an InputError naming it."""
    try:
        return np.asarray(a.values)
    except _LIBRARY_ERRORS as exc:
        raise InputError(
            f"{source}: cannot read the values of variable {name!r}; the file is damaged "
            f"({safe_name(exc, 120)})"
        ) from None


def _open(source: str, path: Path):
    import xarray as xr

    _check_classic(source, path)
    try:
        with warnings.catch_warnings():
            # times pandas cannot hold come back as cftime objects; _utc_index names the problem
            warnings.simplefilter("ignore", xr.SerializationWarning)
            return xr.open_dataset(path)
    except _LIBRARY_ERRORS as exc:
        try:
            xr.open_dataset(path, decode_times=False).close()
        except Exception:
            raise InputError(f"{source}: unreadable NetCDF file ({safe_name(exc, 120)})") from None
        raise InputError(
            f"{source}: cannot decode the time coordinate ({safe_name(exc, 120)})"
        ) from None


def _coord(ds, names: tuple[str, ...], standard: str) -> str | None:
    for n in list(ds.coords) + list(ds.data_vars):
        if ds[n].attrs.get("standard_name") == standard:
            return str(n)
    return next(
        (str(n) for n in list(ds.coords) + list(ds.data_vars) if str(n).lower() in names), None
    )


def _time_name(ds) -> str | None:
    for n in ds.coords:
        a = ds[n].attrs
        if a.get("standard_name") == "time" or a.get("axis") == "T":
            return str(n)
    for n in list(ds.coords) + list(ds.dims):
        if str(n).lower() in _TIME:
            return str(n)
    return next(
        (
            str(n)
            for n in ds.coords
            if np.issubdtype(ds[n].dtype, np.datetime64)
            and ds[n].ndim == 1
            and str(n) not in _ISSUED
        ),
        None,
    )


#: calendars whose dates are all real (Gregorian) dates; 360-day, Julian and all-leap ones are not
_REAL_CALENDARS = ("standard", "gregorian", "proleptic_gregorian", "noleap", "365_day")
#: most values (time steps x mapped variables) one series may hold: bounds what a small,
#: well-compressed NetCDF file can make us allocate (8 bytes each)
MAX_VALUES = 20_000_000
#: most points a grid may have (its coordinates and the distance search are arrays over the grid)
MAX_GRID_POINTS = 5_000_000


def _check_has_times(source: str, tname: str, first) -> None:
    """InputError when the time dimension is empty: nothing to read, and no time step to take
    the grid's coordinates from (it was an IndexError)."""
    if first.sizes[tname] == 0:
        raise InputError(f"{source}: variable {tname!r} has no time steps: the file is empty")


def _utc_index(values: Any, source: str = "", name: str = "time") -> pd.DatetimeIndex:
    idx = values if isinstance(values, pd.Index) else pd.Index(np.asarray(values).ravel())
    if hasattr(
        idx, "to_datetimeindex"
    ):  # CFTimeIndex (non-standard calendar, or years pandas cannot hold)
        calendar = str(getattr(idx, "calendar", "") or "")
        if calendar and calendar not in _REAL_CALENDARS:
            raise InputError(
                f"{source}: variable {name!r}: calendar {calendar!r} has dates that are not real "
                f"dates (e.g. 30 February): wxops needs a standard (Gregorian) time axis"
            )
        years = [t.year for t in idx if t is not None]
        if years and (min(years) < YEAR_RANGE[0] or max(years) > YEAR_RANGE[1]):
            raise InputError(
                f"{source}: variable {name!r}: years {min(years)}..{max(years)} outside what the "
                f"store holds ({YEAR_RANGE[0]}-{YEAR_RANGE[1]})"
            )
        try:
            try:
                idx = idx.to_datetimeindex(time_unit="ns", unsafe=True)
            except TypeError:  # older xarray
                idx = idx.to_datetimeindex(unsafe=True)
        except ValueError:
            raise InputError(
                f"{source}: variable {name!r}: times cannot be read as real dates"
            ) from None
    elif not (np.issubdtype(idx.dtype, np.datetime64) or isinstance(idx, pd.DatetimeIndex)):
        if np.issubdtype(idx.dtype, np.number):
            raise InputError(
                f"{source}: variable {name!r} holds numbers without CF time units (e.g. "
                f"units = 'hours since 1970-01-01 00:00:00'): the times cannot be known"
            )
        raise InputError(f"{source}: variable {name!r} does not hold times")
    return pd.DatetimeIndex(idx)


def _issued(ds, tname: str, tz: str | None, source: str) -> pd.Series | pd.Timestamp | None:
    for n in _ISSUED:
        if n in ds.variables:
            v = ds[n]
            if v.ndim == 0:
                return localize(source, _utc_index([v.values], source, n), tz)[0]
            if v.dims == (tname,):
                idx = localize(source, _utc_index(v.values, source, n), tz)
                return idx[0] if (idx == idx[0]).all() else pd.Series(idx)
        if n in ds.attrs:
            try:
                t = pd.Timestamp(str(ds.attrs[n]))
            except ValueError:
                raise InputError(f"{source}: attribute {n}={ds.attrs[n]!r} is not a time") from None
            return t.tz_convert("UTC") if t.tzinfo else t.tz_localize("UTC")
    return None


def _scalar(ds, names: tuple[str, ...], standard: str) -> float | None:
    name = _coord(ds, names, standard)
    if name is not None and ds[name].size == 1:
        return float(ds[name].values.ravel()[0])
    for a in names:
        if a in ds.attrs:
            try:
                return float(ds.attrs[a])
            except (TypeError, ValueError):
                return None
    return None


def _haversine_km(lat1, lon1, lat2, lon2) -> np.ndarray:
    p1, p2 = np.radians(lat1), np.radians(lat2)
    dlat, dlon = p2 - p1, np.radians(np.asarray(lon2) - lon1)
    h = np.sin(dlat / 2) ** 2 + np.cos(p1) * np.cos(p2) * np.sin(dlon / 2) ** 2
    return 2 * _EARTH_KM * np.arcsin(np.sqrt(np.clip(h, 0, 1)))


def _point_name(lat: float, lon: float) -> str:
    return f"lat{lat:.3f}_lon{lon:.3f}"


class _Grid:
    """The mapped variables as lazy (time, *spatial) arrays and what to convert them with."""

    def __init__(self, source: str, ds, tname: str, mapping: dict[str, str] | None):
        self.source = source
        cands = [
            str(n)
            for n in ds.data_vars
            if tname in ds[n].dims and np.issubdtype(ds[n].dtype, np.number)
        ]
        if not cands:
            raise InputError(
                f"{source}: no numeric variable along {tname!r}; variables: "
                f"{', '.join(map(str, ds.data_vars))}"
            )
        alt = {n: ds[n].attrs.get("standard_name") for n in cands}
        self.res = resolve_columns(
            source, cands, mapping, alt_names={k: v for k, v in alt.items() if v}
        )
        if not self.res.variables and not self.res.components:
            raise InputError(
                f"{source}: no variable maps to a known variable; variables: "
                f"{', '.join(f'{n} ({alt[n]})' if alt[n] else n for n in cands)}; "
                f"use --map canonical=variable"
            )
        self.depth_level: float | None = None
        self.arrays: dict[str, Any] = {}
        self.units: dict[str, str | None] = {}
        for col in [*self.res.variables.values(), *self.res.components.values()]:
            da = ds[col]
            for d in [d for d in da.dims if d != tname]:
                if da.sizes[d] == 1:
                    da = da.isel({d: 0})
                elif str(d).lower() in _DEPTH or (
                    d in ds.coords and ds[d].attrs.get("standard_name") == "depth"
                ):
                    # a profile: the level nearest the surface
                    k = int(np.argmin(np.abs(ds[d].values))) if d in ds.coords else 0
                    self.depth_level = float(ds[d].values[k]) if d in ds.coords else None
                    da = da.isel({d: k})
            self.arrays[col] = da.transpose(tname, ...)
            self.units[col] = da.attrs.get("units")
        shapes = {a.dims[1:] for a in self.arrays.values()}
        if len(shapes) != 1:
            raise InputError(
                f"{source}: mapped variables lie on different grids: "
                f"{', '.join(f'{c}{a.dims}' for c, a in self.arrays.items())}"
            )
        self.dims = shapes.pop()
        first = next(iter(self.arrays.values()))
        self.shape = tuple(first.sizes[d] for d in self.dims)
        if int(np.prod(self.shape, dtype=np.float64)) > MAX_GRID_POINTS:
            raise InputError(
                f"{source}: a grid of {int(np.prod(self.shape, dtype=np.float64))} points, over the limit of "
                f"{MAX_GRID_POINTS}; cut the area first (e.g. ncks -d)"
            )
        _check_has_times(source, tname, first)
        if self.dims:
            lat_n, lon_n = _coord(ds, _LAT, "latitude"), _coord(ds, _LON, "longitude")
            if lat_n is None or lon_n is None:
                raise InputError(
                    f"{source}: a grid over {self.dims} without latitude/longitude coordinates"
                )
            spanned = set(ds[lat_n].dims) | set(ds[lon_n].dims)
            extra = [f"{d} ({first.sizes[d]})" for d in self.dims if d not in spanned]
            if extra:  # e.g. ensemble members: which one is meant is not ours to guess
                raise InputError(
                    f"{source}: dimension {', '.join(extra)} is neither time, depth nor the "
                    f"latitude/longitude grid; select one value of it first (e.g. ncks -d)"
                )
            tmpl = first.isel({tname: 0}, drop=True)
            self.lats, self.lons = (self._on_grid(ds, first, n, tmpl) for n in (lat_n, lon_n))
            check_coordinates(source, lat_n, self.lats, "latitude")
            check_coordinates(source, lon_n, self.lons, "longitude")

    def _on_grid(self, ds, first, name: str, tmpl) -> np.ndarray:
        """A coordinate as an array over the grid dimensions (dropped size-1 dimensions taken at 0)."""
        c = first.coords[name] if name in first.coords else ds[name]
        c = c.isel({d: 0 for d in c.dims if d not in self.dims})
        return c.broadcast_like(tmpl).transpose(*self.dims).values.astype(float)

    def block(self, sl: tuple) -> dict[str, np.ndarray]:
        """Canonical arrays (time, *block) for the grid slice ``sl`` (values read here)."""
        src = self.source
        raw = {
            c: _values(src, c, a[(slice(None), *sl)]).astype(np.float64, copy=False)
            for c, a in self.arrays.items()
        }
        out = {v: convert(src, v, raw[c], self.units[c], c) for v, c in self.res.variables.items()}
        for kind, towards in (("wind", False), ("current", True)):
            u, v = self.res.components.get(f"{kind}_u"), self.res.components.get(f"{kind}_v")
            if u and v:
                uu = convert(src, f"{kind}_speed", raw[u], self.units[u], u)
                vv = convert(src, f"{kind}_speed", raw[v], self.units[v], v)
                speed, direction = uv_to_speed_dir(uu, vv, towards=towards)
                out.setdefault(f"{kind}_speed", speed)
                out.setdefault(f"{kind}_dir", direction)
        return out

    def info(self) -> dict[str, dict]:
        info = {v: {"source": c, "units": self.units[c]} for v, c in self.res.variables.items()}
        for kind in ("wind", "current"):
            u, v = self.res.components.get(f"{kind}_u"), self.res.components.get(f"{kind}_v")
            if u and v:
                for var in (f"{kind}_speed", f"{kind}_dir"):
                    info.setdefault(var, {"source": f"{u},{v}", "units": self.units[u]})
        return info


def iter_netcdf(
    path: Path,
    *,
    mapping: dict[str, str] | None = None,
    lat: float | None = None,
    lon: float | None = None,
    all_points: bool = False,
    tz: str | None = None,
    max_distance_km: float | None = None,
) -> Iterator[ReadResult]:
    """Yield one :class:`ReadResult` for a point file / the nearest sea point, or one per sea point.

    ``max_distance_km``: farthest the nearest sea point may be from ``lat``/``lon`` [km]; default
    one grid cell's diagonal there (:mod:`wxops.weather.readers.gridpoint`).
    """
    source = str(path)
    ds = _open(source, path)
    try:
        tname = _time_name(ds)
        if tname is None:
            raise InputError(
                f"{source}: no time coordinate found; coordinates: {', '.join(map(str, ds.coords))}; "
                f"variables: {', '.join(map(str, ds.data_vars))}"
            )
        times = localize(
            source,
            _utc_index(
                ds.indexes[tname] if tname in ds.indexes else _values(source, tname, ds[tname]),
                source,
                tname,
            ),
            tz,
        )
        times = times.as_unit("ns").rename("time")  # shared by every point's frame
        grid = _Grid(source, ds, tname, mapping)
        if len(times) * len(grid.arrays) > MAX_VALUES:
            raise InputError(
                f"{source}: {len(times)} time steps x {len(grid.arrays)} variables per point, over the "
                f"limit of {MAX_VALUES} values for one series; split the file in time"
            )
        issued = _issued(ds, tname, tz, source)
        depth = _scalar(ds, ("water_depth", "sea_floor_depth"), "sea_floor_depth_below_sea_surface")
        common: dict[str, Any] = dict(
            variables=grid.info(),
            ignored=list(grid.res.ignored),
            format="netcdf",
            source=source,
            n_records=len(times),
            depth_m=depth,
        )

        def make(data: dict[str, np.ndarray], point: dict | None, plat, plon) -> ReadResult:
            frame, iss = finish(source, times, data, issued)
            return ReadResult(frame=frame, issued=iss, point=point, lat=plat, lon=plon, **common)

        if not grid.dims:
            yield make(
                grid.block(()), None, _scalar(ds, _LAT, "latitude"), _scalar(ds, _LON, "longitude")
            )
            return
        if all_points:
            yield from _all_points(grid, make)
            return
        if lat is None or lon is None:
            size = dict(zip(grid.dims, grid.shape))
            raise InputError(
                f"{source}: a grid of {int(np.prod(grid.shape))} points {size}: "
                f"give --lat and --lon (nearest sea point) or --all-points"
            )
        yield _nearest(grid, make, float(lat), float(lon), max_distance_km)
    finally:
        ds.close()


def _nearest(
    grid: _Grid, make, lat: float, lon: float, max_distance_km: float | None = None
) -> ReadResult:
    dist = _haversine_km(lat, lon, grid.lats, grid.lons)
    dist = np.where(np.isfinite(dist), dist, np.inf)  # points without coordinates: never nearest
    for flat in np.argsort(dist, axis=None, kind="stable")[:5000]:
        ij = np.unravel_index(flat, grid.shape)
        data = grid.block(tuple(int(i) for i in ij))
        if any(np.isfinite(a).any() for a in data.values()):
            plat, plon = float(grid.lats[ij]), float(grid.lons[ij])
            check_distance(
                grid.source,
                lat,
                lon,
                plat,
                plon,
                float(dist[ij]),
                cell_diagonal_km(grid.lats, grid.lons, tuple(int(i) for i in ij)),
                max_distance_km,
            )
            point = {
                "name": _point_name(plat, plon),
                "lat": plat,
                "lon": plon,
                "distance_km": round(float(dist[ij]), 3),
            }
            return make(data, point, plat, plon)
    raise InputError(
        f"{grid.source}: no sea point (a point with data) near lat {lat:g}, lon {lon:g}"
    )


def _all_points(grid: _Grid, make) -> Iterator[ReadResult]:
    nt = next(iter(grid.arrays.values())).shape[0]
    row_bytes = nt * int(np.prod(grid.shape[1:])) * 8 * (len(grid.arrays) + 2)
    step = max(1, BLOCK_BYTES // max(row_bytes, 1))
    for i0 in range(0, grid.shape[0], step):
        sl = (slice(i0, min(i0 + step, grid.shape[0])),) + tuple(
            slice(None) for _ in grid.shape[1:]
        )
        data = grid.block(sl)
        sea = np.zeros(next(iter(data.values())).shape[1:], dtype=bool)
        for a in data.values():
            sea |= np.isfinite(a).any(axis=0)
        for ij in zip(*np.nonzero(sea)):
            g = (i0 + int(ij[0]), *map(int, ij[1:]))
            plat, plon = float(grid.lats[g]), float(grid.lons[g])
            point = {"name": _point_name(plat, plon), "lat": plat, "lon": plon}
            yield make(
                {k: np.ascontiguousarray(a[(slice(None), *ij)]) for k, a in data.items()},
                point,
                plat,
                plon,
            )
        del data
