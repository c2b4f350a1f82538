"""wxops: weather windows and operability for offshore marine operations (DNV-RP-H103 Section 8).

The one installed import name. The public API is listed in ``__all__`` and loaded on first use,
so ``import wxops`` (and ``wxops --version``) stays fast::

    import wxops
    site = wxops.open("wxops.duckdb").site("nora10")
    site.windows(hs=[2.0], durations_h=[24], by="month").plot.heatmap()

Subpackages: :mod:`wxops.weather` (store, readers, statistics), :mod:`wxops.operability`
(spectra, limiting-Hs tables, scatter diagrams), :mod:`wxops.activities` (networks, simulation,
go/no-go), :mod:`wxops.reports` (HTML/PDF/Excel); the CLI lives in :mod:`wxops.cli`.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.2.0.dev0"

__all__ = [
    "__version__",
    # notebook API
    "open",
    "Study",
    "Site",
    "Result",
    # store and ingest
    "Store",
    "ingest_files",
    "site_info",
    # statistics (RP-H103 8.2, 8.5)
    "parse_criterion",
    "persistence_table",
    "window_table",
    "return_levels",
    # operability (Tables 8-1, 8-2)
    "LimitTable",
    "load_limit_table",
    "operability_series",
    # activities (8.5.3)
    "load_network",
    "simulate",
    "summarise",
    # errors
    "WxopsError",
    "InputError",
    "DataError",
    "ConfigError",
    "StoreError",
    "WxopsWarning",
]

_LAZY = {
    "open": "wxops.api",
    "Study": "wxops.api",
    "Site": "wxops.api",
    "Result": "wxops.api",
    "Store": "wxops.weather.store",
    "ingest_files": "wxops.weather.ingest",
    "site_info": "wxops.weather.info",
    "parse_criterion": "wxops.weather.criteria",
    "persistence_table": "wxops.weather.persistence",
    "window_table": "wxops.weather.windows",
    "return_levels": "wxops.weather.extremes.analysis",
    "LimitTable": "wxops.operability.limits",
    "load_limit_table": "wxops.operability.limits",
    "operability_series": "wxops.operability.operability",
    "load_network": "wxops.activities.network",
    "simulate": "wxops.activities.simulate",
    "summarise": "wxops.activities.aggregate",
    "WxopsError": "wxops.weather.errors",
    "InputError": "wxops.weather.errors",
    "DataError": "wxops.weather.errors",
    "ConfigError": "wxops.weather.errors",
    "StoreError": "wxops.weather.errors",
    "WxopsWarning": "wxops.weather.errors",
}


def __getattr__(name: str) -> Any:
    # pandas, duckdb and scipy load on first use of the API, not on `import wxops`.
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'wxops' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
