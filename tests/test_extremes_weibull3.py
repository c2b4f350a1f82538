"""The Weibull-3P maximum-likelihood fit reaches the optimum: its log-likelihood is at least
scipy's ``weibull_min.fit`` (the independent oracle) on five real series (docs/methods.md 10)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from wxops.weather.extremes.weibull3 import fit_weibull3, fit_weibull3_full

pytestmark = pytest.mark.filterwarnings("ignore::wxops.weather.errors.WxopsWarning")

# (name, file under the real-data folder or "bundled:<file>") ; slow: the two longest records
SERIES = {
    "ndbc44007": "bundled:ndbc44007_A.txt.gz",
    "nora10": "bundled:nora10_NORA_test.txt.gz",
    "coastdat2": "coastdat2/coastDat2_oneyear.csv",
    "era5-point": "era5-point/ERA5_lon109.94_lat15.51_20000101_20101231.csv",
    "nora3": "nora3/NORA3_wind_wave_lon1.32_lat53.324_20000101_20001231.csv",
    "ndbc44005": "ndbc/buoy_44005_2012.dat",
}
SLOW = {
    "dataset-D": "omae2020/ec-benchmark_dataset_D.txt",
    "ndbc44007-A+Ar": "omae2020/A.txt+omae2020/Ar.txt",
}


def _hs(real_data, spec: str) -> np.ndarray:
    from wxops.bundled import data_dir
    from wxops.weather.readers import read_file

    paths = [
        data_dir() / p.removeprefix("bundled:") if p.startswith("bundled:") else real_data / p
        for p in spec.split("+")
    ]
    f = pd.concat([read_file(p)[0].frame for p in paths])
    x = f["hs"].to_numpy(float)
    return x[np.isfinite(x) & (x > 0)]


def _loglik(x, p) -> float:
    return float(stats.weibull_min.logpdf(x, p[0], loc=p[1], scale=p[2]).sum())


def _check(x) -> None:
    ours = fit_weibull3_full(x)
    theirs = stats.weibull_min.fit(x)  # scipy from its own start
    ll_ours = _loglik(x, (ours.shape, ours.location, ours.scale))
    # at least as likely as scipy's optimum (scipy may also stop at -inf: loc above min(x))
    assert ll_ours >= _loglik(x, theirs) - 1e-6 * abs(ll_ours)
    assert ll_ours == pytest.approx(ours.loglik, rel=1e-10)  # the reported likelihood
    assert 0 <= ours.location < x.min()
    if np.isfinite(_loglik(x, theirs)):  # the same optimum, not just a better number
        assert (ours.shape, ours.location, ours.scale) == pytest.approx(theirs, rel=2e-3, abs=2e-4)


@pytest.mark.parametrize("name", sorted(SERIES))
def test_weibull3_loglik_at_least_scipys_on_real_series(real_data, name):
    _check(_hs(real_data, SERIES[name]))


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SLOW))
def test_weibull3_loglik_at_least_scipys_on_long_records(real_data, name):
    _check(_hs(real_data, SLOW[name]))


def test_weibull3_optimum_a_hair_below_the_minimum():
    # a few sea states at the minimum, the bulk pulling gamma up: the optimum lies within
    # 1e-3 of min(x), where the former search (capped 0.001 below the minimum) stopped short
    x = stats.weibull_min.rvs(1.6, loc=0.3, scale=1.2, size=20_000, random_state=3)
    x = np.round(x, 4)
    f = fit_weibull3_full(x)
    theirs = stats.weibull_min.fit(x, 1.6, loc=0.29, scale=1.2)
    assert _loglik(x, (f.shape, f.location, f.scale)) >= _loglik(x, theirs) - 1e-6
    assert f.boundary == ""


def test_weibull3_boundary_reported():
    # shape < 1: the likelihood grows without bound as gamma -> min(x); the fit says so
    x = stats.weibull_min.rvs(0.7, loc=0.5, scale=1.0, size=5000, random_state=1)
    f = fit_weibull3_full(x)
    assert f.boundary == "min" and f.shape < 1
    assert x.min() - f.location == pytest.approx(1e-9 * x.max(), rel=1e-6)
    assert fit_weibull3(x) == (f.shape, f.location, f.scale)
