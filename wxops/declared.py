"""Every declared analysis (:class:`~wxops.weather.analysis.AnalysisSpec`), by name.

The specs live beside their kernels, one module per layer (:data:`SPEC_MODULES`); this
module finds them (every module-level ``AnalysisSpec``), so a new analysis is its kernel and
its spec: a spec with ``generic = True`` gets its command (``wxops <name> SITE``), its API
method (``Site.<name>()``) and, with ``grid = True``, its grid analysis
(``wxops grid <name>``) from :mod:`wxops.commands.declared`, :class:`wxops.api.site.Site`
and :mod:`wxops.grid.analyses` without another line.
"""

from __future__ import annotations

import importlib
from functools import cache

from wxops.weather.analysis import AnalysisSpec

__all__ = ["SPEC_MODULES", "generic_specs", "specs"]

#: the modules holding the specs, lowest layer first
SPEC_MODULES = (
    "wxops.weather.analyses",
    "wxops.operability.analyses",
    "wxops.activities.analyses",
    "wxops.activities.gonogo.analyses",
)


@cache
def specs() -> dict[str, AnalysisSpec]:
    """Name -> spec of every declared analysis (a name declared twice is an error)."""
    out: dict[str, AnalysisSpec] = {}
    for name in SPEC_MODULES:
        for value in vars(importlib.import_module(name)).values():
            if isinstance(value, AnalysisSpec):
                if value.name in out and out[value.name] is not value:
                    raise RuntimeError(f"analysis {value.name!r} declared twice")
                out[value.name] = value
    return out


def generic_specs() -> list[AnalysisSpec]:
    """The specs whose faces are all derived (no command module of their own)."""
    return [s for s in specs().values() if s.generic]
