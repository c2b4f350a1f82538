"""Tides (METHODS 15, docs/tides.md): UTide fit, prediction, tidal windows, spring-neap phase.

Oracles: a series built from given constituents is recovered within 1 mm and 0.1 deg (a pure
S2 tide written by hand: its Greenwich argument is twice the UTC hour angle of the mean sun,
no nodal correction); the real CO-OPS record's residual equals UTide's own solve+reconstruct;
the vectorised prediction equals ``utide.reconstruct`` (past, future, 40 years); tidal windows
equal a plain loop over the predicted series; the spring-neap phase against the predicted range.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.bundled import data_dir
from wxops.weather.errors import DataError, InputError
from wxops.weather.readers import detect_format, read_file
from wxops.weather.tide import fit_tide, predict_tide, reconstruct_utide
from wxops.weather.tide.harmonics import TideFit, datenum
from wxops.weather.tide.phase import (
    SPRING_NEAP_D,
    phase_of,
    same_phase_periods,
    spring_neap_phase,
    spring_neap_ranges,
)
from wxops.weather.tide.predict import constituent_angles, tide_frame
from wxops.weather.tide.windows import tidal_windows

utide = pytest.importorskip("utide")

COOPS = data_dir() / "coops_9454460_hourly_height_2005-09.csv.gz"
LAT = 61.0233


@pytest.fixture(scope="module")
def record() -> pd.Series:
    [r] = read_file(COOPS)
    return r.frame["water_level"]


@pytest.fixture(scope="module")
def cg(record) -> TideFit:
    return fit_tide(record, lat=LAT, datum="station datum", site="cg")


# ------------------------------------------------------------------ reader


def test_coops_reader_real_record(record):
    assert detect_format(COOPS) == "coops"
    [r] = read_file(COOPS)
    assert (
        r.format == "coops" and r.n_records == 788 and r.ignored == []
    )  # sigma: known, not stored
    assert r.variables["water_level"] == {
        "source": "v",
        "units": None,
        "datum": "not stated in the file",
    }
    assert record.index[0] == pd.Timestamp("2005-09-01 01:00", tz="UTC")
    assert record.index[-1] == pd.Timestamp("2005-10-03 20:00", tz="UTC")
    assert record.iloc[:3].tolist() == [1.555, 1.277, 1.251]  # the file's first rows
    assert record.notna().all() and (np.diff(record.index.asi8) == 3600 * 10**9).all()


def test_coops_reader_download_layout_and_errors(tmp_path):
    p = tmp_path / "dl.csv"
    p.write_text(
        "Date Time, Water Level, Sigma, I, L\n"
        "2005-09-01 01:00,1.555,0.008,0,0\n"
        "2005-09-01 02:00,,0.003,0,0\n"
        "2005-09-01 03:00,1.251,0.002,0,0\n"
    )
    [r] = read_file(p)
    assert r.format == "coops"
    np.testing.assert_array_equal(r.frame["water_level"], [1.555, np.nan, 1.251])
    pred = tmp_path / "pred.csv"
    pred.write_text("Date Time, Prediction\n2030-01-01 00:00,2.1\n2030-01-01 00:06,2.2\n")
    [q] = read_file(pred)
    assert list(q.frame.columns) == ["tide"]
    bad = tmp_path / "bad.csv"
    bad.write_text("t,v,s\n2005-09-01T01:00:00Z,1.5,0.1\n2005-09-01T02:00:00Z,x1,0.1\n")
    with pytest.raises(InputError, match=r"bad.csv: line 3: column 'v': not a number"):
        read_file(bad)


# ------------------------------------------------------------------ fit


def test_pure_s2_written_by_hand_is_recovered():
    """S2's Greenwich argument is 2 x 360 deg x (UTC hours / 24): a cosine written from the clock
    alone has amplitude A and Greenwich phase lag g, up to S2's nodal correction, which is not
    quite nil in t_tide's tables (a satellite of the solar perigee: f = 1.00001, u = -0.114 deg
    in 2011), hence 0.15 deg here; the 0.1 deg oracle is the next test."""
    t = pd.date_range("2011-03-01", periods=24 * 60, freq="h", tz="UTC")
    hours = (t - t.normalize()) / pd.Timedelta(hours=1)
    A, g = 0.8, 123.4
    h = 1.0 + A * np.cos(np.deg2rad(2 * 360.0 * hours / 24.0 - g))
    f = fit_tide(pd.Series(h, index=t), lat=50.0, constit=["S2"])
    s2 = f.constituents.set_index("name").loc["S2"]
    assert abs(s2["amplitude_m"] - A) < 1e-3
    assert abs(s2["phase_deg"] - g) < 0.15
    assert abs(f.mean - 1.0) < 1e-3


def test_known_constituents_recovered_within_1_mm_and_0_1_deg():
    given_ = {  # name: (amplitude [m], Greenwich phase [deg])
        "M2": (1.20, 40.0),
        "S2": (0.45, 75.0),
        "N2": (0.25, 20.0),
        "K1": (0.35, 200.0),
        "O1": (0.28, 160.0),
    }
    lind = {n: int(i) for n, i in zip(*_utide_names_lind(list(given_)), strict=True)}
    t = pd.date_range("2010-01-01", periods=24 * 60, freq="h", tz="UTC")
    fit = TideFit(
        constituents=pd.DataFrame(
            {
                "name": list(given_),
                "frequency_cph": [0.0] * 5,
                "period_h": [0.0] * 5,
                "amplitude_m": [a for a, _ in given_.values()],
                "amplitude_ci_m": [0.0] * 5,
                "phase_deg": [g for _, g in given_.values()],
                "phase_ci_deg": [0.0] * 5,
                "snr": [np.inf] * 5,
                "pe": [0.0] * 5,
                "lind": [lind[n] for n in given_],
            }
        ),
        mean=0.5,
        reftime=float(datenum(t).mean()),
        lat=45.0,
    )
    h = reconstruct_utide(fit, t, min_snr=0)
    got = fit_tide(pd.Series(h, index=t), lat=45.0, constit=list(given_))
    got = got.constituents.set_index("name")
    for name, (a, g) in given_.items():
        assert abs(got.loc[name, "amplitude_m"] - a) < 1e-3, name
        dg = (got.loc[name, "phase_deg"] - g + 180) % 360 - 180
        assert abs(dg) < 0.1, name


def _utide_names_lind(names):
    from utide._ut_constants import ut_constants

    all_names = [str(n).strip() for n in ut_constants.const.name]
    return names, [all_names.index(n) for n in names]


def test_real_record_fit_main_constituents_and_residual_equal_utide(cg, record, capsys):
    c = cg.constituents.set_index("name")
    for name in ("M2", "S2", "N2", "K1", "O1"):
        assert c.loc[name, "amplitude_ci_m"] > 0 and c.loc[name, "phase_ci_deg"] > 0, name
        assert c.loc[name, "snr"] > 100, name
    assert "P1" not in c.index and "K2" not in c.index  # 33 days: Rayleigh keeps K1, S2 only
    assert cg.record()["span_days"] == pytest.approx(32.79, abs=0.01)
    # UTide's own analysis and reconstruction of the same record
    t = record.index.tz_localize(None).to_numpy()
    coef = utide.solve(
        t,
        record.to_numpy(),
        lat=LAT,
        method="ols",
        conf_int="linear",
        trend=False,
        Rayleigh_min=1.0,
        verbose=False,
    )
    own = utide.reconstruct(t, coef, verbose=False)["h"]
    std_utide = float(np.std(record.to_numpy() - own))
    with capsys.disabled():
        print(
            f"\nCO-OPS 9454460 residual std: wxops {cg.residual_std:.6f} m, UTide {std_utide:.6f} m"
        )
    assert cg.residual_std == pytest.approx(std_utide, abs=1e-9)
    assert 0.05 < cg.residual_std < 0.2
    np.testing.assert_allclose(c.loc[list(coef["name"]), "amplitude_m"], coef["A"], atol=1e-12)


def test_fit_refuses_what_it_cannot_do():
    t = pd.date_range("2011-01-01", periods=2, freq="h", tz="UTC")
    with pytest.raises(DataError, match="fewer than 3"):
        fit_tide(pd.Series([1.0, 2.0], index=t), lat=10.0)
    with pytest.raises(InputError, match="latitude"):
        fit_tide(pd.Series([1.0, 2.0, 3.0], index=t.append(t[-1:] + pd.Timedelta("1h"))), lat=99)


def test_short_record_warns_spring_neap_unresolved(record):
    f = fit_tide(record.iloc[: 24 * 10], lat=LAT)
    assert any("M2 from S2" in w for w in f.warnings)
    assert "S2" not in set(f.constituents["name"])


# ------------------------------------------------------------------ prediction


def test_prediction_equals_utide_reconstruct_past_and_future(cg, record):
    np.testing.assert_allclose(
        predict_tide(cg, record.index), reconstruct_utide(cg, record.index), atol=1e-6, rtol=0
    )
    future = pd.date_range("2031-07-01", "2031-08-01", freq="10min", tz="UTC")
    np.testing.assert_allclose(
        predict_tide(cg, future), reconstruct_utide(cg, future), atol=1e-6, rtol=0
    )


@pytest.mark.slow
def test_prediction_over_40_years_equals_reconstruct_on_a_sample(cg):
    t = pd.date_range("2000-01-01", periods=40 * 8766, freq="h", tz="UTC")
    h = predict_tide(cg, t)
    pick = np.random.default_rng(1).choice(len(t), 800, replace=False)
    pick.sort()
    np.testing.assert_allclose(h[pick], reconstruct_utide(cg, t[pick]), atol=1e-6, rtol=0)


def test_prediction_of_unsorted_and_single_times(cg):
    t = pd.DatetimeIndex(["2030-05-01 12:00", "2006-01-01", "2030-05-01 12:00"], tz="UTC")
    h = predict_tide(cg, t)
    assert h[0] == h[2]
    np.testing.assert_allclose(h, reconstruct_utide(cg, t), atol=1e-6)
    assert predict_tide(cg, t[:0]).shape == (0,)


# ------------------------------------------------------------------ windows


def ref_windows(times, x, limit, duration_h):
    """Plain loop: runs of x >= limit; crossings interpolated linearly in x."""
    out = []
    n = len(x)
    i = 0
    while i < n:
        if not x[i] >= limit:
            i += 1
            continue
        j = i
        while j + 1 < n and x[j + 1] >= limit:
            j += 1
        if i == 0:
            t0 = times[0]
        else:
            frac = (limit - x[i - 1]) / (x[i] - x[i - 1])
            t0 = times[i - 1] + frac * (times[i] - times[i - 1])
        if j == n - 1:
            t1 = times[-1]
        else:
            frac = (x[j] - limit) / (x[j] - x[j + 1])
            t1 = times[j] + frac * (times[j + 1] - times[j])
        dur = (t1 - t0) / 3600.0
        if dur >= duration_h - 1e-9:
            out.append((t0, t1, dur, max(x[i : j + 1]), i == 0 or j == n - 1))
        i = j + 1
    return out


@settings(max_examples=60, deadline=None)
@given(
    st.integers(10, 400),
    st.floats(-1.0, 1.5),
    st.floats(0.0, 8.0),
    st.sampled_from([10.0, 30.0, 60.0]),
    st.integers(0, 2**31 - 1),
)
def test_tidal_windows_match_a_plain_loop(n, limit, duration_h, step_min, seed):
    rng = np.random.default_rng(seed)
    t = pd.date_range("2030-01-01", periods=n, freq=pd.Timedelta(minutes=step_min), tz="UTC")
    hrs = np.arange(n) * step_min / 60
    x = 0.5 + np.cos(2 * np.pi * hrs / 12.42 + rng.uniform(0, 6)) + 0.1 * rng.normal(size=n)
    frame = pd.DataFrame({"water_level": x, "tide": x}, index=t)
    got = tidal_windows(frame, f"water_level >= {limit}", duration_h)
    secs = t.as_unit("ns").asi8 / 1e9
    want = ref_windows(list(secs), list(x), limit, duration_h)
    assert len(got) == len(want)
    for row, (t0, t1, dur, peak, cens) in zip(got.itertuples(), want, strict=True):
        start, end = row.start.as_unit("ns").value / 1e9, row.end.as_unit("ns").value / 1e9
        assert abs(start - t0) <= 0.5 and abs(end - t1) <= 0.5
        assert row.duration_h == pytest.approx(dur, abs=1e-9)
        assert row.peak_m == peak and row.censored == cens


def test_tidal_windows_of_the_real_fit_next_month(cg):
    t = pd.date_range("2005-10-04", "2005-11-03", freq="10min", tz="UTC")
    w = tidal_windows(tide_frame(cg, t), "water_level >= 2.5", 2.0, tz="America/Anchorage")
    assert len(w) > 40  # semidiurnal: about two high waters a day above 2.5 m
    assert (w["duration_h"] >= 2.0).all() and (w["peak_m"] >= 2.5).all()
    assert str(w["start"].dt.tz) == "America/Anchorage"
    # every predicted level inside a window is >= 2.5, just outside below it
    h = pd.Series(predict_tide(cg, t), index=t)
    for row in w.itertuples():
        inside = h[row.start : row.end]
        assert (inside >= 2.5 - 1e-9).all()
    with pytest.raises(InputError, match="time zone"):
        tidal_windows(tide_frame(cg, t[:10]), "water_level >= 2.5", 1.0, tz="Mars/Base")


# ------------------------------------------------------------------ spring-neap phase


def test_spring_neap_phase_rises_one_cycle_per_beat_and_ranges(cg):
    t = pd.date_range("2005-09-01", periods=30 * 24, freq="h", tz="UTC")
    p = spring_neap_phase(cg, t)
    # the phase advances 1 / 14.77 per day (unwrapped)
    slope = np.polyfit(np.arange(len(t)) / 24, np.unwrap(2 * np.pi * p) / (2 * np.pi), 1)[0]
    assert slope == pytest.approx(1 / SPRING_NEAP_D, rel=1e-3)
    r = spring_neap_ranges(cg)
    c = cg.constituents.set_index("name")["amplitude_m"]
    assert r["spring_range_m"] == pytest.approx(2 * (c["M2"] + c["S2"]))
    assert r["neap_range_m"] == pytest.approx(2 * (c["M2"] - c["S2"]))


def test_spring_is_where_the_m2_s2_tide_has_its_largest_range(cg):
    """Oracle: the lunar-day range of the M2+S2 tide alone is 2(A_M2 + A_S2) cos-modulated:
    largest where the phase is 0, smallest where it is 0.5."""
    t = pd.date_range("2010-01-01", periods=60 * 24 * 6, freq="10min", tz="UTC")
    h = pd.Series(predict_tide(cg, t, constituents=["M2", "S2"]), index=t)
    day_range = (h.rolling("24h50min").max() - h.rolling("24h50min").min()).shift(-75)
    p = spring_neap_phase(cg, t)
    ok = day_range.notna().to_numpy()
    k_max = int(np.nanargmax(np.where(ok, day_range, np.nan)))
    k_min = int(np.nanargmin(np.where(ok, day_range, np.nan)))
    dist = lambda a, b: abs((a - b + 0.5) % 1.0 - 0.5)
    assert dist(p[k_max], 0.0) * SPRING_NEAP_D < 0.5
    assert dist(p[k_min], 0.5) * SPRING_NEAP_D < 0.5
    angles, _ = constituent_angles(cg, t[[k_max]], ["M2", "S2"])
    assert math.cos(angles[0, 0] - angles[0, 1]) > 0.95  # in phase at springs (within 0.8 d)


def test_phase_of_a_date_and_the_records_periods_of_the_same_phase(cg):
    p = phase_of(cg, "2005-10-15")
    assert p["time"] == pd.Timestamp("2005-10-15 12:00", tz="UTC")
    assert p["days_since_spring"] + p["days_to_spring"] == pytest.approx(SPRING_NEAP_D)
    periods = same_phase_periods(cg, "2005-10-15", window_d=1.0)
    assert len(periods) >= 2
    assert (periods["phase_offset_d"].abs() <= 1.0).all()
    whole = periods[(periods["start"] > cg.start) & (periods["end"] < cg.end)]  # not cut
    assert len(whole) >= 2
    gaps = (whole["centre"].diff().dt.total_seconds() / 86400).to_numpy()[1:]
    np.testing.assert_allclose(gaps, SPRING_NEAP_D, atol=0.1)  # one per cycle
    with pytest.raises(InputError, match="window-d"):
        same_phase_periods(cg, "2005-10-15", window_d=9)
