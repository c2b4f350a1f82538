"""Fleet campaign figures (docs/methods.md 9): cost by start month, fleet comparison, vessel timeline.

Figures render results of :mod:`wxops.activities.fleet` (a ``fleet_summary`` table, a
``timeline`` of one start); :func:`campaign_items` is the campaign section's glue for a fleet
file (it runs the simulation through the activities package, as the section does for networks).
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from wxops.reports.cells import count_text
from wxops.reports.style import PALETTE, add_caption, new_figure, styled

__all__ = [
    "STATE_COLOURS",
    "campaign_items",
    "cost_band_figure",
    "fleet_comparison_figure",
    "timeline_figure",
]

#: One colour per vessel state (docs/methods.md 9).
STATE_COLOURS = {
    "working": PALETTE[2],
    "waiting": "#BBBBBB",
    "transit": PALETTE[0],
    "port": PALETTE[4],
}


def _refuse_overflow(fleet: Any, res: Any) -> None:
    """Costs, fuel and CO2 are sums of finite inputs: a non-finite one (beyond 1.8e308) is an
    overflow from a huge rate, fuel or mobilisation value, refused naming the fleet file."""
    from wxops.weather.errors import DataError

    names = {"base_cost": "planned cost", "cost": "cost", "fuel_t": "fuel", "co2_t": "CO2"}
    for what, label in names.items():
        v = np.asarray(getattr(res, what, np.nan), dtype=float)
        if np.isinf(v).any() or (what == "base_cost" and not np.isfinite(v).all()):
            where = f"{fleet.source}" if getattr(fleet, "source", None) else f"fleet {fleet.name!r}"
            raise DataError(
                f"{where}: the {label} overflows (beyond 1.8e308): a rate, fuel_t_per_day, mobilisation or "
                f"co2_per_t_fuel value is far too large"
            )


def cost_band_figure(summary: pd.DataFrame, fleet: str, currency: str, caption: str) -> Figure:
    """Cost per start period: the P10-P90 band and P50 [million currency], CO2 P50 beneath."""
    x = np.arange(len(summary))
    with styled():
        fig, (ax, bx) = new_figure(2, 1, height_in=5.0, sharex=True)
        ax.fill_between(
            x,
            summary["cost_p10"] / 1e6,
            summary["cost_p90"] / 1e6,
            alpha=0.2,
            color=PALETTE[1],
            lw=0,
            label="P10-P90",
        )
        ax.plot(x, summary["cost_p50"] / 1e6, "o-", color=PALETTE[1], label="P50")
        ax.plot(x, summary["cost_mean"] / 1e6, "s:", color=PALETTE[6], ms=3, label="mean")
        ax.set_ylabel(f"cost [million {currency}]")
        ax.set_title(f"{fleet}: cost by start period")
        ax.legend(ncols=3, fontsize=7)
        bx.bar(x, summary["co2_p50_t"] / 1e3, color=PALETTE[2], label="CO2 P50")
        bx.set_ylabel("CO2 [kt]")
        bx.set_xticks(x, summary["period"].tolist())
        bx.set_xlabel("start period")
        bx.legend(fontsize=7)
        add_caption(fig, caption)
    return fig


def fleet_comparison_figure(
    summaries: dict[str, pd.DataFrame], currency: str, caption: str
) -> Figure:
    """Fleet options side by side per start period: P50 duration (P10-P90 bars) and P50 cost."""
    with styled():
        fig, (ax, bx) = new_figure(2, 1, height_in=5.2, sharex=True)
        k = len(summaries)
        w = 0.8 / max(k, 1)
        labels: list[str] = []
        for i, (name, s) in enumerate(summaries.items()):
            x = np.arange(len(s)) + (i - (k - 1) / 2) * w
            labels = s["period"].tolist()
            c = PALETTE[i % len(PALETTE)]
            ax.errorbar(
                x,
                s["p50_h"] / 24.0,
                yerr=[(s["p50_h"] - s["p10_h"]) / 24.0, (s["p90_h"] - s["p50_h"]) / 24.0],
                fmt="o",
                color=c,
                ms=4,
                capsize=2,
                label=name,
            )
            bx.bar(x, s["cost_p50"] / 1e6, width=w, color=c, label=name)
        ax.set_ylabel("duration P50 (P10-P90) [days]")
        ax.set_title("fleet options by start period")
        ax.legend(fontsize=7)
        bx.set_ylabel(f"cost P50 [million {currency}]")
        bx.set_xticks(np.arange(len(labels)), labels)
        bx.set_xlabel("start period")
        add_caption(fig, caption)
    return fig


def timeline_figure(
    segments: pd.DataFrame, start: pd.Timestamp, fleet: str, caption: str, title_note: str = ""
) -> Figure:
    """Per-vessel state timeline of one start (``wxops.activities.fleet.simulate.timeline``): waiting
    ``[ready, begin)`` in grey, then the activity's state ``[begin, end)`` (an interruptible
    activity's pauses are drawn before its work)."""
    t0 = pd.Timestamp(start)
    vessels = list(dict.fromkeys(segments["vessel"]))
    with styled():
        fig, ax = new_figure(height_in=max(2.2, 1.2 + 0.5 * len(vessels)))

        def days(col: str) -> np.ndarray:
            return (segments[col] - t0).dt.total_seconds().to_numpy() / 86400.0

        r, b, e = days("ready"), days("begin"), days("end")
        y = segments["vessel"].map({v: i for i, v in enumerate(vessels)}).to_numpy()
        wait = b > r
        ax.barh(
            y[wait],
            (b - r)[wait],
            left=r[wait],
            height=0.6,
            color=STATE_COLOURS["waiting"],
            label="waiting",
        )
        for state in ("port", "transit", "working"):
            sel = (segments["state"] == state).to_numpy() & (e > b)
            if sel.any():
                ax.barh(
                    y[sel],
                    (e - b)[sel],
                    left=b[sel],
                    height=0.6,
                    color=STATE_COLOURS[state],
                    label=state,
                )
        ax.set_yticks(np.arange(len(vessels)), vessels)
        ax.invert_yaxis()
        ax.set_xlabel(f"days after the start {t0:%Y-%m-%d %H:%M} UTC")
        ax.set_title(f"{fleet}: vessel states {title_note}".strip())
        ax.legend(ncols=4, fontsize=7, loc="lower right")
        add_caption(fig, caption)
    return fig


def campaign_items(
    series: pd.DataFrame,
    fleets: list[Any],
    starts: pd.DatetimeIndex,
    *,
    by: str,
    max_gap_h: float,
    caption: str,
) -> tuple[list[Any], list[Any]]:
    """Tables and figures of the campaign section for fleet files: per fleet its summary, cost
    band and median-start timeline; with two or more fleets, their comparison."""
    from wxops.activities.fleet.simulate import simulate_fleet, timeline
    from wxops.activities.fleet.summaries import SUMMARY_COLUMNS, fleet_summary, median_start
    from wxops.reports.model import FigureItem, Table

    tables: list[Any] = []
    figures: list[Any] = []
    summaries: dict[str, pd.DataFrame] = {}
    currency = fleets[0].currency if fleets else ""
    for fleet in fleets:
        with np.errstate(over="ignore", invalid="ignore"):  # an overflow is refused below
            res = simulate_fleet(series, fleet, starts=starts, max_gap_h=max_gap_h)
        _refuse_overflow(fleet, res)
        with np.errstate(over="ignore", invalid="ignore"):
            summ = fleet_summary(res, by=by)
        summaries[fleet.name] = summ
        tables.append(
            Table(
                f"{fleet.name}_cost_by_{by}",
                f"{fleet.name}: duration [h], cost [{fleet.currency}] and CO2 [t] by start {by}",
                summ[list(SUMMARY_COLUMNS)],
                floatfmt="{:.0f}",
                note=f"{count_text(res.n_starts, 'start')}, {res.n_censored} censored ({res.n_censored_gap} by data gaps); "
                f"without weather {res.base_h:g} h and {res.base_cost:,.0f} {fleet.currency}; utilisation "
                + ", ".join(f"{v} {u:.0%}" for v, u in res.utilisation().items())
                + ".",
            )
        )
        figures.append(
            FigureItem(
                f"{fleet.name}_cost",
                f"{fleet.name}: cost by start {by}",
                partial(cost_band_figure, summ, fleet.name, fleet.currency, caption),
            )
        )
        t_med = res.start[median_start(res)]
        segs = timeline(series, fleet, t_med, max_gap_h=max_gap_h)
        d = res.duration_h[median_start(res)]
        figures.append(
            FigureItem(
                f"{fleet.name}_timeline",
                f"{fleet.name}: vessel states of the median start",
                partial(
                    timeline_figure,
                    segs,
                    t_med,
                    fleet.name,
                    caption,
                    f"{t_med:%Y-%m-%d} ({d / 24:.1f} days)",
                ),
            )
        )
    if len(summaries) >= 2:
        figures.append(
            FigureItem(
                "fleet_comparison",
                "fleet options compared",
                partial(fleet_comparison_figure, summaries, currency, caption),
            )
        )
    return tables, figures
