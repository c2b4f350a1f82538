"""Persistence table (docs/methods.md 2-3): hand-built statistics, the period rule, fits, empty cases."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from helpers import series
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from wxops.weather.errors import DataError
from wxops.weather.persistence import persistence_table
from wxops.weather.windows import window_table


def test_hand_statistics():
    #     c  c  s  s  s  c  c  c  s  c  c  s  s  c
    hs = [1, 1, 3, 3, 3, 1, 1, 1, 3, 1, 1, 3, 3, 1]
    r = persistence_table(series(hs, step_h=3.0), "hs < 2").iloc[0]
    # complete: storm 3, calm 3, storm 1, calm 2, storm 2 (x 3 h); censored: first and last calm
    assert (r["Nc"], r["Ns"]) == (2, 3)
    assert r["Tc_h"] == 15 and r["Ts_h"] == 18 and r["Ttot_h"] == 33
    assert r["tau_c_h"] == pytest.approx(7.5) and r["tau_s_h"] == pytest.approx(6.0)
    assert (r["censored_calm"], r["censored_storm"]) == (2, 0)
    assert r["censored_calm_h"] == 9.0
    assert r["p_calm"] == pytest.approx(8 / 14)
    assert r["tau_c_fhs_h"] == pytest.approx(33 * (8 / 14) / 2)
    assert (r["step_h"], r["n_samples"], r["n_segments"], r["missing_pct"]) == (3.0, 14, 1, 0.0)
    assert r["criterion"] == "hs < 2" and r["period"] == "all"


def test_event_belongs_to_start_month_followed_to_next_crossing():
    idx = pd.date_range("2000-01-31", "2000-02-03 23:00", freq="h", tz="UTC", name="time")
    hs = np.full(idx.size, 3.0)
    hs[10:40] = 1.0  # calm 2000-01-31 10:00 .. 2000-02-02 15:00, 30 h, starts in January
    hs[50:55] = 1.0  # calm in February, 5 h
    df = pd.DataFrame({"hs": hs}, index=idx)
    t = persistence_table(df, "hs < 2", by="month").set_index("period")
    assert t.loc["Jan", "Nc"] == 1 and t.loc["Jan", "Tc_h"] == 30.0
    assert t.loc["Feb", "Nc"] == 1 and t.loc["Feb", "Tc_h"] == 5.0
    # storms: 10-49 complete storm starting in Feb (40-50), censored first/last storm
    assert t.loc["Feb", "Ns"] == 1 and t.loc["Feb", "Ts_h"] == 10.0
    assert t.loc["Jan", "censored_storm"] == 1 and t.loc["Feb", "censored_storm"] == 1
    assert t.loc["Jan", "note"].startswith("no complete storm event in period")


def test_weibull_columns_match_scipy_and_methods():
    rng = np.random.default_rng(0)
    # alternate calm/storm runs with Weibull-like lengths (hourly)
    lens = np.maximum(
        1, np.round(stats.weibull_min.rvs(1.2, scale=15, size=400, random_state=rng))
    ).astype(int)
    hs = np.concatenate([np.full(n, 1.0 if i % 2 == 0 else 3.0) for i, n in enumerate(lens)])
    df = series(hs)
    r = persistence_table(df, "hs < 2").iloc[0]
    calm = lens[2:-1:2].astype(float)  # complete calms: not the first or the last run
    c, _, s = stats.weibull_min.fit(calm, floc=0)
    w = r["weibull_calm"]
    assert w["method"] == "mle"
    assert (w["shape"], w["scale_h"]) == pytest.approx((c, s), rel=1e-4)
    assert r["tau_c_weibull_h"] == pytest.approx(s * __import__("math").gamma(1 / c + 1), rel=1e-4)
    assert w["ks"] == pytest.approx(
        stats.kstest(calm, stats.weibull_min(c, scale=s).cdf).statistic, abs=1e-4
    )
    rl = persistence_table(df, "hs < 2", weibull="lsq").iloc[0]
    assert rl["weibull_calm"]["method"] == "lsq"
    rc = persistence_table(df, "hs < 2", weibull="censored").iloc[0]
    assert rc["weibull_calm"]["method"] == "censored"


def test_t_prime_functions_present():
    hs = np.tile([1.0] * 5 + [3.0] * 4 + [1.0] * 20 + [3.0] * 3, 10)
    r = persistence_table(series(hs), "hs < 2", t_prime_h=10).iloc[0]
    assert r["n_shorter_emp"] == 9  # the 5 h calms (one is censored at the start)
    assert r["tau_shorter_h_emp"] == 5.0
    assert 0 < r["lambda_fit"] < 1


def test_graham_fit_over_thresholds():
    rng = np.random.default_rng(1)
    e = rng.normal(0, 0.1, 20000)
    z = np.zeros(e.size)
    for i in range(1, e.size):  # AR(1) log-Hs (test data only)
        z[i] = 0.97 * z[i - 1] + e[i]
    df = series(np.exp(0.5 + z))
    t = persistence_table(df, [f"hs < {q:.3f}" for q in np.quantile(df.hs, [0.2, 0.4, 0.6, 0.8])])
    # independent regression: ln tau_c = ln A - (1/beta) ln(-ln F)
    X = np.column_stack([np.log(-np.log(t["p_calm"])), np.ones(len(t))])
    (slope, icpt), *_ = np.linalg.lstsq(X, np.log(t["tau_c_h"]), rcond=None)
    assert t["graham_A_h"].iloc[0] == pytest.approx(np.exp(icpt), rel=1e-9)
    assert t["graham_beta"].iloc[0] == pytest.approx(-1 / slope, rel=1e-9)
    pred = np.exp(icpt) * (-np.log(t["p_calm"])) ** slope
    assert np.allclose(pred, t["tau_c_graham_h"])
    assert np.allclose(pred, t["tau_c_h"], rtol=0.25)  # the approximation is a fair one
    # not a threshold sweep: no Graham fit
    t2 = persistence_table(df, ["hs < 1", "hs > 1"])
    assert t2["graham_A_h"].isna().all()


def test_year_breakdown_and_spread():
    idx = pd.date_range("2000-01-01", "2002-12-31 23:00", freq="3h", tz="UTC", name="time")
    hs = 2 + np.sin(np.arange(idx.size) / 7.0) * (1 + (idx.year.to_numpy() - 2000))
    df = pd.DataFrame({"hs": hs}, index=idx)
    t = persistence_table(df, "hs < 2", by="year")
    assert t["period"].tolist() == ["2000", "2001", "2002"]
    a = persistence_table(df, "hs < 2").iloc[0]
    assert a["n_years"] == 3
    assert a["tau_c_h_p50"] == pytest.approx(np.median(t["tau_c_h"]))
    assert a["Nc_p10"] == pytest.approx(np.percentile(t["Nc"], 10))


def test_no_complete_event_is_an_error():
    with pytest.raises(DataError, match="no complete calm or storm event"):
        persistence_table(series([1.0] * 50), "hs < 2")
    with pytest.raises(DataError, match="no complete"):
        persistence_table(series([1.0] * 50), "hs < 30")


def test_interpolate_mode_table():
    hs = [1.0, 4.0, 3.0, 1.5, 1.0, 2.5]
    r = persistence_table(series(hs), "hs < 2", mode="interpolate").iloc[0]
    assert r["Ts_h"] == pytest.approx(2 + 1 / 1.5 - 1 / 3)
    assert r["Tc_h"] == pytest.approx(2.0)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.one_of(st.just(np.nan), st.sampled_from([1.0, 3.0])), min_size=5, max_size=80))
def test_monthly_totals_match_loop(x):
    df = series(x, step_h=12.0, start="2000-01-20")
    try:
        t = persistence_table(df, "hs < 2", by="month", max_gap_h=0)
    except DataError:
        return
    # loop: walk the runs, attribute complete ones to the start month
    n = len(x)
    totals: dict = {}
    i = 0
    while i < n:
        if np.isnan(x[i]):
            i += 1
            continue
        j = i
        while j < n and not np.isnan(x[j]) and (x[j] < 2) == (x[i] < 2):
            j += 1
        cens = i == 0 or np.isnan(x[i - 1]) or j == n or np.isnan(x[j])
        if not cens:
            m = df.index[i].strftime("%b")
            key = (m, x[i] < 2)
            totals[key] = totals.get(key, 0.0) + (j - i) * 12.0
        i = j
    for _, r in t.iterrows():
        assert r["Tc_h"] == totals.get((r["period"], True), 0.0)
        assert r["Ts_h"] == totals.get((r["period"], False), 0.0)


def test_north_sea_graham_column():
    hs = np.tile([1.0] * 5 + [3.0] * 4, 20)
    r = persistence_table(series(hs), "hs < 2").iloc[0]
    assert r["tau_c_graham_ns_h"] == pytest.approx(20 * (-np.log(r["p_calm"])) ** (-1 / 1.3))


def test_benchmark_kernel_smoke(repo_root):
    """The benchmark's plain-loop references agree with the tables on a short record."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "bench_persistence", repo_root / "benchmarks" / "persistence.py"
    )
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    df = bench.synthetic_hs(years=2, seed=3)
    months, years = df.index.month.to_numpy(), df.index.year.to_numpy()
    ref = bench.loop_persistence(df.hs.to_numpy(), months, years, 1.8, 6)
    t = persistence_table(df, "hs < 1.8", by=("all", "month")).set_index("period")
    for period, r in ref.items():
        row = t.loc["all" if period == "all" else bench.MONTHS[period - 1]]
        assert (row["Nc"], row["Ns"], row["Tc_h"]) == (r["Nc"], r["Ns"], r["Tc_h"])
        assert row["p_calm"] == pytest.approx(r["p_calm"], rel=1e-12)
        assert row["weibull_calm"]["shape"] == pytest.approx(r["weibull_calm"][1], rel=1e-6)
    from wxops.weather.gaps import fill_short_gaps

    filled, _ = fill_short_gaps(df.hs.to_numpy(), 6)
    refw = bench.loop_windows(filled, months, years, 1.8, 12)
    w = window_table(df, "hs < 1.8", [12], by="month").set_index("period")
    for m, r in refw.items():
        for key, val in r.items():
            assert w.loc[bench.MONTHS[m - 1], key] == pytest.approx(val, rel=1e-12, abs=1e-12)


def test_spread_leaves_out_partial_years():
    # two full years and ten days of 2002: the 10-day "year" would drag Nc_p10 down
    idx = pd.date_range("2000-01-01", "2002-01-10 23:00", freq="3h", tz="UTC", name="time")
    hs = 2 + np.sin(np.arange(idx.size) / 5.0)
    df = pd.DataFrame({"hs": hs}, index=idx)
    years = persistence_table(df, "hs < 2", by="year").set_index("period")
    assert years.loc["2002", "Nc"] < 0.1 * years.loc["2001", "Nc"]
    a = persistence_table(df, "hs < 2").iloc[0]
    assert a["n_years"] == 2
    assert a["Nc_p50"] == pytest.approx(np.median(years.loc[["2000", "2001"], "Nc"]))
    assert a["tau_c_h_p10"] == pytest.approx(
        np.percentile(years.loc[["2000", "2001"], "tau_c_h"], 10)
    )
    jan = persistence_table(df, "hs < 2", by="month").set_index("period").loc["Jan"]
    assert jan["n_years"] == 2  # January 2002: 10 of 31 days
    # winters: 2000 = Jan-Feb 2000 (60 of 90 days: in), 2001 complete, 2002 = Dec 2001 and
    # 10 days of January (41 days: out)
    djf = persistence_table(df, "hs < 2", by="season").set_index("period").loc["DJF"]
    assert djf["n_years"] == 2


def test_t_prime_list_and_validation():
    hs = np.tile([1.0] * 5 + [3.0] * 4 + [1.0] * 20 + [3.0] * 3, 10)
    r = persistence_table(series(hs), "hs < 2", t_prime_h=[10, 30]).iloc[0]
    f10, f30 = r["duration_functions"]
    # complete calms: nine of 5 h (the first is censored), ten of 20 h
    assert f10["lambda_emp"] == pytest.approx(45 / 245)
    assert (f10["n_shorter_emp"], f30["n_shorter_emp"]) == (9, 19)
    assert f30["lambda_emp"] == 1.0 and f30["tau_shorter_h_emp"] == pytest.approx(245 / 19)
    assert "lambda_fit" not in r.index  # flat columns only for a single t'
    from wxops.weather.errors import InputError

    for bad in (0, -1, float("nan"), "x"):
        with pytest.raises(InputError, match="t'"):
            persistence_table(series(hs), "hs < 2", t_prime_h=bad)


def test_t_prime_without_fit_gives_empirical_side():
    # one complete calm (2 h): no Weibull fit, the empirical side is still given
    r = persistence_table(series([3, 1, 1, 3, 3]), "hs < 2", t_prime_h=5).iloc[0]
    assert r["weibull_calm"] is None
    assert np.isnan(r["lambda_fit"]) and r["lambda_emp"] == 1.0 and r["n_shorter_emp"] == 1
    assert r["tau_shorter_h_emp"] == 2.0
