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
        ax.fill_between(
            x,
            summary["p10_h"] / 24.0,
            summary["p90_h"] / 24.0,
            alpha=0.2,
            color=PALETTE[0],
            lw=0,
            label="P10-P90",
        )
        ax.plot(x, summary["p50_h"] / 24.0, "o-", color=PALETTE[0], label="P50")
        ax.plot(x, summary["p90_h"] / 24.0, "v:", color=PALETTE[1], ms=3.5, label="P90")
        ax.plot(x, summary["p10_h"] / 24.0, "^:", color=PALETTE[2], ms=3.5, label="P10")
        ax.set_ylabel("duration [days]")
        ax.set_title(f"{network}: duration by start period")
        ax.legend(ncols=4, fontsize=7)
        # P90 as a wide light bar, P50 as a narrow dark bar in front of it: a P50 much smaller
        # than the P90 stays visible (and is written on it), a zero P50 shows as a tick
        p50, p90 = summary["wow_p50_h"].to_numpy() / 24.0, summary["wow_p90_h"].to_numpy() / 24.0
        bx.bar(x, p90, width=0.75, color="#f4a582", edgecolor=PALETTE[1], lw=0.6, label="WoW P90")
        bx.bar(x, p50, width=0.35, color=PALETTE[0], label="WoW P50")
        top = np.nanmax(p90) if np.isfinite(p90).any() else 1.0
        bx.plot(x, p50, "_", color=PALETTE[0], ms=12, mew=2)
        for xi, a, b in zip(x, p50, p90):
            if np.isfinite(a):
                bx.text(
                    xi,
                    a + 0.02 * top,
                    f"{a:.1f}",
                    ha="center",
                    va="bottom",
                    fontsize=6,
                    color=PALETTE[0],
                )
            if np.isfinite(b):
                bx.text(
                    xi,
                    b + 0.02 * top,
                    f"{b:.1f}",
                    ha="center",
                    va="bottom",
                    fontsize=6,
                    color="#8c2d04",
                )
        bx.set_ylim(0, 1.15 * top if top > 0 else 1.0)
        bx.set_ylabel("waiting on weather [days]")
        bx.set_xticks(x, summary["period"].tolist())
        bx.set_xlabel("start period")
        bx.legend(ncols=2, fontsize=7)
        add_caption(fig, caption)
    return fig


_SEASON_MONTHS = (
    ("Dec-Feb", ("Dec", "Jan", "Feb")),
    ("Mar-May", ("Mar", "Apr", "May")),
    ("Jun-Aug", ("Jun", "Jul", "Aug")),
    ("Sep-Nov", ("Sep", "Oct", "Nov")),
)


def exceedance_figure(curves: pd.DataFrame, network: str, caption: str) -> Figure:
    """P(duration > d) against d: one panel per season, its start months and the whole year.

    ``curves`` is :func:`wxops.activities.aggregate.exceedance` output (``period``,
    ``duration_h``, ``p_exceed``). The x axis is logarithmic when the tail is long
    (the longest duration over three times the median) so short and long campaigns
    both read; periods that are not month names are drawn together in one panel.
    """
    periods = [p for p in dict.fromkeys(curves["period"]) if p != "all"]
    months = {m for _, ms in _SEASON_MONTHS for m in ms}
    panels = (
        [(name, [m for m in ms if m in periods]) for name, ms in _SEASON_MONTHS]
        if periods and set(periods) <= months
        else [("start periods", periods)]
    )
    d = curves["duration_h"].to_numpy(dtype=float) / 24.0
    d = d[np.isfinite(d) & (d > 0)]
    log_x = d.size > 0 and d.max() > 3.0 * np.median(d)
    n = len(panels)
    with styled():
        fig, axes = new_figure(
            2 if n > 1 else 1,
            2 if n > 1 else 1,
            height_in=5.4 if n > 1 else 3.8,
            sharex=True,
            sharey=True,
        )
        axes = np.atleast_1d(axes).ravel()
        whole = curves[curves["period"] == "all"]
        for ax, (name, ps) in zip(axes, panels):
            if len(whole):
                ax.step(
                    whole["duration_h"] / 24.0,
                    whole["p_exceed"],
                    where="post",
                    color="#000",
                    lw=1.8,
                    label="all starts",
                )
            for k, p in enumerate(ps):
                g = curves[curves["period"] == p]
                ax.step(
                    g["duration_h"] / 24.0,
                    g["p_exceed"],
                    where="post",
                    color=PALETTE[k % len(PALETTE)],
                    lw=1.1,
                    label=str(p),
                )
            ax.set_title(name, fontsize=8.5)
            ax.set_ylim(0, 1.02)
            if log_x:
                ax.set_xscale("log")
            ax.legend(fontsize=6.5, loc="upper right")
        for ax in axes[len(panels) :]:
            ax.set_visible(False)
        fig.supylabel("exceedance probability P(D > d) [-]", fontsize=8)
        fig.suptitle(f"{network}: exceedance of the duration by start month", fontsize=9.5)
        for ax in axes[-2:] if n > 1 else axes:
            ax.set_xlabel("duration d [days]" + (" (log scale)" if log_x else ""))
        add_caption(fig, caption)
    return fig


def group_activities(acts: pd.DataFrame) -> pd.DataFrame:
    """More than 40 activities: one bar per repeat cycle (``name[i].step`` -> ``name[i]``)."""
    if len(acts) <= _MAX_BARS:
        return acts
    key = acts["activity"].map(lambda s: re.sub(r"\.[^.]*$", "", s) if "[" in s else s)
    g = acts.assign(activity=key).groupby("activity", sort=False)
    out = pd.DataFrame(
        {"activity_start": g["activity_start"].min(), "activity_end": g["activity_end"].max()}
    )
    return out.rename_axis("activity").reset_index()


def gantt_figure(
    acts: pd.DataFrame,
    planned: pd.DataFrame | None,
    start: pd.Timestamp,
    network: str,
    caption: str,
    title_note: str = "",
) -> Figure:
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
        ax.barh(
            y,
            (e_h - s_h) / 24.0,
            left=s_h / 24.0,
            height=0.55,
            color=PALETTE[0],
            label="simulated (waiting on weather included)",
        )
        if planned is not None and n == len(planned):
            p = planned.set_index("activity").reindex(acts["activity"])
            ax.barh(
                y + 0.33,
                (p["earliest_finish_h"] - p["earliest_start_h"]).to_numpy() / 24.0,
                left=p["earliest_start_h"].to_numpy() / 24.0,
                height=0.18,
                color="#999",
                label="plan without weather (T_POP)",
            )
        ax.set_yticks(y, acts["activity"].tolist(), fontsize=7 if n > 20 else 8)
        ax.invert_yaxis()
        ax.set_xlabel(f"days after the start {t0:%Y-%m-%d %H:%M} UTC")
        ax.set_title(f"{network}: median-case start {title_note}".strip())
        ax.legend(loc="lower right", fontsize=7)
        add_caption(fig, caption)
    return fig
