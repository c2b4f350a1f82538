"""Plots of the Data section: coverage per year and month (gaps show as pale cells)."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from wxops.reports.style import add_caption, new_figure, styled

__all__ = ["coverage_figure", "coverage_table"]

_MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")


def coverage_table(frame: pd.DataFrame) -> pd.DataFrame:
    """Coverage per year [%]: steps with every listed variable valid / regular steps in that year.

    ``frame`` is a regular series (absent steps are NaN rows), so the count of
    rows of a year is its number of regular steps inside the record span.
    """
    ok = frame.notna().all(axis=1)
    years = pd.DatetimeIndex(frame.index).year
    g = ok.groupby(years)
    out = pd.DataFrame({"steps": g.size(), "valid_steps": g.sum().astype(int)})
    out["coverage_pct"] = 100.0 * out["valid_steps"] / out["steps"]
    for v in frame.columns:
        out[f"{v}_valid_pct"] = 100.0 * frame[v].notna().groupby(years).mean()
    out.index.name = "year"
    return out


def coverage_figure(frame: pd.DataFrame, caption: str) -> Figure:
    """Heat map year x month of the fraction of steps with data, and a bar per year below."""
    ok = frame.notna().all(axis=1).to_numpy()
    idx = pd.DatetimeIndex(frame.index)
    years = np.arange(idx.year.min(), idx.year.max() + 1)
    cell = pd.Series(ok).groupby([idx.year, idx.month]).mean()
    grid = np.full((12, years.size), np.nan)
    # (year, month) -> share of steps with data, one cell per index level pair
    rows = cell.index.get_level_values(1).to_numpy(dtype=int) - 1
    cols = cell.index.get_level_values(0).to_numpy(dtype=int) - years[0]
    grid[rows, cols] = 100.0 * cell.to_numpy(dtype=float)
    per_year = 100.0 * pd.Series(ok).groupby(idx.year).mean().reindex(years)
    with styled():
        fig, (ax, bx) = new_figure(2, 1, height_in=5.0, height_ratios=[2.2, 1], sharex=True)
        cmap = ListedColormap(["#b2182b", "#ef8a62", "#fddbc7", "#d1e5f0", "#67a9cf", "#2166ac"])
        norm = BoundaryNorm([0, 25, 50, 75, 90, 99, 100.001], cmap.N)
        im = ax.pcolormesh(
            np.append(years, years[-1] + 1) - 0.5,
            np.arange(13) + 0.5,
            grid,
            cmap=cmap,
            norm=norm,
            edgecolors="white",
            linewidth=0.3,
        )
        ax.set_yticks(np.arange(1, 13), _MONTHS)
        ax.invert_yaxis()
        ax.grid(False)
        ax.set_ylabel("month")
        ax.set_title("Data coverage per month [% of steps with all variables valid]")
        fig.colorbar(im, ax=ax, label="coverage [%]", ticks=[0, 25, 50, 75, 90, 99, 100])
        bx.bar(years, per_year.to_numpy(), color="#2166ac", width=0.8)
        bx.set_title("Coverage per year [%]")
        bx.axhline(100, color="#555", lw=0.6)
        bx.set_ylim(0, 105)
        bx.set_ylabel("coverage [%]")
        bx.set_xlabel("year")
        bx.xaxis.set_major_locator(MaxNLocator(integer=True))
        bx.set_xlim(years[0] - 0.5, years[-1] + 0.5)
        add_caption(fig, caption)
    return fig
