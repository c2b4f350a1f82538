"""The forecast error model of docs/methods.md 13: draws against the closed form, the synthetic
forecasts against their definition, and the fit (``verify --fit-errors``) recovering known
parameters from a synthetic archive within their sampling error."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from wxops.activities.decide import (
    ErrorModel,
    SyntheticForecasts,
    fit_errors,
    issue_grid,
    parse_error,
)
from wxops.activities.decide.error_model import draw_errors
from wxops.weather.errors import DataError, InputError


def _closed_form_var(m: ErrorModel, n_lead: int, step_h: float) -> np.ndarray:
    """v(0) = s(0)^2, v(l) = rho^2 v(l-1) + (1 - rho^2) s(l)^2 (a plain loop)."""
    out = []
    for lead in range(n_lead):
        s = m.s0 + m.s1 * lead * step_h / 24.0
        out.append(s * s if lead == 0 else m.rho**2 * out[-1] + (1 - m.rho**2) * s * s)
    return np.array(out)


def test_draws_match_the_closed_form():
    m = ErrorModel(s0=0.1, s1=0.2, rho=0.7)
    e = draw_errors(np.random.default_rng(1), (40_000, 16), m, 3.0)
    v = _closed_form_var(m, 16, 3.0)
    got = e.var(axis=0)
    # sampling sd of a variance estimate: v sqrt(2 / n)
    assert np.all(np.abs(got - v) < 4 * v * math.sqrt(2 / 40_000))
    assert abs(e.mean()) < 0.01
    # lag-one covariance: cov(e_l, e_{l+1}) = rho v(l)
    c = (e[:, :-1] * e[:, 1:]).mean(axis=0)
    assert np.all(np.abs(c - m.rho * v[:-1]) < 4 * v[1:] * math.sqrt(2 / 40_000))


def test_zero_rho_is_independent_and_zero_sd_is_zero():
    e = draw_errors(np.random.default_rng(2), (20_000, 4), ErrorModel(0.3, 0, 0), 1.0)
    assert abs(np.corrcoef(e[:, 0], e[:, 1])[0, 1]) < 0.03
    assert not draw_errors(np.random.default_rng(2), (3, 4), ErrorModel(), 1.0).any()


def _truth(n=2000, step_h=3.0):
    idx = pd.date_range("2000-01-01 03:00", periods=n, freq=f"{step_h:g}h", tz="UTC")
    x = 1.0 + np.abs(np.sin(np.arange(n) / 17.0)) * 3
    return pd.DataFrame({"hs": x, "wave_dir": np.full(n, 200.0)}, index=idx)


def test_synthetic_forecast_is_truth_times_exp_bias_plus_error():
    fr = _truth()
    b = 0.05
    fc = SyntheticForecasts(ErrorModel(bias=b), issue_every_h=12.0)
    fs = fc.realise(fr, 3.0, 0, 10, 0)
    # issues at 00 and 12 UTC (the record starts at 03:00: the first issue is before it)
    t_iss = fr.index[0] + pd.to_timedelta(fs.issues * 3, unit="h")
    assert set(t_iss.hour) == {0, 12}
    assert fs.issues[0] < 0 <= fs.issues[1]
    j, lead = 5, 7
    want = fr["hs"].iloc[fs.issues[j] + lead] * math.exp(b)
    assert fs.values["hs"][j, lead] == pytest.approx(want, rel=1e-12)
    assert fs.values["wave_dir"][j, lead] == 200.0  # directions stay the truth
    assert np.isnan(fs.values["hs"][0, 0])  # before the record: no value


def test_members_share_the_common_error():
    fr = _truth()
    fc = SyntheticForecasts(ErrorModel(s0=0.2), members=50, member_error=ErrorModel(s0=0.1))
    fs = fc.realise(fr, 3.0, 4, 6, 0)
    j = slice(1, fs.issues.size - 2)  # issues whose six leads lie inside the record
    x = fr["hs"].to_numpy()[fs.issues[j, None] + np.arange(6)]
    r = np.log(fs.values["hs"][:, j, :] / x)
    # within an issue the members differ by the member error only (sd 0.1) ...
    assert r.std(axis=0).mean() == pytest.approx(0.1, rel=0.1)
    # ... and the ensemble mean carries the common error (sd 0.2)
    assert r.mean(axis=0).std() == pytest.approx(0.2, rel=0.1)
    # the same seed and realisation: the same draws
    again = fc.realise(fr, 3.0, 4, 6, 0)
    np.testing.assert_array_equal(again.values["hs"], fs.values["hs"])


def test_issue_grid_refuses_a_fraction_of_a_step():
    with pytest.raises(InputError, match="whole number of record steps"):
        issue_grid(pd.Timestamp("2000-01-01", tz="UTC"), 10, 3.0, 4.0, 0)


@pytest.mark.parametrize(
    "true", [ErrorModel(0.12, 0.06, 0.8, 0.03), ErrorModel(0.2, 0.0, 0.5, -0.1)]
)
def test_fit_recovers_known_errors(true):
    """A synthetic archive: the bundled-like truth, issues every 12 h, leads to 72 h."""
    step_h, n_lead, n_iss = 3.0, 25, 3000
    rng = np.random.default_rng(7)
    x = rng.gamma(4.0, 0.5, size=(n_iss, n_lead))
    e = draw_errors(rng, (n_iss, n_lead), true, step_h)
    f = x * np.exp(true.bias + e)
    f[rng.random(f.shape) < 0.02] = np.nan  # a few missing pairs
    fit = fit_errors(f, x, step_h)
    for k in ("s0", "s1", "rho", "bias"):
        got, want, se = getattr(fit.model, k), getattr(true, k), fit.se[k]
        assert se > 0
        assert abs(got - want) < 4 * se + 1e-3, (k, got, want, se)
    assert fit.n_issues == n_iss


def test_fit_errors_needs_pairs():
    with pytest.raises(DataError, match="usable forecast-truth pairs"):
        fit_errors(np.ones((2, 2)), np.ones((2, 2)), 1.0)


def test_parse_error():
    assert parse_error("s0=0.15,s1=0.05,rho=0.8,bias=0") == ErrorModel(0.15, 0.05, 0.8, 0.0)
    assert parse_error("s0=0.1") == ErrorModel(s0=0.1)
    for bad in ("sd=1", "s0=x", "s0=-1", "rho=1", "s0=inf"):
        with pytest.raises(InputError, match="--error"):
            parse_error(bad)
