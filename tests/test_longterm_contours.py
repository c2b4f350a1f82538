"""Contours that agree with the extremes (docs/methods.md 10): the tail-consistent marginal
against closed forms (scipy's Weibull and GPD), the sea states outside a contour against a
polygon test (matplotlib's Path), and the checks on the bundled NDBC 44007 and NORA10 records
against the POT/GPD interval and virocon's DNV model."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from scipy import stats

from wxops.weather.errors import InputError
from wxops.weather.extremes.analysis import fit_extremes
from wxops.weather.longterm import (
    JointModel,
    contour_checks,
    fit_joint_model,
    iform_contour,
    outside_contour,
)

pytestmark = pytest.mark.filterwarnings("ignore::wxops.weather.errors.WxopsWarning")

RPS = [1.0, 10.0, 50.0, 100.0]


def _bundled(name: str) -> pd.DataFrame:
    from wxops.bundled import data_dir
    from wxops.weather.readers import read_file

    if name == "ndbc44007":
        f = pd.concat(
            [
                read_file(data_dir() / n)[0].frame
                for n in ("ndbc44007_A.txt.gz", "ndbc44007_Ar.txt.gz")
            ]
        )
        f = f.reindex(pd.date_range(f.index[0], f.index[-1], freq="1h", name="time"))
        f.attrs["step_h"] = 1.0
        return f
    f = read_file(data_dir() / "nora10_NORA_test.txt.gz")[0].frame
    f.attrs["step_h"] = 3.0
    return f


@pytest.fixture(scope="module")
def ndbc():
    return _bundled("ndbc44007")


@pytest.fixture(scope="module")
def nora10():
    return _bundled("nora10")


SEA_STATE = {"ndbc44007": 1.0, "nora10": 3.0}  # each record's step: one sea state per step


def test_tail_marginal_closed_form():
    rng = np.random.default_rng(5)
    h = np.round(stats.weibull_min.rvs(1.4, loc=0.2, scale=1.5, size=60_000, random_state=rng), 3)
    df = pd.DataFrame(
        {"hs": h, "tz": np.exp(1.2 + 0.3 * h**0.5 + rng.normal(0, 0.1, h.size))},
        index=pd.date_range("2000-01-01", periods=h.size, freq="3h", tz="UTC", name="time"),
    )
    w = fit_joint_model(df)
    m = fit_joint_model(df, marginal="tail", tail_quantile=0.98)
    assert (m.mu, m.sigma) == (w.mu, w.sigma)  # the conditional model unchanged
    t = m.tail
    u, pu = t["threshold_m"], t["p_exceed"]
    assert u == pytest.approx(np.quantile(h, 0.98))
    assert pu == pytest.approx((h > u).mean())
    # the GPD of all sea states above u (not declustered), against scipy's MLE
    c, _, sc = stats.genpareto.fit(h[h > u] - u, floc=0)
    assert (t["shape"], t["scale_m"]) == pytest.approx((c, sc), rel=1e-3, abs=1e-4)
    # above u: P(Hs > h) = P(Hs > u) S_GPD(h - u)
    x = np.array([u + 0.1, u + 1.0, u + 2.5])
    want = pu * stats.genpareto.sf(x - u, t["shape"], scale=t["scale_m"])
    assert m.hs_sf(x) == pytest.approx(want, rel=1e-10)
    # below u: the Weibull scaled to meet it; continuous at u
    fw = lambda v: stats.weibull_min.cdf(v, w.hs_shape, loc=w.hs_location, scale=w.hs_scale)
    y = np.array([0.5, 1.0, 2.0])
    assert m.hs_cdf(y) == pytest.approx(fw(y) * (1 - pu) / fw(u), rel=1e-10)
    assert m.hs_sf(u) == pytest.approx(pu, rel=1e-12)
    assert m.hs_sf(u + 1e-9) == pytest.approx(pu, rel=1e-6)
    # the inverse, on both sides of u
    q = np.array([0.5, 0.1, pu * 1.0001, pu * 0.5, 1e-7])
    assert m.hs_sf(m.hs_isf(q)) == pytest.approx(q, rel=1e-9)
    assert m.describe_marginal().startswith("Hs Weibull-3P (MLE)")
    assert "tail-consistent GPD" in m.describe_marginal()
    with pytest.raises(InputError, match="marginal"):
        fit_joint_model(df, marginal="lognormal")


def test_outside_contour_against_a_polygon_test():
    from matplotlib.path import Path

    m = JointModel("tz", 1.5, 0.2, 1.3, (1.0, 0.5, 0.6), (0.05, 0.2, -0.3), pd.DataFrame(), 1)
    c = iform_contour(m, 10, sea_state_h=3.0, n_points=3600)
    poly = Path(np.column_stack([c["tz"], c["hs"]]))
    rng = np.random.default_rng(2)
    h = rng.uniform(0.25, 9.0, 4000)
    t = rng.uniform(2.0, 20.0, 4000)
    out = outside_contour(m, h, t, 10, 3.0)
    beta = stats.norm.isf(3.0 / (10 * 365.25 * 24))
    r = np.hypot(stats.norm.ppf(m.hs_cdf(h)), (np.log(t) - m.mu_of(h)) / m.sigma_of(h))
    clear = np.abs(r - beta) > 0.05  # away from the line, where the polygon is exact enough
    inside = poly.contains_points(np.column_stack([t, h]))
    assert clear.sum() > 3000 and out.any() and (~out).any()
    assert (out[clear] == ~inside[clear]).all()
    assert not outside_contour(m, np.array([np.nan]), np.array([5.0]), 10, 3.0).any()


@pytest.mark.parametrize("name", ["ndbc44007", "nora10"])
def test_contour_checks_against_the_extremes_and_the_record(name, request):
    df = request.getfixturevalue("ndbc" if name == "ndbc44007" else name)
    d = SEA_STATE[name]
    model = fit_joint_model(df)
    chk = contour_checks(df, model, RPS, sea_state_h=d, n_boot=200)
    t = chk.table.set_index("return_period_y")
    # the POT/GPD estimate and interval are those of fit_extremes (the year fitted on its own)
    r = fit_extremes(df, "hs", method="pot", annual="fit", return_periods=RPS, n_boot=200)
    yr = r.table[r.table.period == "all"].set_index("return_period_y")
    assert t["pot_hs_m"].to_numpy() == pytest.approx(yr["value"].to_numpy(), rel=1e-12)
    assert t["pot_ci_low_m"].to_numpy() == pytest.approx(yr["ci_low"].to_numpy(), rel=1e-12)
    assert (t["record_max_m"] == np.nanmax(df["hs"])).all()
    for T in RPS:  # the marginal's N-year Hs is the contour's largest Hs
        c = iform_contour(model, T, sea_state_h=d, n_points=3600)
        assert t.loc[T, "hs_marginal_m"] == pytest.approx(c["hs"].max(), rel=1e-9)
        # the sea states outside: scipy's Weibull and log-normal, the radius in U-space
        h, p = df["hs"].to_numpy(), df[model.period].to_numpy()
        ok = np.isfinite(h) & np.isfinite(p)
        h, p = h[ok], p[ok]
        sf = stats.weibull_min.sf(h, model.hs_shape, loc=model.hs_location, scale=model.hs_scale)
        cdf_t = stats.lognorm.cdf(p, model.sigma_of(h), scale=np.exp(model.mu_of(h)))
        r = np.hypot(stats.norm.isf(sf), stats.norm.ppf(cdf_t))
        n = int((r > stats.norm.isf(d / (T * 365.25 * 24))).sum())
        assert t.loc[T, "n_outside"] == n
        # expected: Y/N sea states of d hours in the record (none for N >= Y)
        want = 0.0 if chk.record_years <= T else chk.record_years / T * d / df.attrs["step_h"]
        assert t.loc[T, "n_outside_expected"] == pytest.approx(want)
    if name == "ndbc44007":  # the Weibull marginal misses the tail by a factor of 2: warned
        assert t.loc[50.0, "hs_marginal_m"] < 0.6 * t.loc[50.0, "pot_hs_m"]
        assert any("50-year contour's marginal Hs" in w for w in chk.warnings)
        assert any("outside the 50-year contour (none expected" in w for w in chk.warnings)


@pytest.mark.parametrize("name", ["ndbc44007", "nora10"])
def test_tail_consistent_contour_within_the_pot_interval_virocon(name, request):
    virocon = pytest.importorskip("virocon")
    df = request.getfixturevalue("ndbc" if name == "ndbc44007" else name)
    d = SEA_STATE[name]
    p = "tz" if "tz" in df.columns else "tp"
    tail = fit_joint_model(df, marginal="tail")
    chk = contour_checks(df, tail, RPS, sea_state_h=d).table.set_index("return_period_y")
    # virocon's DNV model (method-of-moments Weibull) on the same sea states
    dd, fd, _ = virocon.get_DNVGL_Hs_Tz()
    ghm = virocon.GlobalHierarchicalModel(dd)
    ghm.fit(df[["hs", p]].dropna().to_numpy(), fd)
    vt = ghm.distributions[1]
    assert tail.mu == pytest.approx(
        tuple(vt.conditional_parameters["mu"].parameters.values()), rel=1e-4
    )
    weib = fit_joint_model(df)
    for T in RPS:
        vc = virocon.IFORMContour(ghm, virocon.calculate_alpha(d, T)).coordinates
        ours = iform_contour(tail, T, sea_state_h=d)
        hs_t = ours["hs"].max()
        # the tail-consistent contour never falls below the POT/GPD interval
        assert hs_t >= chk.loc[T, "pot_ci_low_m"]
        assert hs_t == pytest.approx(chk.loc[T, "hs_marginal_m"], rel=1e-9)
        # and reaches further than the bulk-fitted Weibull's (MLE) contour
        assert hs_t > iform_contour(weib, T, sea_state_h=d)["hs"].max()
        assert np.isfinite(vc).all()
    # on NDBC 44007 the Weibull's contour falls below the interval; virocon's MoM is heavier
    if name == "ndbc44007":
        vc50 = virocon.IFORMContour(ghm, virocon.calculate_alpha(d, 50)).coordinates[:, 0].max()
        w50 = iform_contour(weib, 50, sea_state_h=d)["hs"].max()
        assert w50 < chk.loc[50.0, "pot_ci_low_m"] < vc50


def test_cli_contours_checks_and_marginal(tmp_path, nora10):
    from wxops.cli import cli

    csv = tmp_path / "n.csv"
    out = nora10[["hs", "tp"]].iloc[: 8 * 365 * 8].copy()
    out.index = out.index.strftime("%Y-%m-%d %H:%M")
    out.to_csv(csv)
    db = str(tmp_path / "wx.duckdb")
    run = lambda *a: CliRunner().invoke(cli, ["--db", db, *a])
    assert run("ingest", str(csv), "--site", "n").exit_code == 0
    r = run("contours", "n", "--return-periods", "1,10", "--format", "json", "--n-boot", "50")
    assert r.exit_code == 0, r.output
    js = json.loads(r.stdout)
    assert js["model"]["hs_fit"] == "mle" and js["model"]["marginal"] == "weibull"
    ck = {c["return_period_y"]: c for c in js["checks"]}
    assert set(ck) == {1.0, 10.0}
    assert {"hs_marginal_m", "pot_hs_m", "pot_ci_low_m", "pot_ci_high_m", "record_max_m"} <= set(
        ck[1.0]
    )
    hmax = {c["return_period_y"]: max(p["hs"] for p in c["points"]) for c in js["contours"]}
    assert ck[10.0]["hs_marginal_m"] == pytest.approx(hmax[10.0], rel=1e-6)
    assert js["warnings"] == [line[len("warning: ") :] for line in r.stderr.splitlines()]
    r = run("contours", "n", "--marginal", "tail", "--n-boot", "0", "--return-periods", "10")
    assert r.exit_code == 0, r.output
    assert "Weibull-3P (MLE)" in r.stdout and "tail-consistent GPD" in r.stdout
    r = run("contours", "n", "--marginal", "tail", "--tail-quantile", "1.5")
    assert r.exit_code != 0 and "--tail-quantile" in r.output
