"""Reports on the bundled data: the figures (titles, axes, legends, plotted values).

One store per session (NORA10 + NDBC 44007 + two hindcast-as-forecast issues
cut from NORA10), one full report built from data/examples/report.toml plus a
second limit table (the session fixtures ``rstore`` and ``report`` of conftest.py);
each test calls the analysis function itself and compares.
The go/no-go figure: test_reports_gonogo.py.
"""

from __future__ import annotations

import numpy as np
import pytest


def test_return_level_figure_names_its_band(report):
    fig = next(f for f in report.section("climate").figures if f.name == "return_hs").figure
    assert (
        fig.axes[0].get_title() == "Return-period Hs by season (shaded: 90 % confidence interval)"
    )
    assert (
        fig.axes[0].get_xlabel() == "return period [years]" and fig.axes[0].get_ylabel() == "Hs [m]"
    )


def test_hs_exceedance_reaches_the_record_maximum(report, series):
    fig = next(f for f in report.section("climate").figures if f.name == "exceedance").figure
    x, y = fig.axes[0].lines[0].get_data()
    hs = series["hs"].dropna()
    assert x[-1] == hs.max() and y[-1] == pytest.approx((hs == hs.max()).sum() / hs.size)


def test_calm_durations_on_weibull_paper():
    from wxops.reports.plots.persistence import calm_weibull_figure

    d = np.array([3.0, 6.0, 6.0, 9.0, 15.0, 30.0, 60.0])
    fit = {"scale_h": 20.0, "shape": 1.1, "ks": 0.2, "method": "mle"}
    fig = calm_weibull_figure(d, fit, 2, "hs < 2", "cap")
    ax = fig.axes[0]
    x, y = ax.lines[0].get_data()
    f = (np.arange(1, 8) - 0.3) / 7.4  # median ranks
    np.testing.assert_allclose(x, np.log(np.sort(d)))
    np.testing.assert_allclose(y, np.log(-np.log(1 - f)))
    xl, yl = ax.lines[1].get_data()
    np.testing.assert_allclose(yl, 1.1 * (xl - np.log(20.0)))  # F = 1 - exp(-(t/tc)^beta)
    legend = " ".join(t.get_text() for t in ax.get_legend().get_texts())
    assert f"critical {1.36 / np.sqrt(7):.3f}" in legend and "passes" in legend
    assert "censored, not plotted: 2" in legend
    assert ax.get_xlabel() == "ln t [ln h]" and ax.get_ylabel() == "ln(-ln(1 - F)) [-]"


def test_exceedance_panels_per_season_and_wow_p50_visible(report):
    sec = report.section("campaign")
    fig = next(f for f in sec.figures if f.name.endswith("_exceedance")).figure
    titles = [ax.get_title() for ax in fig.axes if ax.get_visible()]
    assert titles == ["Dec-Feb", "Mar-May", "Jun-Aug", "Sep-Nov"]
    for ax in fig.axes:
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert labels[0] == "all starts" and len(labels) == 4  # the year and three months
    perc = next(f for f in sec.figures if f.name.endswith("_percentiles")).figure
    bx = perc.axes[1]
    p90, p50 = bx.containers[0], bx.containers[1]
    # the narrower P50 bar is drawn in front of the P90 one, never hidden behind it
    assert all(
        b.get_width() < a.get_width() and b.get_zorder() >= a.get_zorder() for a, b in zip(p90, p50)
    )
    assert all(b.get_height() <= a.get_height() + 1e-9 for a, b in zip(p90, p50))
