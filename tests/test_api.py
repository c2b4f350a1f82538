"""The Python API's long-term analyses equal the library functions (issue #14, docs/methods.md 10)."""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest
from helpers import bundled_store
from matplotlib.figure import Figure

pytestmark = pytest.mark.filterwarnings("ignore::wxops.weather.errors.WxopsWarning")


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    import wxops.api as api

    db = bundled_store(tmp_path_factory.mktemp("api") / "wxops.duckdb", "nora10")
    return api.open(db).site("nora10")


def _quiet(f, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return f(*a, **k)


def test_extremes_is_fit_extremes(site):
    from wxops.weather.extremes.analysis import fit_extremes

    r = site.extremes(
        "hs", by="season", method="pot", diagnostics=True, n_boot=20, return_periods=[1, 10]
    )
    want = _quiet(
        fit_extremes,
        site.series(),
        "hs",
        by="season",
        method="pot",
        diagnostics=True,
        n_boot=20,
        return_periods=[1, 10],
    )
    pd.testing.assert_frame_equal(r.table, want.table)
    assert r.meta["warnings"] == want.warnings
    pd.testing.assert_frame_equal(r.diagnostics, want.diagnostics)
    assert r.table["period"].iloc[0] == "all"
    assert {"mean_excess", "shape", "modified_scale"} <= set(r.diagnostics.columns)
    assert sorted(r.plot.__dir__()) == ["diagnostics", "fit", "return_levels"]


@pytest.mark.slow  # ~3 s: the goodness-of-fit figure draws bootstrap curves
def test_extremes_plots_are_the_report_figures(site):
    from wxops.weather.extremes.analysis import fit_extremes

    r = site.extremes("hs", by="season", diagnostics=True, n_boot=20, return_periods=[1, 10])
    want = _quiet(
        fit_extremes,
        site.series(),
        "hs",
        by="season",
        diagnostics=True,
        n_boot=20,
        return_periods=[1, 10],
    )
    fig = r.plot.fit(periods=["all", "DJF"])
    assert isinstance(fig, Figure)
    np.testing.assert_allclose(
        fig.axes[0].lines[0].get_ydata(), want.curve("all")["value"], rtol=1e-10
    )
    d = r.plot.diagnostics()
    np.testing.assert_allclose(d.axes[0].lines[0].get_ydata(), want.diagnostics["mean_excess"])


def test_extremes_methods_and_no_diagnostics(site):
    from wxops.weather.extremes.analysis import fit_extremes

    r = site.extremes("hs", method="gev", n_boot=0, return_periods=[10])
    want = _quiet(fit_extremes, site.series(), "hs", method="gev", n_boot=0, return_periods=[10])
    pd.testing.assert_frame_equal(r.table, want.table)
    assert r.diagnostics is None
    with pytest.raises(ValueError, match="diagnostics=True"):
        r.plot.diagnostics()
    assert isinstance(r.plot(), Figure)  # the return-level figure, as before


def test_contours_are_iform_contour(site):
    from wxops.weather.longterm import fit_joint_model, iform_contour

    r = site.contours(return_periods=[1, 100])
    model = fit_joint_model(site.series())
    assert r.meta["period"] == model.period == "tp"  # NORA10 has Tp, not Tz
    for t in (1.0, 100.0):
        got = r.table[r.table.return_period_y == t][["hs", "tp"]].reset_index(drop=True)
        pd.testing.assert_frame_equal(got, iform_contour(model, t))
    assert r.meta["model"] == model.as_dict()
    fig = r.plot.contours()
    lines = [ln for ln in fig.axes[0].lines if "contour" in str(ln.get_label())]
    assert len(lines) == 2
    np.testing.assert_allclose(lines[1].get_ydata()[:-1], iform_contour(model, 100.0)["hs"])


def test_design_is_design_criteria(site):
    from wxops.weather.extremes.analysis import fit_extremes
    from wxops.weather.longterm import design_criteria

    r = site.design(t_r_h=120, months="Jun-Aug", return_period_y=10, n_boot=20)
    want = _quiet(
        design_criteria, site.series(), t_r_h=120, months="Jun-Aug", return_period_y=10, n_boot=20
    )
    row = r.table.iloc[0]
    for k in (
        "hs_design_m",
        "ci_low_m",
        "ci_high_m",
        "tz_min_s",
        "tz_max_s",
        "t_r_h",
        "return_period_y",
    ):
        assert row[k] == pytest.approx(want[k], rel=1e-12)
    assert r.meta["notes"] == want["notes"] and r.meta["warnings"] == want["warnings"]
    # the figure draws the fit the design value came from
    fit = _quiet(
        fit_extremes,
        site.series(),
        "hs",
        by="season",
        seasons=["ops=Jun-Aug"],
        return_periods=[10],
        n_boot=20,
    )
    fig = r.plot.fit()
    np.testing.assert_allclose(
        fig.axes[0].lines[0].get_ydata(), fit.curve("ops")["value"], rtol=1e-10
    )
    assert fit.curve("ops", [10.0])["value"].iloc[0] == pytest.approx(row["hs_design_m"], rel=1e-9)
