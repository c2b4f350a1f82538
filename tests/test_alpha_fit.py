"""Site-specific alpha (ALPHA.md method): Table 4-1 from the JIP statistics, and error statistics."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate, optimize, stats

from wxops.weather.alpha import load_alpha_table
from wxops.weather.alpha_fit import (
    alpha_cell,
    alpha_from_error_stats,
    error_statistics,
    fit_site_alpha,
    hmax_design,
    hmax_exceedance,
    hmax_forecast,
    waves_in_operation,
)

LEADS = [6, 12, 24, 36, 48, 72]
# ALPHA.md, JIP error statistics (forecast - measured Hs) by observed Hs band (rows 1..6 m) and lead.
BIAS = pd.DataFrame(
    [
        [0.22, 0.24, 0.26, 0.27, 0.27, 0.25],
        [0.19, 0.21, 0.23, 0.24, 0.24, 0.23],
        [0.13, 0.15, 0.18, 0.18, 0.15, 0.08],
        [-0.02, 0.02, 0.03, 0.03, 0.01, -0.08],
        [-0.13, -0.12, -0.10, -0.09, -0.09, -0.16],
        [-0.18, -0.17, -0.15, -0.13, -0.13, -0.21],
    ],
    index=[1, 2, 3, 4, 5, 6],
    columns=LEADS,
)
STD = pd.DataFrame(
    [
        [0.33, 0.34, 0.36, 0.37, 0.39, 0.43],
        [0.39, 0.42, 0.45, 0.50, 0.54, 0.66],
        [0.53, 0.56, 0.62, 0.68, 0.75, 0.87],
        [0.62, 0.66, 0.76, 0.85, 0.94, 1.08],
        [0.73, 0.78, 0.90, 1.04, 1.15, 1.36],
        [0.80, 0.83, 0.94, 1.05, 1.16, 1.37],
    ],
    index=[1, 2, 3, 4, 5, 6],
    columns=LEADS,
)
T_POP = [12, 24, 36, 48, 72]
OP_LIM = [1, 2, 4, 6]
# The 4 cells outside 0.02 (ALPHA.md: 16 of 20 within 0.02): (T_POP, OP_LIM).
OUTSIDE = {(48, 4), (72, 2), (72, 4), (72, 6)}


def test_method_reproduces_table_41_in_16_of_20_cells():
    got = alpha_from_error_stats(BIAS, STD)
    ref = load_alpha_table("os-h101-4-1")
    diff = got.values - ref.values
    within = {(T_POP[i], OP_LIM[j]) for i in range(5) for j in range(4) if abs(diff[i, j]) <= 0.02}
    assert len(within) == 16
    assert within == {(t, h) for t in T_POP for h in OP_LIM} - OUTSIDE
    # ALPHA.md: lower (more conservative) than the table for 4-6 m at 48-72 h
    for t in (48, 72):
        for h in (4, 6):
            assert diff[T_POP.index(t), OP_LIM.index(h)] < 0
    for cell in OUTSIDE:
        assert diff[T_POP.index(cell[0]), OP_LIM.index(cell[1])] < -0.02


def test_steps_against_independent_quadrature():
    # n waves: T_POP 12 h, Hs 2 m: Tz = (8.9 sqrt(2/g) + 13)/2, Tp = Tz/0.7777
    tz = (8.9 * np.sqrt(2 / 9.81) + 13) / 2
    assert waves_in_operation(12, 2.0) == pytest.approx(12 * 3600 / (tz / 0.7777))
    # Hmax_design in closed form: 1 - (1 - exp(-2x^2/Hs^2))^n = p  ->  x = Hs sqrt(-ln(1-(1-p)^(1/n))/2)
    n = waves_in_operation(24, 3.0)
    hs = 3.0 + 0.2 / 2
    closed = hs * np.sqrt(-np.log(1 - (1 - 1e-4) ** (1 / n)) / 2)
    assert hmax_design(3.0, 0.2, 24) == pytest.approx(closed, rel=1e-8)
    assert hmax_design(3.0, -0.1, 24) == pytest.approx(closed * (2.9 / 3.1), rel=1e-8)
    # Hmax_WF with scipy.integrate.quad over the truncated normal
    h, s = 3.0, 0.7

    def tail(H):
        f = lambda x: float(hmax_exceedance(H, x, n)) * stats.norm.pdf(x, h, s)
        return integrate.quad(f, 0, h + 12 * s, limit=200)[0] / stats.norm.sf(0, h, s) - 1e-4

    ref = optimize.brentq(tail, 1, 40)
    assert hmax_forecast(h, s, 24) == pytest.approx(ref, rel=1e-4)
    assert alpha_cell(h, 24, 0.2, s) == pytest.approx(closed / ref, rel=1e-4)


def _loop_stats(archive, truth, band):
    groups: dict = {}
    for _, r in archive.iterrows():
        if r["time"] not in truth.index:
            continue
        o = truth.loc[r["time"], "hs"]
        if np.isnan(o) or np.isnan(r["hs"]):
            continue
        key = (np.floor(o / band + 0.5) * band, r["lead_h"])
        groups.setdefault(key, []).append(r["hs"] - o)
    return {k: (len(v), np.mean(v), np.std(v, ddof=1)) for k, v in groups.items() if len(v) >= 2}


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000))
def test_error_statistics_against_plain_loop(seed):
    rng = np.random.default_rng(seed)
    t = pd.date_range("2020-01-01", periods=60, freq="3h", tz="UTC")
    truth = pd.DataFrame({"hs": rng.uniform(0.2, 4.0, t.size)}, index=t)
    truth.iloc[rng.integers(0, t.size, 5)] = np.nan
    rows = []
    for k in range(8):
        issued = t[0] + pd.Timedelta(hours=6 * k)
        for lead in (0, 6, 12):
            vt = issued + pd.Timedelta(hours=lead)
            rows.append(
                {"issued": issued, "time": vt, "lead_h": float(lead), "hs": rng.uniform(0, 4)}
            )
    archive = pd.DataFrame(rows)
    got = error_statistics(archive, truth, band_m=1.0)
    ref = _loop_stats(archive, truth, 1.0)
    assert len(got) == len(ref)
    for r in got.itertuples():
        n, b, s = ref[(r.hs_band_m, r.lead_h)]
        assert r.n == n and r.bias_m == pytest.approx(b) and r.std_m == pytest.approx(s)


def test_fit_recovers_known_bias_and_std_on_real_hindcast(real_data):
    # NORA10 hindcast as truth; synthetic forecasts = truth + bias(band) + N(0, std(lead)).
    raw = pd.read_csv(
        real_data / "nora10" / "NORA_test.txt",
        sep=r"\s+",
        skiprows=4,
        header=None,
        usecols=[0, 1, 2, 3, 16],
        names=["y", "m", "d", "h", "hs"],
    )
    t = pd.to_datetime(dict(year=raw.y, month=raw.m, day=raw.d, hour=raw.h), utc=True)
    truth = pd.DataFrame({"hs": raw["hs"].to_numpy(float)}, index=pd.DatetimeIndex(t)).iloc[:20000]
    rng = np.random.default_rng(7)
    true_bias = {1.0: 0.25, 2.0: 0.2, 3.0: 0.1, 4.0: -0.05}
    true_std = {12.0: 0.3, 24.0: 0.5, 48.0: 0.8}
    parts = []
    for lead, s in true_std.items():
        o = truth["hs"].to_numpy()
        band = np.floor(o + 0.5)
        b = np.vectorize(lambda x: true_bias.get(x, 0.0))(band)
        parts.append(
            pd.DataFrame(
                {"time": truth.index, "lead_h": lead, "hs": o + b + rng.normal(0, s, o.size)}
            )
        )
    archive = pd.concat(parts, ignore_index=True)
    fit = fit_site_alpha(archive, truth, t_pop_h=(12, 24, 48), op_lim_m=(1, 2, 4))
    bt, sd = fit.bias_table(), fit.std_table()
    for band, b in true_bias.items():
        for lead, s in true_std.items():
            n = int(fit.stats.set_index(["hs_band_m", "lead_h"]).loc[(band, lead), "n"])
            assert bt.loc[band, lead] == pytest.approx(b, abs=4 * s / np.sqrt(n) + 1e-3)
            assert sd.loc[band, lead] == pytest.approx(s, rel=0.05)
    # the table from the recovered statistics equals the table from the true ones within 0.01
    exact = alpha_from_error_stats(
        pd.DataFrame({lead: true_bias for lead in true_std}),
        pd.DataFrame({lead: {k: s for k in true_bias} for lead, s in true_std.items()}),
        t_pop_h=(12, 24, 48),
        op_lim_m=(1, 2, 4),
    )
    np.testing.assert_allclose(fit.table.values, exact.values, atol=0.01)
    assert np.all(fit.table.values <= 1.0)


def test_hindcast_as_forecast_perturbations_recovered(real_data):
    from wxops.weather.hindcast_forecast import LABEL, hindcast_as_forecast

    raw = pd.read_csv(
        real_data / "nora10" / "NORA_test.txt",
        sep=r"\s+",
        skiprows=4,
        header=None,
        usecols=[0, 1, 2, 3, 16],
        names=["y", "m", "d", "h", "hs"],
    )
    t = pd.to_datetime(dict(year=raw.y, month=raw.m, day=raw.d, hour=raw.h), utc=True)
    truth = pd.DataFrame({"hs": raw["hs"].to_numpy(float)}, index=pd.DatetimeIndex(t, name="time"))
    issues = pd.date_range("1970-01-01T00Z", periods=1500, freq="24h")
    arch = hindcast_as_forecast(
        truth,
        issues,
        horizon_h=48,
        bias_by_band_m={2: 0.3, 3: -0.2},
        std_by_lead_h={0: 0.2, 48: 0.6},
        seed=3,
    )
    assert (arch["source"] == LABEL).all() and arch["issued"].nunique() == 1500
    arch["lead_h"] = (arch["time"] - arch["issued"]) / pd.Timedelta(hours=1)
    st = error_statistics(arch, truth).set_index(["hs_band_m", "lead_h"])
    for band, b in ((2.0, 0.3), (3.0, -0.2)):
        for lead, sd in ((24.0, 0.4), (48.0, 0.6)):
            row = st.loc[(band, lead)]
            assert row["bias_m"] == pytest.approx(b, abs=4 * sd / np.sqrt(row["n"]))
            assert row["std_m"] == pytest.approx(sd, rel=0.12)
    assert st.loc[(2.0, 0.0), "bias_m"] == pytest.approx(0.3, abs=0.05)


def test_error_statistics_nearest_within_tolerance():
    t = pd.date_range("2020-01-01", periods=10, freq="1h", tz="UTC")
    truth = pd.DataFrame(
        {"hs": np.arange(10, dtype=float) * 0.1 + 1.0}, index=t + pd.Timedelta(minutes=10)
    )
    arch = pd.DataFrame({"time": t, "lead_h": 6.0, "hs": truth["hs"].to_numpy() + 0.5})
    with pytest.raises(Exception, match="no forecast value"):
        error_statistics(arch, truth)
    st = error_statistics(arch, truth, tolerance_min=15)
    assert st["n"].sum() == 10 and np.allclose(st["bias_m"], 0.5)


def test_alpha_capped_at_one():
    # a large positive bias with a tiny spread gives Hmax_design > Hmax_WF: alpha is capped at 1
    assert alpha_cell(2.0, 12, 0.8, 0.05) > 1.0
    b = pd.DataFrame({12: {2.0: 0.8}})
    s = pd.DataFrame({12: {2.0: 0.05}})
    t = alpha_from_error_stats(b, s, t_pop_h=(12,), op_lim_m=(2.0,))
    assert t.values[0, 0] == 1.0
