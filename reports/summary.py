"""The one-page summary in front of a report: site, data basis and the headline numbers.

It renders what the sections found (their ``Section.results``), so it is built after
them; each headline links to the table it comes from (HTML anchors). The data basis
(span, step, % missing, segments) is :func:`wxops.weather.events.prepare`'s record
basis for Hs, the same one the persistence and window statistics state.
"""

from __future__ import annotations

from typing import Any

import pandas as pd

from wxops.reports.cells import count_text, latlon_text
from wxops.reports.model import Section, Table

__all__ = ["data_basis", "summary_section"]


def data_basis(
    series: pd.DataFrame, info: dict[str, Any], *, max_gap_h: float = 6.0
) -> dict[str, Any]:
    """Span, step, % missing, % filled, segments of the Hs record (docs/methods.md 1.3)."""
    from wxops.weather.events import prepare

    var = "hs" if "hs" in series.columns else next(iter(series.columns))
    b = prepare(series, f"{var} < 1e12", max_gap_h=max_gap_h).basis
    n = max(int(b["n_samples"]), 1)
    return {
        "variable": var,
        "start": b["start"],
        "end": b["end"],
        "step_h": float(b["step_h"]),
        "years": float(b["record_years"]),
        "missing_pct": float(b["missing_pct"]),
        "filled_pct": 100.0 * b["filled_steps"] / n,
        "n_segments": int(b["n_segments"]),
        "max_gap_h": max_gap_h,
        "usable_pct": 100.0 * b["data_years"] / max(b["record_years"], 1e-12),
    }


def summary_section(
    sections: list[Section], site: str, info: dict[str, Any], basis: dict[str, Any]
) -> Section:
    """The summary section: a data-basis table and a headline table, each row linked.

    The ``link`` column holds the in-page anchor of the table each number comes from;
    the HTML writer turns it into a link (the PDF and the workbook show the section name).
    """
    s = Section("summary", "Summary")
    what = info["kind"] if info["dataset"] == info["kind"] else f"{info['kind']} {info['dataset']}"
    s.text.append(
        f"Site {site} ({what}"
        + (f", {info['provider']}" if info.get("provider") else "")
        + (
            f", {latlon_text(info['lat'], info['lon'])}"
            if info.get("lat") is not None and info.get("lon") is not None
            else ""
        )
        + ")."
    )
    rows = [
        (
            "span",
            (
                f"{basis['start']:%Y-%m-%d %H:%M} to {basis['end']:%Y-%m-%d %H:%M} UTC "
                f"({basis['years']:.1f} years)"
            ),
            "sec-data",
        ),
        ("time step", f"{basis['step_h']:g} h", "sec-data"),
        (f"{basis['variable']} missing", f"{basis['missing_pct']:.1f} % of the steps", "sec-data"),
        (
            "filled",
            (
                f"{basis['filled_pct']:.1f} % of the steps (gaps up to "
                f"{basis['max_gap_h']:g} h, linear)"
            ),
            "sec-data",
        ),
        ("usable", f"{basis['usable_pct']:.1f} % = present + filled", "sec-data"),
        ("segments", f"{count_text(basis['n_segments'], 'run')} of usable steps", "sec-data"),
    ]
    s.tables.append(
        Table(
            "data_basis",
            "Data basis",
            pd.DataFrame([{"item": a, "value": b, "link": c} for a, b, c in rows]).set_index(
                "item"
            ),
            link_column="link",
        )
    )
    head: list[dict[str, Any]] = []
    by_key = {sec.key: sec for sec in sections}
    for r in by_key.get("campaign", Section("", "")).results.get("best_start", []):
        head.append(
            {
                "headline": f"best start {r['by']}, {r['network']}",
                # hours, as the campaign tables it comes from
                "value": f"{r['period']}: P50 {r['p50_h']:,.0f} h, P90 {r['p90_h']:,.0f} h",
                "link": r["anchor"],
            }
        )
    for r in by_key.get("scatter", Section("", "")).results.get("operability_year", []):
        head.append(
            {
                "headline": f"operability for the year, {r['limit']}",
                "value": f"{r['operability_pct']:.1f} % of the time",
                "link": r["anchor"],
            }
        )
    for r in by_key.get("persistence", Section("", "")).results.get("wait_24h", []):
        head.append(
            {
                "headline": f"24 h window, P90 wait, {r['criterion']}",
                "value": f"worst {r['worst_month']} {r['worst_p90_h']:.0f} h, "
                f"best {r['best_month']} {r['best_p90_h']:.0f} h",
                "link": r["anchor"],
            }
        )
    if head:
        s.tables.append(
            Table(
                "headlines",
                "Headline numbers",
                pd.DataFrame(head).set_index("headline"),
                link_column="link",
                note="Each row links to the table it comes from.",
            )
        )
    else:
        s.text.append(
            "No campaign, scatter or persistence section configured: no headline numbers."
        )
    return s
