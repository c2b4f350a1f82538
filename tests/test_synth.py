"""Synthetic long records (docs/methods.md 14): the transform, the VAR, the simulation, the store,
the check's statistics, the campaign bands and the CLI, each against an independent oracle."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.cli import cli
from wxops.weather.synth.bands import block_bands
from wxops.weather.synth.check import _calm_events, _grouped_quantiles, block_statistics
from wxops.weather.synth.marginal import fit_marginal
from wxops.weather.synth.model import day_of_year, snap_to_levels, steepness_limited
from wxops.weather.synth.var import VarFit, VarSimulator, fit_var, select_order, simulate_loop

# -- the marginal transform -----------------------------------------------------------------


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), positive=st.booleans(), quantised=st.booleans())
def test_transform_is_exactly_invertible(seed, positive, quantised):
    """values -> scores -> values gives the values back (to rounding), quantised records too."""
    rng = np.random.default_rng(seed)
    n = 3000
    day = rng.uniform(0, 366, n)
    x = rng.gamma(2.0, 1.0 + 0.5 * np.cos(2 * np.pi * day / 365.2425), n)
    if quantised:
        x = np.round(x, 1)
    if not positive:
        x = np.cos(x)
    m = fit_marginal("v", x, day, positive=positive)
    z = m.to_scores(x, day)
    assert np.isfinite(z).all()
    np.testing.assert_allclose(m.to_values(z, day), x, rtol=0, atol=1e-9)
    # and scores -> values -> scores, beyond the record's range too (linear extension)
    zz = rng.uniform(-6, 6, n)
    np.testing.assert_allclose(m.to_scores(m.to_values(zz, day), day), zz, atol=1e-8)


def test_scores_are_standard_normal_per_season():
    """The seasonal marginal maps each season's values to N(0, 1) scores (mean 0, sd 1 by month)."""
    rng = np.random.default_rng(3)
    n = 60_000
    day = rng.uniform(0, 365, n)
    w = 2 * np.pi * day / 365.2425
    x = rng.weibull(1.5 + 0.5 * np.sin(w), n) * (2.0 + np.cos(w))  # shape and scale vary
    m = fit_marginal("hs", x, day, positive=True)
    z = m.to_scores(x, day)
    month = np.floor(day / (365.2425 / 12)).astype(int)
    for k in range(12):
        zk = z[month == k]
        assert abs(zk.mean()) < 0.06 and abs(zk.std() - 1) < 0.06


def test_day_of_year_beyond_pandas_calendar():
    t = np.array(["1678-01-01T00", "1678-01-02T12", "2700-03-01T00"], dtype="datetime64[s]")
    np.testing.assert_allclose(day_of_year(t), [0.0, 1.5, 59.0])


def test_snap_and_steepness():
    lv = np.array([0.0, 0.1, 0.2, 1.0])
    np.testing.assert_array_equal(
        snap_to_levels(np.array([0.04, 0.16, 0.7, 5.0]), lv), [0.0, 0.2, 1.0, 1.0]
    )
    np.testing.assert_array_equal(
        snap_to_levels(np.array([359.6, 0.4, 90.2]), np.arange(0.0, 360.0), circular=True),
        [0.0, 0.0, 90.0],
    )
    # steepness 2 pi Hs / (g T^2) never above the class's maximum: hand value for Hs = 4 m
    table = {"period": "tp", "hs_edges": [0.0, 10.0], "s_max": [0.05]}
    t = steepness_limited(np.array([4.0, 4.0]), np.array([5.0, 12.0]), table)
    np.testing.assert_allclose(t, [np.sqrt(2 * np.pi * 4.0 / (9.80665 * 0.05)), 12.0])


# -- the VAR --------------------------------------------------------------------------------


def _stable_var(rng, k: int, p: int) -> VarFit:
    while True:
        coefs = rng.uniform(-0.5, 0.5, (p, k, k)) / (k * p)
        coefs[0] += np.diag(rng.uniform(0.3, 0.9, k))
        a = rng.normal(size=(k, k))
        sigma = a @ a.T / k + 0.2 * np.eye(k)
        f = VarFit(rng.normal(size=k) * 0.1, coefs, sigma, coefs * 0, 0, {}, np.zeros((0, k)))
        if np.abs(np.linalg.eigvals(f.companion())).max() < 0.97:
            return f


@settings(max_examples=15, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    k=st.integers(1, 3),
    p=st.integers(1, 3),
    cut=st.integers(1, 399),
)
def test_simulator_equals_the_recursion(seed, k, p, cut):
    """The FFT moving-average simulation, in two blocks, equals the plain step-by-step recursion."""
    rng = np.random.default_rng(seed)
    f = _stable_var(rng, k, p)
    e = rng.normal(size=(400, k))
    sim = VarSimulator(f)
    got = np.vstack([sim.run(e[:cut]), sim.run(e[cut:])])
    np.testing.assert_allclose(got, simulate_loop(f, e), atol=1e-9)


@settings(max_examples=6, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), k=st.integers(1, 3), p=st.integers(1, 2))
def test_var_refit_within_sampling_error(seed, k, p):
    """A VAR simulated with known parameters is refitted within 4.5 standard errors."""
    rng = np.random.default_rng(seed)
    f = _stable_var(rng, k, p)
    e = rng.normal(size=(20_000, k)) @ np.linalg.cholesky(f.sigma).T
    z = VarSimulator(f).run(e)
    # two stretches: the pooled least squares
    fit = fit_var([z[:9000], z[9000:]], max_order=p, order=p)
    assert np.all(np.abs(fit.coefs - f.coefs) <= 4.5 * fit.stderr)
    np.testing.assert_allclose(fit.sigma, f.sigma, atol=0.06 * np.abs(f.sigma).max())


def test_one_stretch_is_statsmodels_var():
    """One stretch: the coefficients, covariance, standard errors and BIC order of statsmodels."""
    from statsmodels.tsa.api import VAR

    rng = np.random.default_rng(1)
    f = _stable_var(rng, 2, 3)
    z = VarSimulator(f).run(rng.normal(size=(3000, 2)))
    ours = fit_var([z], max_order=6)
    sel = VAR(z).select_order(6)
    assert ours.order == sel.selected_orders["bic"]
    ref = VAR(z).fit(ours.order)
    np.testing.assert_allclose(ours.coefs, ref.coefs, atol=1e-12)
    np.testing.assert_allclose(ours.sigma, ref.sigma_u, atol=1e-12)
    np.testing.assert_allclose(
        ours.stderr, ref.stderr[1:].reshape(ours.order, 2, 2).transpose(0, 2, 1), rtol=1e-8
    )
    # the pooled equations on the same stretch give the same BIC as statsmodels' select_order
    bic = select_order([z], 6)
    np.testing.assert_allclose(
        [bic[q] for q in range(1, 7)], [sel.ics["bic"][q] for q in range(1, 7)], rtol=1e-10
    )


# -- the check's statistics against plain per-block references -------------------------------


def _blocks(seed: int, b: int = 3, n: int = 600):
    rng = np.random.default_rng(seed)
    hs = np.abs(np.cumsum(rng.normal(0, 0.3, (b, n)), axis=1)) % 4.0
    month = np.repeat(np.arange(n) * 12 // n, 1)[None, :].repeat(b, axis=0).astype(np.int8)
    return hs, month


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_grouped_quantiles_equal_numpy(seed):
    hs, month = _blocks(seed)
    hs[0, 5:40] = np.nan
    got = _grouped_quantiles(hs, month, (0.1, 0.5, 0.99))
    for b in range(hs.shape[0]):
        for m in range(12):
            x = hs[b][(month[b] == m) & np.isfinite(hs[b])]
            np.testing.assert_allclose(got[m, :, b], np.quantile(x, [0.1, 0.5, 0.99]))


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), thr=st.floats(0.5, 3.5))
def test_calm_events_equal_a_loop(seed, thr):
    """Complete calm events (bounded by storms inside the block) as a step-by-step loop finds them."""
    hs, _ = _blocks(seed)
    hs[1, 100:110] = np.nan
    valid = np.isfinite(hs)
    ev = _calm_events(valid & (hs < thr), valid)
    ref = []
    for b in range(hs.shape[0]):
        i, n = 0, hs.shape[1]
        while i < n:
            if valid[b, i] and hs[b, i] < thr:
                j = i
                while j < n and valid[b, j] and hs[b, j] < thr:
                    j += 1
                before = i > 0 and valid[b, i - 1] and hs[b, i - 1] >= thr
                after = j < n and valid[b, j] and hs[b, j] >= thr
                if before and after:
                    ref.append((b, i, j - i))
                i = j
            else:
                i += 1
    got = list(zip(ev["block"].tolist(), ev["start"].tolist(), ev["length"].tolist()))
    assert got == ref


def test_window_and_persistence_statistics_equal_the_products_own():
    """p_window and Nc / tau_c of one block equal wxops' windows and persistence on that block."""
    from wxops.weather.criteria import parse_criterion
    from wxops.weather.persistence import persistence_table
    from wxops.weather.windows import window_table

    rng = np.random.default_rng(5)
    n = 24 * 365
    t = pd.date_range("2001-01-01", periods=n, freq="h", tz="UTC")
    hs = 1.5 + np.cumsum(rng.normal(0, 0.08, n))
    hs = np.abs(hs - 0.002 * np.arange(n) % 3)
    frame = pd.DataFrame({"hs": hs}, index=t)
    frame.attrs = {"step_h": 1.0, "site": "x"}
    month = (t.month.to_numpy() - 1).astype(np.int8)[None, :]
    year = np.zeros((1, n), dtype=np.int32)
    keys, vals = block_statistics({"hs": hs[None, :]}, month, year, step_h=1.0, thresholds=[1.5])
    got = dict(zip(keys, vals[:, 0]))
    crit = parse_criterion("hs < 1.5")
    w = window_table(frame, [crit], [24.0], by="all")
    assert got[("windows", "p_window_24h", "hs<1.5", "all")] == pytest.approx(
        float(w["p_window"].iloc[0])
    )
    p = persistence_table(frame, [crit], by="all")
    row = p.iloc[0]
    assert got[("persistence", "tau_c_h", "hs<1.5", "all")] == pytest.approx(float(row["tau_c_h"]))
    years = n / (24 * 365.2425)
    assert got[("persistence", "Nc_per_year", "hs<1.5", "all")] * years == pytest.approx(
        float(row["Nc"])
    )


# -- campaign bands -------------------------------------------------------------------------


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n_blocks=st.integers(2, 6))
def test_block_bands_equal_a_loop(seed, n_blocks):
    rng = np.random.default_rng(seed)
    block_h = 24.0 * 40
    origin = pd.Timestamp("1678-01-01", tz="UTC")
    start = origin + pd.to_timedelta(
        np.sort(rng.uniform(0, n_blocks * block_h + 100, 500)), unit="h"
    )
    start = pd.DatetimeIndex(start).floor("h")
    dur = rng.gamma(2, 30, start.size)
    cens = rng.uniform(size=start.size) < 0.1
    keys = rng.integers(0, 3, start.size)
    labels = ["a", "b", "c"]
    end = origin + pd.Timedelta(hours=n_blocks * block_h + 100)
    got = block_bands(
        start, dur, cens, keys, labels, block_h=block_h, origin=origin, end=end, step_h=1.0
    )
    t_h = (start - origin).total_seconds().to_numpy() / 3600
    for _, row in got.iterrows():
        k = labels.index(row["period"])
        p50, p90 = [], []
        for b in range(n_blocks):  # whole blocks only
            sel = (t_h >= b * block_h) & (t_h < (b + 1) * block_h) & (keys == k) & ~cens
            if sel.any():
                p50.append(np.percentile(dur[sel], 50))
                p90.append(np.percentile(dur[sel], 90))
        assert row["n_blocks"] == len(p50)
        np.testing.assert_allclose(
            [
                row["p50_h_band_lo"],
                row["p50_h_band_hi"],
                row["p90_h_band_lo"],
                row["p90_h_band_hi"],
            ],
            [*np.percentile(p50, [5, 95]), *np.percentile(p90, [5, 95])],
        )


# -- the store and the command line on a 5-year piece of the bundled NORA10 record ----------


@pytest.fixture(scope="module")
def sstore(tmp_path_factory):
    """A store with 5 years of the bundled NORA10 hindcast as site n5 (blocks of 5 years)."""
    from helpers import ingest_bundled

    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    d = tmp_path_factory.mktemp("synth")
    full = Store(d / "full.duckdb")
    ingest_bundled(full)
    f = full.series("nora10", ["hs", "tp", "wind_speed", "wave_dir"], end="1962-12-31T21:00Z")
    full.close()
    f.index.name = "time"
    f.reset_index().assign(time=lambda x: x["time"].dt.strftime("%Y-%m-%dT%H:%M:%SZ")).to_csv(
        d / "n5.csv", index=False
    )
    path = d / "s.duckdb"
    s = Store(path)
    ingest_files(s, [d / "n5.csv"], site="n5", kind="hindcast", progress=False)
    s.close()
    return path


def _cli(path, *args):
    r = CliRunner().invoke(cli, ["--db", str(path), *args])
    return r


def test_fit_run_check_and_analyses_on_a_synthetic_dataset(sstore):
    from wxops.weather.store import Store

    r = _cli(sstore, "synth", "fit", "n5", "--order-max", "6", "--format", "json")
    assert r.exit_code == 0, r.output
    fit = json.loads(r.output)
    assert fit["variables"] == ["hs", "tp", "wind_speed", "wave_dir"] and 1 <= fit["order"] <= 6
    for name, seed in (("a", 7), ("b", 7), ("c", 8)):
        r = _cli(
            sstore, "synth", "run", "n5", "--years", "60", "--seed", str(seed), "--dataset", name
        )
        assert r.exit_code == 0, r.output
    with Store(sstore, read_only=True) as s:
        ids = {n: s.resolve_dataset("n5", dataset=n)["dataset_id"] for n in "abc"}
        kinds = set(s.datasets("n5")["kind"])
        # the same seed: the same values at the same times, every one; another seed: others
        cols = "time, hs, tp, wind_speed, wave_dir"

        def diff(x, y):
            return s.one(
                f"SELECT count(*) FROM (SELECT {cols} FROM samples WHERE dataset_id = {ids[x]} "
                f"EXCEPT SELECT {cols} FROM samples WHERE dataset_id = {ids[y]})"
            )[0]

        n = s.one(f"SELECT count(*) FROM samples WHERE dataset_id = {ids['a']}")[0]
        assert diff("a", "b") == 0 and diff("b", "a") == 0 and diff("a", "c") > n // 2
        src = s.one(f"SELECT file_name, format FROM sources WHERE dataset_id = {ids['a']}")
        syn = s.series("n5", dataset="a")
        rec = s.series("n5")
    assert "synthetic" in kinds and src == (
        "synthetic: model 1, seed 7, 60 years, gaussian residuals",
        "synthetic",
    )
    assert n == (60 * 365 + 14) * 8  # 60 years of 3-hourly steps from 1678 (1700 is no leap year)
    # values keep the record's resolution and range, the steepness limit holds
    assert set(np.unique(syn["tp"])) <= set(np.unique(rec["tp"]))
    s_rec = (2 * np.pi * rec["hs"] / (9.80665 * rec["tp"] ** 2)).max()
    s_syn = (2 * np.pi * syn["hs"] / (9.80665 * syn["tp"] ** 2)).max()
    assert s_syn <= s_rec * 1.35  # Tp snapped to the record's bins after the limit
    assert syn["hs"].min() >= 0 and syn["wave_dir"].between(0, 360, inclusive="left").all()
    # the analyses run on it unchanged
    r = _cli(
        sstore,
        "windows",
        "n5",
        "--dataset",
        "a",
        "--hs",
        "2",
        "--durations",
        "24",
        "--format",
        "json",
    )
    assert r.exit_code == 0, r.output
    assert 0 < json.loads(r.output)[0]["p_window"] < 1
    r = _cli(sstore, "synth", "check", "n5", "--dataset", "a", "--format", "json")
    assert r.exit_code == 0, r.output
    out = json.loads(r.output)
    assert out["n_blocks"] == 12 and 0 <= out["score"] <= 1
    assert [g["group"] for g in out["groups"]] == [
        "marginals",
        "persistence",
        "windows",
        "correlations",
        "extremes",
    ]
    total = sum(g["of"] for g in out["groups"])
    assert out["score"] == pytest.approx(sum(g["passed"] for g in out["groups"]) / total)
    for g in out["groups"]:
        assert g["share"] == pytest.approx(g["passed"] / g["of"])


@pytest.mark.slow
def test_simulate_on_a_synthetic_dataset_gives_bands(sstore, repo_root):
    net = repo_root / "data" / "examples" / "network_module_lift.toml"
    assert _cli(sstore, "synth", "fit", "n5", "--order-max", "4").exit_code == 0
    r = _cli(sstore, "synth", "run", "n5", "--years", "30", "--seed", "1", "--dataset", "sim")
    assert r.exit_code in (0,), r.output
    r = _cli(sstore, "simulate", "n5", str(net), "--dataset", "sim", "--format", "json")
    assert r.exit_code == 0, r.output
    rows = json.loads(r.output)["by_period"]
    jan = next(x for x in rows if x["period"] == "Jan")
    assert jan["n_blocks"] == 6  # 30 years in blocks of the record's 5
    assert jan["p90_h_band_lo"] <= jan["p90_h_band_hi"]
    r = _cli(sstore, "campaign", "n5", str(net), "--dataset", "sim", "--format", "json")
    assert r.exit_code == 0, r.output
    assert "p90_h_band_lo" in json.loads(r.output)["ranking"][0]
    # on the record itself: no band
    r = _cli(sstore, "simulate", "n5", str(net), "--format", "json")
    assert "p90_h_band_lo" not in json.loads(r.output)["by_period"][0]


def test_errors_are_one_line(sstore, tmp_path):
    from wxops.weather.store import Store

    empty = tmp_path / "e.duckdb"
    with Store(empty) as s:
        s.con.execute("INSERT INTO sites (name) VALUES ('x')")
    r = _cli(empty, "synth", "run", "x", "--years", "5", "--seed", "1", "--dataset", "s")
    assert r.exit_code == 1 and r.output.startswith("error: site 'x' has no synthetic-record model")
    r = _cli(sstore, "synth", "check", "n5", "--dataset", "hindcast")
    assert r.exit_code == 1 and "error:" in r.output and "synthetic" in r.output
    r = _cli(sstore, "synth", "fit", "n5", "--variables", "hs,tz")
    assert r.exit_code == 1 and "has no tz" in r.output
    r = _cli(sstore, "synth", "run", "n5", "--years", "0", "--seed", "1", "--dataset", "z")
    assert r.exit_code != 0 and "--years" in r.output


@pytest.mark.slow  # the API path with figures (the CLI path runs in the default tier)
def test_api_fit_run_check_with_plots(sstore, tmp_path):
    """Site.synth_fit / synth_run / synth_check return Results whose tables and plots agree with
    the CLI's JSON (the same library calls) and draw."""
    import shutil

    from wxops import api

    db = tmp_path / "api.duckdb"
    shutil.copy(sstore, db)
    site = api.open(db).site("n5")
    fit = site.synth_fit(order_max=4)
    assert fit.kind == "synth_fit" and 1 <= fit.meta["order"] <= 4
    assert dict(zip(fit.table["key"], fit.table["value"]))["order"] == fit.meta["order"]
    assert fit.plot.bic() is not None
    run = site.synth_run(years=50, seed=3, dataset="api50")
    assert len(run.data) == (50 * 365 + 11) * 8 and run.plot.year() is not None  # 1700: no leap
    chk = site.synth_check("api50")
    r = _cli(db, "synth", "check", "n5", "--dataset", "api50", "--format", "json")
    out = json.loads(r.output)
    assert chk.meta["score"] == pytest.approx(out["score"])
    assert list(chk.diagnostics["of"]) == [g["of"] for g in out["groups"]]
    for g in ("marginals", "persistence", "windows", "correlations", "extremes"):
        assert getattr(chk.plot, g)() is not None


@pytest.mark.slow
def test_report_section(sstore):
    """The report section shows the check's groups and failing statistics and a figure per group."""
    from wxops.reports.config import SectionConfig
    from wxops.reports.sections.context import SectionContext
    from wxops.reports.sections.synth import build
    from wxops.weather.store import Store

    assert _cli(sstore, "synth", "fit", "n5", "--order-max", "4").exit_code == 0
    assert (
        _cli(
            sstore, "synth", "run", "n5", "--years", "55", "--seed", "4", "--dataset", "rep"
        ).exit_code
        == 0
    )
    r = _cli(sstore, "synth", "check", "n5", "--dataset", "rep", "--format", "json")
    want = json.loads(r.output)
    with Store(sstore, read_only=True) as s:
        ctx = SectionContext(s, "n5", s.series("n5"), {}, "n5")
        sec = build(ctx, SectionConfig("synth", {"dataset": "rep"}))
    groups = sec.tables[0].frame
    assert list(groups["passed"]) == [g["passed"] for g in want["groups"]]
    assert len(sec.tables[1].frame) == sum(g["of"] - g["passed"] for g in want["groups"])
    assert [f.name for f in sec.figures] == [f"check_{g['group']}" for g in want["groups"]]
    assert sec.results["synth_score"] == pytest.approx(want["score"])
