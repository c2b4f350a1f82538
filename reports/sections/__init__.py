"""Report sections: each a module with ``SPEC`` and ``build(ctx, section_config) -> Section``.

Adding a section is ONE new module here (see :mod:`wxops.reports.sections.registry`
and ``docs/reports.md``): its ``SPEC`` names it, titles it, orders it and declares its
REPORT.toml options; the config, the build and the CLI read them from the registry.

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
    from wxops.reports.sections.registry import all_specs

    return {n: sp.builder for n, sp in all_specs().items()}
