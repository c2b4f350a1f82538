"""Write the forecast TEST files of the README's forecast tour from a REAL series (NDBC 44007 Hs, bundled).

    python docs/forecast_tour_files.py OUT_DIR

- ``ens_archive.nc``: a NetCDF forecast archive, 119 daily issues at 12:00 UTC from 2004-10-01 to
  2005-01-27, 10 members, leads 0..48 h, dimensions ``forecast_reference_time`` x ``number`` x ``step``;
- ``ens_latest.grib2``: one GRIB2 ensemble issue (2004-12-16 12:00 UTC, 10 members, leads 0..48 h) on a
  regular 0.5 deg grid whose points nearest the buoy are "land" (missing).

Values: the buoy's hourly Hs (gaps up to 3 h interpolated) + the seeded AR(1)-in-lead-time error
model of ``tests/forecast_samples.py`` (phi 0.9, sigma 0.12 m, seed 13): these are NOT real forecasts.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from forecast_samples import ar1_archive, write_grib, write_netcdf_archive

from wxops.weather.readers import read_file

SITE = (43.525, -70.141)
LEADS = np.arange(0, 49)


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    [r] = read_file(ROOT / "data" / "ndbc44007_A.txt.gz")
    hs = (
        r.frame["hs"]["2004-09-25":"2005-02-05"]
        .asfreq("1h")
        .interpolate(limit=3, limit_area="inside")
    )
    issues = pd.date_range("2004-10-01 12:00", "2005-01-27 12:00", freq="1D", tz="UTC")
    vals = ar1_archive(hs, issues, horizon_h=48, n_members=10, phi=0.9, sigma=0.12, seed=13)
    what = (
        "NDBC 44007 Hs + seeded AR(1) lead-time errors (phi 0.9, sigma 0.12 m, seed 13), 10 members"
    )
    write_netcdf_archive(
        out / "ens_archive.nc", vals, issues=issues, leads_h=LEADS, ensemble=True, what=what
    )
    i = issues.get_loc(pd.Timestamp("2004-12-16 12:00", tz="UTC"))
    write_grib(
        out / "ens_latest.grib2",
        vals[i : i + 1],
        issues=issues[i : i + 1],
        leads_h=LEADS,
        site=SITE,
        members=10,
        what=what,
    )
    print(
        f"wrote {out / 'ens_archive.nc'} ({len(issues)} issues) and {out / 'ens_latest.grib2'} (1 issue)"
    )


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "."))
