"""wxops grid equals the site commands, exactly, at random points (docs/methods.md 12).

The oracle is the site path itself: points drawn at random from a grid are
ingested with the normal ``wxops ingest FILES --lat --lon`` (the NetCDF
reader's nearest sea point), the site command runs on them with the same
options, and every field of its JSON must equal the grid result at that
point exactly (NaN where the site gives null). The test grid (``grid``,
``cluster``) is described in ``tests/grid_helpers.py``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from grid_helpers import LAND, _compare, _points, _site, _xr, run
from helpers import MONTH_ABBR

EXAMPLES = Path(__file__).resolve().parents[1] / "data" / "examples"


def test_windows_equal_the_site_command_at_random_points(grid, cluster):
    out = grid["folder"] / "w.nc"
    opts = ["--hs", "1.5", "--durations", "6,24", "--by", "month"]
    run(
        grid["db"],
        "grid",
        "windows",
        "g",
        *opts,
        "--out",
        str(out),
        "--scheduler",
        cluster,
        "--points",
        str(grid["folder"] / "w.csv"),
    )
    ds = _xr(out)
    assert ds["p_window"].dims == ("criterion", "duration_h", "period", "latitude", "longitude")
    assert list(ds["period"].values) == MONTH_ABBR
    assert ds["wait_mean_h"].attrs["units"] == "h" and ds.attrs["Conventions"] == "CF-1.8"
    # land: missing results and its flag, not an error
    assert int(ds["point_status"][LAND]) == 1 and np.isnan(ds["p_window"][..., 0, 0]).all()
    assert (
        ds["point_status"].values[np.arange(3)[:, None] * 4 + np.arange(4) != 0] == 3
    ).all()  # 1 year < 5
    n = 0
    for iy, ix in _points(ds, k=1):
        site = _site(grid, iy, ix, ds)
        rows = json.loads(run(grid["db"], "windows", site, *opts, "--format", "json").stdout)
        n += _compare(ds, iy, ix, rows, ("criterion", "duration_h", "period"))
    assert n > 2 * 2 * 12 * 10  # a random point and the QC point, every field
    pts = pd.read_csv(grid["folder"] / "w.csv")
    assert {"latitude", "longitude", "status", "p_window", "wait_p90_h"} <= set(pts.columns)


@pytest.mark.slow  # a few seconds: a grid run and a site ingest
def test_windows_with_several_hs_and_own_seasons_equal_the_site_command(grid, cluster):
    out = grid["folder"] / "w2.nc"
    # several --hs values (the grid took one) and --season definitions, as the site takes them
    opts = ["--hs", "1,2.5", "--durations", "12", "--by", "season"]
    opts += ["--season", "summer=Apr-Sep", "--season", "winter=Oct-Mar", "--max-gap-h", "2"]
    run(grid["db"], "grid", "windows", "g", *opts, "--out", str(out), "--scheduler", cluster)
    ds = _xr(out)
    assert list(ds["period"].values) == ["summer", "winter"] and ds["criterion"].size == 2
    n = 0
    for iy, ix in _points(ds, k=1, seed=11):
        site = _site(grid, iy, ix, ds)
        rows = json.loads(run(grid["db"], "windows", site, *opts, "--format", "json").stdout)
        n += _compare(ds, iy, ix, rows, ("criterion", "duration_h", "period"))
    assert n > 2 * 2 * 8


@pytest.mark.slow  # a few seconds: several grid runs and site ingests
def test_persistence_equal_the_site_command(grid, cluster):
    out = grid["folder"] / "p.nc"
    # --max-gap-h (the site's name; the grid had only --max-gap) and --mode interpolate
    opts = ["--hs", "1,2", "--by", "season", "--max-gap-h", "3", "--mode", "interpolate"]
    run(grid["db"], "grid", "persistence", "g", *opts, "--out", str(out), "--scheduler", cluster)
    ds = _xr(out)
    assert list(ds["period"].values) == ["DJF", "MAM", "JJA", "SON"]
    n = 0
    for iy, ix in _points(ds, k=2, seed=9):
        site = _site(grid, iy, ix, ds)
        rows = json.loads(run(grid["db"], "persistence", site, *opts, "--format", "json").stdout)
        for (
            r
        ) in rows:  # the site's nested Weibull fits are the grid's wc_*/ws_* fields (its CSV form)
            for col, pre in (("weibull_calm", "wc"), ("weibull_storm", "ws")):
                for k, v in (r.pop(col) or {}).items():
                    r[f"{pre}_{k}"] = v
        n += _compare(ds, iy, ix, rows, ("criterion", "period"))
    assert {"tau_c_h", "Nc", "wc_scale_h"} <= set(ds.data_vars) and n > 100


@pytest.mark.slow  # a few seconds: several grid runs and site ingests
def test_operability_equal_the_site_command(grid, cluster):
    out = grid["folder"] / "o.nc"
    opts = [
        "--limit",
        str(EXAMPLES / "limit_crane_tip.csv"),
        "--limit",
        "wind_speed_max=12",
        "--combine",
        "--by",
        "month",
        "--cell",  # and the site's default --method (both; the grid's was series)
        "conservative",
        "--hs-step",
        "0.25",
    ]
    run(grid["db"], "grid", "operability", "g", *opts, "--out", str(out), "--scheduler", cluster)
    ds = _xr(out)
    assert ds["operability"].dims[:3] == ("limit", "method", "period")
    assert set(ds["method"].values) == {"series", "scatter"}
    n = 0
    for iy, ix in _points(ds, k=2, seed=3):
        site = _site(grid, iy, ix, ds)
        rows = json.loads(run(grid["db"], "operability", site, *opts, "--format", "json").stdout)
        n += _compare(ds, iy, ix, rows, ("limit", "method", "period"))
    assert n > 50


@pytest.mark.slow  # a few seconds: several grid runs and site ingests
def test_simulate_equal_the_site_command(grid, cluster):
    out = grid["folder"] / "s.nc"
    opts = [str(EXAMPLES / "network_module_lift.toml"), "--by", "month", "--deadline-h", "120"]
    # --gaps and --standard: offered on the grid since it takes the site command's options
    opts += ["--gaps", "unworkable", "--alpha", "os-h101-4-1", "--standard", "rp-h103-2010"]
    run(grid["db"], "grid", "simulate", "g", *opts, "--out", str(out), "--scheduler", cluster)
    ds = _xr(out)
    n = 0
    for iy, ix in _points(ds, k=1, seed=4):
        site = _site(grid, iy, ix, ds)
        res = json.loads(run(grid["db"], "simulate", site, *opts, "--format", "json").stdout)
        n += _compare(ds, iy, ix, res["by_period"], ("period",))
        assert (
            float(ds["base_duration_h"].isel(latitude=iy, longitude=ix)[0])
            == res["base_duration_h"]
        )
    assert n > 12 * 5


def test_a_generic_analysis_equals_its_site_command(grid, cluster):
    """``statistics``, added through its spec alone, has its grid face too: equal to the site."""
    out = grid["folder"] / "stats.nc"
    opts = ["--by", "season"]
    run(grid["db"], "grid", "statistics", "g", *opts, "--out", str(out), "--scheduler", cluster)
    ds = _xr(out)
    assert ds["mean"].dims == ("period", "latitude", "longitude")
    assert list(ds["period"].values) == ["DJF", "MAM", "JJA", "SON"]
    n = 0
    for iy, ix in _points(ds, k=1):
        site = _site(grid, iy, ix, ds)
        rows = json.loads(run(grid["db"], "statistics", site, *opts, "--format", "json").stdout)
        n += _compare(ds, iy, ix, rows, ("period",))
    assert n > 2 * 4 * 8  # two points, four seasons, every statistic
