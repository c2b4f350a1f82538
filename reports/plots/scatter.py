"""Plots of the Scatter section: the Hs x period diagram with limit curves, operability bars."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure

from wxops.reports.style import PALETTE, add_caption, new_figure, styled

__all__ = ["limit_curve", "operability_bars_figure", "scatter_grid_figure", "scatter_limits_figure"]


def _cells(ax, t_edges: np.ndarray, hs_edges: np.ndarray, z: np.ndarray, norm, **kw):
    """Draw a grid of cells: one image when the bins are uniform (cheap to draw and to store
    as SVG), else a mesh of quadrilaterals."""
    dt, dh = np.diff(t_edges), np.diff(hs_edges)
    if np.allclose(dt, dt[0]) and np.allclose(dh, dh[0]):
        return ax.imshow(
            z,
            origin="lower",
            aspect="auto",
            interpolation="nearest",
            cmap="Blues",
            norm=norm,
            extent=(t_edges[0], t_edges[-1], hs_edges[0], hs_edges[-1]),
        )
    return ax.pcolormesh(t_edges, hs_edges, z, cmap="Blues", norm=norm, **kw)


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
        im = ax.pcolormesh(
            diagram.t_edges,
            diagram.hs_edges,
            z,
            cmap="Blues",
            norm=LogNorm(vmin=vmin, vmax=np.nanmax(z) if np.isfinite(z).any() else 1),
            edgecolors="#f4f4f4",
            linewidth=0.2,
        )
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


def operability_bars_figure(
    result: pd.DataFrame, caption: str, *, method: str = "series"
) -> Figure:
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
            ax.bar(
                x - 0.4 + w * (k + 0.5),
                100.0 * g["operability"].to_numpy(),
                width=w,
                label=lim,
                color=PALETTE[k % len(PALETTE)],
            )
        ax.set_xticks(x, periods)
        ax.set_ylim(0, 118)
        ax.set_yticks(range(0, 101, 20))
        ax.set_xlabel("month")
        ax.set_ylabel("operability [% of time]")
        ax.set_title(f"Monthly operability per limit ({method} method)")
        ax.legend(loc="upper center", ncols=min(3, max(len(limits), 1)))
        add_caption(fig, caption)
    return fig


def scatter_grid_figure(
    diagram, operable: np.ndarray | None, tables: Sequence, caption: str, *, what: str = "month"
) -> Figure:
    """Small multiples: one Hs x period diagram per group (month or season) of ``diagram``.

    Colour: probability of the cell within its group (one log scale for all panels);
    ``operable`` (``(n_hs, n_t)`` boolean, the first limit table's operable cells by the
    centre convention) is outlined in green, the limit curves drawn over each panel; each
    panel's title gives its operable share of time by those cells.
    """
    pv = diagram.period_variable
    counts = diagram.counts.sum(axis=1).astype(float)  # (groups, hs, t)
    tot = counts.sum(axis=(1, 2), keepdims=True)
    prob = np.divide(counts, tot, out=np.zeros_like(counts), where=tot > 0)
    z = np.where(prob > 0, prob, np.nan)
    finite = np.isfinite(z)
    vmin, vmax = (np.nanmin(z), np.nanmax(z)) if finite.any() else (1e-6, 1.0)
    n = len(diagram.groups)
    ncols = 4 if n > 4 else 2
    nrows = int(np.ceil(n / ncols))
    # crop to the cells that ever hold a sea state (the panels are small)
    rows = np.flatnonzero(counts.sum(axis=(0, 2)) > 0)
    cols = np.flatnonzero(counts.sum(axis=(0, 1)) > 0)
    i1 = (rows.max() + 2) if rows.size else len(diagram.hs_edges)
    j0, j1 = (cols.min(), cols.max() + 2) if cols.size else (0, len(diagram.t_edges))
    he, te = diagram.hs_edges[:i1], diagram.t_edges[j0:j1]
    with styled():
        # a fixed layout: the constrained one costs seconds on a dozen panels
        fig, axes = new_figure(
            nrows, ncols, height_in=2.0 * nrows + 0.9, sharex=True, sharey=True, layout=None
        )
        fig.subplots_adjust(
            left=0.08,
            right=0.86,
            bottom=0.09 if nrows > 2 else 0.13,
            top=0.9 if nrows > 2 else 0.85,
            wspace=0.08,
            hspace=0.32,
        )
        axes = np.atleast_1d(axes).ravel()
        norm = LogNorm(vmin=vmin, vmax=vmax)
        im = None
        for k, ax in enumerate(axes):
            if k >= n:
                ax.set_visible(False)
                continue
            im = _cells(ax, te, he, z[k, : i1 - 1, j0 : j1 - 1], norm, edgecolors="none")
            title = diagram.groups[k]
            if operable is not None:
                op = operable[: i1 - 1, j0 : j1 - 1]
                share = 100.0 * float((prob[k, : i1 - 1, j0 : j1 - 1] * op).sum())
                ax.contour(
                    0.5 * (te[:-1] + te[1:]),
                    0.5 * (he[:-1] + he[1:]),
                    op.astype(float),
                    levels=[0.5],
                    colors=["#1b7837"],
                    linewidths=1.0,
                )
                title += f": {share:.0f} % operable"
            for m, t in enumerate(tables):
                x, y, _ = limit_curve(t, pv)
                ax.plot(x, y, "-", lw=1.0, color=PALETTE[(m + 1) % len(PALETTE)])
            ax.set_title(title, fontsize=7.5)
            ax.set_xlim(te[0], te[-1])
            ax.set_ylim(0, he[-1])
            ax.tick_params(labelsize=6.5)
            if k >= n - ncols:
                ax.set_xlabel(f"{pv.capitalize()} [s]", fontsize=7.5)
        fig.supylabel("Hs [m]", fontsize=8)
        lim = (
            f"; green outline: operable cells for {tables[0].name}"
            if tables and operable is not None
            else ""
        )
        fig.suptitle(f"Scatter diagram Hs x {pv.capitalize()} per {what}{lim}", fontsize=9)
        if im is not None:
            cax = fig.add_axes((0.89, 0.2, 0.018, 0.6))
            fig.colorbar(im, cax=cax, label=f"probability within the {what} [-]")
        add_caption(fig, caption)
    return fig
