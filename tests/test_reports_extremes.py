"""The climate section's long-term content is the library's (docs/methods.md 3, 10; issue #14).

One :func:`fit_extremes` call with the section's seasons: the section's numbers equal the
library's for the same inputs, its warnings are the library's, the diagnostics and the IFORM
contours are those of ``weather.extremes`` / ``weather.longterm``. A short real series
(8 years of NORA10) keeps the default tier fast and gives the record-length warning.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest

from wxops.reports.config import SectionConfig
from wxops.reports.sections import climate
from wxops.reports.sections.context import SectionContext
from wxops.weather.extremes.analysis import fit_extremes
from wxops.weather.longterm import fit_joint_model, iform_contour

pytestmark = pytest.mark.filterwarnings("ignore::wxops.weather.errors.WxopsWarning")


@pytest.fixture(scope="module")
def short(real_data):
    from wxops.weather.readers import read_file

    f = read_file(real_data / "nora10" / "NORA_test.txt")[0].frame
    f = f[f.index < "1966-01-01"].copy()
    f.attrs["step_h"] = 3.0
    return f


def _section(df, **options):
    opts = climate.SPEC.defaults()
    opts.update(variables=["hs"], **options)
    ctx = SectionContext(store=None, site="n", series=df, info={}, caption="NORA10, 8 years")
    return climate.build(ctx, SectionConfig("climate", opts))


def _table(sec, name):
    return next(t for t in sec.tables if t.name == name).frame


@pytest.fixture(scope="module")
def pot(short):
    return _section(
        short, seasons=["winter=Oct-Mar", "summer=Apr-Sep"], return_periods_y=[1, 10, 25]
    )


def test_section_numbers_are_the_library_fit(short, pot):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        want = fit_extremes(
            short,
            "hs",
            by="season",
            seasons=["winter=Oct-Mar", "summer=Apr-Sep"],
            return_periods=[1, 10, 25],
            diagnostics=True,
        )
    t = want.table
    wide = _table(pot, "return_hs")
    assert list(wide.index) == ["all", "winter", "summer"]
    for _, r in t.iterrows():
        assert wide.loc[r["period"], f"hs_{r['return_period_y']:g}y"] == pytest.approx(
            r["value"], rel=1e-12
        )
    long = _table(pot, "return_hs_detail")
    np.testing.assert_allclose(long["ci_low"], t["ci_low"], rtol=1e-12)
    np.testing.assert_allclose(long["ci_high"], t["ci_high"], rtol=1e-12)
    # the year is derived from the section's two seasons, so it is never below either
    for T in (1, 10, 25):
        col = f"hs_{T}y"
        assert wide.loc["all", col] >= wide[col].drop("all").max() - 1e-9
    assert any("year from winter, summer: F_year = prod F" in x for x in pot.text)
    assert str(t["method"].iloc[0]) in " ".join(pot.text)
    pd.testing.assert_frame_equal(_table(pot, "threshold_diagnostics"), want.diagnostics)
    assert sorted(pot.warnings) == sorted(set(want.warnings))
    assert any("8.0 years" in w or "20 years" in w for w in pot.warnings)  # record length


def test_section_figures_place_the_fit(short, pot):
    names = [f.name for f in pot.figures]
    for n in ("return_hs", "extremes_fit", "threshold_diagnostics", "contours"):
        assert n in names
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        want = fit_extremes(
            short,
            "hs",
            by="season",
            seasons=["winter=Oct-Mar", "summer=Apr-Sep"],
            return_periods=[1, 10, 25],
        )
    fig = next(f for f in pot.figures if f.name == "extremes_fit").figure
    np.testing.assert_allclose(
        fig.axes[0].lines[0].get_ydata(), want.curve("all")["value"], rtol=1e-10
    )


def test_section_contours_are_the_long_term_module(short, pot):
    model = fit_joint_model(short)
    got = _table(pot, "contours")
    assert got["return_period_y"].tolist() == [1.0, 10.0, 100.0]
    for _, r in got.iterrows():
        c = iform_contour(model, r["return_period_y"])
        assert r["hs_max_m"] == pytest.approx(c["hs"].max(), rel=1e-12)
    fig = next(f for f in pot.figures if f.name == "contours").figure
    lines = [ln for ln in fig.axes[0].lines if "contour" in str(ln.get_label())]
    c100 = iform_contour(model, 100.0)
    np.testing.assert_allclose(lines[-1].get_ydata()[:-1], c100["hs"], rtol=1e-12)


@pytest.mark.slow  # ~3 s: GEV bootstrap twice
def test_section_method_option_and_warnings(short):
    sec = _section(
        short, method="gev", return_periods_y=[10], diagnostics=True, contours_return_periods=[]
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        want = fit_extremes(short, "hs", by="season", method="gev", return_periods=[10])
    wide = _table(sec, "return_hs")
    np.testing.assert_allclose(
        wide["hs_10y"].to_numpy(),
        want.table.set_index("period").loc[wide.index, "value"],
        rtol=1e-12,
    )
    assert "GEV" in " ".join(sec.text)
    assert "threshold_diagnostics" not in [t.name for t in sec.tables]  # POT only
    assert "contours" not in [t.name for t in sec.tables]
    assert sorted(sec.warnings) == sorted(set(want.warnings))


@pytest.mark.slow  # ~4 s: 12 synthetic years fitted twice
def test_section_flags_record_maximum_and_second_population():
    """A synthetic holdout-like series with late-summer cyclones: both warnings reach the section."""
    from test_extremes_longterm import holdout_like

    df = holdout_like(12, seed=3, cyclones=True)
    sec = _section(df, return_periods_y=[10], contours_return_periods=[], diagnostics=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        want = fit_extremes(df, "hs", by="season", return_periods=[10])
    assert sorted(sec.warnings) == sorted(set(want.warnings))
    assert any(w.startswith("second population") for w in sec.warnings)


def test_section_options_are_validated():
    from wxops.reports.config import parse_config
    from wxops.weather.errors import ConfigError

    with pytest.raises(ConfigError, match="method"):
        parse_config({"climate": {"method": "gumbel"}})
