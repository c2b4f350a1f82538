"""Forecast archives and GRIB (issue 23): nothing lost, nothing guessed, no library output.

Oracles: the real NDBC 44007 values written into the archives (read back value for value), the
real NWS GRIB message decoded by ecCodes itself, hand-computed great-circle distances and cell
diagonals, and the user's stderr captured from a child process (file descriptor 2 itself).
"""

from __future__ import annotations

import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from bad_inputs_archive import GRIB, archive, real_hs

from wxops.weather.errors import ConflictError, InputError
from wxops.weather.readers import read_file
from wxops.weather.readers.gridpoint import cell_diagonal_km, check_coordinates, haversine_km

ROOT = Path(__file__).resolve().parents[1]


def _hav(lat1, lon1, lat2, lon2):
    """Great-circle distance [km] by the spherical law of cosines (independent of the reader's)."""
    p1, p2 = math.radians(lat1), math.radians(lat2)
    c = math.sin(p1) * math.sin(p2) + math.cos(p1) * math.cos(p2) * math.cos(
        math.radians(lon2 - lon1)
    )
    return 6371.0 * math.acos(max(-1.0, min(1.0, c)))


def test_issue_times_with_units_decode_to_the_stated_times(tmp_path):
    ds = archive(n_issues=3)
    ds = ds.assign_coords(
        forecast_reference_time=(
            "forecast_reference_time",
            np.array([0.0, 6.0, 12.0]),
            {"units": "hours since 1996-01-01 00:00:00"},
        )
    )
    p = tmp_path / "fc.nc"
    ds.to_netcdf(p)
    rs = read_file(p)
    hs = real_hs()
    assert sorted({r.issued for r in rs}) == list(
        pd.date_range("1996-01-01", periods=3, freq="6h", tz="UTC")
    )
    for r in rs:  # the real values, at their valid times, member k + 0.1 k m
        i = int((r.issued - pd.Timestamp("1996-01-01", tz="UTC")) / pd.Timedelta(hours=6))
        np.testing.assert_allclose(
            r.frame["hs"].to_numpy(), hs[6 * i : 6 * i + 13] + 0.1 * r.member
        )
        assert r.frame.index[0] == r.issued


def test_unitless_issue_times_are_refused_not_1970(tmp_path):
    ds = archive().assign_coords(forecast_reference_time=np.arange(4.0))
    p = tmp_path / "fc.nc"
    ds.to_netcdf(p)
    with pytest.raises(InputError, match="holds numbers without CF time units") as e:
        read_file(p)
    assert "variable 'forecast_reference_time'" in str(e.value) and "fc.nc" in str(e.value)


@pytest.mark.parametrize("what", ["issue", "member"])
def test_repeated_issue_or_member_is_a_conflict_and_the_store_is_unchanged(tmp_path, store, what):
    from wxops.weather.ingest import ingest_files

    ds = archive()
    t = pd.DatetimeIndex(ds["forecast_reference_time"].values)
    ds = (
        ds.assign_coords(forecast_reference_time=t[[0, 1, 1, 2]])
        if what == "issue"
        else ds.assign_coords(number=[0, 1, 0])
    )
    p = tmp_path / "fc.nc"
    ds.to_netcdf(p)
    with pytest.raises(ConflictError, match="appears 2 times"):
        ingest_files(store, [p], site="s", kind="forecast")
    assert store.one("SELECT count(*) FROM datasets")[0] == 0


def test_one_series_stated_twice_by_a_reader_is_a_conflict_at_ingest(tmp_path, store, monkeypatch):
    """The ingest's own guard (whatever the reader): a second series on one dataset is refused."""
    import wxops.weather.ingest as ingest

    p = tmp_path / "fc.nc"
    archive(n_issues=2).to_netcdf(p)
    real_iter = ingest.iter_read

    def twice(*a, **k):
        rs = list(real_iter(*a, **k))
        return iter([*rs, rs[0]])

    monkeypatch.setattr(ingest, "iter_read", twice)
    with pytest.raises(ConflictError, match=r"holds issue 1996-01-01T00:00Z member 0 twice"):
        ingest.ingest_files(store, [p], site="s", kind="forecast")
    assert store.one("SELECT count(*) FROM samples")[0] == 0


def test_every_issue_and_member_is_stored_exactly(tmp_path, store):
    from wxops.weather.ingest import ingest_files

    p = tmp_path / "fc.nc"
    archive(n_issues=4).to_netcdf(p)
    reps = ingest_files(store, [p], site="s", kind="forecast")
    assert len(reps) == 12 and {r.status for r in reps} == {"ingested"}
    hs = real_hs()
    for i, t in enumerate(pd.date_range("1996-01-01", periods=4, freq="6h", tz="UTC")):
        mem = store.forecast_members("s", t)
        assert [f.attrs["member"] for f in mem] == [0, 1, 2]
        for k, f in enumerate(mem):
            np.testing.assert_allclose(f["hs"].to_numpy(), hs[6 * i : 6 * i + 13] + 0.1 * k)


def test_coordinate_ranges_are_checked_with_counts():
    check_coordinates("f", "lat", np.array([-90.0, 0.0, 90.0, np.nan]), "latitude")
    check_coordinates("f", "lon", np.array([-180.0, 359.9]), "longitude")
    with pytest.raises(
        InputError,
        match=r"'lat': latitudes outside \[-90, 90\] deg at 2 of 3 grid points \(from 100 to 200\)",
    ):
        check_coordinates("f", "lat", np.array([100.0, 0.0, 200.0]), "latitude")
    with pytest.raises(InputError, match=r"from 360.5 to 360.5"):
        check_coordinates("f", "lon", np.array([360.5]), "longitude")


def test_cell_diagonal_by_hand():
    # a 1 x 1 degree regular grid at the equator: sides of 111.19 km, diagonal 157.25 km
    lat, lon = np.meshgrid([-1.0, 0.0, 1.0], [10.0, 11.0, 12.0], indexing="ij")
    side = 2 * math.pi * 6371.0 / 360
    assert cell_diagonal_km(lat, lon, (1, 1)) == pytest.approx(math.hypot(side, side), rel=1e-4)
    # at 60 N the east-west side halves (cos 60 = 0.5)
    lat, lon = np.meshgrid([59.0, 60.0, 61.0], [0.0, 1.0], indexing="ij")
    ew = _hav(60, 0, 60, 1)
    ns = (_hav(60, 0, 59, 0) + _hav(60, 0, 61, 0)) / 2
    assert cell_diagonal_km(lat, lon, (1, 0)) == pytest.approx(math.hypot(ew, ns), rel=1e-9)
    # an unstructured list of points: sqrt(2) x the distance to the nearest other point
    lats, lons = np.array([0.0, 0.0, 0.5]), np.array([0.0, 0.25, 3.0])
    assert cell_diagonal_km(lats, lons, (0,)) == pytest.approx(math.sqrt(2) * _hav(0, 0, 0, 0.25))
    assert haversine_km(0.0, 0.0, 0.0, 0.25) == pytest.approx(_hav(0, 0, 0, 0.25), rel=1e-9)


def test_maximum_distance_default_option_and_the_recorded_grid_point(tmp_path, store):
    from wxops.weather.ingest import ingest_files

    lat, lon = np.array([43.0, 43.5]), np.array([-70.5, -70.0])
    p = tmp_path / "fc.nc"
    archive(n_issues=1, grid=(lat, lon)).to_netcdf(p)
    diag = cell_diagonal_km(*np.meshgrid(lat, lon, indexing="ij"), (1, 1))
    d = _hav(43.2, -69.9, 43.0, -70.0)  # the nearest grid point is (43.0, -70.0)
    assert d < diag  # within the default maximum: only the option refuses it
    with pytest.raises(InputError, match=rf"is {d:,.1f} km from the requested lat 43.2, lon -69.9"):
        ingest_files(store, [p], site="s", kind="forecast", lat=43.2, lon=-69.9, max_distance_km=1)
    reps = ingest_files(store, [p], site="s", kind="forecast", lat=43.45, lon=-70.02)
    assert reps[0].point["lat"] == 43.5 and reps[0].point["lon"] == -70.0
    ds = store.con.execute(
        "SELECT DISTINCT s.lat, s.lon, d.grid_lat, d.grid_lon, d.grid_distance_km "
        "FROM datasets d JOIN sites s USING (site_id)"
    ).fetchall()
    assert ds == [
        (43.45, -70.02, 43.5, -70.0, pytest.approx(_hav(43.45, -70.02, 43.5, -70), abs=1e-3))
    ]


def test_archive_limits_are_refused_before_reading(tmp_path, monkeypatch):
    import wxops.weather.readers.forecast_archive as fa

    p = tmp_path / "fc.nc"
    archive(n_issues=4, grid=(np.array([43.0, 43.5]), np.array([-70.5, -70.0]))).to_netcdf(p)
    monkeypatch.setattr(fa, "MAX_VALUES", 100)
    with pytest.raises(
        InputError,
        match=r"624 values \(forecast_reference_time 4 x number 3 x step 13 x 4 grid points x 1 "
        r"variables\), over the limit of 100 values",
    ):
        read_file(p, lat=43, lon=-70.5)
    monkeypatch.setattr(fa, "MAX_SERIES", 11)
    with pytest.raises(InputError, match=r"4 issues x 3 members = 12 forecast series, over the"):
        read_file(p, lat=43, lon=-70.5)


def _many_series(path: Path, n_issues: int, n_members: int) -> None:
    hs = real_hs()
    vals = np.stack([np.resize(np.roll(hs, -i), 10) for i in range(n_issues)])
    vals = vals[:, None, :] + 0.01 * np.arange(n_members)[None, :, None]
    xr.Dataset(
        {"swh": (("forecast_reference_time", "number", "step"), vals, {"units": "m"})},
        coords={
            "forecast_reference_time": pd.date_range("1996-01-01", periods=n_issues, freq="6h"),
            "number": np.arange(n_members),
            "step": ("step", np.arange(10.0), {"units": "hours"}),
        },
    ).to_netcdf(path)


def test_ten_thousand_series_are_refused_at_once(tmp_path, store):
    """The probe's 1.4 MB archive of 10,000 issue x member series ran past 240 s: now refused."""
    from wxops.weather.ingest import ingest_files

    p = tmp_path / "many.nc"
    _many_series(p, 100, 100)
    t0 = time.process_time()  # CPU of this process (all threads): the 2 cores are shared
    with pytest.raises(InputError, match=r"10000 forecast series, over the limit of 5000"):
        ingest_files(store, [p], site="s", kind="forecast")
    assert time.process_time() - t0 < 5.0
    assert store.one("SELECT count(*) FROM datasets")[0] == 0


@pytest.mark.slow
def test_an_archive_at_the_series_limit_is_stored_exactly_within_the_stated_time(tmp_path, store):
    """docs/reliability.md: 5,000 series (100 issues x 50 members x 10 leads) in under 60 s of CPU."""
    from wxops.weather.ingest import ingest_files

    p = tmp_path / "limit.nc"
    _many_series(p, 100, 50)
    t0 = time.process_time()
    reps = ingest_files(store, [p], site="s", kind="forecast")
    took = time.process_time() - t0
    assert len(reps) == 5000 and took < 60, took
    assert store.one("SELECT count(*) FROM samples")[0] == 50_000
    want = xr.open_dataset(p)["swh"].values
    got = store.con.execute(
        "SELECT d.issued, d.member, s.time, s.hs FROM samples s JOIN datasets d USING (dataset_id) "
        "ORDER BY d.issued, d.member, s.time"
    ).df()
    np.testing.assert_array_equal(got["hs"].to_numpy(), want.ravel())


def _stderr_of(args: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "wxops.cli", *args], capture_output=True, text=True, timeout=120
    )


@pytest.mark.parametrize(
    "damage",
    [
        "cut",
        # a process each (about 1.5 s): the other damages in the slow tier
        pytest.param("zeroed", marks=pytest.mark.slow),
        pytest.param("skipped", marks=pytest.mark.slow),
    ],
)
def test_damaged_grib_prints_only_our_error_line(tmp_path, damage):
    """stderr (file descriptor 2 of a child process) holds one error line and nothing else.

    ``cut``: the real NWS message cut at 5,000 bytes (refused by the framing check);
    ``zeroed``: 200 bytes of a section zeroed (ecCodes' C library prints ``ECCODES ERROR``);
    ``skipped``: the cut file read with the framing check switched off, so that cfgrib logs
    "skipping corrupted Message" and a ``PrematureEndOfFileError`` traceback.
    """
    pytest.importorskip("cfgrib")
    data = GRIB.read_bytes()
    bad = tmp_path / "bad.grib2"
    bad.write_bytes(data[:100] + bytes(200) + data[300:] if damage == "zeroed" else data[:5000])
    db = str(tmp_path / "s.duckdb")
    args = ["--db", db, "ingest", str(bad), "--site", "g", "--kind", "forecast"]
    args += ["--lat", "40", "--lon", "-70"]
    if damage == "skipped":
        code = (
            "import sys\nimport wxops.weather.readers.grib as g\n"
            "g.check_messages = lambda source, path: 1\n"
            "from wxops.cli import main\nsys.argv = ['wxops', *sys.argv[1:]]\nmain()\n"
        )
        run = subprocess.run(
            [sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120
        )
    else:
        run = _stderr_of(args)
    assert run.returncode == 1, run.stderr
    assert run.stderr.count("\n") == 1 and run.stderr.startswith(f"error: {bad}: "), run.stderr
    for noise in ("Traceback", "skipping corrupted", "ECCODES", "PrematureEndOfFile"):
        assert noise not in run.stderr and noise not in run.stdout
    assert "corrupt" in run.stderr or "truncated" in run.stderr


@pytest.mark.slow  # the real message's 4.5 million points decoded (~3 s)
def test_real_grib_request_far_off_the_grid_is_refused_with_the_distance(tmp_path):
    eccodes = pytest.importorskip("eccodes")
    with open(GRIB, "rb") as f:
        h = eccodes.codes_grib_new_from_file(f)
    try:
        lat = eccodes.codes_get_array(h, "latitudes")
        lon = eccodes.codes_get_array(h, "longitudes")
        v = eccodes.codes_get_values(h)
        miss = eccodes.codes_get(h, "missingValue")
    finally:
        eccodes.codes_release(h)
    sea = np.flatnonzero(v != miss)
    p1, p2 = np.radians(-40.0), np.radians(lat[sea])
    c = np.sin(p1) * np.sin(p2) + np.cos(p1) * np.cos(p2) * np.cos(np.radians(lon[sea] - 110.0))
    best = sea[np.argmax(c)]
    d = 6371.0 * math.acos(min(1.0, float(c.max())))
    with pytest.raises(InputError) as e:
        read_file(GRIB, lat=-40, lon=110)
    msg = str(e.value)
    assert f"is {d:,.1f} km from the requested lat -40, lon 110" in msg
    assert f"lat {lat[best]:.4f}" in msg and "one grid cell's diagonal" in msg
    [r] = read_file(GRIB, lat=-40, lon=110, max_distance_km=5000)
    assert r.point["distance_km"] == pytest.approx(d, abs=0.01)


def test_grib_messages_with_the_same_keys_are_a_conflict(tmp_path):
    """Two files of one ensemble concatenated, the second 1 m higher: cfgrib would keep the first."""
    pytest.importorskip("cfgrib")
    from forecast_samples import write_grib

    issues = pd.date_range("1996-01-01", periods=2, freq="12h", tz="UTC")
    leads = np.arange(0, 13, 6)
    hs = real_hs()
    vals = np.stack([[hs[12 * i : 12 * i + 13 : 6] + 0.1 * k for k in range(3)] for i in range(2)])
    a, b = tmp_path / "a.grib2", tmp_path / "b.grib2"
    for p, v in ((a, vals), (b, vals + 1.0)):
        write_grib(p, v, issues=issues, leads_h=leads, site=(43.5, -70.1), members=3, what="44007")
    rs = read_file(a, lat=43.5, lon=-70.1)
    assert len(rs) == 6
    for r in rs:  # the real values, member k + 0.1 k m (GRIB packing: 2 mm)
        i = issues.get_loc(r.issued)
        np.testing.assert_allclose(r.frame["hs"].to_numpy(), vals[i, r.member], atol=2e-3)
    both = tmp_path / "both.grib2"
    both.write_bytes(a.read_bytes() + b.read_bytes())
    with pytest.raises(ConflictError, match=r"36 GRIB messages but only 18 distinct fields"):
        read_file(both, lat=43.5, lon=-70.1)


def test_the_grid_point_is_listed_with_the_datasets(tmp_path, store):
    from wxops.weather.ingest import ingest_files

    lat, lon = np.array([43.0, 43.5]), np.array([-70.5, -70.0])
    p = tmp_path / "fc.nc"
    archive(n_issues=2, n_members=None, grid=(lat, lon)).to_netcdf(p)
    ingest_files(store, [p], site="s", kind="forecast", lat=43.1, lon=-70.45)
    df = store.datasets("s")
    assert len(df) == 2
    assert (df["grid_lat"] == 43.0).all() and (df["grid_lon"] == -70.5).all()
    np.testing.assert_allclose(df["grid_distance_km"], _hav(43.1, -70.45, 43.0, -70.5), atol=1e-3)
    assert store.site("s")["lat"] == 43.1  # the site keeps the requested position
