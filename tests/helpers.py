"""Plain helpers shared by the tests: a regular series builder, the plain-loop gap filler and a
store holding the bundled series.

The gap filler is the step-by-step oracle of docs/methods.md 1.3 that the vectorised
``wxops.weather.gaps`` (used by events, windows and the simulation) is tested against.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

#: the month periods as the commands name them, spelled out here (not the library's list)
MONTH_ABBR = ["Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"]


def peak_rss_mb() -> float:
    """This process's own peak resident memory [MB]: ``VmHWM`` of /proc/self/status.

    Not ``getrusage(RUSAGE_SELF).ru_maxrss``: Linux carries the parent's peak across fork/vfork +
    exec, so a child started by a 1 GB pytest worker would report at least 1 GB. Children that
    measure themselves import this (``sys.path.insert(0, "tests")``).
    """
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024  # kB
    raise OSError("no VmHWM in /proc/self/status (Linux only)")


def series(hs, step_h: float = 1.0, start: str = "2000-01-01", **other) -> pd.DataFrame:
    """A regular UTC series of ``hs`` (and any other canonical columns) at ``step_h`` hours."""
    idx = pd.date_range(
        start, periods=len(hs), freq=pd.Timedelta(hours=step_h), tz="UTC", name="time"
    )
    df = pd.DataFrame(
        {
            "hs": np.asarray(hs, dtype=float),
            **{k: np.asarray(v, dtype=float) for k, v in other.items()},
        },
        index=idx,
    )
    df.attrs["step_h"] = step_h
    return df


def ingest_bundled(store, sites: tuple[str, ...] = ()) -> None:
    """Ingest the bundled series into an open ``store`` as ``wxops demo`` does.

    Parameters
    ----------
    store : wxops.weather.store.Store
        An open, writable store.
    sites : tuple of str
        The bundled sites to ingest (``"nora10"``, ``"ndbc44007"``); empty: all of them.
    """
    from wxops.bundled import BUNDLED

    for b in BUNDLED:
        if not sites or b.site in sites:
            b.ingest(store)


def bundled_store(path: Path, *sites: str) -> Path:
    """A new store at ``path`` holding the bundled series (all, or ``sites``), closed; returns ``path``."""
    from wxops.weather.store import Store

    store = Store(path)
    try:
        ingest_bundled(store, sites)
    finally:
        store.close()
    return path


def write_input(folder: Path, text: str, name: str = "f.csv", newline: str = "\n") -> Path:
    """``text`` written to ``folder / name`` as UTF-8 bytes, each line end as ``newline``."""
    p = folder / name
    p.write_bytes(text.replace("\n", newline).encode())
    return p


def read_one(path: Path, **kw):
    """The one result of ``read_file(path, **kw)`` (a file of one series)."""
    from wxops.weather.readers import read_file

    [r] = read_file(path, **kw)
    return r


def utc(*stamps: str) -> pd.DatetimeIndex:
    """Naive time stamps as a UTC index."""
    return pd.DatetimeIndex(list(stamps)).tz_localize("UTC")


def ref_fill(values, max_steps: int) -> list[float]:
    """docs/methods.md 1.3 with a plain loop: interior NaN runs of at most ``max_steps`` steps, filled linearly."""
    v = list(values)
    n = len(v)
    i = 0
    while i < n:
        if math.isnan(v[i]):
            j = i
            while j < n and math.isnan(v[j]):
                j += 1
            i0, i1 = i - 1, j  # valid neighbours (if inside)
            if i0 >= 0 and i1 < n and j - i <= max_steps:
                y0, y1 = v[i0], v[i1]
                for k in range(i, j):
                    v[k] = y0 + (y1 - y0) * (k - i0) / (i1 - i0)
            i = j
        else:
            i += 1
    return v


# the columns of the NORA10 test file (real data: nora10/NORA_test.txt, 3-hourly, 4 header lines)
NORA_NAMES = [
    "year",
    "month",
    "day",
    "hour",
    "mslp",
    "t2m",
    "rh2m",
    "rr",
    "wind_speed",
    "w50",
    "w80",
    "w100",
    "w150",
    "wind_dir",
    "d100",
    "d150",
    "hs",
    "tp",
    "tm01",
    "dirp",
    "wave_dir",
    "wshs",
    "wstp",
    "wsdirp",
    "swhs",
    "swtp",
    "swdirp",
]


def nora10_hs(path) -> pd.DataFrame:
    """The NORA10 test file's Hs as a UTC series, read with pandas alone (not wxops' reader).

    An independent read for peer comparisons (pyextremes, metocean-stats), so the
    project's reader is not part of the oracle.
    """
    d = pd.read_csv(path, sep=r"\s+", skiprows=4, header=None, names=NORA_NAMES)
    t = pd.to_datetime(d[["year", "month", "day", "hour"]])
    return pd.DataFrame(
        {"hs": d["hs"].to_numpy(float)}, index=pd.DatetimeIndex(t, name="time").tz_localize("UTC")
    )
