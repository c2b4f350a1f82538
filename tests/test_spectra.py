"""Spectra, moments and period relations against numerical integration; largest-wave statistics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from wxops.operability import spectra as s

GAMMAS = [1.0, 1.5, 2.0, 2.5, 3.0, 3.3, 4.0, 5.0, 6.0, 6.9]


def _moments(hs, tp, gamma):
    w = s.default_omega(tp, n=20000)
    return s.moments(w, s.spectrum(w, hs, tp, gamma))


@pytest.mark.parametrize("gamma", GAMMAS)
def test_period_relations_match_numerical_moments(gamma):
    tp = 9.0
    m = _moments(2.0, tp, gamma)
    tz = s.tz_from_moments(m[0], m[2])
    t1 = s.t1_from_moments(m[0], m[1])
    assert tz / tp == pytest.approx(
        s.tz_over_tp(gamma), rel=5e-3
    )  # docs/methods.md 4: within 0.5 %
    assert t1 / tp == pytest.approx(s.t1_over_tp(gamma), rel=5e-3)


@pytest.mark.parametrize("gamma", GAMMAS)
def test_hs_from_m0_recovers_input(gamma):
    m = _moments(3.0, 11.0, gamma)
    # PM is exact; JONSWAP's A_gamma = 1 - 0.287 ln(gamma) is an approximate normalisation (~1 %)
    assert s.hs_from_moments(m[0]) == pytest.approx(3.0, rel=1e-6 if gamma == 1 else 1e-2)


def test_pm_closed_form_and_quoted_constants():
    # PM closed form: m0 = Hs^2/16, m2/m0 = wp^2 sqrt(5 pi/4), so Tz/Tp = (5/4)^(-1/4) pi^(-1/4)
    # (Tp = 1.4077 Tz); the RP's 1.4049 comes from its fitted polynomial at gamma = 1.
    exact = (5.0 / 4.0) ** -0.25 / math.sqrt(math.sqrt(math.pi))
    m = _moments(1.0, 10.0, None)
    assert s.tz_from_moments(m[0], m[2]) / 10.0 == pytest.approx(exact, rel=1e-5)
    assert 1.0 / exact == pytest.approx(1.4049, abs=6e-3)  # RP's fitted PM constant
    assert s.tp_from_tz(1.0) == pytest.approx(1.4049, abs=2e-3)
    assert s.tp_from_tz(1.0, 3.3) == pytest.approx(1.2859, abs=5e-4)
    assert float(s.t1_over_tp(3.3) / s.tz_over_tp(3.3)) == pytest.approx(1.0734, abs=5e-4)
    assert float(s.t1_over_tp(1.0) / s.tz_over_tp(1.0)) == pytest.approx(1.0867, abs=5e-4)


def test_default_gamma_rule():
    hs = np.array([4.0, 4.0, 4.0, 4.0, np.nan])
    tp = np.array([7.0, 7.2, 8.0, 10.0, 8.0])  # Tp/sqrt(Hs) = 3.5, 3.6, 4.0, 5.0
    g = s.default_gamma(hs, tp)
    np.testing.assert_allclose(g[:4], [5.0, 5.0, math.exp(5.75 - 1.15 * 4.0), 1.0])
    assert np.isnan(g[4])
    # continuity at the ends of the middle branch (within the RP's 3-digit constants)
    assert math.exp(5.75 - 1.15 * 3.6) == pytest.approx(5.0, rel=1e-3)


def test_auto_gamma_fixed_point():
    tz = np.array([4.0, 6.0, 8.0, 10.0])
    hs = np.array([2.0, 3.0, 1.0, 0.5])
    tp = s.tp_from_tz_auto_gamma(tz, hs)
    np.testing.assert_allclose(tz, tp * s.tz_over_tp(s.default_gamma(hs, tp)), rtol=1e-9)


def _rayleigh_max(n):
    cdf = lambda x: (1.0 - np.exp(-2.0 * x * x)) ** n
    x = np.linspace(0.01, 5.0, 200001)
    pdf = np.gradient(cdf(x), x)
    return {
        "mode": x[np.argmax(pdf)],
        "median": brentq(lambda v: cdf(v) - 0.5, 0.1, 5.0),
        "mean": float(np.trapezoid(x * pdf, x)),
        "p90": brentq(lambda v: cdf(v) - 0.9, 0.1, 5.0),
    }


@pytest.mark.parametrize("n", [1000, 10000])
def test_largest_wave_against_exact_rayleigh_maximum(n):
    ex = _rayleigh_max(n)
    # asymptotic (Gumbel) forms: tolerances measured for N >= 1000
    assert s.hmax_most_probable(n) == pytest.approx(ex["mode"], rel=6e-3)
    assert s.hmax_median(n) == pytest.approx(ex["median"], rel=1e-3)
    assert s.hmax_expected(n) == pytest.approx(ex["mean"], rel=4e-3)
    assert s.hmax_fractile(n, 0.9) == pytest.approx(ex["p90"], rel=1e-4)
    # the docs/methods.md 4 restatement of the median, sqrt(ln N/2) (1 + 0.367/ln N), is off by > 1.5 %
    ln = math.log(n)
    assert abs(math.sqrt(ln / 2) * (1 + 0.367 / ln) / ex["median"] - 1) > 0.015


def test_largest_wave_monte_carlo():
    rng = np.random.default_rng(3)
    n = 1000
    heights = np.sqrt(-np.log(rng.random((4000, n))) / 2.0)  # Rayleigh H/Hs: P(H > h) = exp(-2 h^2)
    mx = heights.max(axis=1)
    assert np.median(mx) == pytest.approx(s.hmax_median(n), rel=5e-3)
    assert mx.mean() == pytest.approx(s.hmax_expected(n), rel=6e-3)
    assert s.n_waves(3.0, 10.0) == pytest.approx(1080.0)


def test_tz_range_4321():
    r = s.tz_range(4.0)
    lo = 8.9 * math.sqrt(4.0 / 9.81)
    assert r[0] == pytest.approx(lo)
    np.testing.assert_allclose(r[1:], np.arange(6.0, 14.0))
    assert s.tz_range(30.0).size == 0  # 8.9 sqrt(30/9.81) = 15.6 s > 13 s


@pytest.mark.parametrize("n", [2, 4, 10])
def test_cos_n_spreading_integrates_to_one(n):
    th = np.linspace(-180, 180, 72001)
    d = s.cos_n_spreading(th, 30.0, n)
    assert np.trapezoid(d, np.deg2rad(th)) == pytest.approx(1.0, rel=1e-6)
    assert s.cos_n_spreading(np.array([30.0 + 91.0]), 30.0, n)[0] == 0.0
    assert d.max() == pytest.approx(
        math.gamma(1 + n / 2) / (math.sqrt(math.pi) * math.gamma(0.5 + n / 2))
    )
