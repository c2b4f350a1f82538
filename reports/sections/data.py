"""Data section: sources and provenance, span, step, coverage per year, QC flags, record length."""

from __future__ import annotations

from functools import partial

import pandas as pd

from wxops.reports.config import SectionConfig
from wxops.reports.model import FigureItem, Section, Table
from wxops.reports.plots.data import coverage_figure, coverage_table
from wxops.reports.sections.context import SectionContext, captured_warnings
from wxops.reports.sections.registry import SectionSpec
from wxops.weather.validation import Schema, VariableName

__all__ = ["SPEC", "build", "gaps_table", "sources_table", "summary_table", "variables_table"]


class DataOptions(Schema):
    """``[data]`` of REPORT.toml: the variables to show (default: every one the site has)."""

    variables: list[VariableName] | None = None


SPEC = SectionSpec(name="data", title="Data", order=10, options=DataOptions, min_steps=1)


def summary_table(info: dict) -> pd.DataFrame:
    """The site summary of :func:`wxops.weather.info.site_info` as a two-column table."""
    keys = [
        ("site", "site"),
        ("dataset", "dataset"),
        ("kind", "kind"),
        ("provider", "provider"),
        ("lat", "latitude"),
        ("lon", "longitude"),
        ("depth_m", "depth [m]"),
        ("start", "first time (UTC)"),
        ("end", "last time (UTC)"),
        ("step_h", "step [h]"),
        ("n_steps", "regular steps in span"),
        ("n_samples", "stored time steps"),
        ("years", "span [years]"),
    ]
    from wxops.reports.cells import latlon_text

    # a position reads 44.567 N 124.229 W, not -124.229 (deg E)
    shown = {"lat": lambda v: latlon_text(v, None), "lon": lambda v: latlon_text(None, v)}
    rows = [
        (label, shown[k](info[k]) if k in shown else info.get(k))
        for k, label in keys
        if info.get(k) is not None
    ]
    return pd.DataFrame(rows, columns=["item", "value"]).astype({"value": object})


def variables_table(info: dict) -> pd.DataFrame:
    """Per variable: units, valid count, missing steps, QC-flagged values, % valid."""
    n = info["n_steps"] or 1
    rows = [
        {
            "variable": v,
            "units": d["units"],
            "valid": d["count"],
            "missing": d["missing"],
            "qc_flagged": d["qc_flagged"],
            "valid_pct": 100.0 * d["count"] / n,
        }
        for v, d in info["variables"].items()
    ]
    return pd.DataFrame(rows)


def sources_table(info: dict) -> pd.DataFrame:
    """Provenance of every ingested file (name, format, sha256, records, span, QC flags)."""
    rows = []
    for s in info["sources"]:
        rows.append(
            {
                "file": s["file"],
                "format": s["format"],
                "sha256": (s["sha256"] or "")[:16],
                "size_bytes": s["size_bytes"],
                "records": s["records"],
                "inserted": s["inserted"],
                "merged": s["merged"],
                "first": s["first"],
                "last": s["last"],
                "variables": ", ".join(
                    f"{k} <- {v.get('source', k)}" for k, v in (s["variables"] or {}).items()
                ),
                "qc_flags": sum((s["qc_flags"] or {}).values()),
                "ingested_at": s["ingested_at"],
            }
        )
    return pd.DataFrame(rows)


def gaps_table(info: dict) -> pd.DataFrame:
    """The largest gaps (runs of absent steps) of the record."""
    return pd.DataFrame(info["gaps"], columns=["after", "before", "missing_steps", "length_h"])


def build(ctx: SectionContext, cfg: SectionConfig) -> Section:
    """The Data section of a report (RP-H103 8.3.4.1 record length, docs/methods.md 1.3 gaps, 3 length)."""
    from wxops.weather.events import HOURS_PER_YEAR
    from wxops.weather.extremes.record import record_length_warning

    info = ctx.info
    frame = ctx.series
    wanted = cfg.get("variables")
    if wanted:
        frame = frame[[v for v in wanted if v in frame.columns]]
    counts = {v: d["count"] for v, d in info["variables"].items()}
    n_valid = counts.get("hs", max(counts.values(), default=0))
    valid_years = n_valid * float(info.get("step_h") or 0.0) / HOURS_PER_YEAR
    with captured_warnings() as cw:
        # Years of valid data (not the span: gaps do not count), as wxops.weather.extremes counts them.
        record_length_warning(valid_years, what=f"the {ctx.site} record")
    cov = coverage_table(frame)
    s = Section("data", "Data")
    s.warnings = cw.messages
    s.text = [
        f"Site {ctx.site}: {info['kind']} dataset {info['dataset']!r}"
        + (f" from {info['provider']}" if info.get("provider") else "")
        + f", {info['start']} to {info['end']} ("
        + (
            f"{info['years']:.1f} years), native step {info['step_h']:g} h"
            if info.get("step_h")
            else "one sample: no span), step unknown"
        )
        + f", {info['n_steps']} regular steps of which {info['n_samples']} stored; "
        f"{valid_years:.1f} years of valid {'hs' if 'hs' in counts else 'data'} (the basis of the "
        "record-length rule of docs/methods.md 3 / RP-H103 8.3.4.1: warn below 20 years, loudly below 5).",
        (
            "Values outside the QC ranges of the variable registry are flagged at ingest and treated "
            "as missing in every analysis; coverage counts a step as valid when all listed variables "
            "are valid."
        ),
    ]
    s.tables = [
        Table("summary", "Record summary", summary_table(info)),
        Table(
            "variables",
            "Variables: valid, missing and QC-flagged values",
            variables_table(info),
            note="missing = regular steps in the span without a valid value (absent or flagged); "
            "valid_pct of the regular steps.",
            floatfmt="{:.2f}",
        ),
        Table(
            "sources",
            "Sources and provenance",
            sources_table(info),
            note="sha256 shortened to 16 hex digits; variables: canonical <- source column.",
        ),
        Table(
            "gaps",
            "Largest gaps",
            gaps_table(info),
            note="Runs of absent time steps, longest first [h]."
            if info["gaps"]
            else "None: every time step of the regular grid is present (gaps within values "
            "show as missing in the table above).",
        ),
        Table(
            "coverage",
            "Coverage per year",
            cov,
            floatfmt="{:.1f}",
            note="coverage_pct: steps with all variables valid / regular steps of the year [%].",
        ),
    ]
    s.figures = [
        FigureItem(
            "coverage",
            "Coverage per year and month",
            partial(coverage_figure, frame, ctx.caption),
            note="pale cells are gaps",
        )
    ]
    return s
