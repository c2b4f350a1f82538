"""Probabilistic Gantt chart (docs/methods.md 8 Schedules): per activity the P10-P90 spread, P50 marked."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from wxops.reports.style import PALETTE, add_caption, new_figure, styled

__all__ = ["probabilistic_gantt"]

_MAX_BARS = 40


def probabilistic_gantt(
    schedule: pd.DataFrame, network: str, caption: str, title_note: str = ""
) -> Figure:
    """One row per activity: a light bar from its P10 start to its P90 end, a dark bar from its
    P50 start to its P50 end, and ticks at the P10 and P90 ends (days after the start date).

    ``schedule``: ``activity, start_p10_h .. end_p90_h`` (``wxops.activities.aggregate.schedule``
    or one period of ``activity_summary``). Long campaigns keep their first and last activities.
    """
    s = schedule.reset_index(drop=True)
    if len(s) > _MAX_BARS:  # a campaign: the head and tail say enough
        s = pd.concat([s.head(_MAX_BARS // 2), s.tail(_MAX_BARS // 2)], ignore_index=True)
    n = len(s)
    d = {c: s[c].to_numpy(dtype=float) / 24.0 for c in s.columns if c.endswith("_h")}
    with styled():
        fig, ax = new_figure(height_in=max(2.9, min(9.8, 1.5 + 0.24 * n)))
        y = np.arange(n)
        ax.barh(
            y,
            d["end_p90_h"] - d["start_p10_h"],
            left=d["start_p10_h"],
            height=0.6,
            color=PALETTE[0],
            alpha=0.25,
            label="P10 start - P90 end",
        )
        ax.barh(
            y,
            d["end_p50_h"] - d["start_p50_h"],
            left=d["start_p50_h"],
            height=0.32,
            color=PALETTE[0],
            label="P50 start - P50 end",
        )
        ax.plot(d["end_p10_h"], y, "|", color=PALETTE[2], ms=9, label="P10 end")
        ax.plot(d["end_p90_h"], y, "|", color=PALETTE[1], ms=9, label="P90 end")
        ax.set_yticks(y, s["activity"].tolist(), fontsize=7 if n > 20 else 8)
        ax.invert_yaxis()
        ax.set_xlabel("days after the start date")
        ax.set_title(f"{network}: probabilistic schedule {title_note}".strip())
        ax.legend(
            loc="upper center", bbox_to_anchor=(0.5, -0.22), ncols=4, fontsize=7, frameon=False
        )
        add_caption(fig, caption)
    return fig
