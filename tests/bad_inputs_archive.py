"""Bad forecast archives and GRIB files for the corpus of ``tests/test_bad_inputs.py`` (issue 23).

The archives carry a REAL series: NDBC 44007 Hs (``tests/data/ndbc44007_A_head.txt``), one issue
per 6 h, leads 0..12 h, the values the real ones at the valid times (+ 0.1 m per member), then
broken one way each (a kind of fault per case). The GRIB cases cut or damage the real NWS
message ``data/ds.waveh.5.grib``. Every case is a new surface: all run in the default tier.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr
from bad_inputs_corpus import CSV, Case
from bad_inputs_netcdf import nc_bytes

GRIB = Path(__file__).resolve().parents[1] / "data" / "ds.waveh.5.grib"
FC = ["--kind", "forecast"]


def real_hs() -> np.ndarray:
    """The real Hs column of the NDBC 44007 excerpt [m] (300 hourly values)."""
    rows = CSV.decode().splitlines()[1:]
    return np.array([float(r.split(";")[1]) for r in rows])


def archive(
    *,
    n_issues: int = 4,
    n_members: int | None = 3,
    n_leads: int = 13,
    grid: tuple[np.ndarray, np.ndarray] | None = None,
) -> xr.Dataset:
    """A forecast archive of the real series: issues every 6 h, hourly leads, members + 0.1 m."""
    hs = real_hs()
    vals = np.stack([hs[6 * i : 6 * i + n_leads] for i in range(n_issues)])  # (issues, leads)
    m = n_members or 1
    vals = vals[:, None, :] + 0.1 * np.arange(m)[None, :, None]
    dims: tuple[str, ...] = ("forecast_reference_time", "number", "step")
    data = vals if n_members else vals[:, 0, :]
    if not n_members:
        dims = ("forecast_reference_time", "step")
    coords: dict = {
        "forecast_reference_time": pd.date_range("1996-01-01", periods=n_issues, freq="6h"),
        "step": ("step", np.arange(n_leads, dtype=float), {"units": "hours"}),
    }
    if n_members:
        coords["number"] = np.arange(n_members)
    if grid is not None:
        lat, lon = grid
        data = np.broadcast_to(data[..., None, None], (*data.shape, lat.size, lon.size)).copy()
        dims = (*dims, "latitude", "longitude")
        coords["latitude"], coords["longitude"] = lat, lon
    return xr.Dataset({"swh": (dims, data, {"units": "m"})}, coords=coords)


def _with_issue(ds: xr.Dataset, values, attrs: dict) -> xr.Dataset:
    return ds.assign_coords(forecast_reference_time=("forecast_reference_time", values, attrs))


def archive_cases(tmp: Path) -> list[Case]:
    ds = archive()
    n = ds.sizes["forecast_reference_time"]
    out = []

    def add(id_: str, d: xr.Dataset, pattern: str, args: list[str] | None = None) -> None:
        out.append(Case(id_, "fc.nc", nc_bytes(tmp, d), pattern, [*FC, *(args or [])]))

    # issue times without CF units: never 1970-01-01
    for k, attrs in enumerate(({}, {"units": "hours"}, {"units": "days"})):
        add(
            f"arch-issue-no-units-{k}",
            _with_issue(ds, np.arange(n, dtype=float) * 6, attrs),
            r"variable 'forecast_reference_time' holds numbers without CF time units",
        )
    add(
        "arch-issue-int-no-units",
        _with_issue(ds, np.arange(n, dtype=np.int64), {}),
        r"variable 'forecast_reference_time' holds numbers without CF time units",
    )
    nat = np.arange(n, dtype=float) * 6
    nat[2] = np.nan
    add(
        "arch-issue-missing",
        _with_issue(ds, nat, {"units": "hours since 1996-01-01"}),
        r"variable 'forecast_reference_time': issue time #3 is missing",
    )
    add(
        "arch-issue-calendar",
        _with_issue(
            ds, np.arange(n, dtype=float), {"units": "days since 1996-01-01", "calendar": "360_day"}
        ),
        r"calendar '360_day' has dates that are not real dates",
    )
    # the same issue twice (and the same member twice): a conflict, never a silent drop
    t = pd.DatetimeIndex(ds["forecast_reference_time"].values)
    for k, dup in enumerate(([0, 0, 2, 3], [0, 1, 2, 1], [3, 3, 3, 3])):
        add(
            f"arch-dup-issue-{k}",
            ds.assign_coords(forecast_reference_time=t[dup]),
            r"variable 'forecast_reference_time': issue time \S+ appears \d times",
        )
    for k, members in enumerate(([0, 1, 1], [2, 2, 2], [0, 0, 1])):
        add(
            f"arch-dup-member-{k}",
            ds.assign_coords(number=members),
            r"variable 'number': member number \d appears \d times",
        )
    add(
        "arch-member-fraction",
        ds.assign_coords(number=[0.0, 1.5, 2.0]),
        r"variable 'number': member #2 is not a whole number",
    )
    # a deterministic archive with a repeated issue (no member dimension)
    det = archive(n_members=None)
    add(
        "arch-dup-issue-deterministic",
        det.assign_coords(forecast_reference_time=t[[0, 1, 1, 3]]),
        r"issue time 1996-01-01T06:00:00\+00:00 appears 2 times \(issues #2 and #3",
    )
    # lead times that are missing
    lead = np.arange(13, dtype=float)
    lead[4] = np.nan
    add(
        "arch-lead-missing",
        ds.assign_coords(step=("step", lead, {"units": "hours"})),
        r"lead time 'step': lead #5 is missing",
    )
    # positions that are not positions
    lat, lon = np.array([43.0, 43.5]), np.array([-70.5, -70.0])
    for k, (la, lo, what) in enumerate(
        (
            (np.array([100.0, 150.0]), lon, "latitude"),
            (np.array([-95.0, 43.0]), lon, "latitude"),
            (lat, np.array([400.0, 401.0]), "longitude"),
            (lat, np.array([-190.0, -70.0]), "longitude"),
        )
    ):
        add(
            f"arch-{what}-out-{k}",
            archive(grid=(la, lo)),
            rf"variable '{what}': {what}s outside \[-?\d+, \d+\] deg at \d of \d+ grid points",
            ["--lat", "43", "--lon", "-70"],
        )
    # a point-file archive whose scalar position is 100 N
    add(
        "arch-point-latitude-100",
        ds.assign_coords(latitude=100.0, longitude=-70.0).expand_dims(["latitude", "longitude"]),
        r"variable 'latitude': latitudes outside \[-90, 90\] deg at 1 of 1 grid points",
    )
    # the nearest sea point far from the request (a request off the grid)
    for k, (qlat, qlon) in enumerate(((-40.0, 110.0), (45.0, -70.0), (43.0, -60.0))):
        add(
            f"arch-far-point-{k}",
            archive(grid=(lat, lon)),
            r"the nearest sea point \(lat 4\d\.\d+, lon -70\.\d+\) is [\d,]+\.\d km from the "
            r"requested .* over the maximum distance of [\d.]+ km \(one grid cell's diagonal",
            ["--lat", str(qlat), "--lon", str(qlon)],
        )
    add(
        "arch-far-point-option",
        archive(grid=(lat, lon)),
        r"is 2\d\.\d km from the requested lat 43\.2, lon -70\.5, over the maximum distance of "
        r"5\.0 km \(--max-distance-km\)",
        ["--lat", "43.2", "--lon", "-70.5", "--max-distance-km", "5"],
    )
    # an ensemble issue one member of which has no value at the point
    inc = ds.copy(deep=True)
    inc["swh"][1, 2, :] = np.nan
    add("arch-incomplete-ensemble", inc, r"member 2 has no value at the point .* incomplete")
    # --issued would relabel the file's own issue times (every series but one lost)
    add(
        "arch-issued-relabel",
        ds,
        r"the file states its own issue time \(1996-01-01T06:00Z\) and --issued gives "
        r"1996-01-01T00:00Z: leave --issued out",
        ["--issued", "1996-01-01T00:00Z"],
    )
    # more series than the limit (a small file: 5,001 issues x 1 member x 1 lead)
    big = archive(n_issues=2, n_members=None, n_leads=1)
    many = xr.Dataset(
        {"swh": (("forecast_reference_time", "step"), np.ones((5001, 1)), {"units": "m"})},
        coords={
            "forecast_reference_time": pd.date_range("1996-01-01", periods=5001, freq="6h"),
            "step": big["step"],
        },
    )
    add(
        "arch-too-many-series",
        many,
        r"5001 issues x 1 members = 5001 forecast series, over the limit of 5000 series",
    )
    # a shared valid-time axis whose times are numbers without units
    valid = xr.Dataset(
        {
            "swh": (
                ("forecast_reference_time", "time"),
                np.ones((2, 5)),
                {"units": "m"},
            )
        },
        coords={
            "forecast_reference_time": pd.date_range("1996-01-01", periods=2, freq="6h"),
            "time": ("time", np.arange(5.0)),
        },
    )
    add("arch-valid-no-units", valid, r"variable 'time' holds numbers without CF time units")
    return out


def grib_cases() -> list[Case]:
    data = GRIB.read_bytes()
    at = ["--lat", "40", "--lon", "-70", *FC]
    out = []
    for k, cut in enumerate((8, 20, 100, 5000, 125_000, len(data) - 10)):
        out.append(
            Case(
                f"grib-cut-{k}",
                "cut.grib2",
                data[:cut],
                r"GRIB message 1 \(at byte 0\) is cut short: .*the file is truncated",
                at,
            )
        )
    out.append(
        Case(
            "grib-second-message-cut",
            "two.grib2",
            data + data[:3000],
            r"GRIB message 2 \(at byte 251640\) is cut short",
            at,
        )
    )
    out.append(
        Case(
            "grib-section-zeroed",
            "flip.grib2",
            data[:100] + bytes(200) + data[300:],
            r"GRIB message 1 \(at byte 0\) is damaged: the section at byte \d+ states number 0 .*"
            r"; the file is corrupt",
            at,
        )
    )
    # the same message twice (the same field, maybe other values): a conflict, not the first kept
    out.append(
        Case(
            "grib-message-twice",
            "twice.grib2",
            data + data,
            r"2 GRIB messages but only 1 distinct fields .*1 message\(s\) repeat another's keys",
            at,
        )
    )
    end = int.from_bytes(data[8:16], "big")
    out.append(
        Case(
            "grib-no-end-marker",
            "end.grib2",
            data[: end - 4] + b"xxxx" + data[end:],
            r"GRIB message 1 \(at byte 0\) is damaged: it does not end with '7777'",
            at,
        )
    )
    out.append(
        Case(
            "grib-edition-3",
            "ed.grib2",
            data[:7] + b"\x03" + data[8:],
            r"GRIB message 1 \(at byte 0\) states edition 3: 1 or 2 expected",
            at,
        )
    )
    return out
