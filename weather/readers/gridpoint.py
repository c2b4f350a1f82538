"""Grid coordinates and the nearest sea point: ranges, the cell size and the maximum distance.

Used by the NetCDF grid reader (:mod:`wxops.weather.readers.netcdf`) and the forecast-archive /
GRIB reader (:mod:`wxops.weather.readers.forecast_archive`), docs/reliability.md "Forecast
archives and GRIB".

- A grid's latitudes must lie in [-90, 90] deg and its longitudes in [-180, 360] deg (missing
  coordinates, NaN, are allowed: such points are never chosen); anything else, infinities
  included, is refused
  naming the variable, how many values are out and their range.
- The nearest sea point is taken only within a maximum distance of the requested position:
  by default one grid cell's diagonal at that point (:func:`cell_diagonal_km`), or the
  ``max_distance_km`` a caller gives (``--max-distance-km``). Farther, the request is
  refused with the distance in the message: a request off the grid's domain would otherwise
  take data from thousands of km away.
"""

from __future__ import annotations

import numpy as np

from wxops.weather.errors import InputError

__all__ = [
    "EARTH_KM",
    "LAT_RANGE",
    "LON_RANGE",
    "cell_diagonal_km",
    "check_coordinates",
    "check_distance",
    "haversine_km",
]

EARTH_KM = 6371.0
LAT_RANGE = (-90.0, 90.0)
LON_RANGE = (-180.0, 360.0)


def haversine_km(lat1: float, lon1: float, lat2, lon2) -> np.ndarray:
    """Great-circle distance [km] on a sphere of radius :data:`EARTH_KM` (lon 0..360 or -180..180)."""
    p1, p2 = np.radians(lat1), np.radians(lat2)
    dlat, dlon = p2 - p1, np.radians(np.asarray(lon2) - lon1)
    h = np.sin(dlat / 2) ** 2 + np.cos(p1) * np.cos(p2) * np.sin(dlon / 2) ** 2
    return 2 * EARTH_KM * np.arcsin(np.sqrt(np.clip(h, 0, 1)))


def check_coordinates(source: str, name: str, values: np.ndarray, what: str) -> None:
    """InputError when a finite latitude (``what="latitude"``) or longitude is out of range."""
    lo, hi = LAT_RANGE if what == "latitude" else LON_RANGE
    v = np.asarray(values, dtype=float)
    with np.errstate(invalid="ignore"):
        # NaN is a missing coordinate (never chosen); +-inf is a value, and out of range
        out = ~np.isnan(v) & ((v < lo) | (v > hi))
    if out.any():
        bad = v[out]
        raise InputError(
            f"{source}: variable {name!r}: {what}s outside [{lo:g}, {hi:g}] deg at "
            f"{int(out.sum())} of {v.size} grid points (from {bad.min():g} to {bad.max():g}): "
            f"not a {what}"
        )


def cell_diagonal_km(lats: np.ndarray, lons: np.ndarray, index: tuple[int, ...]) -> float:
    """The diagonal of the grid cell at ``index`` [km]; NaN when it cannot be told.

    ``lats``/``lons`` have the grid's shape. With two or more grid dimensions (regular and
    projected grids), the cell's sides are the mean distances to the neighbours along the first
    two dimensions of more than one point, and the diagonal is their hypotenuse. With one
    (reduced Gaussian, unstructured), it is sqrt(2) x the distance to the nearest other point.
    """
    shape = lats.shape
    axes = [a for a, n in enumerate(shape) if n > 1]
    here_lat, here_lon = float(lats[index]), float(lons[index])
    if len(axes) >= 2:
        sides: list[float] = []
        for a in axes[:2]:
            near: list[float] = []
            for step in (-1, 1):
                k = index[a] + step
                if 0 <= k < shape[a]:
                    nb = tuple(k if i == a else x for i, x in enumerate(index))
                    near.append(float(haversine_km(here_lat, here_lon, lats[nb], lons[nb])))
            near = [x for x in near if np.isfinite(x)]
            sides.append(float(np.mean(near)) if near else float("nan"))
        return float(np.hypot(sides[0], sides[1]))
    flat_lat, flat_lon = np.ravel(lats), np.ravel(lons)
    if flat_lat.size < 2:
        return float("nan")
    d = haversine_km(here_lat, here_lon, flat_lat, flat_lon)
    d[int(np.ravel_multi_index(index, shape)) if index else 0] = np.inf
    d[~np.isfinite(d) | (d <= 0)] = np.inf
    m = float(d.min())
    return float(np.sqrt(2.0) * m) if np.isfinite(m) else float("nan")


def check_distance(
    source: str,
    lat: float,
    lon: float,
    point_lat: float,
    point_lon: float,
    distance_km: float,
    cell_km: float,
    max_distance_km: float | None,
) -> None:
    """InputError when the chosen sea point is farther than the maximum distance [km].

    The maximum is ``max_distance_km`` when given, else ``cell_km`` (one grid cell's diagonal at
    the point; not applied when the cell cannot be told, a grid of one point).
    """
    if max_distance_km is None:
        if not (np.isfinite(cell_km) and cell_km > 0):
            return
        limit, why = cell_km, "one grid cell's diagonal there, the default"
    else:
        limit, why = float(max_distance_km), "--max-distance-km"
    if distance_km > limit:
        raise InputError(
            f"{source}: the nearest sea point (lat {point_lat:.4f}, lon {point_lon:.4f}) is "
            f"{distance_km:,.1f} km from the requested lat {lat:g}, lon {lon:g}, over the maximum "
            f"distance of {limit:,.1f} km ({why}); give --max-distance-km to accept a farther point"
        )
