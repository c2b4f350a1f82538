"""Every series in ../shared/data/real reads, with values checked against PROVENANCE.md
and against an independent plain pandas/xarray read of the same file."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from wxops.weather.errors import InputError
from wxops.weather.readers import detect_format, iter_read, read_file


def one(path, **kw):
    [r] = read_file(path, **kw)
    f = r.frame
    assert f.index.name == "time" and str(f.index.tz) == "UTC" and f.index.is_monotonic_increasing
    assert not f.index.has_duplicates
    assert all(f[c].dtype == np.float64 for c in f.columns)
    return r


def span(r):
    return r.frame.index[0].strftime("%Y-%m-%d %H:%M"), r.frame.index[-1].strftime("%Y-%m-%d %H:%M")


# (file, rows, start, end, hs mean, hs max, second variable, its mean) from PROVENANCE.md
OMAE = [
    ("A.txt", 82_805, "1996-01-01 00:00", "2005-12-31 23:00", 0.944, 7.099, "tz", 5.341),
    ("Ar.txt", 92_515, "2006-01-01 00:00", "2017-10-02 05:00", 0.938, 11.798, "tz", 5.167),
    ("B.txt", 83_917, "1996-01-01 01:00", "2005-12-31 23:00", 1.205, 9.797, "tz", 5.255),
    ("Br.txt", 91_403, "2006-01-01 00:00", "2017-07-15 19:00", 1.174, 9.06, "tz", 5.130),
    (
        "ec-benchmark_dataset_D.txt",
        219_144,
        "1965-01-01 00:00",
        "1989-12-31 23:00",
        1.534,
        10.669,
        "wind_speed",
        7.95,
    ),
]


@pytest.mark.parametrize("name,rows,start,end,hs_mean,hs_max,var2,mean2", OMAE)
def test_omae_semicolon_space_crlf(real_data, name, rows, start, end, hs_mean, hs_max, var2, mean2):
    path = real_data / "omae2020" / name
    r = one(path)
    assert r.format == "csv" and r.n_records == rows and len(r.frame) == rows
    assert span(r) == (start, end)
    assert r.frame["hs"].mean() == pytest.approx(hs_mean, abs=6e-4)
    assert r.frame["hs"].max() == pytest.approx(hs_max, abs=2e-3)
    assert r.frame[var2].mean() == pytest.approx(mean2, abs=6e-3)
    assert r.variables["hs"] == {"source": "significant wave height (m)", "units": "m"}
    # independent read as PROVENANCE.md describes it
    ref = pd.read_csv(path, sep=";", skipinitialspace=True)
    np.testing.assert_array_equal(
        r.frame["hs"].to_numpy(), ref.iloc[:, -1 if var2 == "wind_speed" else 1]
    )
    t = pd.to_datetime(ref.iloc[:, 0], format="%Y-%m-%d-%H").dt.tz_localize("UTC")
    assert (r.frame.index == pd.DatetimeIndex(t)).all()


def test_omae_joined_A_Ar(real_data):
    frames = [one(real_data / "omae2020" / n).frame for n in ("A.txt", "Ar.txt")]
    joined = pd.concat(frames)
    assert len(joined) == 175_320 and joined.index.is_monotonic_increasing
    assert joined["hs"].mean() == pytest.approx(0.941, abs=6e-4)
    assert joined["tz"].mean() == pytest.approx(5.249, abs=6e-4)


def test_coastdat2_units_in_brackets_no_space(real_data):
    r = one(real_data / "coastdat2" / "coastDat2_oneyear.csv")
    assert len(r.frame) == 8760 and span(r) == ("2014-01-01 00:00", "2014-12-31 23:00")
    assert r.frame["hs"].mean() == pytest.approx(1.532, abs=6e-4)
    assert r.frame["hs"].max() == pytest.approx(8.357, abs=6e-4)
    assert r.frame["tz"].mean() == pytest.approx(4.266, abs=6e-4)
    # wind at 90 m is not the canonical 10 m wind: reported as ignored
    assert "wind_speed" not in r.frame and r.ignored == ["1-hour mean wind speed at 90m(m/s)"]
    # ... unless mapped explicitly
    r2 = one(
        real_data / "coastdat2" / "coastDat2_oneyear.csv",
        mapping={"wind_speed": "1-hour mean wind speed at 90m(m/s)"},
    )
    assert r2.frame["wind_speed"].mean() == pytest.approx(10.74, abs=6e-3)
    assert r2.frame["wind_speed"].max() == pytest.approx(30.32, abs=6e-3)


def test_nora10_fixed_width_preamble_duplicates(real_data):
    path = real_data / "nora10" / "NORA_test.txt"
    r = one(path)
    assert len(r.frame) == 64_280 and span(r) == ("1958-01-01 00:00", "1979-12-31 21:00")
    assert set(np.diff(r.frame.index.asi8)) == {3 * 3600 * 10**9}
    assert r.frame["hs"].mean() == pytest.approx(2.274, abs=6e-4)
    assert (r.frame["hs"].min(), r.frame["hs"].max()) == (0.2, 13.4)
    assert r.frame["tp"].mean() == pytest.approx(8.84, abs=6e-3)
    assert r.frame["tp"].nunique() == 22
    assert r.frame["wind_speed"].mean() == pytest.approx(8.45, abs=6e-3)
    assert r.frame["wind_speed"].max() == 27.8
    assert r.variables["hs"]["source"] == "HS" and r.variables["wave_dir"]["source"] == "DIRM"
    assert {"HS.1", "TP.1", "DIRP.1", "HS.2", "TP.2", "DIRP.2", "TM", "DIRP"} <= set(r.ignored)
    ref = pd.read_csv(path, sep=r"\s+", skiprows=4, header=None)
    np.testing.assert_array_equal(r.frame["hs"].to_numpy(), ref[16].to_numpy())
    # the duplicates by their pandas-style names
    r2 = one(
        path, mapping={"wind_sea_hs": "HS.1", "swell_hs": "HS.2", "swell_tp": "TP.2", "tm01": "TM"}
    )
    np.testing.assert_array_equal(r2.frame["wind_sea_hs"].to_numpy(), ref[21].to_numpy())
    np.testing.assert_array_equal(r2.frame["swell_hs"].to_numpy(), ref[24].to_numpy())
    np.testing.assert_array_equal(r2.frame["swell_tp"].to_numpy(), ref[25].to_numpy())
    assert r2.frame["tm01"].mean() == pytest.approx(6.07, abs=6e-3)
    assert r.lat is None and r.lon is None  # "LATITUDE: XXX" (anonymised)


@pytest.mark.parametrize(
    "name,rows,start,end,hs_mean,hs_max,tp_mean",
    [
        (
            "NORA3_wind_wave_lon1.32_lat53.324_20000101_20001231.csv",
            8784,
            "2000-01-01 00:00",
            "2000-12-31 23:00",
            1.158,
            4.67,
            6.73,
        ),
        (
            "NORA3_wind_wave_lon1.32_lat53.324_20221001_20221231.csv",
            2208,
            "2022-10-01 00:00",
            "2022-12-31 23:00",
            1.197,
            3.39,
            6.72,
        ),
    ],
)
def test_nora3_comment_lines_position(real_data, name, rows, start, end, hs_mean, hs_max, tp_mean):
    path = real_data / "nora3" / name
    r = one(path)
    assert len(r.frame) == rows and span(r) == (start, end)
    assert r.frame["hs"].mean() == pytest.approx(hs_mean, abs=6e-4)
    assert r.frame["hs"].max() == pytest.approx(hs_max, abs=1e-9)
    assert r.frame["tp"].mean() == pytest.approx(tp_mean, abs=6e-3)
    assert (r.lat, r.lon) == (53.3249, 1.3358)  # the wave point, first comment line
    ref = pd.read_csv(path, comment="#", index_col=0, parse_dates=True)
    for var, col in [
        ("hs", "hs"),
        ("tz", "tm2"),
        ("wind_speed", "wind_speed_10m"),
        ("wind_dir", "wind_direction_10m"),
        ("swell_hs", "hs_swell"),
        ("wind_sea_hs", "hs_sea"),
        ("wave_dir", "thq"),
    ]:
        assert r.variables[var]["source"] == col
        np.testing.assert_allclose(
            r.frame[var].to_numpy(),
            ref[col].to_numpy() % 360 if "dir" in var else ref[col].to_numpy(),
        )


def test_era5_point_units_table(real_data):
    path = real_data / "era5-point" / "ERA5_lon109.94_lat15.51_20000101_20101231.csv"
    r = one(path)
    assert len(r.frame) == 96_432 and span(r) == ("2000-01-01 00:00", "2010-12-31 23:00")
    assert r.frame["hs"].mean() == pytest.approx(1.324, abs=6e-4)
    assert (r.frame["hs"].min(), r.frame["hs"].max()) == (0.23, 8.07)
    assert r.frame["tp"].mean() == pytest.approx(7.32, abs=6e-3)
    assert r.variables["wave_dir"] == {"source": "mwd", "units": "Degree true"}
    assert (r.lat, r.lon) == (15.509, 109.939)
    assert r.frame["wave_dir"].between(0, 360, inclusive="left").all()


def test_wpto_offsets_and_gaps(real_data):
    path = real_data / "wpto-hindcast" / "single_year_hindcast_multiparam.csv"
    r = one(path)
    assert len(r.frame) == 8748 and span(r) == ("1995-01-01 01:00", "1995-12-31 23:00")
    steps = np.diff(r.frame.index.asi8) // (3600 * 10**9)
    assert (steps == 2).sum() == 11 and set(steps) == {1, 2}
    assert r.frame["hs"].mean() == pytest.approx(2.361, abs=6e-4)
    assert r.frame["hs"].max() == pytest.approx(9.228, abs=6e-4)
    assert r.frame["tp"].mean() == pytest.approx(11.94, abs=6e-3)
    assert r.frame["tp"].nunique() == 20


def test_ndbc_44005_one_header_no_hash(real_data):
    path = real_data / "ndbc" / "buoy_44005_2012.dat"
    assert detect_format(path) == "ndbc"
    r = one(path)
    f = r.frame
    assert (
        r.format == "ndbc"
        and len(f) == 8347
        and span(r) == ("2011-12-31 23:50", "2012-12-14 05:50")
    )
    assert f["wave_dir"].isna().all()  # MWD 999 throughout
    assert f["hs"].isna().mean() == pytest.approx(0.0035, abs=5e-4)
    assert f["wind_speed"].isna().mean() == pytest.approx(0.045, abs=2e-3)
    assert f["hs"].mean() == pytest.approx(1.285, abs=6e-4) and f["hs"].max() == 8.65
    assert f["tp"].mean() == pytest.approx(7.66, abs=6e-3)
    assert f["tz"].mean() == pytest.approx(5.23, abs=6e-3)
    assert f["wind_speed"].mean() == pytest.approx(6.32, abs=6e-3)
    ref = pd.read_csv(path, sep=r"\s+")
    assert f["hs"].isna().sum() == (ref["WVHT"] == 99.0).sum()
    assert f["wind_dir"].isna().sum() == (ref["WDIR"] == 999).sum()


def test_ndbc_46097_qc_10min(real_data):
    r = one(real_data / "ndbc" / "46097h201908qc.txt")
    f = r.frame
    assert len(f) == 4464 and span(r) == ("2019-08-01 00:00", "2019-08-31 23:50")
    assert f["hs"].isna().mean() == pytest.approx(5 / 6, abs=1e-3)
    assert f["tz"].isna().all()  # APD always 99.00
    assert f["wind_speed"].notna().all()
    assert f["hs"].mean() == pytest.approx(1.195, abs=6e-4) and f["hs"].max() == 3.31
    assert f["tp"].mean() == pytest.approx(9.92, abs=6e-3)
    assert (f.index[f["hs"].notna()].minute == 10).all()  # waves valid at hh:10 only
    assert r.variables["hs"] == {"source": "WVHT", "units": "m"}


def test_ndbc_46097_realtime_newest_first_MM(real_data):
    path = real_data / "ndbc" / "46097.txt"
    r = one(path)
    f = r.frame
    assert len(f) == 6490 and span(r) == ("2019-02-16 00:00", "2019-04-02 13:50")
    assert f["hs"].isna().mean() == pytest.approx(0.667, abs=1e-3)
    assert f["hs"].mean() == pytest.approx(2.18, abs=6e-3) and f["hs"].max() == 5.7
    assert f["tp"].mean() == pytest.approx(13.2, abs=6e-2)
    text = path.read_text()
    assert text.count(" MM") + text.count("\nMM") >= 53_566 - 10
    # the first data row of the file (newest) is the last row here
    assert (
        f.index[-1] == pd.Timestamp("2019-04-02 13:50", tz="UTC")
        and f["wind_speed"].iloc[-1] == 2.0
    )
    assert "GST" in r.ignored and "PTDY" in r.ignored


def _sea_mask(path):
    import netCDF4

    with netCDF4.Dataset(path) as nc:  # independent decode: raw int16 * scale + offset, fill masked
        v = nc["swh"]
        v.set_auto_maskandscale(False)
        raw = v[:]
        data = np.where(raw == v._FillValue, np.nan, raw * v.scale_factor + v.add_offset)
        return data, nc["latitude"][:], nc["longitude"][:]


@pytest.mark.parametrize("name,mean,mx", [("ecmwf.nc", 1.719, 6.556), ("test.nc", 1.419, 6.73)])
def test_era_interim_nearest_sea_point(real_data, name, mean, mx):
    path = real_data / "era-interim" / name
    assert detect_format(path) == "netcdf"
    data, lats, lons = _sea_mask(path)
    assert np.nanmean(data) == pytest.approx(mean, abs=6e-4) and np.nanmax(data) == pytest.approx(
        mx, abs=1e-3
    )
    # 61N 9.25E is a grid point on land (inland Norway): the nearest SEA point is picked,
    # by great-circle distance (brute force below)
    qlat, qlon = 61.0, 9.25
    assert not np.isfinite(data[:, list(lats).index(qlat), list(lons).index(qlon)]).any()
    # 204.5 km away: farther than one 0.75 deg cell's diagonal (91.9 km at 62.5N), so refused by
    # default with the distance (docs/reliability.md), and taken with a larger maximum
    with pytest.raises(InputError, match=r"is 204\.5 km from the requested lat 61, lon 9\.25, "):
        one(path, lat=qlat, lon=qlon)
    r = one(path, lat=qlat, lon=qlon, max_distance_km=250)
    i, j = list(lats).index(r.point["lat"]), list(lons).index(r.point["lon"])
    assert np.isfinite(data[:, i, j]).any()
    sea = np.isfinite(data).any(axis=0)
    la, lo = np.radians(lats)[:, None], np.radians(lons)[None, :]
    q = np.radians(qlat)
    d = np.arccos(
        np.clip(
            np.sin(q) * np.sin(la) + np.cos(q) * np.cos(la) * np.cos(lo - np.radians(qlon)), -1, 1
        )
    )
    d[~sea] = np.inf
    bi, bj = np.unravel_index(np.argmin(d), d.shape)
    assert (i, j) == (bi, bj) and r.point["distance_km"] > 0
    np.testing.assert_allclose(r.frame["hs"].to_numpy(), data[:, i, j], rtol=1e-12)
    assert r.frame["hs"].mean() == pytest.approx(np.nanmean(data[:, i, j]), rel=1e-12)
    assert (
        len(r.frame) == 30 and r.point["name"] == f"lat{r.point['lat']:.3f}_lon{r.point['lon']:.3f}"
    )
    assert (r.lat, r.lon) == (r.point["lat"], r.point["lon"])
    assert r.variables["hs"] == {"source": "swh", "units": "m"}


@pytest.mark.slow  # a few seconds: the slow tier (CI runs it)
def test_era_interim_all_points(real_data):
    path = real_data / "era-interim" / "ecmwf.nc"
    data, _lats, _lons = _sea_mask(path)
    n_sea = int(np.isfinite(data).any(axis=0).sum())
    assert n_sea == 3434 and n_sea / data[0].size == pytest.approx(0.369, abs=1e-3)
    results = iter_read(path, all_points=True)
    count, total = 0, 0.0
    for r in results:
        count += 1
        total += np.nansum(r.frame["hs"].to_numpy())
        assert r.point is not None and len(r.frame) == 30
    assert count == n_sea
    assert total == pytest.approx(np.nansum(data), rel=1e-10)
