"""Return-period values: GPD fit, declustering, return level formula, peer check, warnings."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from helpers import nora10_hs
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy import stats

from wxops.weather.errors import DataError, InputError, RecordLengthWarning
from wxops.weather.extremes.analysis import return_levels
from wxops.weather.extremes.gpd import decluster_peaks, fit_gpd, gpd_return_level


def synthetic(years: float, step_h: float = 3.0, seed: int = 0) -> pd.DataFrame:
    n = int(years * 8766 / step_h)
    idx = pd.date_range(
        "2000-01-01", periods=n, freq=pd.Timedelta(hours=step_h), tz="UTC", name="time"
    )
    rng = np.random.default_rng(seed)
    z = np.convolve(rng.normal(0, 1, n), np.ones(8) / 8, mode="same")
    df = pd.DataFrame({"hs": np.exp(0.6 + 0.9 * z)}, index=idx)
    df.attrs["step_h"] = step_h
    return df


@pytest.mark.parametrize("c", [-0.3, -0.1, 0.0, 0.2])
def test_fit_gpd_equals_scipy(c):
    x = stats.genpareto.rvs(c, scale=1.5, size=80, random_state=11)
    xi, sigma = fit_gpd(x)
    cs, _, ss = stats.genpareto.fit(x, floc=0)
    assert xi[0] == pytest.approx(cs, abs=2e-4)
    assert sigma[0] == pytest.approx(ss, rel=2e-4)


def test_fit_gpd_vectorised_rows():
    x = stats.genpareto.rvs(0.1, scale=1.0, size=(5, 60), random_state=2)
    xi, sigma = fit_gpd(x)
    for i in range(5):
        # one row: Brent's method; many rows: the vectorised golden section. Both stop at the
        # optimum to the precision a flat likelihood allows (~sqrt(machine epsilon))
        a, b = fit_gpd(x[i])
        assert (xi[i], sigma[i]) == pytest.approx((a[0], b[0]), rel=1e-6)


def test_decluster_against_loop():
    rng = np.random.default_rng(3)
    v = rng.gamma(2.0, 1.0, 3000)
    v[rng.random(3000) < 0.05] = np.nan
    t = np.arange(3000) * 3.0
    got = decluster_peaks(v, t, 4.0, 48.0)
    peaks, cur, last = [], None, None
    for ti, vi in zip(t, v):
        if np.isnan(vi) or vi <= 4.0:
            continue
        if last is not None and ti - last <= 48.0:
            cur = max(cur, vi)
        else:
            if cur is not None:
                peaks.append(cur)
            cur = vi
        last = ti
    peaks.append(cur)
    assert got.tolist() == peaks


def test_return_level_formula_against_scipy_isf():
    u, c, s, lam = 5.0, -0.15, 1.2, 4.0
    T = np.array([1.0, 3.0, 10.0, 25.0])
    want = u + stats.genpareto.isf(1 / (lam * T), c, scale=s)
    assert gpd_return_level(u, c, s, lam, T) == pytest.approx(want, rel=1e-10)
    want0 = u + stats.genpareto.isf(1 / (lam * T), 0.0, scale=s)
    assert gpd_return_level(u, 0.0, s, lam, T) == pytest.approx(want0, rel=1e-10)
    assert np.isnan(gpd_return_level(u, c, s, 0.5, [1.0])[0])  # below the threshold


def test_nora10_against_pyextremes(real_data):
    pyextremes = pytest.importorskip("pyextremes")
    df = nora10_hs(real_data / "nora10" / "NORA_test.txt")
    r = return_levels(df, n_boot=0, annual="fit")  # the year on its own, as pyextremes fits it
    eva = pyextremes.EVA(pd.Series(df["hs"].to_numpy(), index=df.index.tz_localize(None)))
    eva.get_extremes("POT", threshold=r["threshold"].iloc[0], r="48h")
    eva.fit_model("MLE", distribution="genpareto")
    assert len(eva.extremes) == r["n_peaks"].iloc[0]
    theirs, _, _ = eva.get_return_value([1, 3, 5, 10, 25], alpha=None)
    # pyextremes' rate uses the span first-to-last sample; ours the valid hours: 1 step apart
    assert r["value"].to_numpy() == pytest.approx(theirs, rel=2e-4)


def test_bootstrap_interval_and_seasons():
    with pytest.warns(RecordLengthWarning, match="10.0 years"):
        r = return_levels(synthetic(10), by="season", n_boot=100, seed=1)
    assert r["period"].unique().tolist() == ["DJF", "MAM", "JJA", "SON"]
    ok = r.dropna(subset=["value"])
    assert (ok["ci_low"] <= ok["value"]).all() and (ok["value"] <= ok["ci_high"]).all()
    assert (np.diff(ok[ok.period == "JJA"]["value"]) > 0).all()  # longer T, higher value
    assert r["method"].iloc[0].startswith("POT/GPD")


def test_loud_warning_below_5_years():
    with pytest.warns(RecordLengthWarning, match="ONLY 2.0 YEARS"):
        return_levels(synthetic(2), n_boot=0)


def test_errors():
    df = synthetic(21)
    with pytest.raises(InputError, match="single year"):
        return_levels(df, by="year")
    with pytest.raises(DataError, match="available variables: hs"):
        return_levels(df, "tp")
    with pytest.raises(InputError, match="return periods"):
        return_levels(df, return_periods=[0, 10])


def test_rate_counts_covered_time_on_a_finer_grid():
    # the same 3-hourly record on a 1-hour grid (two NaN steps between samples, as hourly
    # waves on a 10-min NDBC grid): same peaks, same years of data, same return values
    df = synthetic(21)
    fine = df.resample("1h").asfreq()
    fine = fine.iloc[:-2] if fine.index[-1] > df.index[-1] else fine
    fine.attrs["step_h"] = 1.0
    a = return_levels(df, n_boot=0, annual="fit")
    b = return_levels(fine, n_boot=0, annual="fit")
    assert b["n_peaks"].tolist() == a["n_peaks"].tolist()
    # covered time: 3 h per sample on both grids, less the 2 h after the last sample
    assert b["years"].iloc[0] == pytest.approx(a["years"].iloc[0] - 2 / 8765.82, rel=1e-12)
    assert b["value"].to_numpy() == pytest.approx(a["value"].to_numpy(), rel=1e-3)


def test_short_record_warning_gives_days():
    with pytest.warns(RecordLengthWarning, match=r"ONLY 0\.08 YEARS \(31 DAYS\)"):
        return_levels(synthetic(31 / 365.2425, step_h=1.0), n_boot=0)


@pytest.mark.filterwarnings("ignore::wxops.weather.extremes.warnings.ExtremesWarning")
def test_auto_threshold_scales_with_the_period(real_data):
    from wxops.weather.seasons import MONTHS

    df = nora10_hs(real_data / "nora10" / "NORA_test.txt")
    r = return_levels(df, by="month", n_boot=0, return_periods=[1, 25])
    days = [31, 28.2425, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31]
    for m, name in enumerate(MONTHS):
        g = r[r.period == name]
        q = 1 - 0.01 / (days[m] / 365.2425)  # same exceedance time per year as q0.99 annual
        x = df["hs"][df.index.month == m + 1]
        assert g["threshold_quantile"].iloc[0] == pytest.approx(q, rel=1e-12)
        assert g["threshold"].iloc[0] == pytest.approx(np.quantile(x, q))
    # regular fits in every month (a fixed q0.99 gives shapes < -1 here, values = the max)
    assert (r["shape"] > -0.7).all() and r["value"].notna().all()
    assert (
        r[r.return_period_y == 25]["value"].to_numpy()
        > r[r.return_period_y == 1]["value"].to_numpy()
    ).all()
    fixed = return_levels(df, by="month", n_boot=0, return_periods=[1], threshold_quantile=0.99)
    assert (fixed["threshold_quantile"] == 0.99).all()
    a = return_levels(df, n_boot=0, return_periods=[1], annual="fit")
    assert a["threshold_quantile"].iloc[0] == 0.99


@given(
    xi=st.floats(-0.45, 0.45),
    scale=st.floats(0.2, 3.0),
    shape_w=st.floats(0.7, 3.0),
    rate=st.floats(0.5, 20.0),
)
@example(xi=5e-324, scale=1.0, shape_w=1.0, rate=1.0)  # the Gumbel limit (found in CI)
@example(xi=0.0, scale=1.0, shape_w=1.0, rate=1.0)
@settings(max_examples=15, deadline=None)
def test_closed_form_levels_equal_the_bisection(xi, scale, shape_w, rate):
    """GroupFit.level (closed form) inverts GroupFit.lam as the bisection does, all three models."""
    from wxops.weather.extremes.groups import GroupFit, _combined, _values

    rps = np.array([0.05, 0.5, 1.0, 10.0, 100.0, 1000.0])
    target = (1.0 / rps)[None, :]
    boot = {"shape": np.array([xi, xi / 2]), "scale": np.array([scale, 1.5 * scale])}
    fits = [
        GroupFit(
            "p",
            "pot",
            10.0,
            np.array([3.0, 4.0]),
            {"threshold": 2.0, "rate": rate, "shape": xi, "scale": scale},
            boot,
        ),
        GroupFit(
            "g",
            "gev",
            10.0,
            np.array([3.0, 4.0, 5.0]),
            {"shape": xi, "location": 4.0, "scale": scale},
            boot | {"location": np.array([4.0, 4.5])},
        ),
        GroupFit(
            "w",
            "weibull3",
            10.0,
            np.array([1.0, 2.0]),
            {"shape": shape_w, "location": 0.3, "scale": scale, "n_per_year": 2920.0},
            {
                "shape": np.array([shape_w, 1.1 * shape_w]),
                "location": np.array([0.3, 0.2]),
                "scale": np.array([scale, 0.9 * scale]),
            },
        ),
    ]
    for f in fits:
        fast = _combined([f])
        assert hasattr(fast, "level")  # one fitted group: closed form

        def slow(x, boot=False, f=f):  # the same Lambda, inverted by bisection
            return f.lam(x, boot=boot)

        got = _values(fast, f.lower(), 10.0, rps, 2, 0.9)
        ref = _values(slow, f.lower(), 10.0, rps, 2, 0.9)
        for g, r in zip(got, ref, strict=True):  # point values, CI low, CI high
            assert np.array_equal(np.isnan(g), np.isnan(r)), (f.method, g, r)
            np.testing.assert_allclose(g, r, rtol=1e-9, atol=1e-9, equal_nan=True)
        lv = f.level(target)  # and the inverse really inverts Lambda where defined
        ok = ~np.isnan(lv)
        np.testing.assert_allclose(f.lam(lv[ok]), target[ok], rtol=1e-9)
