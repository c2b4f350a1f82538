"""Plots of a synthetic record's check (docs/methods.md 14): one figure per group of statistics."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from wxops.reports.style import PALETTE, add_caption, new_figure, styled

__all__ = ["check_group_figure", "real_percentiles"]


def real_percentiles(table: pd.DataFrame, blocks: np.ndarray) -> np.ndarray:
    """Where each statistic's record value falls among the blocks' values [%]: the share of
    blocks below it plus half the share equal to it (the mid-rank)."""
    r = table["real"].to_numpy(dtype=float)[:, None]
    b = np.asarray(blocks, dtype=float)
    ok = np.isfinite(b)
    n = np.maximum(ok.sum(axis=1), 1)
    below = ((b < r) & ok).sum(axis=1)
    equal = ((b == r) & ok).sum(axis=1)
    return np.asarray(100.0 * (below + 0.5 * equal) / n)


def check_group_figure(
    table: pd.DataFrame, blocks: np.ndarray, group: str, caption: str = ""
) -> Figure:
    """The record's value of each statistic of ``group`` as its percentile among the synthetic
    blocks (y), statistic by statistic (x, in the table's order); the 5-95 % band that passes
    is shaded, failures drawn in red."""
    sel = (table["group"] == group).to_numpy()
    t = table[sel].reset_index(drop=True)
    pct = real_percentiles(t, np.asarray(blocks)[sel])
    with styled():
        fig, ax = new_figure()
        ax.axhspan(5, 95, color=PALETTE[5], alpha=0.18, lw=0, label="5-95 % of the blocks (pass)")
        ok = t["passed"].to_numpy(dtype=bool)
        x = np.arange(len(t))
        ax.scatter(x[ok], pct[ok], s=9, color=PALETTE[0], label=f"pass ({ok.sum()})")
        ax.scatter(
            x[~ok], pct[~ok], s=12, color=PALETTE[1], marker="x", label=f"fail ({(~ok).sum()})"
        )
        ax.set_ylim(-3, 103)
        ax.set_xlim(-1, max(len(t), 1))
        ax.set_ylabel("record's value: percentile among blocks [%]")
        labels = (t["statistic"] + " " + t["variable"]).to_numpy()
        starts = [i for i in range(len(t)) if i == 0 or labels[i] != labels[i - 1]]
        if len(starts) <= 24:
            ax.set_xticks(starts)
            ax.set_xticklabels([labels[i] for i in starts], rotation=60, ha="right", fontsize=6)
        else:
            ax.set_xlabel("statistic (table order)")
        share = ok.mean() if len(ok) else float("nan")
        ax.set_title(f"synthetic-record check: {group}, {ok.sum()} of {len(ok)} pass ({share:.0%})")
        ax.legend(loc="upper right", fontsize=7, framealpha=0.9)
        add_caption(fig, caption)
    return fig
