"""NetCDF forecast archives: one file, many issues (and members), each issue its own forecast dataset."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from forecast_samples import ar1_archive, write_netcdf_archive

from wxops.weather.readers import read_file

DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.fixture(scope="module")
def real_hs() -> pd.Series:
    """NDBC 44007 hourly Hs (real, bundled), regular hourly with the gaps interpolated over <= 3 h."""
    [r] = read_file(DATA / "ndbc44007_A.txt.gz")
    s = r.frame["hs"]["2004-01-01":"2004-03-31"]
    return s.asfreq("1h").interpolate(limit=3)


def test_archive_with_members_reads_one_series_per_issue_and_member(tmp_path, real_hs):
    issues = pd.date_range("2004-01-05", periods=6, freq="12h", tz="UTC")
    vals = ar1_archive(real_hs, issues, horizon_h=48, n_members=5, phi=0.9, sigma=0.05, seed=3)
    path = tmp_path / "archive.nc"
    write_netcdf_archive(
        path, vals, issues=issues, leads_h=np.arange(49), ensemble=True, what="NDBC 44007 + AR(1)"
    )
    rs = read_file(path)
    assert len(rs) == 6 * 5
    for r in rs:
        i = issues.get_loc(r.issued)
        np.testing.assert_allclose(r.frame["hs"].to_numpy(), vals[i, r.member])
        assert r.frame.index[0] == r.issued and r.frame.index[-1] == r.issued + pd.Timedelta(
            hours=48
        )


def test_archive_ingests_each_issue_as_its_own_forecast(tmp_path, real_hs, store):
    from wxops.weather.ingest import ingest_files

    issues = pd.date_range("2004-01-05", periods=4, freq="1D", tz="UTC")
    vals = ar1_archive(real_hs, issues, horizon_h=24, n_members=1, seed=4)
    det, ens = tmp_path / "det.nc", tmp_path / "ens.nc"
    write_netcdf_archive(
        det, vals, issues=issues, leads_h=np.arange(25), ensemble=False, what="NDBC 44007"
    )
    ingest_files(store, [det], site="s", kind="forecast", dataset="det")
    vals3 = ar1_archive(real_hs, issues, horizon_h=24, n_members=3, seed=5)
    write_netcdf_archive(
        ens, vals3, issues=issues, leads_h=np.arange(25), ensemble=True, what="NDBC 44007"
    )
    ingest_files(store, [ens], site="s", kind="forecast", dataset="ens")
    fi = store.forecast_issues("s")
    assert fi.groupby("dataset")["members"].unique().to_dict() == {"det": [1], "ens": [3]}
    assert (fi["horizon_h"] == 24).all() and (fi["n_steps"] == 25).all()
    one = store.series("s", kind="forecast", dataset="det", issued=issues[2])
    np.testing.assert_allclose(one["hs"].to_numpy(), vals[2, 0])
    arch = store.forecast_archive("s", ["hs"], dataset="ens")
    assert len(arch) == 4 * 3 * 25 and sorted(arch["member"].unique()) == [0, 1, 2]


def test_other_layouts_time_step_in_minutes_and_shared_valid_axis(tmp_path):
    issued = pd.to_datetime(["2020-01-01T00:00", "2020-01-01T12:00"])
    ds = xr.Dataset(
        {"VHM0": (("time", "leadtime"), [[1.0, 1.5, 2.0], [2.0, 2.5, 3.0]], {"units": "m"})},
        coords={"time": issued, "leadtime": ("leadtime", [0, 180, 360], {"units": "minutes"})},
    )
    p = tmp_path / "a.nc"
    ds.to_netcdf(p)
    a, b = read_file(p)
    assert a.issued == pd.Timestamp("2020-01-01T00:00Z")
    assert list(b.frame.index) == list(
        pd.to_datetime(["2020-01-01T12:00", "2020-01-01T15:00", "2020-01-01T18:00"], utc=True)
    )
    assert b.frame["hs"].tolist() == [2.0, 2.5, 3.0]
    valid = pd.date_range("2020-01-01", periods=4, freq="6h")
    ds2 = xr.Dataset(
        {"hs": (("forecast_reference_time", "time"), [[1, 2, 3, np.nan], [np.nan, 5, 6, 7.0]])},
        coords={"forecast_reference_time": valid[:2], "time": valid},
    )
    p2 = tmp_path / "b.nc"
    ds2.to_netcdf(p2)
    a, b = read_file(p2)
    assert a.frame["hs"].tolist() == [1, 2, 3] and b.frame["hs"].tolist() == [5, 6, 7]
    assert b.frame.index[0] == pd.Timestamp("2020-01-01T06:00Z")


def test_plain_netcdf_with_scalar_issue_is_still_a_series(tmp_path):
    t = pd.date_range("2020-01-01", periods=3, freq="1h")
    ds = xr.Dataset({"swh": ("time", [1.0, 2.0, 3.0])}, coords={"time": t})
    ds.attrs["forecast_reference_time"] = "2019-12-31T18:00Z"
    p = tmp_path / "c.nc"
    ds.to_netcdf(p)
    [r] = read_file(p)
    assert r.issued == pd.Timestamp("2019-12-31T18:00Z") and r.member is None
