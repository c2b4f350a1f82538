"""Plots of campaigns decided on forecasts (docs/methods.md 13): the risk-delay trade-off, and
decided against perfect-foresight durations per start period."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from wxops.reports.style import PALETTE, add_caption, new_figure, styled

__all__ = ["tradeoff_figure", "decided_figure"]


def tradeoff_figure(table: pd.DataFrame, network: str, caption: str) -> Figure:
    """Probability of at least one exceedance per start (x) against P50 and P90 duration (y),
    one point per swept value (``param``, ``value`` and the summary columns of one period)."""
    t = table.sort_values("value")
    param = str(t["param"].iloc[0]) if len(t) else "alpha"
    with styled():
        fig, ax = new_figure(1, 1, height_in=3.8)
        x = t["p_exceed_start"].to_numpy(dtype=float)
        for col, mk, c, lab in (
            ("p50_h", "o-", PALETTE[0], "P50 decided"),
            ("p90_h", "v-", PALETTE[1], "P90 decided"),
        ):
            y = t[col].to_numpy(dtype=float) / 24.0
            ax.plot(x, y, mk, color=c, label=lab, ms=4)
            for xi, yi, v in zip(x, y, t["value"]):
                if np.isfinite(xi) and np.isfinite(yi):
                    ax.annotate(
                        f"{v:g}", (xi, yi), fontsize=6, xytext=(3, 3), textcoords="offset points"
                    )
        for col, ls, c, lab in (
            ("p50_h_perfect", "--", PALETTE[0], "P50 perfect foresight"),
            ("p90_h_perfect", ":", PALETTE[1], "P90 perfect foresight"),
        ):
            if len(t):
                ax.axhline(float(t[col].iloc[0]) / 24.0, ls=ls, color=c, lw=1, label=lab)
        ax.set_xlabel("probability of at least one exceedance per start")
        ax.set_ylabel("duration [days]")
        ax.set_title(f"{network}: risk against delay over {param}")
        ax.legend(fontsize=7)
        add_caption(fig, caption)
    return fig


def decided_figure(summary: pd.DataFrame, network: str, caption: str) -> Figure:
    """Per start period: decided P50/P90 beside perfect-foresight P50/P90 [days] and the
    probability of at least one exceedance per start."""
    x = np.arange(len(summary))
    with styled():
        fig, (ax, bx) = new_figure(2, 1, height_in=5.0, sharex=True)
        ax.plot(x, summary["p50_h"] / 24.0, "o-", color=PALETTE[0], label="P50 decided")
        ax.plot(x, summary["p90_h"] / 24.0, "v-", color=PALETTE[1], label="P90 decided")
        ax.plot(
            x,
            summary["p50_h_perfect"] / 24.0,
            "o--",
            color=PALETTE[0],
            mfc="none",
            label="P50 perfect",
        )
        ax.plot(
            x,
            summary["p90_h_perfect"] / 24.0,
            "v--",
            color=PALETTE[1],
            mfc="none",
            label="P90 perfect",
        )
        ax.set_ylabel("duration [days]")
        ax.set_title(f"{network}: decided on forecasts against perfect foresight")
        ax.legend(ncols=2, fontsize=7)
        bx.bar(x, summary["p_exceed_start"], color=PALETTE[2])
        bx.set_ylabel("P(exceedance) per start")
        bx.set_xticks(x, summary["period"], fontsize=7)
        add_caption(fig, caption)
    return fig
