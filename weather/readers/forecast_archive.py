"""Forecast files: many issues, lead times and ensemble members in one file (docs/methods.md 7 and 11).

One :class:`~wxops.weather.readers.common.ReadResult` per (issue, member) at one
point, each a valid-time series with its issue time (``issued``) and member
number (``member``, None for a deterministic forecast). Used by the NetCDF
forecast archives (this module) and GRIB2 (:mod:`wxops.weather.readers.grib`).

Layouts recognised (xarray names; any order of dimensions):

- issue: a ``forecast_reference_time`` coordinate (a dimension, or scalar), or
  ``time`` when a lead-time coordinate exists beside it (cfgrib: ``time`` is the
  issue, ``step`` the lead);
- lead: ``step``, ``leadtime``, ``lead_time`` or ``forecast_period`` (timedelta,
  or numbers with ``units`` hours/minutes/seconds/days; default hours); or,
  without one, a valid-time dimension ``time``/``valid_time`` beside the issue
  dimension (values outside an issue's horizon are missing);
- member: ``number`` (ECMWF/cfgrib), ``member``, ``realization`` or
  ``ensemble_member``; a size-1 member dimension is still an ensemble of one;
- space: every other dimension, with ``latitude``/``longitude`` coordinates of
  any shape: regular (1-D each), reduced Gaussian / unstructured (both along
  one ``values`` dimension) and projected grids (2-D, Mercator, Lambert). The
  point taken is the nearest *sea* point (one with any value of any mapped
  variable) by great-circle distance.

Times are UTC (CF and GRIB both are).

What is refused (docs/reliability.md, "Forecast archives and GRIB"), each naming the file, the
variable and why: issue or valid times that are numbers without CF time units (they would all
become 1970-01-01), missing (NaT) issue times, a lead time that is missing; an issue time or a
member number that appears twice (:class:`~wxops.weather.errors.ConflictError`: one of the
series would be lost), member numbers that are not whole numbers; latitudes outside [-90, 90]
and longitudes outside [-180, 360]; more than :data:`MAX_SERIES` (issue x member) series or
more than :data:`MAX_VALUES` values read; a nearest sea point farther from the request than
the maximum distance (:mod:`wxops.weather.readers.gridpoint`); and, in an ensemble, a member
without any value at the point while other members of its issue have values. An issue none of
whose members has a value at the point (a missing run) is not a forecast and yields nothing.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pandas as pd

from wxops.weather.errors import ConflictError, InputError
from wxops.weather.readers.common import (
    ReadResult,
    convert,
    finish,
    resolve_columns,
    safe_name,
    uv_to_speed_dir,
)
from wxops.weather.readers.gridpoint import (
    cell_diagonal_km,
    check_coordinates,
    check_distance,
    haversine_km,
)

__all__ = [
    "ISSUE_NAMES",
    "LEAD_NAMES",
    "MAX_SERIES",
    "MAX_VALUES",
    "MEMBER_NAMES",
    "is_forecast_archive",
    "iter_forecast_dataset",
]

ISSUE_NAMES = ("forecast_reference_time", "reference_time", "issue_time")
LEAD_NAMES = ("step", "leadtime", "lead_time", "forecast_period")
MEMBER_NAMES = ("number", "member", "realization", "ensemble_member")
_VALID = ("valid_time", "time")
_LAT = ("latitude", "lat", "nav_lat")
_LON = ("longitude", "lon", "nav_lon")
#: most (issue x member) series one archive may hold: each is a dataset of the store, and the
#: ingest costs a few milliseconds per series (docs/reliability.md states the time at the limit)
MAX_SERIES = 5_000
#: most values read from one archive (issues x members x leads x grid points x mapped
#: variables, 8 bytes each): bounds what a small, well-compressed file can make us allocate
MAX_VALUES = 20_000_000
_LEAD_UNITS = {
    "h": 1.0,
    "hour": 1.0,
    "hours": 1.0,
    "hr": 1.0,
    "min": 1 / 60,
    "minute": 1 / 60,
    "minutes": 1 / 60,
    "s": 1 / 3600,
    "sec": 1 / 3600,
    "second": 1 / 3600,
    "seconds": 1 / 3600,
    "d": 24.0,
    "day": 24.0,
    "days": 24.0,
}


def _first(ds, names: tuple[str, ...]) -> str | None:
    have = {str(n).lower(): str(n) for n in list(ds.coords) + list(ds.dims)}
    return next((have[n] for n in names if n in have), None)


def _roles(ds) -> tuple[str | None, str | None, str | None, str | None]:
    """(issue, lead, valid-time dimension, member) names in ``ds``; issue None when not a forecast file."""
    lead = _first(ds, LEAD_NAMES)
    issue = _first(ds, ISSUE_NAMES)
    valid = None
    if issue is None and lead is not None and "time" in ds.variables:
        issue = "time"
    if issue is not None and lead is None:
        valid = next((n for n in _VALID if n in ds.dims and n != issue), None)
    member = _first(ds, MEMBER_NAMES)
    return issue, lead, valid, member


def is_forecast_archive(ds) -> bool:
    """A NetCDF dataset holding issues along a dimension, or lead times, or members (this module's layouts)."""
    issue, lead, _, member = _roles(ds)
    if issue is None:
        return False
    return issue in ds.dims or lead is not None or (member is not None and member in ds.dims)


def _lead_hours(ds, lead: str, source: str) -> np.ndarray:
    v = ds[lead]
    if np.issubdtype(v.dtype, np.timedelta64):
        td = np.atleast_1d(v.values.astype("timedelta64[ns]"))
        hours = np.where(np.isnat(td), np.nan, td.astype(np.int64) / 3.6e12)
    elif not np.issubdtype(v.dtype, np.number):
        raise InputError(f"{source}: lead time {lead!r} does not hold numbers or durations")
    else:
        if "units" not in v.attrs:  # never a guessed axis: 6 could be hours or days
            raise InputError(
                f"{source}: lead time {lead!r} holds numbers without units: give it units "
                f"hours, minutes, seconds or days"
            )
        units = str(v.attrs["units"]).strip().lower()
        if units not in _LEAD_UNITS:
            raise InputError(
                f"{source}: lead time {lead!r} has units {safe_name(units)!r}: hours, minutes, "
                f"seconds or days expected"
            )
        hours = np.atleast_1d(np.asarray(v.values, float) * _LEAD_UNITS[units])
    bad = np.flatnonzero(~np.isfinite(hours) | (np.abs(hours) > 24 * 366 * 10))
    if bad.size:
        raise InputError(
            f"{source}: lead time {lead!r}: lead #{bad[0] + 1} is missing or beyond 10 years"
        )
    return hours


def _utc(ds, name: str, source: str, what: str) -> pd.DatetimeIndex:
    """A time coordinate as UTC: numbers without CF units, unreal calendars and NaT are refused."""
    from wxops.weather.readers.netcdf import _utc_index

    v = ds[name]
    values = ds.indexes[name] if name in ds.indexes else np.atleast_1d(np.asarray(v.values))
    idx = _utc_index(values, source, name)
    missing = np.flatnonzero(idx.isna())
    if missing.size:
        raise InputError(
            f"{source}: variable {name!r}: {what} #{missing[0] + 1} is missing (NaT)"
            f"{f', and {missing.size - 1} more' if missing.size > 1 else ''}"
        )
    return idx.tz_localize("UTC") if idx.tz is None else idx.tz_convert("UTC")


def _check_unique_issues(source: str, name: str, issues: pd.DatetimeIndex) -> None:
    # stored times are whole seconds: two issues within one second are one issue stated twice
    issues = issues.round("s")
    dup = issues.duplicated(keep=False)
    if dup.any():
        first = issues[dup][0]
        at = np.flatnonzero(issues == first)[:2] + 1
        raise ConflictError(
            f"{source}: variable {name!r}: issue time {first.isoformat()} appears "
            f"{int((issues == first).sum())} times (issues #{at[0]} and #{at[1]}; "
            f"{int(dup.sum())} repeated in all): each (issue, member) series must appear once"
        )


def _members(ds, name: str, source: str) -> np.ndarray:
    """Member numbers as integers: whole, finite and each once."""
    raw = np.atleast_1d(np.asarray(ds[name].values)).ravel()
    if not np.issubdtype(raw.dtype, np.number):
        raise InputError(f"{source}: variable {name!r} (ensemble member) does not hold numbers")
    vals = raw.astype(float)
    bad = np.flatnonzero(~np.isfinite(vals) | (vals != np.round(vals)) | (np.abs(vals) > 1e6))
    if bad.size:
        raise InputError(
            f"{source}: variable {name!r}: member #{bad[0] + 1} is not a whole number "
            f"(member numbers count 0, 1, 2, ...)"
        )
    members = vals.astype(np.int64)
    uniq, counts = np.unique(members, return_counts=True)
    if (counts > 1).any():
        m = int(uniq[counts > 1][0])
        raise ConflictError(
            f"{source}: variable {name!r}: member number {m} appears {int(counts.max())} times "
            f"({int((counts > 1).sum())} numbers repeated): each (issue, member) series must "
            f"appear once"
        )
    return members


def _variables(ds, source: str, mapping: dict[str, str] | None, keep: set[str]):
    cands = [
        str(n) for n in ds.data_vars if np.issubdtype(ds[n].dtype, np.number) and str(n) not in keep
    ]
    alt = {n: ds[n].attrs.get("standard_name") for n in cands}
    for n in cands:  # cfgrib: the GRIB short name when the variable was renamed (u10 <- 10u)
        alt[n] = alt[n] if alt[n] not in (None, "unknown") else ds[n].attrs.get("GRIB_shortName")
    res = resolve_columns(source, cands, mapping, alt_names={k: v for k, v in alt.items() if v})
    if not res.variables and not res.components:
        raise InputError(
            f"{source}: no variable maps to a known variable; variables: {', '.join(cands)}; "
            "use --map canonical=variable"
        )
    return res


def _check_positions(ds, source: str, lats, lons) -> None:
    """The grid's latitudes and longitudes (``lats``/``lons``: arrays over the grid) in range,
    or a point file's own position (scalar coordinates or variables; ``lats`` None), or refused.

    A point file's position is not taken for the site (``--lat``/``--lon`` say where the site
    is), but a latitude of 100 says the file is not what it claims to be.
    """
    if lats is not None:
        check_coordinates(source, _first(ds, _LAT) or "latitude", lats, "latitude")
        check_coordinates(source, _first(ds, _LON) or "longitude", lons, "longitude")
        return
    have = {str(n).lower(): str(n) for n in ds.variables}
    for names, what in ((_LAT, "latitude"), (_LON, "longitude")):
        name = next((have[n] for n in names if n in have), None)
        if name is None or not np.issubdtype(ds[name].dtype, np.number):
            continue
        check_coordinates(source, name, np.asarray(ds[name].values, dtype=float), what)


def iter_forecast_dataset(
    ds,
    source: str,
    fmt: str,
    *,
    mapping: dict[str, str] | None = None,
    lat: float | None = None,
    lon: float | None = None,
    max_distance_km: float | None = None,
) -> Iterator[ReadResult]:
    """Yield one :class:`ReadResult` per (issue, member) of an open forecast dataset at the nearest sea point.

    Parameters
    ----------
    ds : xarray Dataset in one of the module's layouts.
    source : file name for messages; fmt : ``netcdf`` or ``grib`` (the results' ``format``).
    lat, lon : site position [deg]; required when the file holds more than one point.
    max_distance_km : farthest the sea point taken may be from ``lat``/``lon`` [km]; default one
        grid cell's diagonal there (:mod:`wxops.weather.readers.gridpoint`).

    Everything is checked (times, members, coordinates, limits, the point) before the first
    series is yielded.
    """
    issue, lead, valid, member = _roles(ds)
    if issue is None:
        raise InputError(
            f"{source}: no forecast issue time ({', '.join(ISSUE_NAMES)} or time + step)"
        )
    issues = _utc(ds, issue, source, "issue time")
    _check_unique_issues(source, issue, issues)
    members: list[int | None] = (
        [int(m) for m in _members(ds, member, source)] if member is not None else [None]
    )
    n_series = len(issues) * len(members)
    if n_series > MAX_SERIES:
        raise InputError(
            f"{source}: {len(issues)} issues x {len(members)} members = {n_series} forecast "
            f"series, over the limit of {MAX_SERIES} series for one archive; split the file "
            f"by issue time (e.g. ncks -d {issue},0,{MAX_SERIES // max(len(members), 1) - 1})"
        )
    keep = {d for d in (issue, lead, valid, member) if d is not None}
    res = _variables(ds, source, mapping, keep)
    cols = [*res.variables.values(), *res.components.values()]
    first = ds[cols[0]]
    space = [d for d in first.dims if d not in keep]
    for c in cols:
        if [d for d in ds[c].dims if d not in keep] != space:
            raise InputError(
                f"{source}: mapped variables lie on different grids: "
                f"{', '.join(f'{c}{ds[c].dims}' for c in cols)}"
            )
    order = [d for d in (issue, member, lead, valid) if d is not None and d in first.dims]
    nsp = int(np.prod([first.sizes[d] for d in space])) if space else 1
    head = tuple(first.sizes[d] for d in order)
    n_values = int(np.prod(head, dtype=np.float64)) * nsp * len(cols)
    if n_values > MAX_VALUES:
        raise InputError(
            f"{source}: {n_values} values ({' x '.join(f'{d} {first.sizes[d]}' for d in order)}"
            f"{f' x {nsp} grid points' if space else ''} x {len(cols)} variables), over the "
            f"limit of {MAX_VALUES} values for one archive; cut the area or split the file"
        )
    lead_h = _lead_hours(ds, lead, source) if lead is not None else None
    valid_times = _utc(ds, valid, source, "valid time") if valid is not None else None
    point, plat, plon = None, None, None
    j = 0
    lats = lons = None
    if space:
        lat_n, lon_n = _first(ds, _LAT), _first(ds, _LON)
        if lat_n is None or lon_n is None:
            raise InputError(
                f"{source}: a grid over {tuple(space)} without latitude/longitude coordinates"
            )
        tmpl = first.isel({d: 0 for d in order}, drop=True)
        lats = ds[lat_n].broadcast_like(tmpl).transpose(*space).values.astype(float)
        lons = ds[lon_n].broadcast_like(tmpl).transpose(*space).values.astype(float)
    _check_positions(ds, source, lats, lons)
    raw = {c: np.asarray(ds[c].transpose(*order, *space).values, dtype=np.float64) for c in cols}
    flat = {c: a.reshape(int(np.prod(head)) if head else 1, nsp) for c, a in raw.items()}
    del raw
    if lats is not None and lons is not None:
        flat_lat, flat_lon = lats.ravel(), lons.ravel()
        sea = np.isfinite(flat_lat) & np.isfinite(flat_lon)
        has = np.zeros(nsp, bool)
        for a in flat.values():
            has |= np.isfinite(a).any(axis=0)
        sea &= has
        if nsp > 1:
            if lat is None or lon is None:
                raise InputError(
                    f"{source}: a grid of {nsp} points: give --lat and --lon (nearest sea point)"
                )
            dist = np.full(nsp, np.inf)  # land and outside the domain are never the nearest
            dist[sea] = haversine_km(float(lat), float(lon), flat_lat[sea], flat_lon[sea])
            j = int(np.argmin(dist))
            if not np.isfinite(dist[j]):
                raise InputError(f"{source}: no sea point (a point with data) in the file")
        plat, plon = float(flat_lat[j]), float(((flat_lon[j] + 180.0) % 360.0) - 180.0)
        if nsp > 1:
            index = tuple(int(i) for i in np.unravel_index(j, lats.shape))
            check_distance(
                source,
                float(lat),  # type: ignore[arg-type]
                float(lon),  # type: ignore[arg-type]
                plat,
                plon,
                float(dist[j]),
                cell_diagonal_km(lats, lons, index),
                max_distance_km,
            )
            point = {
                "name": f"lat{plat:.3f}_lon{plon:.3f}",
                "lat": plat,
                "lon": plon,
                "distance_km": round(float(dist[j]), 3),
            }
    units = {c: ds[c].attrs.get("units") for c in cols}
    at = {c: flat[c][:, j].reshape(head) for c in cols}
    del flat
    data = {v: convert(source, v, at[c], units[c], c) for v, c in res.variables.items()}
    for kind, towards in (("wind", False), ("current", True)):
        u, v = res.components.get(f"{kind}_u"), res.components.get(f"{kind}_v")
        if u and v:
            speed, direction = uv_to_speed_dir(
                convert(source, f"{kind}_speed", at[u], units[u], u),
                convert(source, f"{kind}_speed", at[v], units[v], v),
                towards=towards,
            )
            data.setdefault(f"{kind}_speed", speed)
            data.setdefault(f"{kind}_dir", direction)
    info = {v: {"source": c, "units": units[c]} for v, c in res.variables.items()}
    for kind in ("wind", "current"):
        u, v = res.components.get(f"{kind}_u"), res.components.get(f"{kind}_v")
        if u and v:
            for var in (f"{kind}_speed", f"{kind}_dir"):
                info.setdefault(var, {"source": f"{u},{v}", "units": units[u]})
    if lead_h is not None:
        offsets = pd.to_timedelta(lead_h * 3600.0, unit="s").round("s")
    n_time = (
        first.sizes[lead]
        if lead in first.dims
        else first.sizes[valid]
        if valid in first.dims
        else 1
    )
    # which (issue, member) series hold a value at the point: (issues, members)
    shape_im = (len(issues), len(members))
    present_im = np.zeros(shape_im, bool)
    for a in data.values():
        ni = len(issues) if issue in order else 1
        full = np.asarray(a).reshape(ni, len(members) if member in order else 1, -1)
        present_im |= np.broadcast_to(np.isfinite(full).any(axis=-1), shape_im)
    if member is not None and len(members) > 1:
        partial = present_im.any(axis=1) & ~present_im.all(axis=1)
        if partial.any():
            i = int(np.flatnonzero(partial)[0])
            k = int(np.flatnonzero(~present_im[i])[0])
            raise InputError(
                f"{source}: issue {issues[i].isoformat()}: member {members[k]} has no value at "
                f"the point while {int(present_im[i].sum())} other members have: the ensemble "
                f"is incomplete ({int((~present_im[partial]).sum())} member series missing)"
            )
    for i, t_issue in enumerate(issues):
        for k, m in enumerate(members):
            if not present_im[i, k]:
                continue  # a missing run: no value at the point in any lead
            idx = tuple(x for x, d in ((i, issue), (k, member)) if d in order)
            series = {v: np.atleast_1d(a[idx]).reshape(n_time) for v, a in data.items()}
            times = (t_issue + offsets) if lead_h is not None else valid_times
            assert times is not None  # a lead or a valid-time axis: _roles gives one
            present = np.zeros(n_time, bool)
            for values in series.values():
                present |= np.isfinite(values)
            if valid is not None:  # a shared valid-time axis: this issue's horizon only
                series = {v: a[present] for v, a in series.items()}
                times = times[present]
            frame, _ = finish(source, pd.DatetimeIndex(times), series, t_issue)
            yield ReadResult(
                frame=frame,
                variables=info,
                ignored=list(res.ignored),
                issued=t_issue,
                point=point,
                lat=plat,
                lon=plon,
                format=fmt,
                source=source,
                n_records=len(frame),
                member=m,
            )


def open_forecast_archive(
    path,
    *,
    mapping: dict[str, str] | None = None,
    lat: float | None = None,
    lon: float | None = None,
    max_distance_km: float | None = None,
) -> Iterator[ReadResult] | None:
    """The (issue, member) series of a NetCDF forecast archive, or None when the file is not one.

    Lead times are read as numbers with their ``units`` (``decode_timedelta=False``:
    a period variable in seconds must stay a number).
    """
    import xarray as xr

    from wxops.weather.readers.netcdf import _LIBRARY_ERRORS, _check_classic

    source = str(path)
    _check_classic(source, path)
    try:
        ds = xr.open_dataset(path, decode_timedelta=False)
    except _LIBRARY_ERRORS:
        return None  # not ours to judge: the NetCDF reader gives the precise message
    if not is_forecast_archive(ds):
        ds.close()
        return None

    def gen() -> Iterator[ReadResult]:
        try:
            yield from iter_forecast_dataset(
                ds,
                source,
                "netcdf",
                mapping=mapping,
                lat=lat,
                lon=lon,
                max_distance_km=max_distance_km,
            )
        finally:
            ds.close()

    return gen()
