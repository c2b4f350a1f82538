"""Joint model, IFORM contours, design criteria and planner tables against independent oracles
(closed forms, plain loops, virocon and metocean-stats on the bundled and real series)."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from scipy import stats

from wxops.weather.climate_tables import (
    hours_below,
    hours_below_summary,
    window_start_probability,
)
from wxops.weather.errors import DataError, InputError
from wxops.weather.longterm import (
    JointModel,
    design_criteria,
    fit_joint_model,
    iform_contour,
    tz_bounds,
)

pytestmark = pytest.mark.filterwarnings("ignore::wxops.weather.errors.WxopsWarning")


@pytest.fixture(scope="module")
def ndbc(real_data):
    """NDBC 44007 (the bundled series; OMAE 2019 benchmark A + Ar), hourly Hs and Tz."""
    from wxops.weather.readers import read_file

    f = pd.concat([read_file(real_data / "omae2020" / n)[0].frame for n in ("A.txt", "Ar.txt")])
    full = f.reindex(pd.date_range(f.index[0], f.index[-1], freq="1h", name="time"))
    full.attrs["step_h"] = 1.0
    return full


@pytest.fixture(scope="module")
def nora10(real_data):
    from wxops.weather.readers import read_file

    f = read_file(real_data / "nora10" / "NORA_test.txt")[0].frame
    f.attrs["step_h"] = 3.0
    return f


def synthetic_joint(n=40_000, seed=0):
    """Hs from a known 3-p Weibull, ln Tz | Hs normal with known dependence functions."""
    rng = np.random.default_rng(seed)
    hs = stats.weibull_min.rvs(1.5, loc=0.2, scale=1.3, size=n, random_state=rng)
    mu = 1.0 + 0.5 * hs**0.6
    sig = 0.05 + 0.2 * np.exp(-0.3 * hs)
    tz = np.exp(rng.normal(mu, sig))
    idx = pd.date_range("2000-01-01", periods=n, freq="3h", tz="UTC", name="time")
    df = pd.DataFrame({"hs": np.round(hs, 2), "tz": tz}, index=idx)
    df.attrs["step_h"] = 3.0
    return df


def test_joint_model_recovers_known_parameters():
    m = fit_joint_model(synthetic_joint())
    assert (m.hs_shape, m.hs_location, m.hs_scale) == pytest.approx(
        (1.5, 0.2, 1.3), rel=0.05, abs=0.03
    )
    h = np.array([1.5, 3.0])
    assert m.mu_of(h) == pytest.approx(1.0 + 0.5 * h**0.6, rel=0.01)
    # the first bin's centre (0.25 m) lies below most of its Hs (>= 0.2 m location): a small
    # bias at the low end, inherent in the bin-centre convention (virocon's too)
    assert m.mu_of(0.5) == pytest.approx(1.0 + 0.5 * 0.5**0.6, rel=0.03)
    assert m.sigma_of(h) == pytest.approx(0.05 + 0.2 * np.exp(-0.3 * h), rel=0.1, abs=0.01)
    # the per-bin fits are the log-normal MLE (mean and ddof-0 std of ln Tz), bin by bin
    df = synthetic_joint()
    b = m.bins.iloc[2]
    sel = np.floor(df["hs"] / 0.5 + 1e-12) == np.floor(b["hs_centre_m"] / 0.5)
    s, _, scale = stats.lognorm.fit(df["tz"][sel], floc=0)
    assert b["mu"] == pytest.approx(np.log(scale), rel=1e-9)
    assert b["sigma"] == pytest.approx(s, rel=1e-4)


def test_iform_contour_closed_form():
    m = JointModel("tz", 1.5, 0.2, 1.3, (1.0, 0.5, 0.6), (0.05, 0.2, -0.3), pd.DataFrame(), 1)
    c = iform_contour(m, 100, sea_state_h=3.0, n_points=360)
    beta = stats.norm.isf(3.0 / (100 * 365.25 * 24))
    # at phi = 0 the contour reaches the marginal Hs of probability Phi(beta), at median Tz
    h0 = 0.2 + 1.3 * (-np.log(stats.norm.sf(beta))) ** (1 / 1.5)
    assert c["hs"].iloc[0] == pytest.approx(h0, rel=1e-12) and c["hs"].max() == c["hs"].iloc[0]
    assert c["tz"].iloc[0] == pytest.approx(np.exp(1.0 + 0.5 * h0**0.6), rel=1e-12)
    # every point lies on the circle of radius beta in standard normal space
    h, t = c["hs"].to_numpy(), c["tz"].to_numpy()
    u1 = stats.norm.ppf(m.hs_cdf(h))
    u2 = (np.log(t) - m.mu_of(h)) / m.sigma_of(h)
    assert np.hypot(u1, u2)[5:-5] == pytest.approx(beta, rel=1e-6)
    assert iform_contour(m, 10)["hs"].max() < c["hs"].max()  # longer T, larger contour


def test_model_scatter_sums_to_the_marginal():
    m = fit_joint_model(synthetic_joint())
    he = np.arange(0, 12.5, 0.5)
    te = np.arange(0, 30.0, 1.0)
    s = m.scatter(he, te)
    assert s.to_numpy().sum() == pytest.approx(m.hs_cdf(he[-1]) - m.hs_cdf(0), abs=1e-6)
    row = s.iloc[3].sum()
    assert row == pytest.approx(m.hs_cdf(2.0) - m.hs_cdf(1.5), rel=1e-6)
    # oracle: quadrature of f(h) [Phi(t2) - Phi(t1)] over one cell
    from scipy import integrate

    f = lambda h: (
        stats.weibull_min.pdf(h, m.hs_shape, loc=m.hs_location, scale=m.hs_scale)
        * (m.t_cdf(6.0, h) - m.t_cdf(5.0, h))
    )
    want, _ = integrate.quad(f, 1.5, 2.0)
    assert s.iloc[3, 5] == pytest.approx(want, rel=2e-3)


def test_joint_model_errors():
    df = synthetic_joint(2000)
    with pytest.raises(DataError, match="needs 'tz'|needs at least"):
        fit_joint_model(df.drop(columns=["tz"]), period="tz")
    with pytest.raises(InputError, match="period .tm02.: choose one of tz, tp"):
        fit_joint_model(df, period="tm02")


def test_contours_agree_with_virocon(ndbc):
    virocon = pytest.importorskip("virocon")
    # virocon's DNVGL Hs-Tz model with its default MoM Hs fit; ours is MLE, so compare the
    # conditional model on the same data and the contour built on virocon's own marginal
    # (the first five years of the record keep this in the default tier)
    ndbc = ndbc.loc[:"2000-12-31"]
    d = ndbc[["hs", "tz"]].dropna()
    dd, fd, _ = virocon.get_DNVGL_Hs_Tz()
    ghm = virocon.GlobalHierarchicalModel(dd)
    ghm.fit(d.to_numpy(), fd)
    ours = fit_joint_model(ndbc)
    vt = ghm.distributions[1]
    vmu = tuple(vt.conditional_parameters["mu"].parameters.values())
    vsig = tuple(vt.conditional_parameters["sigma"].parameters.values())
    # the same least-squares optimum (ours separable, virocon's curve_fit iterations): equal to
    # 1e-4, with a sum of squares at most virocon's
    assert ours.mu == pytest.approx(vmu, rel=1e-4)
    assert ours.sigma[1:] == pytest.approx(vsig[1:], rel=1e-4)
    x = ours.bins["hs_centre_m"].to_numpy()
    sse_mu = lambda p: ((ours.bins["mu"] - (p[0] + p[1] * x ** p[2])) ** 2).sum()
    sse_sd = lambda p: ((ours.bins["sigma"] - (p[0] + p[1] * np.exp(p[2] * x))) ** 2).sum()
    assert sse_mu(ours.mu) <= sse_mu(vmu) * (1 + 1e-9)
    assert sse_sd(ours.sigma) <= sse_sd(vsig) * (1 + 1e-9)
    vh = ghm.distributions[0]
    same = JointModel("tz", vh.beta, vh.gamma, vh.alpha, ours.mu, ours.sigma, ours.bins, ours.n)
    vc = virocon.IFORMContour(ghm, virocon.calculate_alpha(1.0, 50)).coordinates
    c = iform_contour(same, 50, sea_state_h=1.0).to_numpy()
    assert np.abs(c - vc).max() < 1e-4


@pytest.mark.slow
def test_contours_agree_with_virocon_mle(ndbc):
    virocon = pytest.importorskip("virocon")
    d = ndbc[["hs", "tz"]].dropna()
    dd, _, _ = virocon.get_DNVGL_Hs_Tz()
    ghm = virocon.GlobalHierarchicalModel(dd)
    ghm.fit(d.to_numpy(), [{"method": "mle"}, None])
    vc = virocon.IFORMContour(ghm, virocon.calculate_alpha(1.0, 50)).coordinates
    c = iform_contour(fit_joint_model(ndbc), 50, sea_state_h=1.0).to_numpy()
    # both MLE; ours on 0.01 m rounded Hs (NDBC reports 4 decimals): within 5 mm and 5 ms
    assert np.abs(c - vc).max(axis=0) == pytest.approx([0, 0], abs=5e-3)


def test_tz_range_rp_h103_4_3_2_1():
    lo, hi = tz_bounds(4.0)
    assert lo == pytest.approx(8.9 * np.sqrt(4.0 / 9.81)) and hi == 13.0


def test_design_criteria(nora10):
    out = design_criteria(nora10, t_r_h=120, months="Jun-Aug", return_period_y=10, n_boot=0)
    from wxops.weather.extremes.analysis import return_levels

    jja = return_levels(nora10, by="season", return_periods=[10], n_boot=0)
    assert out["hs_design_m"] == pytest.approx(
        jja.loc[jja.period == "JJA", "value"].iloc[0], rel=1e-12
    )
    assert out["tz_min_s"] == pytest.approx(8.9 * np.sqrt(out["hs_design_m"] / 9.81))
    assert out["tz_max_s"] == 13.0 and out["months"] == "Jun-Aug" and out["t_r_h"] == 120
    assert not any("72 h" in n for n in out["notes"])
    short = design_criteria(nora10, t_r_h=48, months="Nov-Feb", return_period_y=10, n_boot=0)
    assert any("weather-restricted" in n for n in short["notes"])
    year = design_criteria(nora10, t_r_h=200, return_period_y=10, n_boot=0)
    assert year["hs_design_m"] >= short["hs_design_m"] >= out["hs_design_m"]
    with pytest.raises(InputError, match="t-r"):
        design_criteria(nora10, t_r_h=-1, return_period_y=10)
    with pytest.raises(InputError, match="month"):
        design_criteria(nora10, t_r_h=100, months="Jun-Foo", return_period_y=10)


# ------------------------------------------------------------------ planner tables
def _plain_hours(df, thr):
    rows = {}
    for t, v in df["hs"].items():  # the plain reference: one step at a time
        if np.isnan(v):
            continue
        k = (t.year, t.month)
        b, d = rows.get(k, (0.0, 0.0))
        rows[k] = (b + (3.0 if v < thr else 0.0), d + 3.0)
    return rows


def test_hours_below_against_a_plain_loop():
    rng = np.random.default_rng(1)
    idx = pd.date_range("2001-01-01", periods=6000, freq="3h", tz="UTC", name="time")
    df = pd.DataFrame({"hs": rng.gamma(2, 0.8, 6000)}, index=idx)
    df.iloc[rng.integers(0, 6000, 400), 0] = np.nan
    df.attrs["step_h"] = 3.0
    t = hours_below(df, "hs", [1.0, 2.0], by="month")
    ref = _plain_hours(df, 2.0)
    got = t[t.threshold == 2.0].set_index(["year", "month"])
    for k, (b, d) in ref.items():
        assert got.loc[k, "hours_below_h"] == b and got.loc[k, "hours_data_h"] == d
        assert got.loc[k, "share_below"] == pytest.approx(b / d)
    y = hours_below(df, "hs", [2.0], by="year").set_index("year")
    assert y.loc[2001, "hours_below_h"] == sum(b for (yy, _), (b, _) in ref.items() if yy == 2001)


@pytest.mark.slow
def test_hours_below_summary_against_metocean_stats(nora10):
    gen = pytest.importorskip("metocean_stats.tables.general")
    s = hours_below_summary(hours_below(nora10, "hs", [1, 2, 3], by="year"))
    naive = nora10.copy()
    naive.index = naive.index.tz_localize(None)
    with contextlib.redirect_stdout(io.StringIO()):
        m = gen.table_nb_hours_below_threshold(naive, "hs", [1, 2, 3], output_file="/dev/null")
    # 22 complete years of 3-hourly data: the same min / (rounded) mean / max hours per year
    assert s["hours_min_h"].tolist() == m["Minimum"].tolist()
    assert s["hours_max_h"].tolist() == m["Maximum"].tolist()
    assert np.round(s["hours_mean_h"]).tolist() == m["Mean"].tolist()


def test_window_starts_against_metocean_stats(nora10):
    general = pytest.importorskip("metocean_stats.plots.general")
    _weather_window_simulator = general._weather_window_simulator

    w = window_start_probability(nora10, "hs <= 2", 24, by="day")
    naive = nora10[["hs"]].copy()
    naive.index = naive.index.tz_localize(None)
    with contextlib.redirect_stdout(io.StringIO()):
        ok = _weather_window_simulator(naive, pd.DataFrame({"hs": [2.0] * 8})).all(axis=1)
    day = ok.astype(int).resample("D").max()
    day = day.groupby(day.index.day_of_year).mean()
    # gap-free record: their daily curve of plot_weather_window_probability, exactly
    assert w["p_start"].to_numpy() == pytest.approx(day.to_numpy(), abs=1e-12)


def test_window_starts_week_and_gaps():
    from helpers import series

    hs = np.tile(np.r_[np.full(30, 1.0), np.full(18, 3.0)], 24 * 365 * 2 // 48)
    df = series(hs, step_h=1.0, start="2001-01-01")
    w = window_start_probability(df, "hs < 2", 24, by="week")
    # every 48 h a 30-h calm: a 24-h window starts in every week (the record's last days
    # excepted, where the next calm is cut off by the end)
    assert (w["p_start"][w["week"] <= 52] == 1.0).all() and w["n_years"].max() == 2
    df2 = df.copy()
    df2.loc["2001-03-01":"2001-03-31", "hs"] = np.nan  # a month missing in the first year
    w2 = window_start_probability(df2, "hs < 2", 24, by="week").set_index("week")
    assert w2.loc[10, "n_years"] == 1  # that week was judged in one year only
    never = window_start_probability(df, "hs < 2", 36, by="day")
    assert (never["p_start"] == 0).all()  # 30-h calms never hold a 36-h window


def test_cli_contours_design_climate(tmp_path, nora10):
    from wxops.cli import cli

    csv = tmp_path / "n.csv"
    out = nora10[["hs", "tp"]].iloc[: 8 * 365 * 6].copy()
    out.index = out.index.strftime("%Y-%m-%d %H:%M")
    out.to_csv(csv)
    db = str(tmp_path / "wx.duckdb")
    run = lambda *a: CliRunner().invoke(cli, ["--db", db, *a])
    assert run("ingest", str(csv), "--site", "n").exit_code == 0
    r = run("contours", "n", "--return-periods", "1,10,100", "--format", "json")
    assert r.exit_code == 0, r.output
    js = json.loads(r.stdout)
    assert [c["return_period_y"] for c in js["contours"]] == [1, 10, 100]
    assert set(js["contours"][0]["points"][0]) == {"hs", "tp"}
    hmax = [max(p["hs"] for p in c["points"]) for c in js["contours"]]
    assert hmax == sorted(hmax)
    r = run(
        "design",
        "n",
        "--t-r",
        "120",
        "--months",
        "Jun-Aug",
        "--return-period",
        "10",
        "--n-boot",
        "0",
        "--format",
        "json",
    )
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert {"hs_design_m", "return_period_y", "months", "t_r_h", "tz_min_s", "tz_max_s"} <= set(d)
    r = run("climate", "hours-below", "n", "--thresholds", "1,2", "--format", "json")
    assert r.exit_code == 0 and len(json.loads(r.stdout)) == 24
    r = run("climate", "window-starts", "n", "--criterion", "hs < 2", "--duration", "24")
    assert r.exit_code == 0 and "p_start" in r.stdout
    r = run("design", "n", "--t-r", "x", "--return-period", "10")  # a bad value: one error line
    assert r.exit_code == 1 and r.stderr.startswith("error: --t-r: 'x' is not a number")
    r = run("climate", "hours-below", "n", "--thresholds", "1,a")
    assert r.exit_code == 1 and r.stderr.startswith("error:")
    for cmd in (["contours"], ["design"], ["climate", "hours-below"], ["climate", "window-starts"]):
        h = CliRunner().invoke(cli, [*cmd, "--help"])
        assert h.exit_code == 0 and f"wxops {' '.join(cmd)} field" in h.output
