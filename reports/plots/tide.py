"""Plots of the Tide section: the predicted tide with its tidal windows (docs/tides.md)."""

from __future__ import annotations

import pandas as pd
from matplotlib.figure import Figure

from wxops.reports.style import add_caption, new_figure, styled

__all__ = ["tide_prediction_figure"]


def tide_prediction_figure(
    predicted: pd.DataFrame,
    windows: pd.DataFrame,
    criterion: str,
    caption: str,
    *,
    measured: pd.Series | None = None,
    datum: str = "",
) -> Figure:
    """The predicted tide [m] over time, the tidal windows shaded, the measured level if given.

    Parameters
    ----------
    predicted : ``tide`` on a UTC index (:func:`wxops.weather.tide.predict.tide_frame`).
    windows : :func:`wxops.weather.tide.windows.tidal_windows` of it (``start``, ``end``).
    criterion : the windows' criterion (legend).
    measured : a measured level on the same time axis, drawn under the prediction.
    """
    with styled():
        fig, ax = new_figure(height_in=3.4)
        if measured is not None and len(measured):
            ax.plot(measured.index, measured.to_numpy(), color="#999999", lw=0.8, label="measured")
        ax.plot(
            predicted.index,
            predicted["tide"].to_numpy(),
            color="#2166ac",
            lw=1.0,
            label="predicted tide",
        )
        spans = zip(
            pd.DatetimeIndex(windows["start"]), pd.DatetimeIndex(windows["end"]), strict=True
        )
        for i, (t0, t1) in enumerate(spans):
            ax.axvspan(
                t0,
                t1,
                color="#fdb863",
                alpha=0.45,
                lw=0,
                label=f"windows: {criterion}" if i == 0 else None,
            )
        ax.set_ylabel(f"level [m{(' above ' + datum) if datum else ''}]")
        ax.set_xlabel("time (UTC)")
        ax.legend(loc="upper right", fontsize=7, ncols=3)
        add_caption(fig, caption)
    return fig
