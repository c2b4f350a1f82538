"""The one registry of report sections: every section module declares its :class:`SectionSpec`.

Adding a section is one new module in ``reports/sections/`` that defines

* its options as a pydantic model (a :class:`wxops.weather.validation.Schema` subclass: field
  names, types, defaults, choice lists and cross-field checks of its REPORT.toml table),
* ``SPEC = SectionSpec(name=..., title=..., order=..., options=TheModel, ...)`` (files to
  load, the variables it needs), and
* ``build(ctx, cfg) -> Section``: what it shows.

Nothing else is edited: :mod:`wxops.reports.config` validates the section's table with the
model through :func:`wxops.weather.validation.validate` (the same "N problems in report
config FILE:" and ``dotted.path: message`` lines as every other configuration file),
:mod:`wxops.reports.build` titles and builds it, the default report order is ``SPEC.order``.
Modules are found by name (``pkgutil``) the first time the registry is asked, so a
section's heavy imports stay inside its ``build``.

Field types: ``str``, ``bool``, :data:`~wxops.weather.validation.FiniteFloat`,
:data:`~wxops.weather.validation.PositiveFloat`,
:data:`~wxops.weather.validation.NonNegativeFloat`,
:data:`~wxops.weather.validation.ConfigPath` (relative to the config file, must exist) and
lists of those; a choice is ``choice(CHOICES)`` (:func:`wxops.weather.validation.choice`) with the tuple
of :mod:`wxops.weather.choices`, so the CLI and the report config offer the same words. A
field without a default is required (its ``Field(description=...)`` is said when missing).
Checks across options are a classmethod ``cross_check(values) -> [(subpath, message)]`` of the
model: the config runs it on every table, valid or not (on the values as given where the
table has problems), so a file lists every problem at once, as the network's cycle check
does through :class:`~wxops.weather.validation.Problems`.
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
    options : the section's options model (a ``Schema`` subclass); None: no options.
    files : option -> ``"module:function"`` loading each listed path (errors reported with
        the option's dotted path; the parsed object is in ``ctx.extra["loaded"][str(path)]``).
    needs : ``(section_config, report_config) -> [[var, alternative...], ...]``: variables
        the site must have (one of each group).
    min_steps : the fewest time steps of the site's series the section can work on (2 for
        the statistics: a step and a run need two; 1 for the data summary; 0 for the sections
        that read forecasts or a grid result instead); fewer is a site problem of the section.
    """

    name: str
    title: str
    order: float
    options: type[Any] | None = None
    files: dict[str, str] = field(default_factory=dict)
    needs: Callable[[Any, Any], list[list[str]]] | None = None
    min_steps: int = 2
    module: str = ""  # filled in by the registry: the module holding ``build``

    def builder(self) -> Callable:
        return importlib.import_module(self.module).build

    def fields(self) -> list[str]:
        """The option names, in the model's order."""
        return list(self.options.model_fields) if self.options is not None else []

    def defaults(self) -> dict[str, Any]:
        """Option -> default (None for a required option or one without a default)."""
        if self.options is None:
            return {}
        out: dict[str, Any] = {}
        for name, f in self.options.model_fields.items():
            out[name] = None if f.is_required() else f.get_default(call_default_factory=True)
        return out

    @property
    def choices(self) -> dict[str, tuple[str, ...]]:
        """Option -> allowed words (the ``OneOf`` checks of the model)."""
        from wxops.weather.validation import OneOf

        out: dict[str, tuple[str, ...]] = {}
        for name, f in (self.options.model_fields if self.options is not None else {}).items():
            for m in _metadata(f):
                if isinstance(getattr(m, "func", None), OneOf):
                    out[name] = m.func.choices
        return out


def _metadata(f: Any) -> list[Any]:
    """The validators of a field, also inside ``X | None``."""
    found = list(f.metadata)
    for arg in getattr(f.annotation, "__args__", ()) or ():
        found += list(getattr(arg, "__metadata__", ()))
    return found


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
