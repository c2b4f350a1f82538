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
    "Store", "ingest_files", "site_info", "persistence_table", "window_table", "return_levels",
    "parse_criterion", "CANONICAL", "VARIABLES",
    "WxopsError", "InputError", "DataError", "ConfigError", "StoreError", "StoreLockedError",
    "ConflictError", "WxopsWarning",
]


_LAZY = {
    "ingest_files": "weather.ingest",
    "site_info": "weather.info",
    "persistence_table": "weather.persistence",
    "window_table": "weather.windows",
    "return_levels": "weather.extremes",
    "parse_criterion": "weather.criteria",
}


def __getattr__(name: str) -> Any:
    # Readers and statistics pull in xarray/scipy; load them on first use only.
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(name)
