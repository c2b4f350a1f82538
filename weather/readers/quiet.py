"""Keep the file libraries' own output off the user's terminal (docs/reliability.md, "The error contract").

The libraries under the readers talk on their own: cfgrib logs ``skipping corrupted Message``
with a ``PrematureEndOfFileError`` traceback, ecCodes' C library prints ``ECCODES ERROR ...``
straight onto file descriptor 2, xarray, netCDF4 and h5netcdf issue Python warnings. A damaged
file must give our one ``error: ...`` line and nothing before it, so every reading step
(:func:`wxops.weather.readers._guarded`) runs inside :func:`quiet_libraries`:

- the loggers of those libraries get a :class:`logging.NullHandler` (Python's "last resort"
  handler, which writes a record to stderr when no handler exists, is never used); their
  records still propagate to the root logger, so an application that configures logging (the
  service's log) keeps them;
- Python warnings raised inside the step are recorded and logged at DEBUG on
  ``wxops.weather.readers`` (wxops' own :class:`~wxops.weather.errors.WxopsWarning` is issued
  again, unchanged);
- what C code writes to file descriptor 2 during the step goes to a temporary file and is
  logged at DEBUG on ``wxops.weather.readers`` (``--debug`` and the service's log show it).
"""

from __future__ import annotations

import atexit
import logging
import os
import sys
import tempfile
import warnings
from collections.abc import Iterator
from contextlib import contextmanager

from wxops.weather.errors import WxopsWarning

__all__ = ["LIBRARY_LOGGERS", "LOG", "quiet_libraries"]

#: the loggers of the libraries the readers call (each gets a NullHandler)
LIBRARY_LOGGERS = ("cfgrib", "eccodes", "gribapi", "xarray", "netCDF4", "h5netcdf", "h5py")
LOG = logging.getLogger("wxops.weather.readers")
LOG.addHandler(logging.NullHandler())


def _silence_loggers() -> None:
    for name in LIBRARY_LOGGERS:
        logger = logging.getLogger(name)
        if not any(isinstance(h, logging.NullHandler) for h in logger.handlers):
            logger.addHandler(logging.NullHandler())


_SINK: list = []  # one temporary file per process receives fd 2 during the steps


def _sink():
    if not _SINK:
        # unbuffered: tell() is the descriptor's; kept open for the process (one per process)
        _SINK.append(tempfile.TemporaryFile(buffering=0))  # noqa: SIM115
        atexit.register(_SINK[0].close)
    return _SINK[0]


@contextmanager
def _fd2_to_log() -> Iterator[None]:
    """Send what is written to file descriptor 2 meanwhile (C libraries) to the log."""
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):  # no fd 2 (embedded interpreter): nothing to do
        yield
        return
    sink = _sink()
    os.dup2(sink.fileno(), 2)
    try:
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        if sink.tell():
            sink.seek(0)
            text = sink.read(64 * 1024).decode("utf-8", errors="replace").strip()
            sink.seek(0)
            sink.truncate()
            if text:
                LOG.debug("library output on stderr: %s", text)


@contextmanager
def quiet_libraries() -> Iterator[None]:
    """Run a reading step with the libraries' logging, warnings and C stderr sent to the log."""
    _silence_loggers()
    with warnings.catch_warnings(record=True) as caught, _fd2_to_log():
        warnings.simplefilter("always")
        yield
    for w in caught:
        if issubclass(w.category, WxopsWarning):  # ours: the caller decides what to do with it
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
        else:
            LOG.debug("%s: %s", w.category.__name__, w.message)
