"""Weibull fits and the RP-H103 8.5.2.3-8.5.2.6 functions against independent oracles."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate, special, stats

from wxops.weather.errors import DataError, InputError
from wxops.weather.weibull import (
    duration_functions,
    fit_weibull,
    graham_fit,
    ks_statistic,
    lambda_fraction,
    tau_c_from_fhs,
    tau_c_graham,
    weibull_mean,
)


@pytest.mark.parametrize("shape, scale, n", [(0.8, 30.0, 300), (1.3, 20.0, 1000), (2.5, 5.0, 50)])
def test_mle_equals_scipy(shape, scale, n):
    t = stats.weibull_min.rvs(shape, scale=scale, size=n, random_state=7)
    f = fit_weibull(t, method="mle")
    c, _loc, s = stats.weibull_min.fit(t, floc=0)
    assert f.shape == pytest.approx(c, rel=1e-4)
    assert f.scale_h == pytest.approx(s, rel=1e-4)


def test_mle_on_tied_sample_durations_equals_scipy():
    t = np.round(stats.weibull_min.rvs(0.9, scale=40, size=400, random_state=1) / 3 + 0.5) * 3
    f = fit_weibull(t)
    c, _, s = stats.weibull_min.fit(t, floc=0)
    assert (f.shape, f.scale_h) == pytest.approx((c, s), rel=1e-4)


def test_lsq_against_hand_regression():
    t = np.array([3.0, 6.0, 6.0, 9.0, 15.0, 24.0, 30.0, 51.0])
    n = t.size
    F = (np.arange(1, n + 1) - 0.3) / (n + 0.4)  # Bernard's median ranks
    X = np.column_stack([np.log(np.sort(t)), np.ones(n)])
    y = np.log(-np.log(1 - F))
    (b, a), *_ = np.linalg.lstsq(X, y, rcond=None)
    f = fit_weibull(t, method="lsq")
    assert f.shape == pytest.approx(b, rel=1e-10)
    assert f.scale_h == pytest.approx(np.exp(-a / b), rel=1e-10)


def test_censored_mle_recovers_parameters():
    rng = np.random.default_rng(42)
    shape, scale = 1.3, 20.0
    t = stats.weibull_min.rvs(shape, scale=scale, size=5000, random_state=rng)
    c_time = rng.exponential(40.0, size=t.size)  # random right-censoring
    obs = np.minimum(t, c_time)
    cens = c_time < t
    assert 0.2 < cens.mean() < 0.5
    f = fit_weibull(obs, cens, method="censored")
    assert f.shape == pytest.approx(shape, rel=0.04)
    assert f.scale_h == pytest.approx(scale, rel=0.04)
    assert f.n_censored == cens.sum()
    naive = fit_weibull(obs, cens, method="mle")  # drops the long censored ones
    assert naive.scale_h < 0.85 * scale


def test_censored_without_censoring_is_mle_and_max_likelihood():
    t = stats.weibull_min.rvs(1.1, scale=12, size=200, random_state=3)
    a = fit_weibull(t, np.zeros(t.size, bool), method="censored")
    b = fit_weibull(t, method="mle")
    assert (a.shape, a.scale_h) == pytest.approx((b.shape, b.scale_h), rel=1e-8)
    # the censored log-likelihood is maximal at the fit (perturbation check)
    cens = np.arange(t.size) % 4 == 0

    def ll(k, lam):
        z = (t / lam) ** k
        return np.sum(np.where(cens, -z, np.log(k / lam) + (k - 1) * np.log(t / lam) - z))

    f = fit_weibull(t, cens, method="censored")
    best = ll(f.shape, f.scale_h)
    for dk, dl in [(1.01, 1), (0.99, 1), (1, 1.01), (1, 0.99)]:
        assert ll(f.shape * dk, f.scale_h * dl) < best


def test_mean_formula_against_numerical_mean():
    for k, lam in [(0.7, 30), (1.3, 20), (3.0, 8)]:
        num, _ = integrate.quad(lambda t: t * stats.weibull_min.pdf(t, k, scale=lam), 0, np.inf)
        assert weibull_mean(lam, k) == pytest.approx(num, rel=1e-7)
    f = fit_weibull(stats.weibull_min.rvs(1.3, scale=20, size=100, random_state=0))
    assert f.mean_h == pytest.approx(f.scale_h * special.gamma(1 / f.shape + 1))


def test_ks_statistic_equals_scipy():
    t = stats.weibull_min.rvs(1.2, scale=10, size=80, random_state=5)
    d = stats.kstest(t, stats.weibull_min(1.3, scale=11).cdf).statistic
    assert ks_statistic(t, 11, 1.3) == pytest.approx(d, rel=1e-12)


def test_functions_of_8_5_2_5_against_numerical_integration():
    k, lam, tp = 1.3, 20.0, 24.0
    pdf = lambda t: stats.weibull_min.pdf(t, k, scale=lam)
    part, _ = integrate.quad(lambda t: t * pdf(t), 0, tp)
    full, _ = integrate.quad(lambda t: t * pdf(t), 0, np.inf)
    assert lambda_fraction(tp, lam, k) == pytest.approx(part / full, rel=1e-8)
    from wxops.weather.weibull import WeibullFit

    fit = WeibullFit(lam, k, 0.0, "mle", 10)
    durs = np.array([3.0, 6.0, 12.0, 30.0, 48.0])
    out = duration_functions(durs, tp, fit=fit, p_calm=0.6, n_calm=100)
    F = stats.weibull_min.cdf(tp, k, scale=lam)
    assert out["p_calm_longer_fit"] == pytest.approx(0.6 * (1 - part / full), rel=1e-8)
    assert out["n_shorter_fit"] == pytest.approx(F * 100, rel=1e-10)
    assert out["tau_shorter_h_fit"] == pytest.approx(part / F, rel=1e-8)
    # empirical side: calms shorter than t' = 3, 6, 12 h
    assert out["lambda_emp"] == pytest.approx(21 / 99)
    assert out["n_shorter_emp"] == 3
    assert out["tau_shorter_h_emp"] == pytest.approx(7.0)
    assert out["p_calm_longer_emp"] == pytest.approx(0.6 * (1 - 21 / 99))


def test_approximations_of_8_5_2_4():
    assert tau_c_from_fhs(1000.0, 0.4, 8) == pytest.approx(50.0)
    # North Sea defaults A = 20 h, beta = 1.3
    assert tau_c_graham(0.5) == pytest.approx(20 * np.log(2) ** (-1 / 1.3))
    f = np.array([0.2, 0.4, 0.6, 0.8, 0.9])
    a, b = graham_fit(f, tau_c_graham(f, 33.0, 1.7))
    assert (a, b) == pytest.approx((33.0, 1.7), rel=1e-10)
    assert np.isnan(graham_fit([0.5], [10.0])[0])


def test_errors():
    with pytest.raises(DataError, match="at least 2 complete"):
        fit_weibull([5.0])
    with pytest.raises(DataError, match="equal"):
        fit_weibull([3.0, 3.0, 3.0])
    with pytest.raises(InputError, match="method"):
        fit_weibull([1.0, 2.0], method="moments")


@pytest.mark.parametrize("unit", [None, 3.0])
@pytest.mark.parametrize("method", ["mle", "lsq", "censored"])
def test_grouped_fits_equal_one_by_one(method, unit):
    from wxops.weather.weibull_groups import fit_weibull_groups

    rng = np.random.default_rng(4)
    ds, cs = [], []
    for n in [0, 1, 2, 7, 60, 900]:
        ds.append(
            (np.round(stats.weibull_min.rvs(1.1, scale=8, size=n, random_state=rng)) + 1) * 3.0
        )
        cs.append(rng.random(n) < 0.25)
    ds.append(np.array([6.0, 6.0, 6.0]))
    cs.append(np.zeros(3, bool))
    for d, c, g in zip(ds, cs, fit_weibull_groups(ds, cs, method, unit=unit)):
        try:
            f = fit_weibull(d, c, method=method)
        except DataError:
            f = None
        if f is None or g is None:
            assert f is None and g is None
            continue
        assert (g.shape, g.scale_h, g.ks) == pytest.approx((f.shape, f.scale_h, f.ks), rel=1e-9)
        assert (g.n, g.n_censored) == (f.n, f.n_censored)


def test_duration_functions_without_fit_and_bad_t_prime():
    from wxops.weather.errors import InputError

    out = duration_functions(np.array([2.0, 4.0, 10.0]), 5, fit=None, p_calm=0.5, n_calm=3)
    assert np.isnan(out["lambda_fit"]) and np.isnan(out["tau_shorter_h_fit"])
    assert out["lambda_emp"] == pytest.approx(6 / 16) and out["n_shorter_emp"] == 2
    assert out["p_calm_longer_emp"] == pytest.approx(0.5 * 10 / 16)
    for bad in (0.0, -3.0, float("nan")):
        with pytest.raises(InputError, match="positive"):
            duration_functions(np.array([2.0, 4.0]), bad, fit=None, p_calm=0.5, n_calm=2)


# ------------------------------------------------------------ KS critical value (docs/methods.md 10)
def test_ks_critical_and_supported():
    from scipy import stats

    from wxops.weather.weibull import ks_critical
    from wxops.weather.weibull_groups import fit_weibull_groups

    assert ks_critical(100) == pytest.approx(0.136)
    assert ks_critical(2500) == pytest.approx(1.36 / 50)
    assert np.isnan(ks_critical(0))
    good = stats.weibull_min.rvs(1.3, scale=20.0, size=2000, random_state=7)
    # a two-population mix (short and long calms) the Weibull cannot follow
    bad = np.concatenate(
        [
            np.full(1000, 3.0) + stats.expon.rvs(size=1000, random_state=1),
            stats.norm.rvs(200, 10, size=1000, random_state=2),
        ]
    )
    fg, fb = fit_weibull(good), fit_weibull(bad)
    assert fg.ks_critical == pytest.approx(1.36 / np.sqrt(2000)) and fg.supported
    assert fb.ks > fb.ks_critical and not fb.supported
    # scipy's one-sample KS distance is the same statistic
    assert fb.ks == pytest.approx(
        stats.kstest(bad, "weibull_min", args=(fb.shape, 0, fb.scale_h)).statistic
    )
    assert fb.as_dict()["supported"] is False and "ks_critical" in fg.as_dict()
    g = fit_weibull_groups([good, bad], [np.zeros(2000, bool), np.zeros(2000, bool)])
    assert [f.supported for f in g] == [True, False]


def test_persistence_json_and_table_flag_poor_fits(tmp_path):
    import json

    import pandas as pd
    from click.testing import CliRunner

    from wxops.cli import cli

    rng = np.random.default_rng(3)
    n = 24 * 365 * 3
    z = np.convolve(rng.normal(0, 1, n), np.ones(24) / np.sqrt(24), mode="same")
    idx = pd.date_range("2001-01-01", periods=n, freq="1h")
    csv = tmp_path / "s.csv"
    pd.DataFrame({"time": idx.strftime("%Y-%m-%d %H:%M"), "hs": np.exp(0.3 + 0.5 * z)}).to_csv(
        csv, index=False
    )
    db = str(tmp_path / "wx.duckdb")
    assert CliRunner().invoke(cli, ["--db", db, "ingest", str(csv), "--site", "s"]).exit_code == 0
    res = CliRunner().invoke(
        cli, ["--db", db, "persistence", "s", "--hs", "1.5", "--format", "json"]
    )
    assert res.exit_code == 0, res.output
    w = json.loads(res.stdout)[0]["weibull_calm"]
    assert w["ks_critical"] == pytest.approx(1.36 / np.sqrt(json.loads(res.stdout)[0]["Nc"]))
    assert w["supported"] == (w["ks"] <= w["ks_critical"])
    table = CliRunner().invoke(cli, ["--db", db, "persistence", "s", "--hs", "1.5"])
    assert "wc_supported" in table.stdout
    assert ("critical value" in table.stdout) == (not w["supported"])
