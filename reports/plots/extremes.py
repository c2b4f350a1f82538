"""Plots of the long-term statistics (docs/methods.md 10): return levels with their fit, threshold
diagnostics, environmental contours and the planner tables.

Each function takes the result of one library function and returns a Figure; nothing is
computed here beyond placing the numbers (the fits come from :mod:`wxops.weather.extremes`,
:mod:`wxops.weather.longterm` and :mod:`wxops.weather.climate_tables`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from wxops.reports.style import add_caption, new_figure, styled

__all__ = [
    "contour_figure",
    "extremes_fit_figure",
    "hours_below_figure",
    "threshold_diagnostics_figure",
    "window_start_figure",
]

_MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")
_COLORS = ("#2166ac", "#b2182b", "#1b7837", "#762a83", "#e08214", "#35978f", "#8c510a", "#c51b7d")


def extremes_fit_figure(
    result, periods: Sequence[str] | None = None, *, label: str = "Hs [m]", caption: str = ""
) -> Figure:
    """Goodness of fit of an :class:`~wxops.weather.extremes.result.ExtremesResult`.

    Left: return-level plot (value against T on a log axis): the fitted curve
    with its bootstrap band and the sample's plotting positions (declustered
    peaks, block maxima or sea states). Right: the same points as a
    quantile plot, empirical against the model's value at the same rate; on
    the diagonal when the model fits.
    """
    names = list(periods) if periods is not None else ["all"]
    with styled():
        fig, (ax, qq) = new_figure(1, 2)
        lim = [np.inf, -np.inf]
        for k, name in enumerate(names):
            col = _COLORS[k % len(_COLORS)]
            cur = result.curve(name)
            ax.plot(
                cur["return_period_y"], cur["value"], "-", color=col, lw=1.4, label=f"{name} fit"
            )
            if cur["ci_low"].notna().any():
                ax.fill_between(
                    cur["return_period_y"],
                    cur["ci_low"],
                    cur["ci_high"],
                    color=col,
                    alpha=0.15,
                    lw=0,
                )
            emp = result.empirical(name)
            emp = emp[emp["return_period_y"] >= 0.1]
            if len(emp) > 400:  # sea states: the upper tail is what matters here
                emp = emp.iloc[-400:]
            ax.plot(emp["return_period_y"], emp["value"], "o", ms=2.5, color=col, alpha=0.7)
            model = result.curve(name, emp["return_period_y"].to_numpy())["value"]
            qq.plot(emp["value"], model, "o", ms=2.5, color=col, alpha=0.7, label=name)
            finite = np.isfinite(model.to_numpy())
            if finite.any():
                lim = [
                    min(lim[0], emp["value"].min(), np.nanmin(model)),
                    max(lim[1], emp["value"].max(), np.nanmax(model)),
                ]
        ax.set_xscale("log")
        ax.set_xlabel("return period [years]")
        ax.set_ylabel(label)
        ax.legend(fontsize=7)
        if np.isfinite(lim[0]):
            qq.plot(lim, lim, "--", color="#555", lw=0.8)
        qq.set_xlabel(f"record {label}")
        qq.set_ylabel(f"model {label} at the same rate")
        ax.set_title(str(result.table["method"].iloc[0])[:70], fontsize=7)
        add_caption(fig, caption)
    return fig


def threshold_diagnostics_figure(
    diag: pd.DataFrame, *, label: str = "Hs [m]", caption: str = ""
) -> Figure:
    """Mean residual life (with its 95 % band), GPD shape and modified scale against the
    threshold (:func:`wxops.weather.extremes.diagnostics.threshold_diagnostics`)."""
    with styled():
        fig, axes = new_figure(1, 3)
        u = diag["threshold"]
        axes[0].plot(u, diag["mean_excess"], "-o", ms=3, color=_COLORS[0])
        axes[0].fill_between(
            u, diag["mean_excess_low"], diag["mean_excess_high"], color=_COLORS[0], alpha=0.15, lw=0
        )
        axes[0].set_ylabel(f"mean excess {label}")
        axes[1].plot(u, diag["shape"], "-o", ms=3, color=_COLORS[1])
        axes[1].axhline(0, color="#555", lw=0.6)
        axes[1].set_ylabel("GPD shape")
        axes[2].plot(u, diag["modified_scale"], "-o", ms=3, color=_COLORS[2])
        axes[2].set_ylabel("modified scale [units]")
        for a in axes:
            a.set_xlabel(f"threshold {label}")
        add_caption(fig, caption)
    return fig


def contour_figure(
    contours: Sequence[tuple[float, pd.DataFrame]],
    data: pd.DataFrame | None = None,
    *,
    caption: str = "",
    checks: pd.DataFrame | None = None,
) -> Figure:
    """IFORM contours ``[(T, frame with hs and tz|tp)]`` over the record's sea states.

    ``checks`` (:func:`wxops.weather.longterm.contour_checks`' table): each contour's POT/GPD
    estimate of the same return period as a dashed line with its interval as a band, and the
    record maximum as a dotted line.
    """
    with styled():
        fig, ax = new_figure()
        p = next(c for c in contours[0][1].columns if c != "hs")
        if data is not None and {"hs", p} <= set(data.columns):
            d = data[["hs", p]].dropna()
            if len(d) > 20000:
                d = d.iloc[:: len(d) // 20000 + 1]
            ax.plot(d[p], d["hs"], ".", ms=1, color="#999", alpha=0.4, label="sea states")
        for k, (T, c) in enumerate(contours):
            closed = pd.concat([c, c.iloc[:1]])
            ax.plot(
                closed[p],
                closed["hs"],
                "-",
                color=_COLORS[k % len(_COLORS)],
                lw=1.4,
                label=f"{T:g}-year contour",
            )
        if checks is not None and len(checks):
            ck = checks.set_index("return_period_y")
            for k, (T, _) in enumerate(contours):
                if T not in ck.index:
                    continue
                col = _COLORS[k % len(_COLORS)]
                r = ck.loc[T]
                ax.axhline(r["pot_hs_m"], color=col, ls="--", lw=0.9, label=f"{T:g}-year POT/GPD")
                ax.axhspan(r["pot_ci_low_m"], r["pot_ci_high_m"], color=col, alpha=0.08, lw=0)
            ax.axhline(
                float(ck["record_max_m"].iloc[0]), color="k", ls=":", lw=0.9, label="record maximum"
            )
        ax.set_xlabel(f"{p.capitalize()} [s]")
        ax.set_ylabel("Hs [m]")
        ax.legend(fontsize=7)
        add_caption(fig, caption)
    return fig


def hours_below_figure(summary: pd.DataFrame, *, caption: str = "") -> Figure:
    """Mean hours per month below each threshold, with the P10-P90 range across years
    (:func:`wxops.weather.climate_tables.hours_below_summary` by month)."""
    with styled():
        fig, ax = new_figure()
        thr = sorted(summary["threshold"].unique())
        w = 0.8 / max(len(thr), 1)
        for k, t in enumerate(thr):
            g = summary[summary["threshold"] == t].sort_values("month")
            x = g["month"].to_numpy() + (k - (len(thr) - 1) / 2) * w
            ax.bar(x, g["hours_mean_h"], width=w, color=_COLORS[k % len(_COLORS)], label=f"< {t:g}")
            ax.vlines(x, g["hours_p10_h"], g["hours_p90_h"], color="#333", lw=0.8)
        ax.set_xticks(range(1, 13), _MONTHS)
        ax.set_ylabel("hours below threshold per month (mean, P10-P90)")
        ax.legend(fontsize=7, title="threshold")
        add_caption(fig, caption)
    return fig


def window_start_figure(tables: Sequence[tuple[str, pd.DataFrame]], *, caption: str = "") -> Figure:
    """Probability that a window starts on each day / week of the year, one line per
    ``(label, table)`` of :func:`wxops.weather.climate_tables.window_start_probability`."""
    with styled():
        fig, ax = new_figure()
        for k, (lab, t) in enumerate(tables):
            key = "day" if "day" in t.columns else "week"
            x = t[key].to_numpy() if key == "day" else (t[key].to_numpy() - 0.5) * 7
            ax.plot(
                x,
                t["p_start"],
                "-" if key == "day" else "-o",
                ms=3,
                color=_COLORS[k % len(_COLORS)],
                label=lab,
            )
        edges = np.cumsum([0, 31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31])
        ax.set_xticks(edges[:-1] + 15, _MONTHS)
        ax.set_xlim(0, 366)
        ax.set_ylim(0, 1)
        ax.set_ylabel("share of years with a window starting")
        ax.legend(fontsize=7)
        add_caption(fig, caption)
    return fig
