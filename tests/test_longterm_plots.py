"""The long-term report figures place the library's numbers (nothing recomputed)."""

from __future__ import annotations

import numpy as np
import pytest
from test_extremes_longterm import holdout_like

from wxops.reports.plots.extremes import (
    contour_figure,
    extremes_fit_figure,
    hours_below_figure,
    threshold_diagnostics_figure,
    window_start_figure,
)
from wxops.weather.climate_tables import (
    hours_below,
    hours_below_summary,
    window_start_probability,
)
from wxops.weather.extremes.analysis import fit_extremes

pytestmark = pytest.mark.filterwarnings("ignore::wxops.weather.errors.WxopsWarning")


def test_fit_figure_draws_the_curve_and_the_sample():
    df = holdout_like(12, seed=2)
    r = fit_extremes(df, by="season", n_boot=20, diagnostics=True)
    fig = extremes_fit_figure(r, ["all", "DJF"], caption="synthetic")
    ax = fig.axes[0]
    cur = r.curve("all")
    line = ax.lines[0]
    assert np.allclose(line.get_ydata(), cur["value"], equal_nan=True)
    # the curve passes through the table's values at the table's return periods
    tab = r.table[r.table.period == "all"]
    assert r.curve("all", tab["return_period_y"])["value"].to_numpy() == pytest.approx(
        tab["value"].to_numpy(), rel=1e-10
    )
    pts = ax.lines[1]
    emp = r.empirical("all")
    assert len(pts.get_xdata()) == int((emp["return_period_y"] >= 0.1).sum())
    d = threshold_diagnostics_figure(r.diagnostics)
    assert np.allclose(d.axes[0].lines[0].get_ydata(), r.diagnostics["mean_excess"])


@pytest.mark.parametrize("method", ["gev", "weibull3"])
def test_fit_figure_for_block_maxima_and_sea_states(method):
    r = fit_extremes(holdout_like(10, seed=3), method=method, n_boot=10)
    fig = extremes_fit_figure(r)
    assert np.allclose(fig.axes[0].lines[0].get_ydata(), r.curve("all")["value"], equal_nan=True)
    assert method.upper()[:3] in fig.axes[0].get_title().upper()


def test_other_figures_render():
    df = holdout_like(6, seed=4, gaps=False)
    h = hours_below_summary(hours_below(df, "hs", [1, 2]))
    f = hours_below_figure(h)
    assert len(f.axes[0].patches) == 24  # 12 months x 2 thresholds
    w = window_start_probability(df, "hs < 2", 12, by="week")
    f = window_start_figure([("hs < 2, 12 h", w)])
    assert np.allclose(f.axes[0].lines[0].get_ydata(), w["p_start"])
    import pandas as pd

    c = pd.DataFrame({"hs": [1.0, 2.0, 1.0], "tz": [5.0, 6.0, 7.0]})
    f = contour_figure([(10.0, c)])
    assert f.axes[0].lines[0].get_xdata().tolist() == [5.0, 6.0, 7.0, 5.0]
