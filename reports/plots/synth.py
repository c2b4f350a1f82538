"""Plots of a synthetic record's check (docs/methods.md 14): one figure per group of statistics."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from wxops.reports.style import PALETTE, add_caption, new_figure, styled

__all__ = ["check_group_figure", "real_percentiles", "bic_figure", "synthetic_year_figure"]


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


def bic_figure(bic: dict[str, float], order: int, caption: str = "") -> Figure:
    """BIC of the VAR per order (the chosen order marked)."""
    p = np.array(sorted(int(k) for k in bic))
    v = np.array([bic[str(k)] for k in p])
    with styled():
        fig, ax = new_figure()
        ax.plot(p, v, marker="o", ms=3, color=PALETTE[0])
        if order in p:
            ax.scatter(
                [order],
                [bic[str(order)]],
                s=40,
                color=PALETTE[1],
                zorder=3,
                label=f"chosen order {order}",
            )
            ax.legend(fontsize=7)
        ax.set_xlabel("VAR order p [steps]")
        ax.set_ylabel("BIC")
        ax.set_title("synthetic-record model: order by BIC")
        add_caption(fig, caption)
    return fig


def synthetic_year_figure(
    record: pd.DataFrame, synthetic: pd.DataFrame, variable: str = "hs", caption: str = ""
) -> Figure:
    """The first year of the record above the first year of a synthetic record (one variable)."""
    with styled():
        fig, axes = new_figure(2, 1, sharey=True)
        for ax, frame, label, colour in (
            (axes[0], record, "record", PALETTE[0]),
            (axes[1], synthetic, "synthetic", PALETTE[1]),
        ):
            if variable in frame.columns and len(frame):
                one = frame[variable][frame.index < frame.index[0] + pd.Timedelta(days=365)]
                ax.plot(np.arange(one.size), one.to_numpy(), lw=0.6, color=colour)
            ax.set_ylabel(f"{variable} ({label})")
        axes[1].set_xlabel("step from the start of the year")
        axes[0].set_title(f"{variable}: the first year of the record and of the synthetic record")
        add_caption(fig, caption)
    return fig
