"""Go/no-go section: the forecast against OP_WF and OP_LIM, the T_R window, decision and reason.

:func:`render_gonogo_page` renders the same content as a stand-alone HTML
page, for the nightly service (``wxops/service/scheduler.py``) to write per decision.
"""

from __future__ import annotations

import html
from typing import Any

import pandas as pd

from wxops.activities.gonogo.analyses import GONOGO
from wxops.reports.cells import count_text
from wxops.reports.config import SectionConfig
from wxops.reports.model import FigureItem, Section, Table
from wxops.reports.plots.gonogo import forecast_figure
from wxops.reports.sections.context import SectionContext
from wxops.reports.sections.registry import SectionSpec
from wxops.weather.validation import Schema, files, param_type

__all__ = ["SPEC", "build", "decision_section", "render_gonogo_page", "render_summary_page"]


#: the times' types are the declared parameters' (wxops.activities.gonogo.analyses): the words
#: of `wxops gonogo --issued/--start/--now` and of Site.gonogo ('latest' or an ISO 8601 time)
_ISSUED = param_type(GONOGO.param("issued"))
_START = param_type(GONOGO.param("start"))
_NOW = param_type(GONOGO.param("now"))
_DATASET = param_type(GONOGO.param("dataset"))  # the section's name for it: forecast_dataset


class GonogoOptions(Schema):
    """``[gonogo]`` of REPORT.toml (docs/reports.md)."""

    operations: files("operation")  # type: ignore[valid-type]
    issued: _ISSUED = GONOGO.param("issued").default  # type: ignore[valid-type]
    start: _START | None = None  # type: ignore[valid-type]
    now: _NOW | None = None  # type: ignore[valid-type]
    forecast_dataset: _DATASET | None = None  # type: ignore[valid-type]
    nrt: bool = True


SPEC = SectionSpec(
    name="gonogo",
    title="Go/no-go",
    order=60,
    options=GonogoOptions,
    files={"operations": "wxops.activities.gonogo.operation:load_operation"},
    min_steps=0,  # reads forecasts / a grid result, not the site series
)


def _iso(t: Any) -> str:
    return "" if t is None or pd.isna(t) else pd.Timestamp(t).strftime("%Y-%m-%d %H:%M UTC")


def _forecast_name(decision) -> str:
    """``forecast 'ens' (ensemble of 10 members)``: the dataset a decision used (docs/methods.md 11)."""
    ds = getattr(decision, "forecast_dataset", None)
    kind = (
        f"ensemble of {count_text(decision.members, 'member')}"
        if decision.members > 1 or decision.p_exceed is not None
        else "deterministic"
    )
    return f"forecast {ds!r} ({kind})" if ds else f"forecast ({kind})"


def _limits_frame(decision) -> pd.DataFrame:
    rows = [
        {
            "parameter": k,
            "op_lim": v.get("op_lim", v.get("min")),
            "alpha": v.get("alpha"),
            "op_wf": v.get("op_wf"),
            "alpha_source": v.get("alpha_source"),
        }
        for k, v in decision.limits.items()
    ]
    return pd.DataFrame(
        rows, columns=["parameter", "op_lim", "alpha", "op_wf", "alpha_source"]
    ).astype({"op_lim": object})


def decision_section(
    decision, forecast: pd.DataFrame, caption: str, *, key: str = "gonogo", title: str | None = None
) -> Section:
    """A Section for one decision (:class:`wxops.activities.gonogo.decision.GoNoGo`) and its forecast."""
    ok = decision.decision == "GO"
    s = Section(key, title or f"Go/no-go: {decision.operation}")
    s.html_extra = (
        f'<p><span class="decision {"go" if ok else "nogo"}">'
        f"{html.escape(decision.decision)}</span></p>"
    )
    s.text = [
        f"Decision: {decision.decision} for {decision.operation} starting {_iso(decision.planned_start)}.",
        f"Reason: {decision.reason}",
        f"T_POP {decision.t_pop_h:g} h, T_R {decision.t_r_h:g} h (window {_iso(decision.planned_start)} "
        f"to {_iso(decision.window_end)}, both ends included); standard {decision.standard}; "
        f"{_forecast_name(decision)} issued {_iso(decision.issued)}"
        + (
            f" ({decision.forecast_age_h:.1f} h before the decision at {_iso(decision.now)})"
            if decision.forecast_age_h is not None
            else ""
        )
        + f", valid to {_iso(decision.forecast_end)}.",
        "Earliest GO start: "
        + (
            _iso(decision.earliest_go)
            if decision.earliest_go is not None
            else "none within the forecast horizon"
        )
        + ".",
    ]
    s.warnings = list(decision.flags)
    s.tables.append(
        Table(
            "limits", "Limits: OP_WF = alpha x OP_LIM", _limits_frame(decision), floatfmt="{:.4g}"
        )
    )
    wins = pd.DataFrame(decision.go_windows, columns=["start", "latest_start", "end", "length_h"])
    s.tables.append(
        Table(
            "go_windows",
            "GO windows within the forecast",
            wins,
            floatfmt="{:.1f}",
            note="first start, latest start that is still GO, and the end of the "
            "latest start's T_R window.",
        )
    )
    if decision.activities:
        acts = pd.DataFrame(
            [
                {
                    k: a.get(k)
                    for k in ("name", "mode", "checked", "start", "t_pop_h", "t_r_h", "window_end")
                }
                for a in decision.activities
            ]
        )
        s.tables.append(Table("activities", "Activities checked in sequence", acts))
    if decision.nrt:
        s.tables.append(
            Table(
                "nrt", "Near-real-time observation against the forecast", pd.DataFrame(decision.nrt)
            )
        )
    s.figures.append(
        FigureItem(
            "forecast",
            f"Forecast against the limits: {decision.operation}",
            forecast_figure(decision, forecast, caption),
            note="shaded: the T_R window of the planned start"
            + (" (each continuous activity's own, in sequence)" if decision.activities else ""),
        )
    )
    return s


def render_gonogo_page(
    decision, forecast_frame: pd.DataFrame, *, site: str | None = None, title: str | None = None
) -> str:
    """The go/no-go page of one decision as a self-contained HTML document (str).

    Parameters
    ----------
    decision : :class:`wxops.activities.gonogo.decision.GoNoGo` from :func:`wxops.activities.gonogo.decision.decide`.
    forecast_frame : the forecast issue it was decided on (valid-time index, canonical columns).
    site : shown in the caption.
    """
    from wxops.reports.html import page, section_html

    fc = forecast_frame
    span = f"{_iso(fc.index.min())} to {_iso(fc.index.max())}" if len(fc) else "empty"
    caption = (
        f"{site + ' · ' if site else ''}{_forecast_name(decision)} issued "
        f"{_iso(decision.issued)} · valid {span}"
    )
    sec = decision_section(decision, fc, caption, title=title)
    try:
        body = (
            f'<header><h1>{html.escape(sec.title)}</h1><p class="meta">{html.escape(caption)}'
            f"</p></header>\n" + section_html(sec, 1)
        )
        return page(sec.title, body)
    finally:
        for f in sec.figures:
            if f.made:
                f.figure.clear()


def build(ctx: SectionContext, cfg: SectionConfig) -> Section:
    """The Go/no-go section: one decision per configured operation (docs/methods.md 7, 11; RP-H103 8.4).

    Each operation is decided on ``forecast_dataset`` of the section, else its own
    ``forecast_dataset``, else the site's only forecast dataset that could serve
    (:func:`wxops.activities.gonogo.store.choose_dataset`: several are refused with their names).
    """
    from wxops.activities.gonogo.decision import decide
    from wxops.activities.gonogo.store import decision_inputs

    inputs: dict = {}  # one fetch per forecast dataset asked for

    def inputs_for(name: str | None):
        if name not in inputs:
            inputs[name] = decision_inputs(
                ctx.store,
                ctx.site,
                issued=cfg.get("issued", "latest"),
                now=cfg.get("now"),
                dataset=name,
                nrt=cfg.get("nrt", True),
                name_with="forecast_dataset in [gonogo] of the report config",
            )
        return inputs[name]

    s = Section("gonogo", "Go/no-go")
    summary = []
    used: list[str] = []
    for path in cfg.get("operations", []):
        op = ctx.extra["loaded"][str(path)]
        inp = inputs_for(cfg.get("forecast_dataset") or op.forecast_dataset)
        fc = inp.forecast
        d = decide(
            op,
            fc,
            start=cfg.get("start"),
            now=inp.now,
            issued=fc.attrs.get("issued"),
            nrt=inp.nrt,
            members=list(inp.members) or None,
            dataset=inp.dataset,
        )
        caption = (
            f"{ctx.site} · {_forecast_name(d)} issued {_iso(inp.issued)} · valid "
            f"{_iso(fc.index.min())} to {_iso(fc.index.max())}"
        )
        line = f"{_forecast_name(d)} issued {_iso(inp.issued)}"
        if line not in used:
            used.append(line)
        sub = decision_section(d, fc, caption)
        summary.append(
            {
                "operation": d.operation,
                "decision": d.decision,
                "planned_start": d.planned_start,
                "t_r_h": d.t_r_h,
                "earliest_go": d.earliest_go,
                "forecast_dataset": d.forecast_dataset,
                "issued": d.issued,
                "rule": d.rule,
                "members": d.members,
                "p_exceed": d.p_exceed,
                "reason": d.reason,
            }
        )
        ok = d.decision == "GO"
        s.html_extra += (
            f'<h3>{html.escape(d.operation)}: <span class="decision '
            f'{"go" if ok else "nogo"}">{html.escape(d.decision)}</span></h3>'
        )
        s.text += sub.text
        s.warnings += sub.warnings
        for t in sub.tables:
            t.name = f"{d.operation}_{t.name}"
            t.title = f"{d.operation}: {t.title}"
        s.tables += sub.tables
        s.figures += sub.figures
    now = next(iter(inputs.values())).now if inputs else None
    s.text.insert(0, f"Decisions as of {_iso(now)} on the {'; '.join(used) or 'forecast'}.")
    s.tables.insert(0, Table("decisions", "Decisions", pd.DataFrame(summary), floatfmt="{:g}"))
    return s


def render_summary_page(d: dict) -> str:
    """A one-page report of a decision that could not be made on a forecast (escaped HTML, no scripts).

    ``d`` is the decision as the service records it (``operation``, ``decision``, ``reason``,
    ``limits``, ``go_windows``, ``flags``, ...). Decisions made on a forecast get
    :func:`render_gonogo_page`, plots included; both go/no-go pages live here, in the report
    layer, so the service renders nothing of its own.
    """

    def e(v: Any) -> str:
        if isinstance(v, float):
            v = f"{v:.4g}"
        return html.escape("" if v is None else str(v))

    color = "#1a7f37" if d["decision"] == "GO" else "#b42318"
    lim = "".join(
        f"<tr><td>{e(k)}</td><td>{e(v.get('op_lim', v.get('min')))}</td><td>{e(v.get('alpha'))}"
        f"</td><td>{e(v.get('op_wf'))}</td></tr>"
        for k, v in d.get("limits", {}).items()
    )
    win = "".join(
        f"<tr><td>{e(w['start'])}</td><td>{e(w['latest_start'])}</td><td>{e(w['end'])}</td>"
        f"<td>{e(w['length_h'])}</td></tr>"
        for w in d.get("go_windows", [])
    )
    flags = "".join(f"<li>{e(f)}</li>" for f in d.get("flags", []))
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{e(d["operation"])}: {e(d["decision"])}</title>
<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:4px 8px}}</style></head><body>
<h1>{e(d["operation"])}: <span style="color:{color}">{e(d["decision"])}</span></h1>
<p><b>Planned start</b> {e(d["planned_start"])} &middot; <b>T_R</b> {e(d["t_r_h"])} h &middot;
<b>forecast</b> {e(d.get("forecast_dataset") or "none")} &middot;
<b>issued</b> {e(d["issued"])} &middot; <b>decided</b> {e(d["now"])} &middot;
<b>standard</b> {e(d["standard"])}</p>
<p><b>Reason:</b> {e(d["reason"])}</p>
<p><b>Earliest GO start:</b> {e(d["earliest_go"] or "none within the forecast")}</p>
<h2>Limits (OP_WF = alpha &times; OP_LIM)</h2>
<table><tr><th>parameter</th><th>OP_LIM</th><th>alpha</th><th>OP_WF</th></tr>{lim}</table>
<h2>GO windows</h2>
<table><tr><th>first start</th><th>latest start</th><th>clear until</th><th>length [h]</th></tr>{win}</table>
{f"<h2>Flags</h2><ul>{flags}</ul>" if flags else ""}
<p style="color:#666">wxops go/no-go (DNV-RP-H103 8.4, DNV-OS-H101 alpha factors)</p>
</body></html>
"""
