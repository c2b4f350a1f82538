"""Format readers: CSV/text, NDBC stdmet, NetCDF -> canonical :class:`ReadResult` series.

>>> from wxops.weather.readers import read_file
>>> [r] = read_file("A.txt")                     # doctest: +SKIP
>>> r.frame.columns.tolist()                       # doctest: +SKIP
['hs', 'tz']

Every reader returns frames on a sorted UTC ``DatetimeIndex`` named ``time``
with canonical float64 columns in canonical units (see :mod:`wxops.weather.variables`
and :mod:`wxops.weather.readers.common` for the mapping rules). Errors are
:class:`~wxops.weather.errors.InputError` with a message starting with the file name
(and the 1-based line number and column where there is one); a message never quotes
the file's content.

Readers are a registry (:data:`READERS`, :func:`register_reader`): each format has a
name, a detector and a read function. Detection (``format="auto"``) asks the binary
readers first (NetCDF by magic bytes ``CDF``/``\\x89HDF``; others may register, e.g.
GRIB), then the text readers on the decompressed start of the file (NDBC by its header
line ``#YY  MM DD hh`` or ``YYYY MM DD hh``), and falls back to delimited text (``csv``).
Gzip is undone first for text files, within :data:`~wxops.weather.readers.text.MAX_TEXT_BYTES`.

Anything a reader raises that is not a :class:`~wxops.weather.errors.WxopsError` (a
pandas, numpy or xarray exception on an input nobody foresaw) becomes an InputError
naming the file and the exception type, never a traceback.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from wxops.weather.errors import InputError, WxopsError

if TYPE_CHECKING:  # pandas and numpy load with the first read, not with the CLI's choice list
    from wxops.weather.readers.common import ReadResult

__all__ = [
    "read_file",
    "iter_read",
    "detect_format",
    "ReadResult",
    "FORMATS",
    "Reader",
    "ReadOptions",
    "READERS",
    "register_reader",
    "input_formats",
]


@dataclass(frozen=True)
class ReadOptions:
    """What a caller may ask of any reader (each reader uses the options that apply to it)."""

    mapping: dict[str, str] | None = None
    time_format: str | None = None
    lat: float | None = None
    lon: float | None = None
    all_points: bool = False
    tz: str | None = None
    max_distance_km: float | None = None


@dataclass(frozen=True)
class Reader:
    """One input format.

    Attributes
    ----------
    name : the format name (``--input-format NAME``).
    detect : ``detect(path, head)`` is True when the file is of this format. For a binary
        reader ``head`` is the file's first 4 KiB as stored; for a text reader, the first
        lines of the decompressed text (``str``). None: never chosen by ``auto``.
    read : ``read(path, data, options)`` yields :class:`ReadResult`s; ``data`` is the
        decompressed text (bytes) for a text reader, None for a binary one (it opens the file).
    binary : a binary format (NetCDF, GRIB), read from the file itself.
    suffixes : file name endings that mean this format (a file named so that does not
        :attr:`detect` as it is refused rather than read as text).
    """

    name: str
    detect: Callable[[Path, Any], bool] | None
    read: Callable[[Path, bytes | None, ReadOptions], Iterator[ReadResult]]
    binary: bool = False
    suffixes: tuple[str, ...] = ()
    label: str = ""

    @property
    def title(self) -> str:
        """How messages name the format (``NetCDF``)."""
        return self.label or self.name


#: format name -> reader, in detection order (binary formats first, ``csv`` the fallback last)
READERS: dict[str, Reader] = {}


def register_reader(reader: Reader) -> None:
    """Add (or replace) a format. Binary formats are detected before text ones, ``csv`` last."""
    READERS[reader.name] = reader
    order = sorted(READERS.values(), key=lambda r: (not r.binary, r.name == "csv"))
    READERS.clear()
    READERS.update((r.name, r) for r in order)


def input_formats() -> tuple[str, ...]:
    """``auto`` and every registered format name."""
    return ("auto", *READERS)


_NC_MAGIC = (b"CDF\x01", b"CDF\x02", b"CDF\x05", b"\x89HDF")


def _read_netcdf(path: Path, data: bytes | None, o: ReadOptions) -> Iterator[ReadResult]:
    from wxops.weather.readers.forecast_archive import open_forecast_archive
    from wxops.weather.readers.netcdf import iter_netcdf

    # a forecast archive (issues x leads [x members]) gives one forecast series per issue/member
    gen = open_forecast_archive(
        path, mapping=o.mapping, lat=o.lat, lon=o.lon, max_distance_km=o.max_distance_km
    )
    if gen is None:
        gen = iter_netcdf(
            path,
            mapping=o.mapping,
            lat=o.lat,
            lon=o.lon,
            all_points=o.all_points,
            tz=o.tz,
            max_distance_km=o.max_distance_km,
        )
    first = next(gen, None)  # fail now (bad variables, no point), not half-way through a consumer
    if first is None:
        raise InputError(f"{path}: no grid point holds data (all values missing)")
    yield first
    yield from gen


def _is_ndbc(path: Path, head: list[str]) -> bool:
    from wxops.weather.readers.ndbc import is_ndbc_header

    first = next((line for line in head if line.strip()), "")
    return is_ndbc_header(first)


def _read_ndbc(path: Path, data: bytes | None, o: ReadOptions) -> Iterator[ReadResult]:
    from wxops.weather.readers.ndbc import read_ndbc_file

    result = read_ndbc_file(path, data, mapping=o.mapping, tz=o.tz)
    del data  # parsed: the text goes before the consumer stores the rows (bounded memory)
    yield result


def _read_csv(path: Path, data: bytes | None, o: ReadOptions) -> Iterator[ReadResult]:
    from wxops.weather.readers.csv_reader import read_csv_file

    result = read_csv_file(path, data, mapping=o.mapping, time_format=o.time_format, tz=o.tz)
    del data  # parsed: the text goes before the consumer stores the rows (bounded memory)
    yield result


register_reader(
    Reader(
        "netcdf",
        lambda path, head: head[:4] in _NC_MAGIC,
        _read_netcdf,
        binary=True,
        suffixes=(".nc", ".nc4", ".cdf", ".netcdf", ".h5"),
        label="NetCDF",
    )
)


def _read_grib(path: Path, data: bytes | None, o: ReadOptions) -> Iterator[ReadResult]:
    from wxops.weather.readers.grib import iter_grib

    gen = iter_grib(
        path, mapping=o.mapping, lat=o.lat, lon=o.lon, max_distance_km=o.max_distance_km
    )
    first = next(gen, None)
    if first is None:
        raise InputError(f"{path}: no GRIB message holds data at a sea point")
    yield first
    yield from gen


register_reader(
    Reader(
        "grib",
        lambda path, head: head[:4] == b"GRIB",
        _read_grib,
        binary=True,
        suffixes=(".grib", ".grib2", ".grb", ".grb2"),
        label="GRIB",
    )
)
register_reader(Reader("ndbc", _is_ndbc, _read_ndbc, label="NDBC stdmet"))


def _is_coops(path: Path, head: list[str]) -> bool:
    from wxops.weather.readers.coops import is_coops_header

    first = next((line for line in head if line.strip()), "")
    return is_coops_header(first)


def _read_coops(path: Path, data: bytes | None, o: ReadOptions) -> Iterator[ReadResult]:
    from wxops.weather.readers.coops import read_coops_file

    yield read_coops_file(path, data or b"", tz=o.tz)


register_reader(Reader("coops", _is_coops, _read_coops, label="NOAA CO-OPS"))
register_reader(Reader("csv", lambda path, head: True, _read_csv, label="csv"))

#: kept for callers that list the choices; :func:`input_formats` sees later registrations too
FORMATS = input_formats()


def _sniff(path: Path) -> tuple[str, bytes | None]:
    """(format, text bytes or None for a binary format)."""
    from wxops.weather.readers.text import encoding_of, head_lines, load_bytes

    source = str(path)
    if not path.exists():
        raise InputError(f"{source}: no such file")
    if path.is_dir():
        raise InputError(f"{source}: is a directory, not a file")
    if not path.is_file():
        raise InputError(f"{source}: not a regular file")
    try:
        with open(path, "rb") as f:
            magic = f.read(4096)
    except OSError as exc:
        raise InputError(f"{source}: cannot read: {exc.strerror or type(exc).__name__}") from None
    binary = [r for r in READERS.values() if r.binary]
    for r in binary:
        if r.detect is not None and r.detect(path, magic):
            return r.name, None
    for r in binary:
        if path.suffix.lower() in r.suffixes:
            if not magic:
                raise InputError(f"{source}: empty file")
            raise InputError(
                f"{source}: not a {r.title} file (no {r.title} signature) although named "
                f"{path.suffix}"
            )
    raw = load_bytes(path)
    if raw[:4] in _NC_MAGIC:
        raise InputError(f"{source}: gzip-compressed NetCDF: decompress it first (gunzip)")
    if not raw.strip():
        raise InputError(f"{source}: empty file")
    if b"\x00" in raw[:4096]:
        raise InputError(f"{source}: unknown binary format (not text, not NetCDF)")
    head = head_lines(raw, encoding_of(raw), 5)
    for r in READERS.values():
        if not r.binary and r.detect is not None and r.detect(path, head):
            return r.name, raw
    return "csv", raw  # pragma: no cover - csv detects everything


def detect_format(path: str | Path) -> str:
    """The registered format of a file (InputError when missing, empty or binary of no known format)."""
    return _sniff(Path(path))[0]


def iter_read(
    path: str | Path,
    *,
    format: str = "auto",
    mapping: dict[str, str] | None = None,
    time_format: str | None = None,
    lat: float | None = None,
    lon: float | None = None,
    all_points: bool = False,
    tz: str | None = None,
    max_distance_km: float | None = None,
) -> Iterator[ReadResult]:
    """Read a file lazily: one :class:`ReadResult` per series (grid point with ``all_points``).

    Parameters
    ----------
    path : the file.
    format : ``auto`` or a registered format (``csv``, ``netcdf``, ``ndbc``, ...).
    mapping : canonical name (or ``time``, ``issued``, ``wind_u``/``wind_v``,
        ``current_u``/``current_v``) -> source column or variable; wins over aliases.
    time_format : strftime format of the CSV time column (``%Y-%m-%d-%H``).
    lat, lon : NetCDF grid: take the nearest sea point [deg].
    all_points : NetCDF grid: every sea point, read in blocks (bounded memory).
    tz : time zone of naive timestamps (``UTC`` default, ``+01:00``, ``Europe/Oslo``).
    max_distance_km : grids: farthest the nearest sea point may be from ``lat``/``lon`` [km];
        default one grid cell's diagonal there (:mod:`wxops.weather.readers.gridpoint`).

    The file is checked (existence, format) and its first series read when this is
    called; the rest are read as the iterator is consumed.
    """
    path = Path(path)
    if format not in READERS and format != "auto":
        raise InputError(
            f"{path}: unknown input format {format!r}: one of {', '.join(input_formats())}"
        )
    detected, raw = _guarded(path, lambda: _sniff(path))
    fmt = detected if format == "auto" else format
    reader = READERS[fmt]
    if fmt != detected and READERS[detected].binary:
        raise InputError(
            f"{path}: is a {READERS[detected].title} file, not {fmt}: use --input-format "
            f"{detected} or auto"
        )
    if reader.binary and fmt != detected:
        raise InputError(f"{path}: not a {reader.title} file (no {reader.title} signature)")
    options = ReadOptions(
        mapping=mapping,
        time_format=time_format,
        lat=lat,
        lon=lon,
        all_points=all_points,
        tz=tz,
        max_distance_km=max_distance_km,
    )
    gen = reader.read(path, raw, options)
    first = _guarded(path, lambda: next(gen, None))
    return _guarded_iter(path, first, gen)


def _guarded(path: Path, call: Callable[[], Any]) -> Any:
    """Run one reading step; an exception that is not a WxopsError becomes an InputError naming the file.

    The step runs with the file libraries' logging, warnings and C-level stderr sent to the log
    (:func:`wxops.weather.readers.quiet.quiet_libraries`): the user sees our one error line only.
    """
    from wxops.weather.readers.quiet import quiet_libraries

    try:
        with quiet_libraries():
            return call()
    except WxopsError:
        raise
    except MemoryError:
        raise InputError(f"{path}: too large to read into memory") from None
    except Exception as exc:  # the boundary: whatever pandas/numpy/xarray raise on odd input
        raise InputError(
            f"{path}: cannot read this file ({type(exc).__name__} from the "
            f"{type(exc).__module__.split('.')[0]} library); run with --debug for the details"
        ) from exc


def _guarded_iter(
    path: Path, first: ReadResult | None, rest: Iterator[ReadResult]
) -> Iterator[ReadResult]:
    if first is None:
        return
    yield first
    while True:
        item = _guarded(path, lambda: next(rest, None))
        if item is None:
            return
        yield item


def read_file(path: str | Path, **kwargs) -> list[ReadResult]:
    """Read a whole file into a list of :class:`ReadResult` (see :func:`iter_read` for the options)."""
    return list(iter_read(path, **kwargs))


def __getattr__(name: str) -> Any:
    # ``from wxops.weather.readers import ReadResult`` still works; it loads pandas on first use.
    if name == "ReadResult":
        from wxops.weather.readers.common import ReadResult

        return ReadResult
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
