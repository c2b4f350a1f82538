"""NetCDF reader on tiny files written here: point files, grids, packing, names, issue times, errors."""

from __future__ import annotations

import gzip

import numpy as np
import pandas as pd
import pytest
import xarray as xr

import wxops.weather.readers.netcdf as ncmod
from wxops.weather.errors import InputError
from wxops.weather.readers import detect_format, iter_read, read_file

TIMES = pd.date_range("2020-01-01", periods=4, freq="6h")


def point_ds(**vars_):
    ds = xr.Dataset(
        {k: ("time", np.asarray(v, float), a) for k, (v, a) in vars_.items()},
        coords={"time": TIMES},
    )
    return ds


def test_point_file_cf_standard_names_and_units(tmp_path):
    ds = point_ds(
        a=(
            [100, 150, 200, 250],
            {"standard_name": "sea_surface_wave_significant_height", "units": "cm"},
        ),
        b=(
            [8, 9, 10, 11],
            {
                "standard_name": "sea_surface_wave_period_at_variance_spectral_density_maximum",
                "units": "s",
            },
        ),
        other=([1, 2, 3, 4], {"units": "K"}),
    )
    ds = ds.assign_coords(latitude=56.5, longitude=3.25)
    p = tmp_path / "p.nc"
    ds.to_netcdf(p, format="NETCDF4")
    assert p.read_bytes()[:4] == b"\x89HDF" and detect_format(p) == "netcdf"
    [r] = read_file(p)
    np.testing.assert_allclose(r.frame["hs"], [1.0, 1.5, 2.0, 2.5])
    np.testing.assert_allclose(r.frame["tp"], [8, 9, 10, 11])
    assert (r.frame.index == TIMES.tz_localize("UTC")).all() and r.frame.index.name == "time"
    assert (r.lat, r.lon, r.point) == (56.5, 3.25, None)
    assert r.variables["hs"] == {"source": "a", "units": "cm"} and r.ignored == ["other"]
    assert r.format == "netcdf" and r.n_records == 4


def test_cmems_names_vtm10_not_mapped(tmp_path):
    ds = point_ds(
        VHM0=([1, 2, 3, 4], {"units": "m"}),
        VTPK=([9, 9, 9, 9], {"units": "s"}),
        VTM02=([5, 5, 5, 5], {"units": "s"}),
        VMDR=([10, 360, 350, 0], {"units": "degree"}),
        VTM10=(
            [7, 7, 7, 7],
            {
                "units": "s",
                "standard_name": "sea_surface_wave_mean_period_from_variance_spectral_density_inverse_frequency_moment",
            },
        ),
    )
    p = tmp_path / "c.nc"
    ds.to_netcdf(p, format="NETCDF3_64BIT")
    assert p.read_bytes()[:4] == b"CDF\x02"
    [r] = read_file(p)
    assert list(r.frame.columns) == ["hs", "tp", "tz", "wave_dir"]
    np.testing.assert_array_equal(r.frame["wave_dir"], [10, 0, 350, 0])
    assert r.ignored == ["VTM10"]
    [r2] = read_file(p, mapping={"tm01": "VTM10"})
    np.testing.assert_array_equal(r2.frame["tm01"], [7, 7, 7, 7])


def test_packed_int16_with_fill_decoded(tmp_path):
    import netCDF4

    p = tmp_path / "packed.nc"
    with netCDF4.Dataset(p, "w", format="NETCDF3_64BIT_OFFSET") as nc:
        nc.createDimension("time", 4)
        t = nc.createVariable("time", "i4", ("time",))
        t.units = "hours since 2018-09-01 00:00:00"
        t[:] = [0, 24, 48, 72]
        v = nc.createVariable("swh", "i2", ("time",), fill_value=np.int16(-32767))
        v.scale_factor, v.add_offset, v.units = 0.001, 3.0, "m"
        v.missing_value = np.int16(-32767)
        v.set_auto_maskandscale(False)
        v[:] = np.array([-2000, 0, -32767, 1500], dtype=np.int16)
    [r] = read_file(p)
    np.testing.assert_allclose(r.frame["hs"], [1.0, 3.0, np.nan, 4.5], rtol=1e-12)
    assert list(r.frame.index.strftime("%Y-%m-%d")) == [
        "2018-09-01",
        "2018-09-02",
        "2018-09-03",
        "2018-09-04",
    ]


def test_forecast_reference_time(tmp_path):
    ds = point_ds(swh=([1, 2, 3, 4], {"units": "m"})).assign_coords(
        forecast_reference_time=pd.Timestamp("2019-12-31 12:00")
    )
    p = tmp_path / "f.nc"
    ds.to_netcdf(p)
    [r] = read_file(p)
    assert r.issued == pd.Timestamp("2019-12-31 12:00", tz="UTC")
    ds2 = point_ds(swh=([1, 2, 3, 4], {"units": "m"})).assign_coords(
        forecast_reference_time=(
            "time",
            pd.DatetimeIndex(["2019-12-31 00:00"] * 2 + ["2020-01-01 00:00"] * 2),
        )
    )
    ds2.to_netcdf(tmp_path / "f2.nc")
    [r2] = read_file(tmp_path / "f2.nc")
    assert isinstance(r2.issued, pd.Series) and list(r2.issued.dt.day) == [31, 31, 1, 1]
    assert str(r2.issued.dt.tz) == "UTC"
    ds3 = point_ds(swh=([1, 2, 3, 4], {"units": "m"}))
    ds3.attrs["forecast_reference_time"] = "2019-12-31T06:00:00Z"
    ds3.to_netcdf(tmp_path / "f3.nc")
    assert read_file(tmp_path / "f3.nc")[0].issued == pd.Timestamp("2019-12-31 06:00", tz="UTC")


def grid_ds():
    lats, lons = np.array([55.0, 54.5, 54.0]), np.array([6.0, 6.5, 7.0, 7.5])
    rng = np.random.default_rng(3)
    u = rng.normal(0, 5, (4, 3, 4))
    v = rng.normal(0, 5, (4, 3, 4))
    hs = rng.uniform(0.5, 3, (4, 3, 4))
    land = np.zeros((3, 4), bool)
    land[1, 1] = land[2, 1] = land[0, 3] = True  # land points: all NaN
    for a in (u, v, hs):
        a[:, land] = np.nan
    hs[2, 0, 0] = np.nan  # a sea point with one missing value stays sea
    ds = xr.Dataset(
        {
            "u10": (("time", "latitude", "longitude"), u, {"units": "m s**-1"}),
            "v10": (("time", "latitude", "longitude"), v, {"units": "m s**-1"}),
            "swh": (("time", "latitude", "longitude"), hs, {"units": "m"}),
        },
        coords={"time": TIMES, "latitude": lats, "longitude": lons},
    )
    return ds, land


def test_grid_nearest_sea_point_u10_v10(tmp_path):
    ds, land = grid_ds()
    p = tmp_path / "g.nc"
    ds.to_netcdf(p)
    [r] = read_file(p, lat=54.45, lon=6.55)  # nearest grid point (54.5, 6.5) is land
    assert r.point["name"] in ("lat54.500_lon6.000", "lat55.000_lon6.500", "lat54.500_lon7.000")
    # brute force: sea points by great-circle distance
    best = min(
        (
            (la, lo)
            for i, la in enumerate(ds.latitude.values)
            for j, lo in enumerate(ds.longitude.values)
            if not land[i, j]
        ),
        key=lambda q: np.arccos(
            np.sin(np.radians(54.45)) * np.sin(np.radians(q[0]))
            + np.cos(np.radians(54.45)) * np.cos(np.radians(q[0])) * np.cos(np.radians(q[1] - 6.55))
        ),
    )
    assert (r.point["lat"], r.point["lon"]) == best == (r.lat, r.lon)
    u = ds.u10.sel(latitude=best[0], longitude=best[1]).values
    v = ds.v10.sel(latitude=best[0], longitude=best[1]).values
    np.testing.assert_allclose(r.frame["wind_speed"], np.sqrt(u**2 + v**2))
    expect = [(np.degrees(np.arctan2(-a, -b)) + 360) % 360 for a, b in zip(u, v)]
    np.testing.assert_allclose(r.frame["wind_dir"], expect)
    assert r.variables["wind_speed"] == {"source": "u10,v10", "units": "m s**-1"}


def test_grid_needs_lat_lon_or_all_points(tmp_path):
    ds, _ = grid_ds()
    ds.to_netcdf(tmp_path / "g.nc")
    with pytest.raises(
        InputError, match=r"g\.nc: a grid of 12 points .* give --lat and --lon .* or --all-points"
    ):
        read_file(tmp_path / "g.nc")


@pytest.mark.parametrize("block", [ncmod.BLOCK_BYTES, 1])
def test_all_points_every_sea_point(tmp_path, monkeypatch, block):
    monkeypatch.setattr(ncmod, "BLOCK_BYTES", block)  # 1 byte: one grid row per block
    ds, land = grid_ds()
    ds.to_netcdf(tmp_path / "g.nc")
    results = list(iter_read(tmp_path / "g.nc", all_points=True))
    assert len(results) == (~land).sum() == 9
    names = {r.point["name"] for r in results}
    assert len(names) == 9 and "lat55.000_lon6.000" in names
    for r in results:
        ref = ds.swh.sel(latitude=r.point["lat"], longitude=r.point["lon"]).values
        np.testing.assert_array_equal(r.frame["hs"].to_numpy(), ref)
    assert np.isnan(results[0].frame["hs"].iloc[2])


def test_one_by_one_grid_is_a_point(tmp_path):
    ds = xr.Dataset(
        {"VHM0": (("time", "lat", "lon"), np.arange(4.0).reshape(4, 1, 1), {"units": "m"})},
        coords={"time": TIMES, "lat": [60.1], "lon": [2.2]},
    )
    ds.to_netcdf(tmp_path / "one.nc")
    [r] = read_file(tmp_path / "one.nc")
    assert r.point is None and (r.lat, r.lon) == pytest.approx((60.1, 2.2))
    np.testing.assert_array_equal(r.frame["hs"], [0, 1, 2, 3])


def test_current_profile_surface_level(tmp_path):
    uo = np.zeros((4, 2))
    vo = np.zeros((4, 2))
    uo[:, 0], vo[:, 0] = 0.5, 0.0  # surface: 0.5 m/s towards east
    uo[:, 1], vo[:, 1] = 0.0, -9.0  # deep level, not taken
    ds = xr.Dataset(
        {
            "uo": (("time", "depth"), uo, {"units": "m s-1"}),
            "vo": (("time", "depth"), vo, {"units": "m s-1"}),
        },
        coords={"time": TIMES, "depth": [0.49, 100.0]},
    )
    ds.to_netcdf(tmp_path / "cur.nc")
    [r] = read_file(tmp_path / "cur.nc")
    np.testing.assert_allclose(r.frame["current_speed"], 0.5)
    np.testing.assert_allclose(r.frame["current_dir"], 90.0)


def test_errors(tmp_path):
    xr.Dataset({"swh": ("x", [1.0, 2.0])}).to_netcdf(tmp_path / "nt.nc")
    with pytest.raises(InputError, match=r"nt\.nc: no time coordinate found"):
        read_file(tmp_path / "nt.nc")
    point_ds(foo=([1, 2, 3, 4], {})).to_netcdf(tmp_path / "nv.nc")
    with pytest.raises(
        InputError, match=r"nv\.nc: no variable maps to a known variable; variables: foo; use --map"
    ):
        read_file(tmp_path / "nv.nc")
    with pytest.raises(InputError, match=r"nv\.nc: --map hs=bar: no such column"):
        read_file(tmp_path / "nv.nc", mapping={"hs": "bar"})
    point_ds(swh=([1, 2, 3, 4], {"units": "fathoms"})).to_netcdf(tmp_path / "u.nc")
    with pytest.raises(InputError, match=r"u\.nc: column 'swh': cannot convert units 'fathoms'"):
        read_file(tmp_path / "u.nc")
    (tmp_path / "fake.nc").write_text("time,hs\n")
    with pytest.raises(InputError, match=r"fake\.nc: not a NetCDF file"):
        read_file(tmp_path / "fake.nc")
    (tmp_path / "empty.nc").write_bytes(b"")
    with pytest.raises(InputError, match=r"empty\.nc: empty file"):
        read_file(tmp_path / "empty.nc")
    long = xr.Dataset(
        {"swh": ("time", np.arange(1000.0))},
        coords={"time": pd.date_range("2000", periods=1000, freq="h")},
    )
    for fmt, msg in (
        ("NETCDF3_64BIT", "truncated or corrupt NetCDF-3 file"),
        ("NETCDF4", "unreadable NetCDF file"),
    ):
        long.to_netcdf(tmp_path / "full.nc", format=fmt)
        raw = (tmp_path / "full.nc").read_bytes()
        (tmp_path / "trunc.nc").write_bytes(raw[: len(raw) // 2])
        with pytest.raises(InputError, match=rf"trunc\.nc: {msg}"):
            read_file(tmp_path / "trunc.nc")
    point_ds(swh=([1, 2, 3, 4], {"units": "m"})).to_netcdf(
        tmp_path / "z.nc", format="NETCDF3_64BIT"
    )
    (tmp_path / "z.nc.gz").write_bytes(gzip.compress((tmp_path / "z.nc").read_bytes()))
    with pytest.raises(InputError, match=r"z\.nc\.gz: gzip-compressed NetCDF"):
        read_file(tmp_path / "z.nc.gz")
    with pytest.raises(InputError, match=r"z\.nc: is a NetCDF file, not csv"):
        read_file(tmp_path / "z.nc", format="csv")


def test_nearest_across_the_dateline_and_0_360_longitudes(tmp_path):
    ds = xr.Dataset(
        {"swh": (("time", "lat", "lon"), np.arange(4 * 1 * 3.0).reshape(4, 1, 3), {"units": "m"})},
        coords={"time": TIMES, "lat": [10.0], "lon": [180.0, 270.0, 359.0]},
    )
    ds.to_netcdf(tmp_path / "w.nc")
    [r] = read_file(tmp_path / "w.nc", lat=10.0, lon=-2.0)  # -2 E is 358 E: nearest is 359
    assert r.point["lon"] == 359.0 and r.point["distance_km"] == pytest.approx(109.5, abs=0.5)
    np.testing.assert_array_equal(r.frame["hs"], [2, 5, 8, 11])


def test_unknown_extra_dimension(tmp_path):
    ds = xr.Dataset(
        {"swh": (("time", "number", "lat", "lon"), np.ones((4, 3, 2, 2)), {"units": "m"})},
        coords={"time": TIMES, "number": [0, 1, 2], "lat": [1.0, 2.0], "lon": [3.0, 4.0]},
    )
    ds.to_netcdf(tmp_path / "ens.nc")
    with pytest.raises(
        InputError, match=r"ens\.nc: dimension number \(3\) is neither time, depth nor"
    ):
        read_file(tmp_path / "ens.nc", lat=1, lon=3)


def test_library_runtime_errors_on_a_damaged_file_name_the_file(tmp_path, monkeypatch):
    # netCDF4 reports its C library's errors ("NetCDF: Invalid argument") as RuntimeError: a
    # damaged file is a clear InputError, never the reader's catch-all "cannot read this file"
    p = tmp_path / "damaged.nc"
    point_ds(hs=([1.0, 1.5, 2.0, 2.5], {"units": "m"})).to_netcdf(p, format="NETCDF4")
    real_open = xr.open_dataset

    def failing_open(path, *a, **kw):
        if kw.get("decode_timedelta") is False:  # the forecast-archive sniff: let it see it
            return real_open(path, *a, **kw)
        raise RuntimeError("NetCDF: Invalid argument")

    monkeypatch.setattr(xr, "open_dataset", failing_open)
    with pytest.raises(InputError, match=r"damaged\.nc: unreadable NetCDF file") as e:
        read_file(p)
    assert "cannot read this file" not in str(e.value)

    class Unreadable:
        @property
        def values(self):
            raise RuntimeError("NetCDF: HDF error")

    with pytest.raises(InputError, match=r"f\.nc: cannot read the values of variable 'hs'"):
        ncmod._values("f.nc", "hs", Unreadable())
