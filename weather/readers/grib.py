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

A damaged file is refused before cfgrib reads it: the messages' framing is checked
(:func:`check_messages`: each message's stated length fits in the file and it ends with
``7777``), and a message the library skips as corrupted is an error, not a silent gap. The
library's own logging and ecCodes' C-level messages go to the log, never to the user's
terminal (:mod:`wxops.weather.readers.quiet`).
"""

from __future__ import annotations

import logging
import mmap
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from wxops.weather.errors import ConflictError, InputError
from wxops.weather.readers.common import ReadResult
from wxops.weather.readers.quiet import fd2_to_log

__all__ = ["GRIB_MAGIC", "check_messages", "iter_grib", "open_grib"]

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


def check_messages(source: str, path: Path) -> int:
    """The number of GRIB messages in the file; InputError when one is cut short or damaged.

    Each message starts with ``GRIB``, states its total length (edition 2: 8 bytes at offset 8;
    edition 1: 3 bytes at offset 4) and ends with ``7777``. Bytes between messages are skipped
    (as ecCodes does). Only the framing is read (memory-mapped), not the values.
    """
    size = path.stat().st_size
    with open(path, "rb") as f, mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as m:
        pos, n = m.find(GRIB_MAGIC), 0
        while pos != -1:
            n += 1
            where = f"GRIB message {n} (at byte {pos})"
            if pos + 16 > size:
                raise InputError(f"{source}: {where} is cut short: the file is truncated")
            edition = m[pos + 7]
            if edition == 2:
                length = int.from_bytes(m[pos + 8 : pos + 16], "big")
            elif edition == 1:
                length = int.from_bytes(m[pos + 4 : pos + 7], "big")
                if length & 0x800000:  # ECMWF's large GRIB1 message: the library knows its length
                    return n
            else:
                raise InputError(f"{source}: {where} states edition {edition}: 1 or 2 expected")
            if length < 16 or pos + length > size:
                raise InputError(
                    f"{source}: {where} is cut short: it states {length} bytes, the file holds "
                    f"{size - pos} from its start; the file is truncated"
                )
            if m[pos + length - 4 : pos + length] != b"7777":
                raise InputError(
                    f"{source}: {where} is damaged: it does not end with '7777' where its stated "
                    f"length of {length} bytes ends; the file is corrupt"
                )
            if edition == 2:
                _check_sections(source, where, m, pos, length)
            pos = m.find(GRIB_MAGIC, pos + length)
    return n


def _check_sections(source: str, where: str, m, pos: int, length: int) -> None:
    """InputError when the sections of an edition-2 message do not tile it exactly.

    After the 16-byte indicator section come sections 1-7, each starting with its 4-byte length
    (at least 5 bytes: the length and the section's number) and its number; the last ends where
    ``7777`` starts. ecCodes loops for minutes on a section length of 0 (the probe's hang), so
    the framing is walked here first: one read of 5 bytes per section, not of the values.
    """
    at, end = pos + 16, pos + length - 4
    last = 0
    while at < end:
        if at + 5 > end:
            raise InputError(
                f"{source}: {where} is damaged: a section starts at byte {at} with fewer than 5 "
                f"bytes before the '7777' end; the file is corrupt"
            )
        size, number = int.from_bytes(m[at : at + 4], "big"), m[at + 4]
        if not 1 <= number <= 7 or size < 5 or at + size > end:
            raise InputError(
                f"{source}: {where} is damaged: the section at byte {at} states number {number} "
                f"and {size} bytes (sections 1-7 of at least 5 bytes that end by the '7777' at "
                f"byte {end} expected); the file is corrupt"
            )
        if number < last and number not in (2, 3, 4):  # sections 2-7 may repeat, from 2, 3 or 4
            raise InputError(
                f"{source}: {where} is damaged: section {number} at byte {at} follows "
                f"section {last}; the file is corrupt"
            )
        last = number
        at += size
    if last != 7:
        raise InputError(
            f"{source}: {where} is damaged: its last section is {last}, not 7 (the data section); the file is corrupt"
        )


def _fields(ds) -> int:
    """Number of 2-D fields (one per GRIB message) a cfgrib hypercube holds."""
    space: set = set()
    for c in ("latitude", "longitude"):
        if c in ds.coords:
            space |= set(ds[c].dims)
    total = 0
    for v in ds.data_vars.values():
        n_space = int(np.prod([v.sizes[d] for d in v.dims if d in space])) if space else 1
        total += int(v.size // max(n_space, 1))
    return total


class _Skipped(logging.Handler):
    """Counts the messages cfgrib skips as corrupted (``errors="ignore"`` logs each one)."""

    def __init__(self) -> None:
        super().__init__(logging.ERROR)
        self.count = 0

    def emit(self, record: logging.LogRecord) -> None:
        self.count += 1


def open_grib(path: Path):
    """The file's hypercubes merged into one xarray Dataset (values read lazily)."""
    _import_cfgrib()
    import cfgrib
    import xarray as xr

    source = str(path)
    n = check_messages(source, path)
    skipped = _Skipped()
    logger = logging.getLogger("cfgrib")
    logger.addHandler(skipped)
    failed: Exception | None = None
    try:
        with fd2_to_log():  # ecCodes' C library prints its errors on stderr
            parts = cfgrib.open_datasets(
                str(path), backend_kwargs={"indexpath": ""}, errors="ignore"
            )
    except Exception as exc:  # EOFError when no message decodes, and whatever ecCodes raises
        failed = exc
    finally:
        logger.removeHandler(skipped)
    if skipped.count:
        raise InputError(
            f"{source}: {min(skipped.count, n)} of {n} GRIB messages are damaged (the GRIB "
            f"library cannot decode them); the file is corrupt"
        )
    if isinstance(failed, EOFError):  # cfgrib: "No valid message found"
        raise InputError(
            f"{source}: none of its {n} GRIB messages can be decoded; the file is corrupt"
        )
    if failed is not None:
        raise InputError(
            f"{source}: unreadable GRIB file ({type(failed).__name__} from the "
            f"{type(failed).__module__.split('.')[0]} library)"
        )
    if not parts:
        raise InputError(f"{source}: no GRIB message could be read")
    fields = sum(_fields(ds) for ds in parts)
    if fields < n:  # cfgrib keeps the first of messages with the same keys, silently
        raise ConflictError(
            f"{source}: {n} GRIB messages but only {fields} distinct fields (parameter, issue, "
            f"step, member, level): {n - fields} message(s) repeat another's keys; each field "
            f"must appear once"
        )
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
    max_distance_km: float | None = None,
) -> Iterator[ReadResult]:
    """One :class:`ReadResult` per (issue, member) at the sea point nearest ``lat``/``lon`` [deg].

    ``max_distance_km``: farthest that point may be [km] (default one grid cell's diagonal).
    """
    from wxops.weather.readers.forecast_archive import iter_forecast_dataset

    ds = open_grib(path)
    try:
        gen = iter_forecast_dataset(
            ds,
            str(path),
            "grib",
            mapping=mapping,
            lat=lat,
            lon=lon,
            max_distance_km=max_distance_km,
        )
        try:
            with fd2_to_log():  # every value is decoded before the first series is yielded
                first = next(gen, None)
        except Exception as exc:
            # a message whose framing is whole but whose values are damaged fails only here,
            # when ecCodes decodes them (gribapi's DecodingError, ...): the file is named
            lib = type(exc).__module__.split(".")[0]
            if lib not in ("gribapi", "eccodes", "cfgrib"):
                raise
            raise InputError(
                f"{path}: the values of its GRIB messages cannot be decoded ({type(exc).__name__} "
                f"from the GRIB library); the file is corrupt"
            ) from None
        if first is None:
            return
        yield first
        yield from gen
    finally:
        ds.close()
