"""weather: metocean series in a DuckDB store, and the statistics of DNV-RP-H103 Section 8.

The store (:class:`Store`) is the only way other packages read data::

    from wxops.weather import Store
    store = Store("wxops.duckdb")
    df = store.series("field", variables=["hs", "tp"])      # pandas, UTC index
    ds = store.dataset("field")                              # xarray, CF attributes

Files get in through :func:`ingest_files` (CSV, NetCDF, NDBC; see ``wxops.weather.readers``).
"""

from __future__ import annotations

from typing import Any

from wxops.weather.errors import (
    ConfigError,
    ConflictError,
    DataError,
    InputError,
    StoreError,
    StoreLockedError,
    WxopsError,
    WxopsWarning,
)

__all__ = [
    "Store",
    "ingest_files",
    "site_info",
    "persistence_table",
    "window_table",
    "return_levels",
    "fit_extremes",
    "parse_criterion",
    "CANONICAL",
    "VARIABLES",
    "WxopsError",
    "InputError",
    "DataError",
    "ConfigError",
    "StoreError",
    "StoreLockedError",
    "ConflictError",
    "WxopsWarning",
]


_LAZY = {
    "Store": "wxops.weather.store",
    "CANONICAL": "wxops.weather.variables",
    "VARIABLES": "wxops.weather.variables",
    "ingest_files": "wxops.weather.ingest",
    "site_info": "wxops.weather.info",
    "persistence_table": "wxops.weather.persistence",
    "window_table": "wxops.weather.windows",
    "return_levels": "wxops.weather.extremes.analysis",
    "fit_extremes": "wxops.weather.extremes.analysis",
    "parse_criterion": "wxops.weather.criteria",
}


def __getattr__(name: str) -> Any:
    # Readers and statistics pull in xarray/scipy; load them on first use only.
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(name)
