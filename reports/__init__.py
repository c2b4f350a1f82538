"""reports: the operability scatter-diagram report, the campaign report and the go/no-go page.

Reports compute nothing of their own beyond layout: each section calls the
public functions of ``weather``, ``operability`` and ``activities`` and
renders the DataFrames/dataclasses they return.

* :func:`wxops.reports.build.build_report` (store, site, REPORT.toml) -> :class:`wxops.reports.model.Report`
  with ``.html()``, ``.pdf()``, ``.excel()``, ``.csv()`` and ``.to_html(path)`` etc.
* :mod:`wxops.reports.config` - REPORT.toml validation (every problem, dotted paths).
* :mod:`wxops.reports.sections` - data, climate, scatter, persistence, campaign, gonogo.
* :func:`wxops.reports.sections.gonogo.render_gonogo_page` - the stand-alone go/no-go page.
* :mod:`wxops.reports.style` - the one deterministic, print-friendly matplotlib style.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "FigureItem",
    "Report",
    "Section",
    "Table",
    "build_report",
    "load_config",
    "render_gonogo_page",
]


def __getattr__(name: str) -> Any:
    # Lazy: importing ``reports`` does not pull in matplotlib or the analysis packages.
    if name == "build_report":
        from wxops.reports.build import build_report

        return build_report
    if name == "load_config":
        from wxops.reports.config import load_config

        return load_config
    if name == "render_gonogo_page":
        from wxops.reports.sections.gonogo import render_gonogo_page

        return render_gonogo_page
    if name in ("Report", "Section", "Table", "FigureItem"):
        from wxops.reports import model

        return getattr(model, name)
    raise AttributeError(name)
