"""Plots of the Persistence section: calm durations on Weibull paper, tau_c/Nc, window map."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from wxops.reports.style import PALETTE, add_caption, new_figure, styled

__all__ = [
    "calm_weibull_figure",
    "ks_critical",
    "threshold_figure",
    "weibull_paper_points",
    "window_heatmap_figure",
]


def weibull_paper_points(durations_h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weibull-paper coordinates of a sample: (ln t, ln(-ln(1 - F))) with median ranks.

    ``F_i = (i - 0.3) / (n + 0.4)`` for the sorted durations (the plotting position of
    :mod:`wxops.weather.weibull`'s least-squares fit); a 2-parameter Weibull is then the
    straight line ``y = beta (ln t - ln tc)`` (RP-H103 8.5.2.2).
    """
    t = np.sort(np.asarray(durations_h, dtype=float))
    n = t.size
    f = (np.arange(1, n + 1) - 0.3) / (n + 0.4)
    return np.log(t), np.log(-np.log1p(-f))


def ks_critical(n: int, alpha_coef: float = 1.36) -> float:
    """Kolmogorov-Smirnov critical value at 5 % for a sample of n, ``1.36 / sqrt(n)``.

    The large-sample approximation; with parameters fitted from the same sample the
    test is conservative (a fit passing it is a fair description, one failing it is not).
    """
    return alpha_coef / np.sqrt(n) if n > 0 else float("nan")


def calm_weibull_figure(
    durations_h: np.ndarray, fit: dict | None, n_censored: int, criterion: str, caption: str
) -> Figure:
    """Complete calm durations on Weibull probability paper with the fitted line and KS test.

    x = ln t, y = ln(-ln(1 - F)); the fit (``weibull_calm`` dict of
    :func:`wxops.weather.persistence.persistence_table`: ``scale_h``, ``shape``, ``ks``,
    ``method``) is the line ``y = beta (ln t - ln tc)``; the legend gives its KS statistic
    against the 5 % critical value 1.36/sqrt(n).
    """
    d = np.asarray(durations_h, dtype=float)
    d = d[d > 0]
    with styled():
        fig, ax = new_figure(height_in=3.9)
        if d.size:
            x, y = weibull_paper_points(d)
            ax.plot(
                x,
                y,
                ".",
                ms=2.5,
                color=PALETTE[0],
                label=f"complete calms, n = {d.size} (censored, not plotted: {n_censored})",
            )
            if fit:
                xl = np.array([x.min() - 0.3, x.max() + 0.3])
                crit = ks_critical(d.size)
                verdict = "passes" if fit["ks"] <= crit else "fails"
                ax.plot(
                    xl,
                    fit["shape"] * (xl - np.log(fit["scale_h"])),
                    color="#b2182b",
                    lw=1.6,
                    label=(
                        f"Weibull {fit['method']}: tc = {fit['scale_h']:.1f} h, "
                        f"beta = {fit['shape']:.2f}\nKS D = {fit['ks']:.3f} vs 5 % "
                        f"critical {crit:.3f} (1.36/sqrt(n)): {verdict}"
                    ),
                )
            # secondary labels: durations in hours and F in percent
            hours = [
                h
                for h in (1, 3, 6, 12, 24, 48, 96, 200, 500, 1000)
                if np.log(h) >= x.min() - 0.3 and np.log(h) <= x.max() + 0.3
            ]
            top = ax.secondary_xaxis(
                "top", functions=(np.exp, lambda h: np.log(np.maximum(h, 1e-9)))
            )
            top.set_xticks(hours, [f"{h:g}" for h in hours])
            top.set_xlabel("calm duration t [h]")
            right = ax.secondary_yaxis(
                "right",
                functions=(
                    lambda v: 1 - np.exp(-np.exp(v)),
                    lambda p: np.log(-np.log1p(-np.clip(p, 1e-12, 1 - 1e-12))),
                ),
            )
            right.set_yticks([0.01, 0.1, 0.5, 0.9, 0.99], ["1", "10", "50", "90", "99"])
            right.set_ylabel("F [%]")
        ax.set_xlabel("ln t [ln h]")
        ax.set_ylabel("ln(-ln(1 - F)) [-]")
        ax.set_title(f"Calm durations on Weibull paper, {criterion}")
        ax.legend(loc="upper left", fontsize=7)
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
            ax.fill_between(
                x,
                t["tau_c_h_p10"],
                t["tau_c_h_p90"],
                alpha=0.15,
                color=PALETTE[0],
                lw=0,
                label="P10-P90 across years",
            )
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
        im = ax.imshow(
            100.0 * grid.to_numpy(), aspect="auto", cmap="RdYlGn", vmin=0, vmax=100, origin="lower"
        )
        for (i, j), v in np.ndenumerate(grid.to_numpy()):
            if np.isfinite(v):
                ax.text(j, i, f"{100 * v:.0f}", ha="center", va="center", fontsize=7, color="black")
        ax.set_xticks(range(len(months)), months)
        ax.set_yticks(range(len(grid.index)), [f"{d:g}" for d in grid.index])
        ax.grid(False)
        ax.set_xlabel("month")
        ax.set_ylabel("window length [h]")
        ax.set_title(f"Probability that a window starts at a given time [%], {criterion}")
        fig.colorbar(im, ax=ax, label="window probability [%]")
        add_caption(fig, caption)
    return fig
