"""weather: metocean series in a DuckDB store, and the statistics of DNV-RP-H103 Section 8.

The store (:class:`Store`) is the only way other packages read data::

    from weather import Store
    store = Store("wxops.duckdb")
    df = store.series("field", variables=["hs", "tp"])      # pandas, UTC index
    ds = store.dataset("field")                              # xarray, CF attributes

Files get in through :func:`ingest_files` (CSV, NetCDF, NDBC; see ``weather.readers``).
"""

from __future__ import annotations

from typing import Any

from weather.errors import (ConfigError, ConflictError, DataError, InputError, StoreError,
                            StoreLockedError, WxopsError, WxopsWarning)
from weather.store import Store
from weather.variables import CANONICAL, VARIABLES

__all__ = [
    "Store", "ingest_files", "CANONICAL", "VARIABLES",
    "WxopsError", "InputError", "DataError", "ConfigError", "StoreError", "StoreLockedError",
    "ConflictError", "WxopsWarning",
]


def __getattr__(name: str) -> Any:
    # Ingestion pulls in the format readers (xarray, netCDF4); load them on first use only.
    if name == "ingest_files":
        from weather.ingest import ingest_files

        return ingest_files
    raise AttributeError(name)
