"""Plots of the Campaign section: P10/P50/P90 by start month, duration exceedance, Gantt chart."""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from wxops.reports.style import PALETTE, add_caption, new_figure, styled

__all__ = ["exceedance_figure", "gantt_figure", "group_activities", "percentiles_figure"]

_MAX_BARS = 40


def percentiles_figure(summary: pd.DataFrame, network: str, caption: str) -> Figure:
    """Duration P10/P50/P90 (line with band) and waiting-on-weather P50/P90 (bars) per period."""
    x = np.arange(len(summary))
    with styled():
        fig, (ax, bx) = new_figure(2, 1, height_in=5.2, sharex=True)
        ax.fill_between(x, summary["p10_h"] / 24.0, summary["p90_h"] / 24.0, alpha=0.2,
                        color=PALETTE[0], lw=0, label="P10-P90")
        ax.plot(x, summary["p50_h"] / 24.0, "o-", color=PALETTE[0], label="P50")
        ax.plot(x, summary["p90_h"] / 24.0, "v:", color=PALETTE[1], ms=3.5, label="P90")
        ax.plot(x, summary["p10_h"] / 24.0, "^:", color=PALETTE[2], ms=3.5, label="P10")
        ax.set_ylabel("duration [days]")
        ax.set_title(f"{network}: duration by start period")
        ax.legend(ncols=4, fontsize=7)
        w = 0.38
        bx.bar(x - w / 2, summary["wow_p50_h"] / 24.0, width=w, color=PALETTE[0], label="WoW P50")
        bx.bar(x + w / 2, summary["wow_p90_h"] / 24.0, width=w, color=PALETTE[1], label="WoW P90")
        bx.set_ylabel("waiting on weather [days]")
        bx.set_xticks(x, summary["period"].tolist())
        bx.set_xlabel("start period")
        bx.legend(ncols=2, fontsize=7)
        add_caption(fig, caption)
    return fig


def exceedance_figure(curves: pd.DataFrame, network: str, caption: str) -> Figure:
    """P(duration > d) against d, one curve per start period (from wxops.activities.aggregate.exceedance)."""
    with styled():
        fig, ax = new_figure()
        periods = list(dict.fromkeys(curves["period"]))
        for k, p in enumerate(periods):
            g = curves[curves["period"] == p]
            ax.step(g["duration_h"] / 24.0, g["p_exceed"], where="post",
                    color="#000" if p == "all" else PALETTE[k % len(PALETTE)],
                    lw=2.0 if p == "all" else 1.0, label=str(p))
        ax.set_xlabel("duration [days]")
        ax.set_ylabel("exceedance probability P(D > d) [-]")
        ax.set_ylim(0, 1.02)
        ax.set_title(f"{network}: exceedance curve of the duration")
        ax.legend(ncols=4 if len(periods) > 4 else 1, fontsize=7)
        add_caption(fig, caption)
    return fig


def group_activities(acts: pd.DataFrame) -> pd.DataFrame:
    """More than 40 activities: one bar per repeat cycle (``name[i].step`` -> ``name[i]``)."""
    if len(acts) <= _MAX_BARS:
        return acts
    key = acts["activity"].map(lambda s: re.sub(r"\.[^.]*$", "", s) if "[" in s else s)
    g = acts.assign(activity=key).groupby("activity", sort=False)
    out = pd.DataFrame({"activity_start": g["activity_start"].min(),
                        "activity_end": g["activity_end"].max()})
    return out.rename_axis("activity").reset_index()


def gantt_figure(acts: pd.DataFrame, planned: pd.DataFrame | None, start: pd.Timestamp,
                 network: str, caption: str, title_note: str = "") -> Figure:
    """Gantt chart of one start: each activity's simulated span, the weather-free plan beside it.

    ``acts``: ``activity, activity_start, activity_end`` (one start of
    ``SimulationResult.per_activity``); ``planned``: ``activity, earliest_start_h,
    earliest_finish_h`` (the critical-path schedule without weather) or None.
    """
    acts = group_activities(acts)
    n = len(acts)
    t0 = pd.Timestamp(start)
    with styled():
        fig, ax = new_figure(height_in=max(2.6, min(9.5, 1.2 + 0.22 * n)))
        y = np.arange(n)
        s_h = (acts["activity_start"] - t0).dt.total_seconds().to_numpy() / 3600.0
        e_h = (acts["activity_end"] - t0).dt.total_seconds().to_numpy() / 3600.0
        ax.barh(y, (e_h - s_h) / 24.0, left=s_h / 24.0, height=0.55, color=PALETTE[0],
                label="simulated (waiting on weather included)")
        if planned is not None and n == len(planned):
            p = planned.set_index("activity").reindex(acts["activity"])
            ax.barh(y + 0.33, (p["earliest_finish_h"] - p["earliest_start_h"]).to_numpy() / 24.0,
                    left=p["earliest_start_h"].to_numpy() / 24.0, height=0.18, color="#999",
                    label="plan without weather (T_POP)")
        ax.set_yticks(y, acts["activity"].tolist(), fontsize=7 if n > 20 else 8)
        ax.invert_yaxis()
        ax.set_xlabel(f"days after the start {t0:%Y-%m-%d %H:%M} UTC")
        ax.set_title(f"{network}: median-case start {title_note}".strip())
        ax.legend(loc="lower right", fontsize=7)
        add_caption(fig, caption)
    return fig
