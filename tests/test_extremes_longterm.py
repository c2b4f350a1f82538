"""Long-term extremes (docs/methods.md 10): the year consistent with its parts, GEV blocks, Weibull-3P,
warnings, diagnostics and the peers (pyextremes, metocean-stats) on real data."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from wxops.weather.errors import InputError, RecordLengthWarning
from wxops.weather.extremes.analysis import MAX_BOOT, check_n_boot, fit_extremes, return_levels
from wxops.weather.extremes.diagnostics import threshold_diagnostics
from wxops.weather.extremes.periods import block_maxima
from wxops.weather.extremes.warnings import ExtremesWarning
from wxops.weather.extremes.weibull3 import fit_weibull3

pytestmark = pytest.mark.filterwarnings("ignore::wxops.weather.errors.WxopsWarning")


def holdout_like(
    years: int = 25,
    *,
    step_h: float = 3.0,
    seed: int = 0,
    cyclones: bool = False,
    gaps: bool = True,
) -> pd.DataFrame:
    """A synthetic hindcast: seasonal cycle, AR storms, direction, optional gaps and cyclones.

    ``cyclones``: about one late-summer event a year (Aug-Oct) far above the
    season's storms (a second population, as in the Gulf of Mexico).
    """
    n = int(years * 8766 / step_h)
    idx = pd.date_range(
        "1990-01-01", periods=n, freq=pd.Timedelta(hours=step_h), tz="UTC", name="time"
    )
    rng = np.random.default_rng(seed)
    doy = idx.day_of_year.to_numpy()
    season = 0.45 * np.cos(2 * np.pi * (doy - 15) / 365.25)  # winter high
    z = np.convolve(rng.normal(0, 1, n), np.ones(10) / np.sqrt(10), mode="same")
    hs = np.exp(0.4 + season + 0.45 * z)
    wave_dir = (250 + 60 * np.tanh(z) + rng.normal(0, 40, n)) % 360
    if cyclones:
        aug_oct = np.flatnonzero(np.isin(idx.month, [8, 9, 10]))
        for c in rng.choice(aug_oct, size=years, replace=False):  # a few dozen events
            w = np.arange(-8, 9)
            hs[np.clip(c + w, 0, n - 1)] += rng.uniform(9, 14) * np.exp(-0.5 * (w / 3.0) ** 2)
    if gaps:
        for s in rng.integers(0, n - 200, size=years):
            hs[s : s + rng.integers(1, 150)] = np.nan
    df = pd.DataFrame({"hs": hs, "wave_dir": wave_dir}, index=idx)
    df.attrs["step_h"] = step_h
    df.attrs["units"] = {"hs": "m", "wave_dir": "degree"}
    return df


def _check_year_is_max(r, where: str):
    t = r.table
    year = t[t.period == "all"].set_index("return_period_y")["value"]
    for name, g in t[t.period != "all"].groupby("period"):
        v = g.set_index("return_period_y")["value"]
        ok = v.notna() & year.reindex(v.index).notna()
        assert (year.reindex(v.index)[ok] >= v[ok] - 1e-9).all(), (where, name, v, year)


CASES = [
    {"by": "season"},
    {"by": "month"},
    {"by": "season", "seasons": ["summer=Apr-Sep", "winter=Oct-Mar"]},
    {"sectors": 8},
]


@pytest.mark.parametrize("method", ["pot", "gev", "weibull3"])
@pytest.mark.parametrize("case", CASES, ids=["season", "month", "custom", "sectors"])
def test_year_never_below_a_part_synthetic(method, case):
    df = holdout_like(22, seed=3)
    r = fit_extremes(df, method=method, n_boot=0, return_periods=[1, 3, 5, 10, 25, 100], **case)
    _check_year_is_max(r, f"synthetic {method} {case}")
    assert r.table[r.table.period == "all"]["value"].notna().all()


def test_year_is_the_root_of_the_summed_rates():
    # oracle: scipy's GPD survival function, summed over the seasons at the year's value = 1/T
    df = holdout_like(22, seed=5)
    r = fit_extremes(df, by="season", n_boot=0, return_periods=[1, 10, 25])
    t = r.table
    for T, yv in t[t.period == "all"].set_index("return_period_y")["value"].items():
        total = 0.0
        for _, s in t[(t.period != "all") & (t.return_period_y == T)].iterrows():
            total += s["rate_per_year"] * stats.genpareto.sf(
                yv - s["threshold"], s["shape"], scale=s["scale"]
            )
        assert total == pytest.approx(1.0 / T, rel=1e-6)
        # and each season alone: rate * sf = 1/T (the period's own T-year value)
    for _, s in t[t.period != "all"].iterrows():
        got = s["rate_per_year"] * stats.genpareto.sf(
            s["value"] - s["threshold"], s["shape"], scale=s["scale"]
        )
        assert got == pytest.approx(1.0 / s["return_period_y"], rel=1e-6)


def test_annual_fit_flags_an_inconsistent_season():
    # a fitted year is free to fall below a season; the flag starts with "inconsistent"
    found = False
    for seed in range(3):
        r = fit_extremes(
            holdout_like(8, seed=seed, gaps=False),
            by="month",
            annual="fit",
            n_boot=0,
            return_periods=[25, 100],
        )
        yr = r.table[r.table.period == "all"].set_index("return_period_y")["value"]
        worst = r.table[r.table.period != "all"].groupby("return_period_y")["value"].max()
        bad = (worst > yr + 1e-9).any()
        assert bad == any(w.startswith("inconsistent") for w in r.warnings)
        found |= bad
    assert found  # at least one seed shows the problem the derived year removes


def test_gev_blocks_need_90_percent_and_are_counted():
    df = holdout_like(12, seed=1, gaps=False)
    df.loc["1995-03-01":"1995-05-15", "hs"] = np.nan  # 1995 has ~79 % of its steps
    df.loc["1997-06-01":"1997-06-20", "hs"] = np.nan  # 1997 has ~95 %: kept
    r = fit_extremes(df, method="gev", annual="fit", n_boot=0, return_periods=[10, 50])
    row = r.table[r.table.period == "all"].iloc[0]
    assert row["n_blocks"] == 11 and row["blocks_left_out"] == 1
    # oracle: pandas annual maxima of the kept years, scipy's GEV fit and quantile
    am = df["hs"].groupby(df.index.year).max().drop(1995)
    c, loc, scale = stats.genextreme.fit(am.to_numpy())
    assert row["shape"] == pytest.approx(-c, abs=2e-3)
    assert row["location"] == pytest.approx(loc, rel=1e-3)
    nll = lambda p: -stats.genextreme.logpdf(am.to_numpy(), *p).sum()
    assert nll((-row["shape"], row["location"], row["scale"])) <= nll((c, loc, scale)) + 1e-6
    want = stats.genextreme.ppf(
        np.exp(-1 / np.array([10, 50])), -row["shape"], row["location"], row["scale"]
    )
    got = r.table[r.table.period == "all"]["value"].to_numpy()
    assert got == pytest.approx(want, rel=1e-8)


def test_block_maxima_of_a_wrapping_season():
    df = holdout_like(6, seed=2, gaps=False)
    from wxops.weather.seasons import DEFAULT_SEASONS

    djf = DEFAULT_SEASONS[0]
    x = df["hs"].to_numpy()
    mx, yrs, left = block_maxima(x, ~np.isnan(x), df.index, 3.0, djf)
    # Dec 1990 + Jan-Feb 1991 form the winter of 1991; Jan-Feb 1990 lack their December
    assert yrs.tolist() == [1991, 1992, 1993, 1994, 1995] and left == 2  # 1990 and 1996 partial
    w91 = df["hs"]["1990-12-01":"1991-02-28 23:00"].max()
    assert mx[0] == pytest.approx(w91)


def test_weibull3_mle_against_scipy():
    x = stats.weibull_min.rvs(1.4, loc=0.3, scale=1.6, size=4000, random_state=4)
    x = np.round(x, 2)  # the fit works on 0.01-rounded values; give scipy the same data
    b, g, a = fit_weibull3(x)
    cs, ls, ss = stats.weibull_min.fit(x, 1.4, loc=0.2, scale=1.5)
    ll = lambda p: stats.weibull_min.logpdf(x, p[0], loc=p[1], scale=p[2]).sum()
    assert ll((b, g, a)) >= ll((cs, ls, ss)) - 1e-3  # at least as likely as scipy's optimum
    assert (b, g, a) == pytest.approx((cs, ls, ss), rel=2e-2, abs=5e-3)


def test_weibull3_return_value_closed_form():
    df = holdout_like(10, seed=7, gaps=False)
    r = fit_extremes(df, method="weibull3", annual="fit", n_boot=0, return_periods=[1, 10])
    row = r.table[r.table.period == "all"]
    b, g, a, n = (row.iloc[0][k] for k in ("shape", "location", "scale", "n_sea_states_per_year"))
    assert n == pytest.approx(8766 / 3.0, rel=2e-3)  # 3-h sea states in a year of data
    want = g + a * np.log(n * np.array([1.0, 10.0])) ** (1 / b)  # n T (1 - F(x)) = 1
    assert row["value"].to_numpy() == pytest.approx(want, rel=1e-8)


def test_bootstrap_brackets_the_value_for_every_method():
    df = holdout_like(10, seed=9)
    for m in ("pot", "gev", "weibull3"):
        r = fit_extremes(df, method=m, by="season", n_boot=20, return_periods=[5, 25])
        t = r.table.dropna(subset=["value", "ci_low"])
        assert len(t) >= 6
        assert (t.ci_low <= t.value + 1e-9).all() and (t.value <= t.ci_high + 1e-9).all()


def test_second_population_and_record_maximum_warnings():
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = fit_extremes(holdout_like(25, seed=11, cyclones=True), n_boot=0)
    assert any(s.startswith("second population") for s in r.warnings), r.warnings
    assert "Aug" in next(
        s for s in r.warnings if s.startswith("second population")
    ) or "Sep" in next(s for s in r.warnings if s.startswith("second population"))
    assert any(issubclass(x.category, ExtremesWarning) for x in w)
    plain = fit_extremes(holdout_like(25, seed=11), n_boot=0)
    assert not any(s.startswith("second population") for s in plain.warnings)
    # one outsized storm: the record maximum the fit makes improbable
    df = holdout_like(25, seed=12)
    df.iloc[50_000, 0] = 25.0
    r = fit_extremes(df, n_boot=0)
    rec = [s for s in r.warnings if s.startswith("record maximum")]
    assert rec and "25.00 m" in rec[0]
    assert not any(s.startswith("record maximum") for s in plain.warnings)


def test_short_record_warning_listed():
    r = fit_extremes(holdout_like(8, seed=1, gaps=False), n_boot=0)
    assert any("8.0 years" in s and "< 20" in s for s in r.warnings)
    with pytest.warns(RecordLengthWarning):
        return_levels(holdout_like(3, seed=1), n_boot=0)


def test_threshold_diagnostics_on_exponential_excesses():
    # independent exponential values: GPD shape 0 and a constant modified scale at every u
    rng = np.random.default_rng(2)
    n = 80_000
    idx = pd.date_range("2000-01-01", periods=n, freq="3h", tz="UTC", name="time")
    df = pd.DataFrame({"hs": rng.exponential(1.5, n)}, index=idx)
    d = threshold_diagnostics(df, quantiles=[0.9, 0.95, 0.98], min_separation_h=0)
    assert d["mean_excess"].to_numpy() == pytest.approx(1.5, rel=0.06)
    assert np.abs(d["shape"]).max() < 0.08
    assert d["modified_scale"].to_numpy() == pytest.approx(1.5, rel=0.12)
    assert (d["n_peaks"].diff().dropna() < 0).all()
    assert (d["mean_excess_low"] < d["mean_excess"]).all()


def test_n_boot_is_bounded():
    assert check_n_boot(0) == 0 and check_n_boot(MAX_BOOT) == MAX_BOOT
    for bad in (-1, MAX_BOOT + 1, 10**9, 2.5, "many"):
        with pytest.raises(InputError, match="n_boot"):
            check_n_boot(bad)
    with pytest.raises(InputError, match="n_boot"):
        fit_extremes(holdout_like(2), n_boot=10**7)


def test_errors_are_input_errors():
    df = holdout_like(3, seed=1)
    with pytest.raises(InputError, match="method"):
        fit_extremes(df, method="gumbel")
    with pytest.raises(InputError, match="sectors"):
        fit_extremes(df, by="season", sectors=8)
    with pytest.raises(Exception, match="direction"):
        fit_extremes(df.drop(columns=["wave_dir"]), sectors=8)


# ------------------------------------------------------------------ real series
REAL = {
    "ndbc44007": ["omae2020/A.txt", "omae2020/Ar.txt"],
    "ndbc44009": ["omae2020/B.txt", "omae2020/Br.txt"],
    "coastD": ["omae2020/ec-benchmark_dataset_D.txt"],
    "era5": ["era5-point/ERA5_lon109.94_lat15.51_20000101_20101231.csv"],
    "nora10": ["nora10/NORA_test.txt"],
}


def _real_frame(real_data, name: str) -> pd.DataFrame:
    """A real series on its regular grid (gaps as NaN), as the store would give it."""
    from wxops.weather.readers import read_file

    f = pd.concat([read_file(real_data / p)[0].frame for p in REAL[name]])
    f = f[~f.index.duplicated()]
    step = f.index.to_series().diff().mode().iloc[0]
    full = f.reindex(pd.date_range(f.index[0], f.index[-1], freq=step, name="time"))
    full.attrs["step_h"] = step / pd.Timedelta(hours=1)
    return full


@pytest.mark.slow
def test_year_never_below_a_part_on_real_series(real_data):
    for name in REAL:
        df = _real_frame(real_data, name)
        for method in ("pot", "gev", "weibull3"):
            for case in CASES:
                if "sectors" in case and "wave_dir" not in df.columns:
                    continue
                r = fit_extremes(df, method=method, n_boot=0, **case)
                _check_year_is_max(r, f"{name} {method} {case}")


def test_year_never_below_a_part_on_bundled_series():
    # the series wxops ships (data/*.gz), read as the demo ingests them
    from wxops.bundled import BUNDLED
    from wxops.weather.readers import read_file

    for b in BUNDLED:
        f = pd.concat([read_file(p, mapping=b.mapping or None)[0].frame for p in b.paths()])
        step = f.index.to_series().diff().mode().iloc[0]
        df = f.reindex(pd.date_range(f.index[0], f.index[-1], freq=step, name="time"))
        df.attrs["step_h"] = step / pd.Timedelta(hours=1)
        for case in ({"by": "season"}, {"by": "month"}):
            r = fit_extremes(df, by=case["by"], n_boot=0, return_periods=[1, 3, 5, 10, 25, 50, 100])
            _check_year_is_max(r, f"{b.site} {case}")


@pytest.mark.slow  # a few seconds: the slow tier (CI runs it)
def test_gev_against_metocean_stats_and_pyextremes(real_data):
    ms = pytest.importorskip("metocean_stats.stats.extreme")
    pyextremes = pytest.importorskip("pyextremes")
    df = _real_frame(real_data, "nora10")  # 22 complete calendar years
    T = np.array([5.0, 10.0, 25.0, 100.0])
    # both peers use F = 1 - 1/T; ours is Lambda = 1/T, i.e. F = exp(-1/T'): T' = -1/ln(1-1/T)
    ours = return_levels(
        df, method="gev", annual="fit", n_boot=0, return_periods=-1 / np.log(1 - 1 / T)
    )
    assert ours["n_blocks"].iloc[0] == 22 and ours["blocks_left_out"].iloc[0] == 0
    naive = df.dropna(subset=["hs"])
    naive.index = naive.index.tz_localize(None)
    theirs = ms.return_levels_annual_max(naive, "hs", "GEV", periods=T)
    # the same maxima; the two optimisers agree to 2e-5 (ours reaches an equal or higher
    # likelihood than scipy's fmin)
    assert ours["value"].to_numpy() == pytest.approx(theirs["return_levels"].to_numpy(), rel=5e-5)
    s = df["hs"].dropna()
    eva = pyextremes.EVA(pd.Series(s.to_numpy(), index=s.index.tz_localize(None)))
    eva.get_extremes("BM", block_size="365.2425D")
    eva.fit_model("MLE", distribution="genextreme")
    pv, _, _ = eva.get_return_value(T, alpha=None)
    # pyextremes' blocks run from the first sample, 365.2425 days each (calendar years drift
    # by under a day over 22 years here): the same maxima, so the same GEV
    assert len(eva.extremes) == 22
    assert ours["value"].to_numpy() == pytest.approx(np.asarray(pv), rel=2e-3)


def test_cli_extremes_json_contract(tmp_path):
    from wxops.cli import cli

    db = tmp_path / "wx.duckdb"
    df = holdout_like(12, seed=11, cyclones=True)
    csv = tmp_path / "gulf.csv"
    out = df.copy()
    out.index = out.index.strftime("%Y-%m-%d %H:%M")
    out.to_csv(csv)
    res = CliRunner().invoke(cli, ["--db", str(db), "ingest", str(csv), "--site", "gulf"])
    assert res.exit_code == 0, res.output
    res = CliRunner().invoke(
        cli,
        [
            "--db",
            str(db),
            "extremes",
            "gulf",
            "--n-boot",
            "10",
            "--diagnostics",
            "--by",
            "season",
            "--format",
            "json",
        ],
    )
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert set(out) == {"rows", "warnings", "diagnostics"}
    assert {"period", "return_period_y", "value", "method"} <= set(out["rows"][0])
    assert any(w.startswith("second population") for w in out["warnings"])
    assert {"threshold", "mean_excess", "shape", "modified_scale"} <= set(out["diagnostics"][0])
    res = CliRunner().invoke(cli, ["--db", str(db), "extremes", "gulf", "--n-boot", "100000"])
    assert res.exit_code == 1 and "--n-boot" in res.stderr
    res = CliRunner().invoke(
        cli,
        [
            "--db",
            str(db),
            "extremes",
            "gulf",
            "--sectors",
            "8",
            "--method",
            "weibull3",
            "--n-boot",
            "0",
        ],
    )
    assert res.exit_code == 0, res.output
    assert "NW" in res.stdout and "Weibull-3P" in res.stdout


@given(
    seed=st.integers(0, 10_000),
    years=st.integers(6, 14),
    method=st.sampled_from(["pot", "gev", "weibull3"]),
    by=st.sampled_from(["season", "month"]),
    cyclones=st.booleans(),
)
@settings(max_examples=6, deadline=None, derandomize=True)
def test_year_never_below_a_part_property(seed, years, method, by, cyclones):
    # random holdout-like records (gaps, seasonal cycle, optional second population)
    df = holdout_like(years, seed=seed, cyclones=cyclones)
    r = fit_extremes(df, by=by, method=method, n_boot=0, return_periods=[1, 5, 25, 100])
    _check_year_is_max(r, f"seed {seed} {years} y {method} {by}")
