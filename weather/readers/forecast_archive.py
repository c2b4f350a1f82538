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
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pandas as pd

from wxops.weather.errors import InputError
from wxops.weather.readers.common import (
    ReadResult,
    convert,
    finish,
    resolve_columns,
    uv_to_speed_dir,
)

__all__ = [
    "ISSUE_NAMES",
    "LEAD_NAMES",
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
_EARTH_KM = 6371.0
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
        return np.atleast_1d(v.values.astype("timedelta64[ns]").astype(np.int64) / 3.6e12)
    units = str(v.attrs.get("units", "hours")).strip().lower()
    if units not in _LEAD_UNITS:
        raise InputError(
            f"{source}: lead time {lead!r} has units {units!r}: hours, minutes, seconds or days expected"
        )
    return np.atleast_1d(np.asarray(v.values, float) * _LEAD_UNITS[units])


def _utc(values: Any) -> pd.DatetimeIndex:
    idx = pd.DatetimeIndex(np.atleast_1d(np.asarray(values)).ravel())
    return idx.tz_localize("UTC") if idx.tz is None else idx.tz_convert("UTC")


def _haversine_km(lat1: float, lon1: float, lat2: np.ndarray, lon2: np.ndarray) -> np.ndarray:
    p1, p2 = np.radians(lat1), np.radians(lat2)
    dlat, dlon = (
        p2 - p1,
        np.radians(np.asarray(lon2) - lon1),
    )  # sin^2(dlon/2): 0..360 and -180..180 alike
    h = np.sin(dlat / 2) ** 2 + np.cos(p1) * np.cos(p2) * np.sin(dlon / 2) ** 2
    return 2 * _EARTH_KM * np.arcsin(np.sqrt(np.clip(h, 0, 1)))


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


def iter_forecast_dataset(
    ds,
    source: str,
    fmt: str,
    *,
    mapping: dict[str, str] | None = None,
    lat: float | None = None,
    lon: float | None = None,
) -> Iterator[ReadResult]:
    """Yield one :class:`ReadResult` per (issue, member) of an open forecast dataset at the nearest sea point.

    Parameters
    ----------
    ds : xarray Dataset in one of the module's layouts.
    source : file name for messages; fmt : ``netcdf`` or ``grib`` (the results' ``format``).
    lat, lon : site position [deg]; required when the file holds more than one point.
    """
    issue, lead, valid, member = _roles(ds)
    if issue is None:
        raise InputError(
            f"{source}: no forecast issue time ({', '.join(ISSUE_NAMES)} or time + step)"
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
    raw = {c: np.asarray(ds[c].transpose(*order, *space).values, dtype=np.float64) for c in cols}
    nsp = int(np.prod([first.sizes[d] for d in space])) if space else 1
    head = tuple(first.sizes[d] for d in order)
    flat = {c: a.reshape(int(np.prod(head)) if head else 1, nsp) for c, a in raw.items()}
    point, plat, plon = None, None, None
    j = 0
    if space:
        lat_n, lon_n = _first(ds, _LAT), _first(ds, _LON)
        if lat_n is None or lon_n is None:
            raise InputError(
                f"{source}: a grid over {tuple(space)} without latitude/longitude coordinates"
            )
        tmpl = first.isel({d: 0 for d in order}, drop=True)
        lats = ds[lat_n].broadcast_like(tmpl).transpose(*space).values.astype(float).ravel()
        lons = ds[lon_n].broadcast_like(tmpl).transpose(*space).values.astype(float).ravel()
        sea = np.zeros(nsp, bool)
        for a in flat.values():
            sea |= np.isfinite(a).any(axis=0)
        if nsp > 1:
            if lat is None or lon is None:
                raise InputError(
                    f"{source}: a grid of {nsp} points: give --lat and --lon (nearest sea point)"
                )
            dist = np.full(
                nsp, np.inf
            )  # land and outside the domain are never the nearest sea point
            dist[sea] = _haversine_km(
                float(lat), float(lon), lats[sea], lons[sea]
            )  # a quarter of the NWS grid
            j = int(np.argmin(dist))
            if not np.isfinite(dist[j]):
                raise InputError(f"{source}: no sea point (a point with data) in the file")
        plat, plon = float(lats[j]), float(((lons[j] + 180.0) % 360.0) - 180.0)  # -180..180
        if nsp > 1:
            point = {
                "name": f"lat{plat:.3f}_lon{plon:.3f}",
                "lat": plat,
                "lon": plon,
                "distance_km": round(float(dist[j]), 3),
            }
    units = {c: ds[c].attrs.get("units") for c in cols}
    at = {c: flat[c][:, j].reshape(head) for c in cols}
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
    issues = _utc(ds[issue].values)
    members = np.atleast_1d(ds[member].values).astype(int) if member is not None else [None]
    if lead is not None:
        offsets = pd.to_timedelta(_lead_hours(ds, lead, source) * 3600.0, unit="s").round("s")
    n_time = (
        first.sizes[lead]
        if lead in first.dims
        else first.sizes[valid]
        if valid in first.dims
        else 1
    )
    for i, t_issue in enumerate(issues):
        for k, m in enumerate(members):
            idx = tuple(x for x, d in ((i, issue), (k, member)) if d in order)
            series = {v: np.atleast_1d(a[idx]).reshape(n_time) for v, a in data.items()}
            times = (t_issue + offsets) if lead is not None else _utc(ds[valid].values)
            present = np.zeros(n_time, bool)
            for a in series.values():
                present |= np.isfinite(a)
            if (
                valid is not None
            ):  # an archive on a shared valid-time axis: this issue's horizon only
                series = {v: a[present] for v, a in series.items()}
                times = times[present]
            if not len(times) or not present.any():
                continue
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
                member=None if m is None else int(m),
            )


def open_forecast_archive(
    path,
    *,
    mapping: dict[str, str] | None = None,
    lat: float | None = None,
    lon: float | None = None,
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
                ds, source, "netcdf", mapping=mapping, lat=lat, lon=lon
            )
        finally:
            ds.close()

    return gen()
