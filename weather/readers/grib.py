"""GRIB (edition 1 and 2) forecasts through xarray's cfgrib engine (ecCodes from the ``eccodes`` wheel).

cfgrib presents a GRIB file as one or more hypercubes ("heterogeneous" files
split by level type, data type, ...): ``time`` is the issue time, ``step`` the
lead time, ``valid_time`` their sum and ``number`` the ensemble member. The
hypercubes are merged (a control forecast, ``number`` 0, joins the perturbed
members) and read as a forecast file by
:func:`wxops.weather.readers.forecast_archive.iter_forecast_dataset`: one
series per (issue, member) at the nearest sea point, on regular, reduced
Gaussian and projected (Mercator, Lambert) grids alike.

Parameters map to canonical names by GRIB short name through the alias table
(:mod:`wxops.weather.variables`): ECMWF WAM ``swh``, ``pp1d``, ``mwd``,
``10u``/``10v``; NWS/WW3 ``swh``, ``shww`` (wind sea), ``perpw`` (peak period
of the primary wave), ``dirpw``, ``wind``/``wdir``. ECMWF ``mwp`` is Tm-1,0 and
maps to nothing by default (as for NetCDF).

No index file is written beside the GRIB file (``indexpath=""``): the reader
never writes.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

from wxops.weather.errors import InputError
from wxops.weather.readers.common import ReadResult

__all__ = ["GRIB_MAGIC", "iter_grib", "open_grib"]

GRIB_MAGIC = b"GRIB"
_DROP = (
    "surface",
    "meanSea",
    "heightAboveGround",
    "depthBelowSea",
    "isobaricInhPa",
    "level",
    "orderedSequenceData",
)


def _import_cfgrib():
    try:
        import cfgrib  # noqa: F401 - imported to check it is there, before xarray's engine needs it
        import eccodes  # noqa: F401
    except (ImportError, RuntimeError) as exc:  # RuntimeError: ecCodes library not found
        raise InputError(
            f"reading GRIB needs cfgrib and eccodes (pip install cfgrib eccodes): {exc}"
        ) from None


def open_grib(path: Path):
    """The file's hypercubes merged into one xarray Dataset (values read lazily)."""
    _import_cfgrib()
    import cfgrib
    import xarray as xr

    source = str(path)
    try:
        parts = cfgrib.open_datasets(str(path), backend_kwargs={"indexpath": ""}, errors="ignore")
    except Exception as exc:
        raise InputError(f"{source}: unreadable GRIB file ({type(exc).__name__}: {exc})") from None
    if not parts:
        raise InputError(f"{source}: no GRIB message could be read")
    cleaned = []
    for ds in parts:
        ds = ds.drop_vars([c for c in _DROP if c in ds.coords and ds[c].ndim == 0])
        if "number" in ds.coords and ds["number"].ndim == 0:
            ds = ds.expand_dims("number")
        cleaned.append(ds)
    # control (number 0) and perturbed members arrive as separate hypercubes of the same variables
    groups: dict[tuple, list] = {}
    for ds in cleaned:
        groups.setdefault(tuple(sorted(map(str, ds.data_vars))), []).append(ds)
    merged = []
    for dss in groups.values():
        if len(dss) > 1 and all("number" in d.dims for d in dss):
            merged.append(
                xr.concat(
                    dss,
                    dim="number",
                    data_vars="all",
                    coords="minimal",
                    compat="override",
                    join="outer",
                ).sortby("number")
            )
        else:
            merged.extend(dss)
    try:
        return xr.merge(merged, compat="override", join="outer", combine_attrs="drop_conflicts")
    except (ValueError, KeyError) as exc:
        raise InputError(
            f"{source}: GRIB messages on incompatible grids or times ({exc})"
        ) from None


def iter_grib(
    path: Path,
    *,
    mapping: dict[str, str] | None = None,
    lat: float | None = None,
    lon: float | None = None,
) -> Iterator[ReadResult]:
    """One :class:`ReadResult` per (issue, member) at the sea point nearest ``lat``/``lon`` [deg]."""
    from wxops.weather.readers.forecast_archive import iter_forecast_dataset

    ds = open_grib(path)
    try:
        yield from iter_forecast_dataset(ds, str(path), "grib", mapping=mapping, lat=lat, lon=lon)
    finally:
        ds.close()
