"""GRIB2 through cfgrib: the real NWS file, and multi-step / ensemble files written with ecCodes from a
real series (tests/forecast_samples.py). Oracles: ecCodes' own decoding of the messages (values, grid
coordinates) and a brute-force nearest sea point by the spherical law of cosines."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from forecast_samples import central_angle, write_grib

from wxops.weather.errors import InputError
from wxops.weather.readers import detect_format, read_file

eccodes = pytest.importorskip("eccodes")
pytest.importorskip("cfgrib")

NWS = Path(__file__).resolve().parents[1] / "data" / "ds.waveh.5.grib"


@pytest.fixture(scope="module")
def nws_arrays():
    """ecCodes' decoding of the real NWS message: latitudes, longitudes, values (NaN = missing)."""
    with open(NWS, "rb") as f:
        h = eccodes.codes_grib_new_from_file(f)
    try:
        lat = eccodes.codes_get_array(h, "latitudes")
        lon = eccodes.codes_get_array(h, "longitudes")
        v = eccodes.codes_get_values(h)
        miss = eccodes.codes_get(h, "missingValue")
        keys = {
            k: eccodes.codes_get(h, k) for k in ("dataDate", "dataTime", "forecastTime", "gridType")
        }
    finally:
        eccodes.codes_release(h)
    return lat, lon, np.where(v == miss, np.nan, v), keys


@pytest.mark.slow  # 4.5 million grid points decoded twice per case (~3 s)
@pytest.mark.parametrize("pos", [(40.0, -70.0), (38.5, -98.0), (57.0, -150.0)])
def test_real_nws_file_nearest_sea_point(nws_arrays, pos):
    lat, lon, v, keys = nws_arrays
    assert keys["gridType"] == "mercator" and keys["forecastTime"] == 14
    assert detect_format(NWS) == "grib"
    # (38.5, -98) is inland: its nearest sea point is 132.6 km away, refused by default (one
    # cell's diagonal, 11.9 km there) and taken when the caller allows that far
    [r] = read_file(NWS, lat=pos[0], lon=pos[1], max_distance_km=250.0)
    sea = np.flatnonzero(np.isfinite(v))
    best = sea[np.argmin(central_angle(pos[0], pos[1], lat[sea], lon[sea]))]
    assert r.point["lat"] == pytest.approx(lat[best], abs=1e-9)
    assert r.point["lon"] == pytest.approx((lon[best] + 180) % 360 - 180, abs=1e-9)
    assert r.issued == pd.Timestamp("2023-11-30T16:00Z")  # dataDate 20231130, dataTime 1600
    assert list(r.frame.index) == [pd.Timestamp("2023-12-01T06:00Z")]  # + forecastTime 14 h
    assert r.frame["wind_sea_hs"].iloc[0] == pytest.approx(v[best], abs=1e-6)
    assert r.format == "grib" and r.member is None
    if pos == (38.5, -98.0):
        with pytest.raises(InputError, match=r"132\.6 km from the requested .* over the maximum"):
            read_file(NWS, lat=pos[0], lon=pos[1])


@pytest.mark.slow  # a few seconds: the slow tier (CI runs it)
def test_real_nws_file_ingests_with_issue_lead_and_point(tmp_path):
    from click.testing import CliRunner

    from wxops.cli import cli

    db = str(tmp_path / "s.duckdb")
    run = CliRunner().invoke(
        cli,
        [
            "--db",
            db,
            "ingest",
            str(NWS),
            "--site",
            "gulf",
            "--kind",
            "forecast",
            "--lat",
            "40",
            "--lon",
            "-70",
            "--report",
            "json",
        ],
    )
    assert run.exit_code == 0, run.output
    [rep] = json.loads(run.output)
    assert rep["issued"] == "2023-11-30T16:00:00Z" and rep["start"] == "2023-12-01T06:00:00Z"
    assert rep["point"].startswith("39.9495,-69.9866")
    run = CliRunner().invoke(cli, ["--db", db, "forecasts", "gulf", "--format", "json"])
    [issue] = json.loads(run.output)
    assert issue["horizon_h"] == 14 and issue["members"] == 1
    run = CliRunner().invoke(cli, ["--db", db, "sites", "--format", "json"])
    assert (
        json.loads(run.output)[0]["lat"] == 40
    )  # the site keeps its position; the grid point serves it


@pytest.fixture(scope="module")
def real_hs():
    """NDBC 44007 hourly Hs (real, bundled), January 2005."""
    [r] = read_file(Path(__file__).resolve().parents[1] / "data" / "ndbc44007_A.txt.gz")
    return r.frame["hs"]["2005-01-01":"2005-01-10"]


@pytest.mark.slow
@pytest.mark.parametrize("grid", ["regular", "reduced", "lambert"])
@pytest.mark.parametrize("members", [None, 4])
def test_multistep_ensemble_grib_written_from_real_series(tmp_path, real_hs, grid, members):
    issues = pd.date_range("2005-01-02", periods=3, freq="12h", tz="UTC")
    leads = np.arange(0, 25, 6)
    m = members or 1
    vals = np.empty((len(issues), m, leads.size))
    for i, t in enumerate(issues):
        truth = real_hs.reindex(t + pd.to_timedelta(leads, unit="h")).to_numpy()
        vals[i] = (
            truth[None, :] + 0.25 * np.arange(m)[:, None]
        )  # member k: the real series + k x 0.25 m
    path = tmp_path / f"ens_{grid}.grib2"
    site = (43.525, -70.141)
    oracle = write_grib(
        path,
        vals,
        issues=issues,
        leads_h=leads,
        site=site,
        grid=grid,
        members=members,
        what="NDBC 44007 Hs, member k + 0.25 k m",
    )
    assert oracle[
        "land_nearest"
    ]  # the grid point nearest the site is land: the reader must skip it
    rs = read_file(path, lat=site[0], lon=site[1])
    assert len(rs) == len(issues) * m
    for r in rs:
        i = issues.get_loc(r.issued)
        k = 0 if members is None else r.member
        assert (r.member is None) == (members is None)
        np.testing.assert_allclose(r.frame["hs"].to_numpy(), vals[i, k], atol=2e-3)  # GRIB packing
        assert list(r.frame.index) == list(r.issued + pd.to_timedelta(leads, unit="h"))
        assert (r.point["lat"], r.point["lon"]) == pytest.approx(
            (oracle["lat"], oracle["lon"]), abs=1e-9
        )


def test_ensemble_grib_ingests_as_members_of_one_issue(tmp_path, real_hs, store):
    from wxops.weather.ingest import ingest_files

    issues = pd.date_range("2005-01-02", periods=2, freq="12h", tz="UTC")
    leads = np.arange(0, 13, 6)
    vals = np.stack(
        [
            np.stack(
                [
                    real_hs.reindex(t + pd.to_timedelta(leads, unit="h")).to_numpy() + 0.1 * k
                    for k in range(5)
                ]
            )
            for t in issues
        ]
    )
    path = tmp_path / "ens.grib2"
    write_grib(
        path, vals, issues=issues, leads_h=leads, site=(43.5, -70.1), members=5, what="NDBC 44007"
    )
    reps = ingest_files(
        store, [path], site="maine", kind="forecast", dataset="ens", lat=43.5, lon=-70.1
    )
    assert sorted({r.member for r in reps}) == [0, 1, 2, 3, 4]
    fi = store.forecast_issues("maine")
    assert fi["members"].tolist() == [5, 5] and fi["n_steps"].tolist() == [3, 3]
    mem = store.forecast_members("maine", issues[1])
    assert [f.attrs["member"] for f in mem] == [0, 1, 2, 3, 4]
    np.testing.assert_allclose(np.stack([f["hs"].to_numpy() for f in mem]), vals[1], atol=2e-3)
    # re-ingesting the same file changes nothing
    again = ingest_files(
        store, [path], site="maine", kind="forecast", dataset="ens", lat=43.5, lon=-70.1
    )
    assert {r.status for r in again} == {"unchanged"}


def test_bad_grib_is_one_clear_error(tmp_path):
    bad = tmp_path / "cut.grib2"
    bad.write_bytes(NWS.read_bytes()[:5000])
    with pytest.raises(InputError, match=r"cut\.grib2: "):
        read_file(bad, lat=40, lon=-70)
    csv = tmp_path / "a.csv"
    csv.write_text("time,hs\n2020-01-01T00:00Z,1\n")
    with pytest.raises(InputError, match="not a GRIB file"):
        read_file(csv, format="grib")
    with pytest.raises(InputError, match="give --lat and --lon"):
        read_file(NWS)
