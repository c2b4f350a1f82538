"""Report sections: each a function ``(ctx, section_config) -> Section``.

:class:`SectionContext` carries what every section reads: the store, the
site, its series (loaded once, all variables), the site summary and the
caption (site and data span) that every figure carries.
"""

from __future__ import annotations

from wxops.reports.sections.context import SectionContext

__all__ = ["SectionContext", "builders"]


def builders() -> dict:
    """Section name -> builder function (imported lazily: a section's analysis module
    is only imported when that section is configured)."""
    import importlib

    names = ("data", "climate", "scatter", "persistence", "campaign", "gonogo", "regional")
    return {n: (lambda n=n: importlib.import_module(f"wxops.reports.sections.{n}").build) for n in names}
