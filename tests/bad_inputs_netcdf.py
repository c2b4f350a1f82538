"""The NetCDF cases of the bad-input corpus (``tests/test_bad_inputs.py``), written with xarray."""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import xarray as xr
from bad_inputs_corpus import NC, Case


def nc_bytes(tmp: Path, ds: xr.Dataset, **kw) -> bytes:
    p = tmp / "x.nc"
    ds.to_netcdf(p, **kw)
    data = p.read_bytes()
    p.unlink()
    return data


def netcdf_cases(tmp: Path) -> list[Case]:
    t = np.arange(10.0)
    hs = ("time", np.linspace(1, 2, 10))

    def point(time_attrs, values=t):
        return nc_bytes(tmp, xr.Dataset({"hs": hs}, coords={"time": ("time", values, time_attrs)}))

    tt = t.copy()
    tt[3] = np.nan
    out = [
        Case(
            "nc-no-units", "t.nc", point({}), r"variable 'time' holds numbers without CF time units"
        ),
        Case(
            "nc-days-no-since",
            "t.nc",
            point({"units": "days"}),
            r"variable 'time' holds numbers without CF time units",
        ),
        Case(
            "nc-nan-time",
            "t.nc",
            point({"units": "hours since 2000-01-01"}, tt),
            r"time #4: missing time",
        ),
        Case(
            "nc-year-3000",
            "t.nc",
            point({"units": "days since 3000-01-01"}),
            r"years 3000..3000 outside what the store holds",
        ),
        Case(
            "nc-subsecond",
            "t.nc",
            point({"units": "seconds since 2000-01-01"}, t * 1e-7),
            r"distinct times fall on the same second",
        ),
        Case(
            "nc-no-time",
            "t.nc",
            nc_bytes(tmp, xr.Dataset({"hs": ("x", np.ones(3))})),
            r"no time coordinate found",
        ),
        Case(
            "nc-no-variable",
            "t.nc",
            nc_bytes(
                tmp,
                xr.Dataset(
                    {"foo": hs}, coords={"time": ("time", t, {"units": "days since 2000-01-01"})}
                ),
            ),
            r"no variable maps to a known variable; variables: foo",
        ),
        Case("nc-grid-needs-point", "g.nc", NC, r"a grid of 16 points .*give --lat and --lon"),
        Case("nc-cut-half", "g.nc", NC[: len(NC) // 2], r"truncated or corrupt NetCDF-3 file"),
        Case("nc-cut-end", "g.nc", NC[:-100], r"truncated or corrupt NetCDF-3 file"),
        Case(
            "nc-not-netcdf",
            "t.nc",
            b"time,hs\n2000-01-01,1\n",
            r"not a NetCDF file \(no NetCDF signature\) although named \.nc",
        ),
        Case("nc-empty", "t.nc", b"", r"empty file"),
        Case(
            "nc-gzipped", "t.txt", gzip.compress(NC), r"gzip-compressed NetCDF: decompress it first"
        ),
        Case(
            "nc-far-point",
            "g.nc",
            NC,
            r"--lat: '95' must be a number in \[-90, 90\] deg",
            ["--lat", "95", "--lon", "0"],
        ),
    ]
    for cal in ("360_day", "julian", "all_leap", "366_day"):
        out.append(
            Case(
                f"nc-calendar-{cal}",
                "t.nc",
                point({"units": "days since 2000-01-01", "calendar": cal}),
                rf"calendar '({cal}|all_leap)' has dates that are not real dates",
            )
        )
    ens = xr.Dataset(
        {"hs": (("time", "member", "latitude", "longitude"), np.ones((3, 2, 2, 2)))},
        coords={
            "time": ("time", t[:3], {"units": "days since 2000-01-01"}),
            "latitude": [60.0, 61.0],
            "longitude": [0.0, 1.0],
        },
    )
    out.append(
        Case(
            "nc-ensemble",
            "e.nc",
            nc_bytes(tmp, ens),
            r"dimension member \(2\) is neither time",
            ["--lat", "60", "--lon", "0"],
        )
    )
    return out
