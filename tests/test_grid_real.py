"""The real ERA-Interim grid end to end (87 x 107 points, daily, June and September 2018, 63 % land).

Register both files, run ``wxops grid windows`` over every point on a local
cluster, compare randomly drawn sea points with the site command on the same
files ingested as sites (``wxops ingest FILES --lat --lon``), and draw the map.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from grid_helpers import _compare, _xr, run

pytestmark = pytest.mark.slow


def test_era_interim_end_to_end_to_a_map(real_data, tmp_path):
    files = [str(real_data / "era-interim" / f) for f in ("test.nc", "ecmwf.nc")]
    db = tmp_path / "w.duckdb"
    info = run(db, "grid", "add", "erai", *files, "--format", "json")
    row = json.loads(info.stdout)[0]
    assert row["points"] == "87 x 107" and row["sea_points"] == 3434 and row["step_h"] == 24.0
    out = tmp_path / "erai.nc"
    opts = ["--hs", "2", "--durations", "24,48", "--by", "month"]
    res = run(db, "grid", "windows", "erai", *opts, "--out", str(out), "--workers", "2")
    assert "42 blocks computed" in res.stderr
    ds = _xr(out)
    status = ds["point_status"].values
    assert (status == 1).sum() == 87 * 107 - 3434 and (status == 3).sum() == 3434  # 61 days: short
    assert list(ds["period"].values) == ["Jun", "Sep"]
    rng = np.random.default_rng(11)
    sea = np.argwhere(status != 1)
    n = 0
    for k in rng.choice(len(sea), size=3, replace=False):
        iy, ix = map(int, sea[k])
        lat, lon = float(ds["latitude"][iy]), float(ds["longitude"][ix])
        site = f"e{iy}_{ix}"
        run(db, "ingest", *files, "--site", site, "--lat", str(lat), "--lon", str(lon))
        rows = json.loads(run(db, "windows", site, *opts, "--format", "json").stdout)
        n += _compare(ds, iy, ix, rows, ("criterion", "duration_h", "period"))
    assert n > 3 * 4 * 10
    png = tmp_path / "jun.png"
    run(
        db,
        "grid",
        "map",
        str(out),
        "--var",
        "wait_mean_h",
        "--period",
        "Jun",
        "--duration",
        "24",
        "--out",
        str(png),
    )
    assert png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 20_000
