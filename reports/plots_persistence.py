"""Plots of the Persistence section: calm histograms with Weibull density, tau_c/Nc, window map."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from wxops.reports.style import PALETTE, add_caption, new_figure, styled

__all__ = ["calm_histogram_figure", "threshold_figure", "window_heatmap_figure"]


def _weibull_pdf(t: np.ndarray, scale_h: float, shape: float) -> np.ndarray:
    """2-parameter Weibull density f(t) = (b/tc)(t/tc)^(b-1) exp(-(t/tc)^b) [1/h] (8.5.2.2)."""
    z = t / scale_h
    return (shape / scale_h) * z ** (shape - 1.0) * np.exp(-(z ** shape))


def calm_histogram_figure(durations_h: np.ndarray, step_h: float, fit: dict | None,
                          n_censored: int, criterion: str, caption: str) -> Figure:
    """Density histogram of complete calm durations, the fitted Weibull density over it.

    ``fit`` is the ``weibull_calm`` dict of :func:`wxops.weather.persistence.persistence_table`
    (``scale_h``, ``shape``, ``ks``, ``method``); censored events are counted in the legend.
    """
    d = np.asarray(durations_h, dtype=float)
    with styled():
        fig, ax = new_figure()
        if d.size:
            top = float(np.percentile(d, 99)) if d.size > 20 else float(d.max())
            width = max(step_h, np.ceil(top / 40.0 / step_h) * step_h)
            edges = np.arange(0.0, top + width, width)  # bin widths in whole steps
            ax.hist(d, bins=edges, density=True, color="#9ecae1", edgecolor="#2166ac", lw=0.4,
                    label=f"complete calms, n = {d.size} (censored: {n_censored})")
            if fit:
                t = np.linspace(max(step_h * 0.25, 1e-3), edges[-1], 400)
                ax.plot(t, _weibull_pdf(t, fit["scale_h"], fit["shape"]), color="#b2182b", lw=1.6,
                        label=(f"Weibull {fit['method']}: tc = {fit['scale_h']:.1f} h, "
                               f"beta = {fit['shape']:.2f}, KS = {fit['ks']:.3f}"))
            ax.set_xlim(0, edges[-1])
        ax.set_xlabel("calm duration [h]")
        ax.set_ylabel("probability density [1/h]")
        ax.set_title(f"Calm durations for {criterion}")
        ax.legend()
        add_caption(fig, caption)
    return fig


def threshold_figure(table: pd.DataFrame, variable: str, caption: str) -> Figure:
    """tau_c (empirical, Weibull mean, Graham fit) and Nc against the Hs threshold."""
    t = table.sort_values("threshold")
    with styled():
        fig, (ax, bx) = new_figure(1, 2, height_in=3.8)
        x = t["threshold"].to_numpy()
        ax.plot(x, t["tau_c_h"], "o-", label="tau_c empirical")
        ax.plot(x, t["tau_c_weibull_h"], "s--", ms=3.5, label="tc Gamma(1/beta + 1)")
        if t["tau_c_graham_h"].notna().any():
            ax.plot(x, t["tau_c_graham_h"], ":", lw=1.8, label="A (-ln F)^(-1/beta) fit")
        if {"tau_c_h_p10", "tau_c_h_p90"} <= set(t.columns):
            ax.fill_between(x, t["tau_c_h_p10"], t["tau_c_h_p90"], alpha=0.15, color=PALETTE[0],
                            lw=0, label="P10-P90 across years")
        ax.set_xlabel(f"threshold {variable} [m]")
        ax.set_ylabel("mean calm duration tau_c [h]")
        ax.set_title("Mean calm duration")
        ax.legend(fontsize=7)
        bx.plot(x, t["Nc"], "o-", color=PALETTE[1], label="Nc (complete calms)")
        bx.set_xlabel(f"threshold {variable} [m]")
        bx.set_ylabel("number of calm periods Nc [-]")
        bx.set_title("Number of calm periods")
        bx.legend(fontsize=7)
        add_caption(fig, caption)
    return fig


def window_heatmap_figure(windows: pd.DataFrame, criterion: str, caption: str) -> Figure:
    """Heat map month x window length of p_window (the fraction of start steps that begin one)."""
    w = windows[windows["period"] != "all"]
    grid = w.pivot(index="duration_h", columns="period", values="p_window")
    months = list(dict.fromkeys(w["period"]))
    grid = grid.reindex(columns=months)
    with styled():
        fig, ax = new_figure(height_in=3.6)
        im = ax.imshow(100.0 * grid.to_numpy(), aspect="auto", cmap="RdYlGn", vmin=0, vmax=100,
                       origin="lower")
        for (i, j), v in np.ndenumerate(grid.to_numpy()):
            if np.isfinite(v):
                ax.text(j, i, f"{100 * v:.0f}", ha="center", va="center", fontsize=7,
                        color="black")
        ax.set_xticks(range(len(months)), months)
        ax.set_yticks(range(len(grid.index)), [f"{d:g}" for d in grid.index])
        ax.grid(False)
        ax.set_xlabel("month")
        ax.set_ylabel("window length [h]")
        ax.set_title(f"Probability that a window starts at a given time [%], {criterion}")
        fig.colorbar(im, ax=ax, label="window probability [%]")
        add_caption(fig, caption)
    return fig
