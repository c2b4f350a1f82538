"""Format readers: CSV/text, NDBC stdmet, NetCDF -> canonical :class:`ReadResult` series.

>>> from wxops.weather.readers import read_file
>>> [r] = read_file("A.txt")                     # doctest: +SKIP
>>> r.frame.columns.tolist()                       # doctest: +SKIP
['hs', 'tz']

Every reader returns frames on a sorted UTC ``DatetimeIndex`` named ``time``
with canonical float64 columns in canonical units (see :mod:`wxops.weather.variables`
and :mod:`wxops.weather.readers.common` for the mapping rules). Errors are
:class:`~wxops.weather.errors.InputError` with a message starting with the file name
(and the 1-based line number and column where there is one).

Format detection (``format="auto"``): NetCDF by magic bytes (``CDF``,
``\\x89HDF``) or a ``.nc``/``.nc4``/``.cdf`` extension; NDBC by its header line
(``#YY  MM DD hh`` or ``YYYY MM DD hh``); otherwise delimited text. Gzip
(``.gz``) is undone first for text files.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

from wxops.weather.errors import InputError
from wxops.weather.readers.common import ReadResult
from wxops.weather.readers.text import encoding_of, head_lines, load_bytes

__all__ = ["read_file", "iter_read", "detect_format", "ReadResult", "FORMATS"]

FORMATS = ("auto", "csv", "netcdf", "ndbc", "grib")
_NC_MAGIC = (b"CDF\x01", b"CDF\x02", b"CDF\x05", b"\x89HDF")
_NC_EXT = (".nc", ".nc4", ".cdf", ".netcdf", ".h5")


def _sniff(path: Path) -> tuple[str, bytes | None]:
    """(format, text bytes or None for NetCDF)."""
    source = str(path)
    if not path.exists():
        raise InputError(f"{source}: no such file")
    if path.is_dir():
        raise InputError(f"{source}: is a directory, not a file")
    with open(path, "rb") as f:
        magic = f.read(4)
    if magic in _NC_MAGIC:
        return "netcdf", None
    if magic == b"GRIB":  # GRIB edition 1 and 2 (weather.readers.grib)
        return "grib", None
    if path.suffix.lower() in _NC_EXT:
        if not magic:
            raise InputError(f"{source}: empty file")
        raise InputError(f"{source}: not a NetCDF file (no CDF/HDF5 signature) although named {path.suffix}")
    raw = load_bytes(path)
    if raw[:4] in _NC_MAGIC:
        raise InputError(f"{source}: gzip-compressed NetCDF: decompress it first (gunzip)")
    if not raw.strip():
        raise InputError(f"{source}: empty file")
    if b"\x00" in raw[:4096]:
        raise InputError(f"{source}: unknown binary format (not text, not NetCDF)")
    from wxops.weather.readers.ndbc import is_ndbc_header

    first = next((line for line in head_lines(raw, encoding_of(raw), 5) if line.strip()), "")
    return ("ndbc" if is_ndbc_header(first) else "csv"), raw


def detect_format(path: str | Path) -> str:
    """``csv``, ``ndbc``, ``netcdf`` or ``grib`` for a file (InputError when missing, empty or binary)."""
    return _sniff(Path(path))[0]


def iter_read(path: str | Path, *, format: str = "auto", mapping: dict[str, str] | None = None,
              time_format: str | None = None, lat: float | None = None, lon: float | None = None,
              all_points: bool = False, tz: str | None = None) -> Iterator[ReadResult]:
    """Read a file lazily: one :class:`ReadResult` per series (grid point with ``all_points``).

    Parameters
    ----------
    path : the file.
    format : ``auto``, ``csv``, ``netcdf`` or ``ndbc``.
    mapping : canonical name (or ``time``, ``issued``, ``wind_u``/``wind_v``,
        ``current_u``/``current_v``) -> source column or variable; wins over aliases.
    time_format : strftime format of the CSV time column (``%Y-%m-%d-%H``).
    lat, lon : NetCDF grid: take the nearest sea point [deg].
    all_points : NetCDF grid: every sea point, read in blocks (bounded memory).
    tz : time zone of naive timestamps (``UTC`` default, ``+01:00``, ``Europe/Oslo``).

    The file is checked (existence, format) when this is called; the data are
    read as the iterator is consumed.
    """
    path = Path(path)
    if format not in FORMATS:
        raise InputError(f"{path}: unknown format {format!r}: one of {', '.join(FORMATS)}")
    detected, raw = _sniff(path)
    fmt = detected if format == "auto" else format
    if fmt != "netcdf" and detected == "netcdf":
        raise InputError(f"{path}: is a NetCDF file, not {fmt}: use --format netcdf or auto")
    if (fmt == "grib") != (detected == "grib"):
        raise InputError(f"{path}: is a {detected} file, not {fmt}: use --format {detected} or auto"
                         if detected == "grib" else f"{path}: not a GRIB file (no GRIB signature)")
    if fmt in ("netcdf", "grib"):
        if detected != fmt:
            raise InputError(f"{path}: not a NetCDF file (no CDF/HDF5 signature)")
        gen = _forecast_or_grid(path, fmt, mapping=mapping, lat=lat, lon=lon, all_points=all_points, tz=tz)
        first = next(gen, None)  # fail now (bad variables, no point), not half-way through a consumer
        if first is None:
            raise InputError(f"{path}: no grid point holds data (all values missing)")
        return _chain(first, gen)
    if fmt == "ndbc":
        from wxops.weather.readers.ndbc import read_ndbc_file

        return iter([read_ndbc_file(path, raw, mapping=mapping, tz=tz)])
    from wxops.weather.readers.csv_reader import read_csv_file

    return iter([read_csv_file(path, raw, mapping=mapping, time_format=time_format, tz=tz)])


def _forecast_or_grid(path: Path, fmt: str, *, mapping, lat, lon, all_points, tz) -> Iterator[ReadResult]:
    """GRIB, NetCDF forecast archives (issues x leads x members) or plain NetCDF series/grids."""
    if fmt == "grib":
        from wxops.weather.readers.grib import iter_grib

        return iter_grib(path, mapping=mapping, lat=lat, lon=lon)
    from wxops.weather.readers.forecast_archive import open_forecast_archive

    archive = open_forecast_archive(path, mapping=mapping, lat=lat, lon=lon)
    if archive is not None:
        return archive
    from wxops.weather.readers.netcdf import iter_netcdf

    return iter_netcdf(path, mapping=mapping, lat=lat, lon=lon, all_points=all_points, tz=tz)


def _chain(first: ReadResult, rest: Iterator[ReadResult]) -> Iterator[ReadResult]:
    yield first
    yield from rest


def read_file(path: str | Path, **kwargs) -> list[ReadResult]:
    """Read a whole file into a list of :class:`ReadResult` (see :func:`iter_read` for the options)."""
    return list(iter_read(path, **kwargs))
