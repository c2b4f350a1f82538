"""NOAA CO-OPS water-level text files (tide gauges of the US National Ocean Service).

Layouts accepted
----------------
- The API's data records as CSV, ``t,v,s[,f,q]`` (time, value, sigma, flags, quality), as
  mirrored from the JSON ``data`` list (``coops_9454460_hourly_height_2005-09.csv``), times
  ISO 8601 (``2005-09-01T01:00:00Z``; naive times are UTC unless ``tz`` says otherwise).
- The API's CSV download (``product=water_level|hourly_height|predictions``): header
  ``Date Time, Water Level, Sigma, ...`` or ``Date Time, Prediction``, times
  ``2005-09-01 01:00`` in the time zone of the request (``GMT`` unless ``tz`` says).

Mapping: ``v`` / ``Water Level`` -> ``water_level``; ``Prediction`` -> ``tide``. The sigma,
flag and quality columns describe the gauge's samples, not the water: they are known, not
stored, and not reported as unmapped (ingest would otherwise suggest ``--map`` for them). Values are metres: CO-OPS files do not state their
units (the request does), so a file downloaded with ``units=english`` must be read with a
``--map`` of its own, or converted first. Blank values (CO-OPS leaves gaps empty) are missing.

Datum: a CO-OPS file does not state its datum either (it is a request parameter: MLLW, MSL,
STND, ...); the reader records ``"datum": "not stated in the file"`` with the variable, and a
tidal fit takes the datum the user states (``wxops tide fit SITE --datum MLLW``).
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np
import pandas as pd

from wxops.weather.errors import InputError
from wxops.weather.readers.common import ReadResult, finish, parse_times
from wxops.weather.readers.text import encoding_of, head_lines

__all__ = ["is_coops_header", "read_coops_file", "DATUM_NOT_STATED"]

#: what a CO-OPS file says of its datum
DATUM_NOT_STATED = "not stated in the file"

_RECORDS = re.compile(r"^\ufeff?\s*t\s*,\s*v\s*,\s*s\s*(,\s*f\s*)?(,\s*q\s*)?,?\s*$", re.I)
_DOWNLOAD = re.compile(r"^\ufeff?\s*date time\s*,\s*(water level|prediction)\s*(,|$)", re.I)

#: header name (normalised) -> canonical variable
_VALUE_COLUMNS = {"v": "water_level", "water level": "water_level", "prediction": "tide"}


def is_coops_header(line: str) -> bool:
    """True for a CO-OPS header line (``t,v,s`` records or the ``Date Time, Water Level`` CSV)."""
    return bool(_RECORDS.match(line) or _DOWNLOAD.match(line))


def read_coops_file(path: Path, raw: bytes, *, tz: str | None = None) -> ReadResult:
    """Read a CO-OPS water-level file (see the module docstring).

    Parameters
    ----------
    path : the file (for messages).
    raw : its decompressed bytes.
    tz : time zone of naive times (default UTC, as CO-OPS' ``GMT``).

    Returns
    -------
    :class:`ReadResult` with ``water_level`` [m] (or ``tide`` [m] for predictions), format
    ``coops``; the variable's entry records ``"datum"``.
    """
    source = str(path)
    enc = encoding_of(raw)
    head = head_lines(raw, enc, 2)
    if not head or not is_coops_header(head[0]):
        raise InputError(
            f"{source}: line 1: not a CO-OPS header (expected 't,v,s' or 'Date Time, Water Level')"
        )
    df = pd.read_csv(
        io.BytesIO(raw),
        dtype=str,
        keep_default_na=False,
        skipinitialspace=True,
        encoding=enc,
        encoding_errors="replace",
    )
    names = [str(c).strip().lstrip("\ufeff") for c in df.columns]
    df.columns = pd.Index(names)
    if df.empty:
        raise InputError(f"{source}: no data rows")
    time_col = names[0]
    value_col = names[1]
    variable = _VALUE_COLUMNS[value_col.lower()]

    def line_of(i: int) -> int:
        return i + 2

    times = parse_times(
        source, df[time_col], time_format=None, tz=tz, line_of=line_of, column=time_col
    )
    text = df[value_col].str.strip()
    values = pd.to_numeric(text.where(text != ""), errors="coerce").to_numpy(dtype=float)
    bad = np.isnan(values) & (text != "").to_numpy()
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"{source}: line {line_of(i)}: column {value_col!r}: not a number")
    frame, _ = finish(source, times, {variable: values}, None)
    return ReadResult(
        frame=frame,
        variables={
            variable: {"source": value_col, "units": None, "datum": DATUM_NOT_STATED},
        },
        ignored=[],  # sigma, flags, quality: known, not stored (see the module's docstring)
        format="coops",
        source=source,
        n_records=len(df),
    )
