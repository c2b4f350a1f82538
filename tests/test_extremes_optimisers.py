"""The fast optimisers of the extremes (issue 25) reach the optimum.

Each fit reaches at least the log-likelihood of scipy's own fit (the independent oracle:
``genextreme.fit``, ``genpareto.fit``, ``weibull_min.fit``) and of the former search on the same
sample; the analytic derivatives agree with central differences; the fast paths (the
derived year's root-finder, block maxima by spans, distinct values by counting, the closed-form
GEV ``Lambda``) agree with plain references.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from wxops.weather.extremes.gev import _gev_derivs, _gev_fit_rows, _gev_nll, fit_gev
from wxops.weather.extremes.gpd import fit_gpd
from wxops.weather.extremes.groups import GroupFit, _combined, _solve
from wxops.weather.extremes.periods import block_maxima
from wxops.weather.extremes.weibull3 import _distinct, _refine, _w3_derivs, fit_weibull3_full
from wxops.weather.seasons import DEFAULT_SEASONS, Period, parse_season, periods_for


def _gev_ll(m: np.ndarray, xi: float, mu: float, s: float) -> float:
    return float(stats.genextreme.logpdf(m, -xi, mu, s).sum())


def _former_gev(m: np.ndarray) -> tuple[float, float, float]:
    """The former fit: Levenberg-Marquardt from the Gumbel moments with xi0 = +-0.1."""
    s0 = (float(m.std()) or 1.0) * np.sqrt(6) / np.pi
    best = None
    for xi0 in (0.1, -0.1):
        r = _gev_fit_rows(m[None, :], (float(m.mean()) - 0.5772 * s0, np.log(s0), xi0), 200)[0]
        f = _gev_nll(m[None, :], np.array([[r[1], np.log(r[2]), r[0]]]))[0]
        if best is None or f < best[0]:
            best = (f, r)
    return tuple(float(v) for v in best[1])  # type: ignore[index]


def _gev_samples(seed: int, k: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    out = []
    for i in range(k):
        n = int(rng.integers(10, 50))
        m = stats.genextreme.rvs(
            rng.uniform(-0.4, 0.4), loc=5, scale=rng.uniform(0.3, 2), size=n, random_state=rng
        )
        out.append(np.round(m, 1) if i % 3 == 0 else m)  # ties, as in rounded records
    return out


def _check_gev(m: np.ndarray) -> None:
    ours = _gev_ll(m, *fit_gev(m))
    sc = stats.genextreme.fit(m)
    scipy_ll = float(stats.genextreme.logpdf(m, *sc).sum())
    former = _gev_ll(m, *_former_gev(m))
    if -sc[0] > -1:  # xi < -1: the likelihood is unbounded (no MLE; any fit can be beaten)
        assert ours >= scipy_ll - 1e-9 * abs(scipy_ll)
    assert ours >= former - 1e-9 * abs(former)


def test_fit_gev_at_least_scipy_and_the_former_fit():
    for m in _gev_samples(0, 3):
        _check_gev(m)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(2, 8))
def test_fit_gev_at_least_scipy_and_the_former_fit_many(seed):
    for m in _gev_samples(seed, 20):
        _check_gev(m)


@pytest.mark.parametrize(
    "th", [(5.0, 0.1, 0.2), (5.2, -0.1, -0.15), (5.0, 0.0, 0.01), (4.8, 0.3, 0.35)]
)
def test_gev_derivatives_against_differences(th):
    m = stats.genextreme.rvs(0.1, loc=5, scale=1, size=30, random_state=0)
    th = np.array(th)
    f, g, H = _gev_derivs(m, th)
    assert f == pytest.approx(_gev_nll(m[None], th[None])[0], rel=1e-13)
    h = 1e-6
    for i in range(3):
        e = np.eye(3)[i] * h
        gi = (_gev_nll(m[None], (th + e)[None])[0] - _gev_nll(m[None], (th - e)[None])[0]) / (2 * h)
        Hi = (_gev_derivs(m, th + e)[1] - _gev_derivs(m, th - e)[1]) / (2 * h)
        assert g[i] == pytest.approx(gi, rel=1e-6, abs=1e-6)
        assert H[:, i] == pytest.approx(Hi, rel=1e-5, abs=1e-5)


def test_gev_derivatives_in_the_gumbel_limit():
    # |xi| < 1e-6: the Gumbel branch, xi's derivatives the mean of those at +-1e-4; the
    # mean of the general branch's at +-1e-3 is the reference (its error is O(1e-6))
    m = stats.genextreme.rvs(0.0, loc=5, scale=1, size=30, random_state=1)
    th = np.array([4.9, 0.05, 0.0])
    _, g, H = _gev_derivs(m, th)
    p, q = _gev_derivs(m, th + [0, 0, 1e-3]), _gev_derivs(m, th - [0, 0, 1e-3])
    assert g == pytest.approx((p[1] + q[1]) / 2, rel=1e-4, abs=1e-3)
    assert np.allclose(H, (p[2] + q[2]) / 2, rtol=1e-3, atol=1e-2)


def _gpd_ll(x: np.ndarray, xi: float, s: float) -> float:
    return float(stats.genpareto.logpdf(x, xi, scale=s).sum())


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fit_gpd_at_least_scipy_and_the_golden_section(seed):
    rng = np.random.default_rng(seed)
    for i in range(8):
        n = int(rng.integers(15, 250))
        x = stats.genpareto.rvs(
            rng.uniform(-0.45, 0.5), scale=rng.uniform(0.3, 2), size=n, random_state=rng
        )
        if i % 3 == 0:
            x = np.round(x, 2) + 1e-3  # ties
        xi, s = fit_gpd(x)  # one row: Newton on the profile (Brent where it fails)
        ours = _gpd_ll(x, xi[0], s[0])
        c, _, sc = stats.genpareto.fit(x, floc=0)
        # two identical rows: the vectorised golden section, the former single-row optimum's
        # precision
        gx, gs = fit_gpd(np.vstack([x, x]))
        assert ours >= _gpd_ll(x, c, sc) - 1e-9 * abs(ours)
        assert ours >= _gpd_ll(x, gx[0], gs[0]) - 1e-11 * abs(ours)


def _w3_ll(x: np.ndarray, b: float, g: float, a: float) -> float:
    return float(stats.weibull_min.logpdf(x, b, loc=g, scale=a).sum())


@pytest.mark.parametrize(
    ("shape", "loc", "decimals"), [(1.5, 0.3, 2), (1.2, 0.05, 4), (2.0, 0.8, None)]
)
def test_fit_weibull3_at_least_scipy_and_brent(shape, loc, decimals):
    x = stats.weibull_min.rvs(shape, loc=loc, scale=1.3, size=20_000, random_state=5)
    if decimals is not None:
        x = np.round(x, decimals)
    f = fit_weibull3_full(x)
    ours = _w3_ll(x, f.shape, f.location, f.scale)
    assert ours == pytest.approx(f.loglik, rel=1e-10)
    theirs = stats.weibull_min.fit(x, shape, loc=loc * 0.9, scale=1.3)
    assert ours >= _w3_ll(x, *theirs) - 1e-9 * abs(ours)
    # the former search: Brent on the profile over the whole range of gamma
    u, cnt = _distinct(x, None)
    b, g, a, _, _ = _refine(u, cnt, 0.0, float(u[0]), shape)
    assert ours >= _w3_ll(x, b, g, a) - 1e-11 * abs(ours)


def test_weibull3_derivatives_against_differences():
    v, w = _distinct(np.round(stats.weibull_min.rvs(1.4, 0.2, 1.5, 5000, random_state=2), 3), None)
    th = np.array([0.15, 1.3, 1.4])
    ll, g, H = _w3_derivs(v, w, th)
    assert ll == pytest.approx(_w3_ll(np.repeat(v, w.astype(int)), 1.3, 0.15, 1.4), rel=1e-12)
    h = 1e-6
    for i in range(3):
        e = np.eye(3)[i] * h
        gi = (_w3_derivs(v, w, th + e)[0] - _w3_derivs(v, w, th - e)[0]) / (2 * h)
        Hi = (_w3_derivs(v, w, th + e)[1] - _w3_derivs(v, w, th - e)[1]) / (2 * h)
        assert g[i] == pytest.approx(gi, rel=1e-6)
        assert H[:, i] == pytest.approx(Hi, rel=1e-5, abs=1e-3)


@pytest.mark.parametrize("decimals", [0, 2, 4, 6, None])
def test_distinct_values_equal_numpy_unique(decimals):
    x = stats.weibull_min.rvs(1.4, 0.2, 1.5, 3000, random_state=4)
    if decimals is not None:
        x = np.round(x, decimals)
    u, c = _distinct(x, None)
    ru, rc = np.unique(x, return_counts=True)
    assert np.array_equal(u, ru) and np.array_equal(c, rc.astype(float))
    wide = np.concatenate([x, [1e6 + 0.5]])  # a span too wide to count per step: np.unique
    assert np.array_equal(_distinct(wide, None)[0], np.unique(wide))


def _pot(name: str, u: float, rate: float, xi: float, s: float) -> GroupFit:
    p = {"threshold": u, "rate": rate, "shape": xi, "scale": s}
    return GroupFit(name, "pot", 20.0, np.array([u + 1.0]), p)


def test_derived_year_root_against_bisection():
    fits = [
        _pot("DJF", 4.0, 8.0, 0.05, 0.9),
        _pot("MAM", 3.0, 5.0, -0.1, 0.6),
        _pot("JJA", 2.0, 4.0, -0.3, 0.4),
        _pot("SON", 3.5, 6.0, 0.2, 0.7),
    ]
    lam = _combined(fits)
    rps = np.array([0.2, 1.0, 3.0, 10.0, 100.0, 1e4])
    got = _solve(lambda x: lam(x), 2.0, 10.0, (1.0 / rps)[None, :])[0]
    for T, v in zip(rps, got):  # the plain reference: bisection of the scalar equation
        a, b = 2.0, 10.0
        while lam(np.array([b]))[0] > 1.0 / T:
            b = 2.0 + 2.0 * (b - 2.0)
        for _ in range(200):
            m = 0.5 * (a + b)
            a, b = (m, b) if lam(np.array([m]))[0] > 1.0 / T else (a, m)
        assert v == pytest.approx(0.5 * (a + b), rel=1e-13)
    # a target above lam(lo): below the modelled range
    assert np.isnan(_solve(lambda x: lam(x), 5.0, 10.0, np.array([[50.0]]))[0, 0])


@pytest.mark.parametrize("xi", [-0.3, -1e-12, 0.0, 0.15])
def test_gev_lambda_and_level_against_scipy(xi):
    f = GroupFit("all", "gev", 20.0, np.array([5.0]), {"shape": xi, "location": 5, "scale": 1})
    x = np.linspace(2.0, 12.0, 41)
    c = -xi if xi != -1e-12 else 0.0  # scipy's c; a denormal xi is the Gumbel limit
    F = stats.genextreme.cdf(x, c, loc=5, scale=1)
    inside = (F > 1e-300) & (F < 1 - 1e-6)
    assert f.lam(x)[inside] == pytest.approx(-np.log(F[inside]), rel=1e-9)
    t = np.array([2.0, 1.0, 0.1, 0.01, 1e-4])
    want = stats.genextreme.ppf(np.exp(-t), c, loc=5, scale=1)
    assert f.level(t) == pytest.approx(want, rel=1e-9)


@pytest.mark.parametrize("unit", ["s", "us", "ns"])
def test_block_maxima_by_spans_equal_the_step_grouping(unit):
    # a gappy hourly record from a mid-year start: every calendar year, season, month and
    # wrapping season by spans against the former step-by-step grouping (a value mask of
    # ones takes that path), on each time unit an index may hold
    idx = pd.date_range("2001-05-17 05:00", "2009-02-11", freq="1h", tz="UTC").as_unit(unit)
    rng = np.random.default_rng(7)
    x = rng.gamma(2.0, 1.0, idx.size)
    x[rng.random(idx.size) < 0.05] = np.nan
    x[20_000:26_000] = np.nan  # a long gap: a block left out
    cover = ~np.isnan(x)
    ones = np.ones(idx.size, bool)
    periods = [
        Period("all"),
        *DEFAULT_SEASONS,
        parse_season("w=Oct-Mar"),
        parse_season("z=Dec-Jan"),
    ]
    for p in periods + periods_for("month", None):
        a = block_maxima(x, cover, idx, 1.0, p)
        b = block_maxima(x, cover, idx, 1.0, p, ones)
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) and a[2] == b[2], p
