"""Plots of the Scatter section: the Hs x period diagram with limit curves, operability bars."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure

from wxops.reports.style import PALETTE, add_caption, new_figure, styled

__all__ = ["limit_curve", "operability_bars_figure", "scatter_limits_figure"]


def limit_curve(table, diagram_period: str) -> tuple[np.ndarray, np.ndarray, str]:
    """A limit table's curve on the diagram's period axis: (periods [s], hs_max [m], label).

    A table stated in the other period is placed with the fixed-gamma (PM)
    relation of RP-H103 2.2.6.8 (:func:`wxops.operability.limits.conversion_factor`),
    the same one the scatter method of :mod:`wxops.operability.operability` uses.
    Directional tables are drawn with their most restrictive direction.
    """
    from wxops.operability.limits import conversion_factor

    f = conversion_factor(table.period_variable, diagram_period)
    h = np.nanmin(table.hs_max_2d, axis=0)
    label = table.name + (" (most restrictive direction)" if table.directional else "")
    if table.period_variable != diagram_period:
        label += f" ({table.period_variable} table at {diagram_period} = {table.period_variable} / {f:.3f})"
    return table.periods_s / f, h, label


def scatter_limits_figure(diagram, tables: Sequence, caption: str) -> Figure:
    """Joint frequency of (period, Hs) as a log-coloured grid with each limit curve drawn over it."""
    counts = diagram.total.astype(float)
    prob = counts / counts.sum() if counts.sum() else counts
    pv = diagram.period_variable
    with styled():
        fig, ax = new_figure(height_in=4.8)
        z = np.where(prob > 0, prob, np.nan)
        vmin = np.nanmin(z) if np.isfinite(z).any() else 1e-6
        im = ax.pcolormesh(diagram.t_edges, diagram.hs_edges, z, cmap="Blues",
                           norm=LogNorm(vmin=vmin, vmax=np.nanmax(z) if np.isfinite(z).any() else 1),
                           edgecolors="#f4f4f4", linewidth=0.2)
        fig.colorbar(im, ax=ax, label="probability of the cell [-]")
        for k, t in enumerate(tables):
            x, y, label = limit_curve(t, pv)
            ax.plot(x, y, "-o", ms=2.5, lw=1.8, color=PALETTE[(k + 1) % len(PALETTE)], label=label)
        ax.set_xlabel(f"{pv.capitalize()} [s]")
        ax.set_ylabel("Hs [m]")
        ax.set_title(f"Scatter diagram Hs x {pv.capitalize()} with limiting-Hs curves")
        ax.set_xlim(diagram.t_edges[0], diagram.t_edges[-1])
        ax.set_ylim(0, diagram.hs_edges[-1])
        if tables:
            ax.legend(loc="upper left")
        add_caption(fig, caption)
    return fig


def operability_bars_figure(result: pd.DataFrame, caption: str, *, method: str = "series") -> Figure:
    """Grouped bars: operability [%] per month for each limit (the ``method`` rows)."""
    sel = result[(result["method"] == method) & (result["period"] != "all")]
    limits = list(dict.fromkeys(sel["limit"]))
    periods = list(dict.fromkeys(sel["period"]))
    with styled():
        fig, ax = new_figure()
        w = 0.8 / max(len(limits), 1)
        x = np.arange(len(periods))
        for k, lim in enumerate(limits):
            g = sel[sel["limit"] == lim].set_index("period").reindex(periods)
            ax.bar(x - 0.4 + w * (k + 0.5), 100.0 * g["operability"].to_numpy(), width=w,
                   label=lim, color=PALETTE[k % len(PALETTE)])
        ax.set_xticks(x, periods)
        ax.set_ylim(0, 118)
        ax.set_yticks(range(0, 101, 20))
        ax.set_xlabel("month")
        ax.set_ylabel("operability [% of time]")
        ax.set_title(f"Monthly operability per limit ({method} method)")
        ax.legend(loc="upper center", ncols=min(3, max(len(limits), 1)))
        add_caption(fig, caption)
    return fig
