"""RP-H103 9.5.2 lift-off: P(tau), sigma_max and the limiting Hs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate
from scipy.special import erfc

from wxops.operability.liftoff import (
    barge_hit,
    barge_hit_table,
    hit_probability,
    tau_for_probability,
)
from wxops.weather.errors import InputError


def test_rp_worked_example():
    r = barge_hit(0.3, 7.0, 0.001)
    # RP: "requires U Tz / sigma > 2.9" (read off Figure 9-4 to two digits); solving exactly gives 2.937
    assert r.tau == pytest.approx(2.9, abs=0.05)
    assert hit_probability(r.tau) == pytest.approx(0.001, rel=1e-9)
    # RP: sigma < 0.72 m (= 0.3 * 7 / 2.9 = 0.724); exact tau gives 0.715
    assert r.sigma_max_m == pytest.approx(0.72, abs=0.01)
    # RP: Hs_max = 4 sigma = 2.9 m when the relative motion equals the wave motion
    assert r.hs_max_m == pytest.approx(2.9, abs=0.05)
    assert r.hs_max_m == pytest.approx(4 * r.sigma_max_m)


def test_probability_formula_against_plain_erfc_and_integral():
    # independent evaluation: the RP's erfc(x) = 2/sqrt(pi) int_x^inf exp(-t^2) dt, by quadrature
    for tau in (0.0, 0.5, 1.0, 2.0, 2.9, 4.0):
        erfc_q = (
            2 / math.sqrt(math.pi) * integrate.quad(lambda t: math.exp(-t * t), tau / 2, np.inf)[0]
        )
        direct = (
            0.5
            * math.exp(-(tau**2) / 2)
            * (1 - math.sqrt(math.pi) / 2 * tau * math.exp(tau**2 / 4) * erfc_q)
        )
        assert hit_probability(tau) == pytest.approx(direct, rel=1e-9, abs=1e-15)
        assert erfc_q == pytest.approx(erfc(tau / 2), rel=1e-9)
    assert hit_probability(0.0) == 0.5
    taus = np.linspace(0, 8, 200)
    assert np.all(np.diff(hit_probability(taus)) < 0)
    assert np.isfinite(hit_probability(40.0))  # no overflow in exp(tau^2/4)


def test_table_scales_with_tz_and_transfer_function():
    t = barge_hit_table(
        0.3, 0.001, np.array([5.0, 7.0, 9.0]), sigma_per_hs=np.array([0.25, 0.5, 0.25])
    )
    tau = tau_for_probability(0.001)
    np.testing.assert_allclose(
        t.hs_max_m, 0.3 * np.array([5, 7, 9]) / tau / np.array([0.25, 0.5, 0.25])
    )
    assert t.period_variable == "tz"


def test_bad_inputs():
    with pytest.raises(InputError, match="between 0 and 0.5"):
        tau_for_probability(0.7)
    with pytest.raises(InputError):
        barge_hit(0.0, 7.0, 0.001)
