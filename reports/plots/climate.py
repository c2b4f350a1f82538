"""Plots of the Climate section: monthly distributions, exceedance curve, return levels."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from wxops.reports.style import add_caption, new_figure, styled

__all__ = ["LABELS", "exceedance_figure", "monthly_distribution_figure", "return_level_figure"]

_MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")

#: axis label with units per canonical variable
LABELS = {
    "hs": "Hs [m]",
    "tp": "Tp [s]",
    "tz": "Tz [s]",
    "tm01": "Tm01 [s]",
    "wind_speed": "wind speed [m/s]",
    "swell_hs": "swell Hs [m]",
    "wind_sea_hs": "wind-sea Hs [m]",
    "swell_tp": "swell Tp [s]",
    "current_speed": "current speed [m/s]",
    "wave_dir": "wave direction [deg]",
    "wind_dir": "wind direction [deg]",
}


def _label(v: str) -> str:
    return LABELS.get(v, v)


def monthly_distribution_figure(frame: pd.DataFrame, variable: str, caption: str) -> Figure:
    """Box plot per calendar month: box P25-P75, line P50, whiskers P5-P95, mean as a dot."""
    x = frame[variable]
    month = pd.DatetimeIndex(frame.index).month
    groups = [x[month == m].dropna().to_numpy() for m in range(1, 13)]
    with styled():
        fig, ax = new_figure()
        pos = [m for m, g in zip(range(1, 13), groups) if g.size]
        data = [g for g in groups if g.size]
        ax.boxplot(
            data,
            positions=pos,
            whis=(5, 95),
            showfliers=False,
            widths=0.6,
            patch_artist=True,
            boxprops={"facecolor": "#d1e5f0", "edgecolor": "#2166ac"},
            medianprops={"color": "#b2182b", "lw": 1.5},
            label="P25-P75 box, P5-P95 whiskers",
        )
        ax.plot(pos, [g.mean() for g in data], "o", color="#000", ms=3.5, label="mean")
        ax.plot(
            [], [], "-", color="#b2182b", lw=1.5, label="median"
        )  # legend entry for the box line
        ax.set_xticks(range(1, 13), _MONTHS)
        ax.set_xlim(0.4, 12.6)
        ax.set_xlabel("month")
        ax.set_ylabel(_label(variable))
        ax.set_title(f"Monthly distribution of {_label(variable).split(' [')[0]}")
        ax.legend(loc="upper center", ncols=3)
        add_caption(fig, caption)
    return fig


def exceedance_figure(
    frame: pd.DataFrame,
    variable: str,
    caption: str,
    seasons: list[tuple[str, np.ndarray]] | None = None,
) -> Figure:
    """Empirical exceedance probability P(X >= x) on a log axis, for the year and each season.

    Each curve runs to the record's maximum (plotted at 1/n, n = the period's valid steps).

    ``seasons`` is a list of (name, boolean mask over ``frame``) pairs.
    """
    with styled():
        fig, ax = new_figure()
        curves = [("all year", np.ones(len(frame), dtype=bool))] + list(seasons or [])
        for k, (name, mask) in enumerate(curves):
            v = frame[variable].to_numpy(dtype=float)[mask]
            v = v[~np.isnan(v)]
            if not v.size:
                continue
            # one point per distinct value (same curve as the sorted sample, far fewer points)
            v, counts = np.unique(v, return_counts=True)
            # P(X >= v_i): the largest value keeps its own 1/n, so the curve reaches the maximum
            p = (counts.sum() - np.concatenate([[0], np.cumsum(counts)[:-1]])) / counts.sum()
            ax.step(
                v,
                p,
                where="post",
                lw=2.0 if k == 0 else 1.1,
                color="#000" if k == 0 else None,
                label=f"{name} (max {v[-1]:.2f})",
            )
        ax.set_yscale("log")
        ax.set_xlabel(_label(variable))
        ax.set_ylabel("exceedance probability P(X \u2265 x) [-]")
        ax.set_title(f"Exceedance curve of {_label(variable).split(' [')[0]}")
        ax.legend()
        add_caption(fig, caption)
    return fig


def return_level_figure(
    rl: pd.DataFrame, variable: str, caption: str, *, band: str = "confidence interval"
) -> Figure:
    """Return value against return period per period (season/year), with its CI band (``band`` names it)."""
    with styled():
        fig, ax = new_figure()
        for name, g in rl.groupby("period", sort=False):
            g = g.sort_values("return_period_y")
            (line,) = ax.plot(
                g["return_period_y"],
                g["value"],
                "o-",
                ms=3.5,
                label=str(name),
                lw=2.0 if name == "all" else 1.2,
            )
            ax.fill_between(
                g["return_period_y"],
                g["ci_low"],
                g["ci_high"],
                color=line.get_color(),
                alpha=0.15,
                lw=0,
            )
        ax.set_xscale("log")
        rps = sorted(rl["return_period_y"].unique())
        ax.set_xticks(rps, [f"{t:g}" for t in rps])
        ax.minorticks_off()
        ax.set_xlabel("return period [years]")
        ax.set_ylabel(_label(variable))
        ax.set_title(f"Return-period {_label(variable).split(' [')[0]} by season (shaded: {band})")
        ax.legend(ncols=3)
        add_caption(fig, caption)
    return fig
