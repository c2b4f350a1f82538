"""Plot of the Go/no-go section: the forecast against OP_WF and OP_LIM, the T_R window shaded."""

from __future__ import annotations

import re

import matplotlib.dates as mdates
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from wxops.reports.plots.climate import LABELS
from wxops.reports.style import PALETTE, add_caption, new_figure, styled

__all__ = ["forecast_figure", "limit_lines"]


def _num(v) -> float | None:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    return f if np.isfinite(f) else None


def _unit(param: str) -> str:
    """`` m`` for Hs, `` m/s`` for wind speed, from the axis label (empty when unknown)."""
    m = re.search(r"\[(.*)\]", LABELS.get(param, ""))
    return f" {m.group(1)}" if m else ""


def limit_lines(limits: dict) -> dict[str, list[tuple[str, float | None, float | None]]]:
    """Per parameter: ``(label, op_lim, op_wf)`` from a decision's ``limits`` dict.

    Network operations key their limits ``"activity:parameter"``; a limit given
    as a table has no single OP_LIM (``None``) and its OP_WF is the minimum over
    the window, as :func:`wxops.activities.gonogo.decision.decide` reports it.
    """
    out: dict[str, list] = {}
    for key, v in limits.items():
        param = key.split(":")[-1]
        label = key.split(":")[0] if ":" in key else ""
        out.setdefault(param, []).append((label, _num(v.get("op_lim")), _num(v.get("op_wf"))))
    return out


def forecast_figure(decision, forecast: pd.DataFrame, caption: str) -> Figure:
    """One panel per limited parameter: forecast, OP_LIM, OP_WF, T_R window, GO windows."""
    lines = limit_lines(decision.limits)
    params = [p for p in lines if p in forecast.columns] or list(forecast.columns[:1])
    t = pd.DatetimeIndex(forecast.index)
    t = t.tz_convert("UTC").tz_localize(None) if t.tz is not None else t

    def naive(x):
        x = pd.Timestamp(x)
        return x.tz_convert("UTC").tz_localize(None) if x.tzinfo is not None else x

    with styled():
        fig, axes = new_figure(len(params), 1, height_in=1.2 + 2.0 * len(params), sharex=True)
        axes = np.atleast_1d(axes)
        for ax, p in zip(axes, params):
            ax.plot(
                t,
                forecast[p].to_numpy(dtype=float),
                "-",
                color="#000",
                lw=1.4,
                label=f"forecast {LABELS.get(p, p).split(' [')[0]}",
            )
            u = _unit(p)
            for k, (lab, op_lim, op_wf) in enumerate(lines.get(p, [])):
                sfx = f" ({lab})" if lab else ""
                if op_lim is not None:
                    ax.axhline(
                        op_lim,
                        color=PALETTE[1],
                        ls="--",
                        lw=1.1,
                        label=f"OP_LIM {op_lim:.4g}{u}{sfx}",
                    )
                if op_wf is not None:
                    ax.axhline(
                        op_wf, color=PALETTE[0], ls="-", lw=1.3, label=f"OP_WF {op_wf:.4g}{u}{sfx}"
                    )
            checked = [a for a in (decision.activities or []) if a.get("checked")]
            if checked:  # a network: each continuous activity's own T_R window, in sequence
                for k, a in enumerate(checked):
                    ax.axvspan(
                        naive(a["start"]),
                        naive(a["window_end"]),
                        color="#f4a582",
                        alpha=0.35 if k % 2 == 0 else 0.2,
                        lw=0,
                        label="T_R windows of the activities" if k == 0 else None,
                    )
            else:
                ax.axvspan(
                    naive(decision.planned_start),
                    naive(decision.window_end),
                    color="#f4a582",
                    alpha=0.35,
                    lw=0,
                    label=f"T_R window ({decision.t_r_h:g} h)",
                )
            for w in decision.go_windows:
                ax.axvspan(
                    naive(w["start"]), naive(w["end"]), ymin=0, ymax=0.06, color="#1b7837", lw=0
                )
            if decision.earliest_go is not None:
                ax.axvline(
                    naive(decision.earliest_go),
                    color="#1b7837",
                    lw=1.2,
                    ls=":",
                    label="earliest GO start",
                )
            ax.set_ylabel(LABELS.get(p, p))
            # beside the panel, never over the forecast curve it explains
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=7)
        axes[-1].set_xlabel("valid time [UTC] (green strip: GO windows)")
        axes[-1].xaxis.set_major_formatter(mdates.DateFormatter("%d %b\n%H:%M"))
        issued = (
            f"issued {decision.issued:%Y-%m-%d %H:%M} UTC" if decision.issued is not None else ""
        )
        # on the figure, not the first panel: the panel is narrowed by the legend beside it
        fig.suptitle(
            f"{decision.operation}: {decision.decision} for the start "
            f"{decision.planned_start:%Y-%m-%d %H:%M} UTC ({issued})",
            fontsize=10,
        )
        add_caption(fig, caption)
    return fig
