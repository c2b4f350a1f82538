"""Limiting-Hs tables from RAOs and response tables, against hand calculations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wxops.operability import spectra
from wxops.operability.response import (
    RaoCoverageWarning,
    hs_max_from_rao,
    hs_max_from_response,
    read_rao,
    response_per_unit_hs,
)
from wxops.weather.errors import ConfigError, InputError


def _write(tmp_path, text, name="rao.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _const_rao(tmp_path, c=0.8):
    w = np.linspace(0.05, 12.0, 600)
    lines = ["omega_rad_s,rao"] + [f"{x:.6f},{c}" for x in w]
    return read_rao(_write(tmp_path, "\n".join(lines)))


def test_constant_rao_hand_calculation(tmp_path):
    c, x_max = 0.8, 0.6
    rao = _const_rao(tmp_path, c)
    tz = np.array([5.0, 8.0, 11.0])
    df = response_per_unit_hs(rao, tz)
    # |H| = c: m0_resp = c^2 m0 = c^2 / 16 for Hs = 1, so X_sig = 2 c sqrt(m0) = c / 2
    np.testing.assert_allclose(df["x_per_hs"], c / 2, rtol=2e-3)
    np.testing.assert_allclose(df["m0"], c**2 / 16, rtol=4e-3)
    t = hs_max_from_rao(rao, x_max, tz_s=tz)
    np.testing.assert_allclose(t.hs_max_m, 2 * x_max / c, rtol=2e-3)
    # the response's Tz equals the wave Tz for a constant RAO
    np.testing.assert_allclose(df["tz_response"], tz, rtol=5e-3)


def test_mpm_over_duration(tmp_path):
    c = 1.0
    rao = _const_rao(tmp_path, c)
    tz, dur = 8.0, 3.0
    df = response_per_unit_hs(rao, np.array([tz]), statistic="mpm", duration_h=dur)
    n = dur * 3600 / tz
    # X_mpm = sqrt(2 m0 ln N) = (Hs/4) sqrt(2 ln N) for |H| = 1 and Hs = 1 (Tz_resp = Tz)
    assert df["x_per_hs"].iloc[0] == pytest.approx(0.25 * math.sqrt(2 * math.log(n)), rel=3e-3)
    # equals Hmax/Hs of 2.2.8.1 divided by 2 (amplitude vs height)
    assert df["x_per_hs"].iloc[0] == pytest.approx(spectra.hmax_most_probable(n) / 2, rel=3e-3)


def test_jonswap_rao_by_heading_and_convention(tmp_path):
    # wide form in the WAMIT convention (propagation direction, 180 = head seas); RAO only below 0.1 Hz
    text = "f_hz,0,90,180\n" + "\n".join(
        f"{f:.4f},{1.0 if f < 0.1 else 0.0},{2.0 if f < 0.1 else 0.0},{0.5 if f < 0.1 else 0.0}"
        for f in np.linspace(0.005, 1.5, 400)
    )
    rao = read_rao(_write(tmp_path, text), convention="wamit")
    np.testing.assert_allclose(rao.headings_deg, [0.0, 90.0, 180.0])  # 180 -> 0 (head), 0 -> 180
    np.testing.assert_allclose(rao.amplitude[:, 0], [0.5, 2.0, 1.0])
    t = hs_max_from_rao(rao, 1.0, tz_s=np.array([8.0, 10.0]), gamma=3.3)
    # hand: X_sig = 2 |H| sqrt(m0 below 2 pi 0.1 rad/s); the table ratio between headings is the RAO ratio
    np.testing.assert_allclose(t.hs_max_m[0] / t.hs_max_m[1], 4.0, rtol=1e-6)
    w = np.linspace(2 * np.pi * 0.005, 2 * np.pi * 1.5, 20000)
    tp = float(spectra.tp_from_tz(10.0, 3.3))
    s = spectra.jonswap(w, 1.0, tp, 3.3)
    h = np.interp(w, rao.omega_rad_s, rao.amplitude[2])
    x = 2 * math.sqrt(np.trapezoid(h**2 * s, w))
    assert t.hs_max_m[2, 1] == pytest.approx(1.0 / x, rel=5e-3)


def test_narrow_rao_warns_about_coverage(tmp_path):
    rao = read_rao(_write(tmp_path, "omega,rao\n0.5,1\n0.8,1\n"))
    with pytest.warns(RaoCoverageWarning, match="covers less than 99 %"):
        df = response_per_unit_hs(rao, np.array([8.0]))
    assert df["coverage"].iloc[0] < 0.99


def test_from_response_table(tmp_path):
    p = _write(tmp_path, "tz,x_per_hs\n4,0.1\n8,0.4\n12,0.2\n", "resp.csv")
    t = hs_max_from_response(p, 0.5)
    np.testing.assert_allclose(t.hs_max_m, [5.0, 1.25, 2.5])
    t2 = hs_max_from_response(p, 0.5, convert="significant-to-mpm", duration_h=0.5)
    n = 1800 / np.array([4.0, 8.0, 12.0])
    np.testing.assert_allclose(t2.hs_max_m, [5.0, 1.25, 2.5] / np.sqrt(np.log(n) / 2))


def test_rao_errors(tmp_path):
    with pytest.raises(ConfigError, match="no frequency column") as e:
        read_rao(_write(tmp_path, "x,rao\n1,2\n"))
    assert "rao.csv" in str(e.value)
    with pytest.raises(ConfigError, match="line 3"):
        read_rao(_write(tmp_path, "omega,rao\n0.5,1\n0.6,-1\n"))
    with pytest.raises(InputError):
        hs_max_from_rao(_const_rao(tmp_path), -1.0)
    with pytest.raises(InputError, match="duration"):
        response_per_unit_hs(_const_rao(tmp_path), np.array([6.0]), statistic="mpm")


def test_example_rao_loads(repo_root):
    rao = read_rao(repo_root / "data" / "examples" / "rao_heave_crane_tip.csv")
    t = hs_max_from_rao(rao, 1.0, tz_s=np.arange(5.0, 13.1))
    assert t.directional and np.all(t.hs_max_m > 0)
    # beam seas (90 deg) respond most, so they limit most
    assert np.all(t.hs_max_m[2] <= t.hs_max_m[0])


def test_an_empty_rao_file_is_one_clear_error(tmp_path):
    import pytest

    from wxops.operability.response import read_rao
    from wxops.weather.errors import ConfigError

    p = tmp_path / "rao.csv"
    p.write_text("")
    with pytest.raises(ConfigError, match=r"rao.csv: empty RAO file"):
        read_rao(p)


@pytest.mark.parametrize("header", ["period_s,heading_deg,rao\n", "period_s,rao\n", "omega,0,90\n"])
def test_a_header_only_rao_is_one_clear_error(tmp_path, header):
    # a header without rows used to load (omega None, or empty arrays) and fail later with an
    # unexpected TypeError / IndexError in response_per_unit_hs
    with pytest.raises(ConfigError, match=r"rao.csv: no data rows"):
        read_rao(_write(tmp_path, header))
