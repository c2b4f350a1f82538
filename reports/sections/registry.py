"""The one registry of report sections: every section module declares its :class:`SectionSpec`.

Adding a section is one new module in ``reports/sections/`` that defines

* ``SPEC = SectionSpec(name=..., title=..., order=..., options={...}, ...)``: its REPORT.toml
  table (option types and defaults, choice lists, files to load, required options, the
  variables it needs), and
* ``build(ctx, cfg) -> Section``: what it shows.

Nothing else is edited: :mod:`wxops.reports.config` validates the section's table from
``SPEC``, :mod:`wxops.reports.build` titles and builds it, the default report order is
``SPEC.order``. Modules are found by name (``pkgutil``) the first time the registry is
asked, so a section's heavy imports stay inside its ``build``.

Option types (``options = {"key": (type, default)}``): ``str``, ``bool``, ``num``,
``num>0``, ``num>=0``, ``path`` (relative to the config file, must exist) and
``list[...]`` of those. ``choices = {"key": (...)}`` take the library's own constant
(e.g. :data:`wxops.weather.events.MODES`), so the CLI and the report config offer the
same words.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

__all__ = ["SectionSpec", "all_specs", "spec"]


@dataclass(frozen=True)
class SectionSpec:
    """What the report machinery needs to know about one section.

    Attributes
    ----------
    name : the REPORT.toml table name (``[persistence]``) and the section's anchor.
    title : heading of the section in the report.
    order : position in the default report order (lower first).
    options : option -> (type description, default).
    choices : option -> allowed words.
    files : option -> ``"module:function"`` loading each listed path (errors reported with
        the option's dotted path; the parsed object is in ``ctx.extra["loaded"][str(path)]``).
    required : option -> message when it is missing or empty.
    check : ``(options, problems)``: cross-field checks; append ``"name.key: message"``.
    needs : ``(section_config, report_config) -> [[var, alternative...], ...]``: variables
        the site must have (one of each group).
    """

    name: str
    title: str
    order: float
    options: dict[str, tuple[str, Any]] = field(default_factory=dict)
    choices: dict[str, tuple[str, ...]] = field(default_factory=dict)
    files: dict[str, str] = field(default_factory=dict)
    required: dict[str, str] = field(default_factory=dict)
    check: Callable[[dict[str, Any], list[str]], None] | None = None
    needs: Callable[[Any, Any], list[list[str]]] | None = None
    module: str = ""  # filled in by the registry: the module holding ``build``

    def builder(self) -> Callable:
        return importlib.import_module(self.module).build


_SPECS: dict[str, SectionSpec] | None = None


def all_specs() -> dict[str, SectionSpec]:
    """Every section's spec, in the default report order (name -> spec)."""
    global _SPECS
    if _SPECS is None:
        from wxops.reports import sections as pkg

        found = []
        for m in pkgutil.iter_modules(pkg.__path__):
            if m.name in ("registry", "context") or m.name.startswith("_"):
                continue
            mod = importlib.import_module(f"{pkg.__name__}.{m.name}")
            sp = getattr(mod, "SPEC", None)
            if isinstance(sp, SectionSpec):
                found.append(replace(sp, module=mod.__name__))
        found.sort(key=lambda s: (s.order, s.name))
        _SPECS = {s.name: s for s in found}
    return _SPECS


def spec(name: str) -> SectionSpec:
    """The spec of one section (KeyError naming the known ones)."""
    specs = all_specs()
    if name not in specs:
        raise KeyError(f"unknown report section {name!r} (known: {', '.join(specs)})")
    return specs[name]
