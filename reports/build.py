"""Assemble a report: load the series once, build each configured section, collect failures.

Usage (what ``wxops report`` and ``wxops demo`` call)::

    from wxops.reports.build import build_report
    report = build_report(store, "nora10", "data/examples/report.toml")
    report.to_html("report.html"); report.to_pdf("report.pdf"); report.to_excel("tables.xlsx")

Before anything is rendered the config is validated (:mod:`wxops.reports.config`)
and checked against the site's variables. Without ``keep_going`` every
problem is raised at once as a :class:`ConfigError`; with it, the sections
that can render do, and each failing one shows its error in place.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

from wxops.reports.config import (
    ReportConfig,
    load_config,
    parse_config,
    report_problems,
    site_problems,
)
from wxops.reports.model import Report, Section
from wxops.reports.sections import SectionContext, builders
from wxops.weather.choices import HTML_FIGURES
from wxops.weather.errors import ConfigError, WxopsError

__all__ = ["build_report", "caption_for", "section_title"]


def section_title(name: str) -> str:
    """The heading of a section (its ``SPEC.title``)."""
    from wxops.reports.sections.registry import all_specs

    sp = all_specs().get(name)
    return sp.title if sp is not None else name


def caption_for(info: dict[str, Any]) -> str:
    """'site - kind dataset - start to end (years) - step' line carried by every figure."""
    start, end = (info.get("start") or "")[:10], (info.get("end") or "")[:10]
    # "hindcast nora10", or just "hindcast" when the dataset is named after its kind (the default)
    what = info["kind"] if info["dataset"] == info["kind"] else f"{info['kind']} {info['dataset']}"
    return (
        f"{info['site']} \u00b7 {what} \u00b7 {start} to {end} "
        f"({info.get('years', 0):.1f} y) \u00b7 step {info.get('step_h') or 0:g} h"
    )


def _as_config(config: ReportConfig | str | Path | dict, strict: bool) -> ReportConfig:
    if isinstance(config, ReportConfig):
        return config
    if isinstance(config, dict):
        return parse_config(config, strict=strict)
    return load_config(config, strict=strict)


def _build_sections(
    report: Report,
    cfg: ReportConfig,
    ctx: SectionContext,
    table: dict,
    missing: dict[str, str],
    keep_going: bool,
    on_section: Callable[[str, float], object] | None,
    renderer: Any,
) -> None:
    """Build each configured section into ``report`` (errors in place with ``keep_going``)."""
    for sec in cfg.sections:
        t0 = time.perf_counter()
        if sec.name in missing:
            section = Section(sec.name, section_title(sec.name), error=missing[sec.name])
        else:
            try:
                try:
                    section = table[sec.name]()(ctx, sec)
                except ArithmeticError as exc:  # overflow from finite but huge inputs
                    raise _overflow(sec, exc) from exc
                _refuse_infinite_costs(section, sec)
            except WxopsError as exc:
                if not keep_going:
                    raise
                section = Section(sec.name, section_title(sec.name), error=str(exc))
            except Exception as exc:  # a bug: with keep_going, show it in place, with the trace
                if not keep_going:
                    raise
                section = Section(
                    sec.name,
                    section_title(sec.name),
                    error=f"{type(exc).__name__}: {exc}\n"
                    + "".join(traceback.format_exc(limit=-3)),
                )
        section.title = section.title or section_title(sec.name)
        report.sections.append(section)
        renderer.submit(section.figures)
        if on_section is not None:
            on_section(sec.name, time.perf_counter() - t0)


def _inputs(sec: Any) -> str:
    """The files a section read, as ``section.key[i] (name)``, for a message."""
    from wxops.reports.sections.registry import all_specs

    sp = all_specs().get(sec.name)
    out = []
    for key in sp.files if sp is not None else {}:
        for i, p in enumerate(sec.get(key) or []):
            out.append(f"{sec.name}.{key}[{i}] ({Path(p).name})")
    return ", ".join(out)


def _overflow(sec: Any, exc: ArithmeticError) -> WxopsError:
    """An overflow inside a section's analysis, as an error naming the section and its files."""
    from wxops.weather.errors import DataError

    files = _inputs(sec)
    return DataError(
        f"section {sec.name!r}: a number overflowed ({type(exc).__name__}) in the analysis"
        + (
            f" of {files}: a value in that file is too large (a duration, distance, speed, rate or "
            "count far beyond any real operation)"
            if files
            else ""
        )
    )


def _refuse_infinite_costs(section: Section, sec: Any) -> None:
    """Costs are sums of finite inputs: an infinite one is an overflow, refused naming its file."""
    import numpy as np

    from wxops.weather.errors import DataError

    for t in section.tables:
        frame = getattr(t, "frame", None)
        if frame is None:
            continue
        for col in frame.columns:
            if "cost" not in str(col).lower() or not np.issubdtype(frame[col].dtype, np.number):
                continue
            bad = ~np.isfinite(frame[col].to_numpy(dtype=float)) & frame[col].notna().to_numpy()
            if bad.any():
                files = _inputs(sec)
                raise DataError(
                    f"section {sec.name!r}: table {t.name!r} column {col!r} is infinite: the "
                    f"costs overflow (past 1.8e308)"
                    + (
                        f"; a rate, fuel or mobilisation value of {files} is too large"
                        if files
                        else ""
                    )
                )


def build_report(
    store: Any,
    site: str,
    config: ReportConfig | str | Path | dict,
    *,
    keep_going: bool = False,
    title: str | None = None,
    on_section: Callable[[str, float], object] | None = None,
    render: tuple[str, ...] = (),
    html_figures: str = "png",
) -> Report:
    """Build the report of ``site`` for ``config`` (a ReportConfig, a REPORT.toml path or a dict).

    Parameters
    ----------
    store : an open :class:`weather.Store`.
    keep_going : render the other sections when one fails (its error shown in place).
    on_section : called with (section name, seconds) after each section (progress output);
        what it returns is ignored.
    render : outputs to draw the figures for while the next sections are built
        (``"html"``, ``"pdf"``; :mod:`wxops.reports.render`); the default draws them when
        a writer first asks.
    html_figures : the HTML's figures: ``"png"``, the PDF's 150 dpi raster (each figure is
        drawn once for both outputs), or ``"svg"``, inline vector drawings (sharp at any
        zoom, a second drawing of every figure: the report takes about 40 % longer).

    Raises
    ------
    ConfigError : config problems (unknown section, missing limit table/network/
        operation, bad option) or a site without the variables a section needs, every
        problem listed; with ``keep_going`` they are shown in place instead (a config
        with no valid section at all, or a file that is not TOML, still raises).
    """
    from wxops.weather.info import site_info

    if html_figures not in HTML_FIGURES:
        raise ConfigError(f"html_figures {html_figures!r}: one of {', '.join(HTML_FIGURES)}")
    cfg = _as_config(config, strict=not keep_going)
    if cfg.problems and not keep_going:
        raise report_problems([m for ms in cfg.problems.values() for m in ms], cfg.source).error()
    series = store.series(site, kind=cfg.kind, dataset=cfg.dataset, start=cfg.start, end=cfg.end)
    info = site_info(store, site, kind=cfg.kind, dataset=cfg.dataset)
    ctx = SectionContext(
        store=store,
        site=site,
        series=series,
        info=info,
        caption=caption_for(info),
        base_dir=cfg.source.parent if cfg.source else None,
        extra={"loaded": cfg.loaded, "config": cfg},
    )
    missing = site_problems(cfg, ctx.variables, n_steps=len(series), site=site)
    # with keep_going, config problems of a section are shown in its place
    for name, msgs in cfg.problems.items():
        if name:
            missing[name] = "\n".join(msgs if name not in missing else msgs + [missing[name]])
    if missing and not keep_going:
        where = f"{cfg.source}: " if cfg.source else ""
        raise ConfigError(
            f"{where}site {site!r} lacks what {len(missing)} section(s) need:\n  "
            + "\n  ".join(missing.values())
        )
    report = Report(
        title=title or cfg.title or f"Operability report: {site}",
        site=site,
        caption=ctx.caption,
        meta={"sections": ", ".join(cfg.names())}
        | ({"config": cfg.source.name} if cfg.source else {}),
        html_figures=html_figures,
    )
    from wxops.reports.render import FigureRenderer, formats_for

    renderer = FigureRenderer(formats_for(render, html_figures))
    report.renderer = renderer
    table = builders()
    if cfg.problems.get(""):
        report.sections.append(
            Section("config", "Report configuration", error="\n".join(cfg.problems[""]))
        )
    try:
        _build_sections(report, cfg, ctx, table, missing, keep_going, on_section, renderer)
        if cfg.summary and len(series) < 2:  # no step, no span: nothing to summarise
            for sec in report.sections:
                if sec.key == "data":
                    sec.warnings.append(
                        f"no summary page: the series has {len(series)} time step(s) (at least 2 "
                        "are needed for a span, a step and the statistics)"
                    )
        elif cfg.summary:
            from wxops.reports.summary import data_basis, summary_section

            max_gap = next(
                (float(s.get("max_gap_h", 6.0)) for s in cfg.sections if s.name == "persistence"),
                6.0,
            )
            at = 1 if report.sections and report.sections[0].key == "config" else 0
            report.sections.insert(
                at,
                summary_section(
                    report.sections, site, info, data_basis(series, info, max_gap_h=max_gap)
                ),
            )
    except BaseException:
        renderer.abort()  # no worker left drawing for a report nobody will write
        raise
    return report
