"""The per-service index page: every operation of a job, its latest decision and p_exceed, and the
last 14 days of decisions (docs/methods.md 11). Escaped HTML, no scripts, no external resources."""

from __future__ import annotations

import html
import json
import math
from typing import Any

import pandas as pd

from wxops.service.store import ready
from wxops.weather.store import Store
from wxops.weather.timeaxis import utc_naive

__all__ = ["INDEX_DAYS", "recent_decisions", "render_index"]

INDEX_DAYS = 14


def recent_decisions(
    store: Store, job: str, now: pd.Timestamp, days: int = INDEX_DAYS
) -> pd.DataFrame:
    """The job's decisions decided within ``days`` before ``now`` (newest first), with ``p_exceed``."""
    ready(store)
    df = store.con.execute(
        "SELECT run_id, operation, decided_at, issued, planned_start, decision, reason, result FROM decisions "
        "WHERE job = ? AND decided_at >= ? AND decided_at <= ? ORDER BY decided_at DESC, run_id DESC, operation",
        [job, utc_naive(now - pd.Timedelta(days=days)), utc_naive(now)],
    ).df()
    res = [json.loads(r) if isinstance(r, str) else {} for r in df.pop("result")]
    df["p_exceed"] = [r.get("p_exceed") for r in res]
    df["members"] = [r.get("members", 1) for r in res]
    df["forecast_dataset"] = [r.get("forecast_dataset") for r in res]
    for c in ("decided_at", "issued", "planned_start"):
        df[c] = pd.to_datetime(df[c]).dt.tz_localize("UTC")
    return df


def _e(v: Any) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    if isinstance(v, float):
        return html.escape(f"{v:.3g}")
    if isinstance(v, pd.Timestamp):
        return html.escape(v.strftime("%Y-%m-%d %H:%M UTC"))
    return html.escape(str(v))


def render_index(
    job: str,
    site: str,
    latest: list[tuple[str, dict, str]],
    recent: pd.DataFrame,
    now: pd.Timestamp,
) -> str:
    """The index page. ``latest``: ``(operation, decision dict, page file name)`` of this run."""

    def badge(dec: str) -> str:
        cls = "go" if dec == "GO" else "nogo"
        return f'<span class="{cls}">{_e(dec)}</span>'

    rows = "".join(
        f'<tr><td><a href="{html.escape(page)}">{_e(name)}</a></td><td>{badge(d["decision"])}</td>'
        f"<td>{_e(d.get('planned_start'))}</td><td>{_e(d.get('p_exceed'))}</td><td>{_e(d.get('p_accept'))}</td>"
        f"<td>{_e(d.get('rule'))}</td><td>{_e(d.get('members'))}</td>"
        f"<td>{_e(d.get('forecast_dataset'))}</td><td>{_e(d.get('issued'))}</td>"
        f"<td>{_e(d.get('reason'))}</td></tr>"
        for name, d, page in latest
    )
    hist = "".join(
        f"<tr><td>{_e(r.decided_at)}</td><td>{_e(r.operation)}</td><td>{badge(r.decision)}</td>"
        f"<td>{_e(r.planned_start)}</td><td>{_e(r.p_exceed)}</td><td>{_e(r.forecast_dataset)}</td>"
        f"<td>{_e(r.issued)}</td></tr>"
        for r in recent.itertuples()
    )
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{_e(job)}: go/no-go</title>
<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse;margin-bottom:1.5em}}
td,th{{border:1px solid #ccc;padding:4px 8px;text-align:left}}.go{{color:#1a7f37;font-weight:bold}}
.nogo{{color:#b42318;font-weight:bold}}</style></head><body>
<h1>{_e(job)} &middot; site {_e(site)}</h1>
<p>Updated {_e(now)}. Latest decision per operation; p_exceed is the share of ensemble members
reaching OP_LIM in the window (docs/methods.md 11), blank for a deterministic forecast without p_accept.</p>
<table id="latest"><tr><th>operation</th><th>decision</th><th>planned start</th><th>p_exceed</th>
<th>p_accept</th><th>rule</th><th>members</th><th>forecast</th><th>forecast issued</th><th>reason</th></tr>{rows}</table>
<h2>Decisions of the last {INDEX_DAYS} days</h2>
<table id="history"><tr><th>decided</th><th>operation</th><th>decision</th><th>planned start</th>
<th>p_exceed</th><th>forecast</th><th>forecast issued</th></tr>{hist}</table>
<p style="color:#666">wxops go/no-go service (DNV-RP-H103 8.4, DNV-OS-H101 alpha factors)</p>
</body></html>
"""
