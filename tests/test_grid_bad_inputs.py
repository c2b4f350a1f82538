"""``wxops grid add`` refuses impossible files (issue 23): a NetCDF cut in half, latitudes of
100..200, repeated or backward times; each with the file, the variable and why, one error line,
and no grid registered.

The files are the real ERA-Interim excerpt (``tests/data/era_interim_excerpt.nc``, NetCDF-3) and
the bundled month (``data/erai_test.nc``) as they are, cut, or with one coordinate changed; the
oracle is the change made (which time, how many points) and the registry left empty.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

from wxops.cli import cli

ROOT = Path(__file__).resolve().parents[1]
EXCERPT = ROOT / "tests" / "data" / "era_interim_excerpt.nc"
MONTH = ROOT / "data" / "erai_test.nc"


def _changed(tmp: Path, name: str, change, fmt: str = "NETCDF3_64BIT") -> Path:
    with xr.open_dataset(EXCERPT) as src:
        ds = change(src.load())
    p = tmp / name
    ds.to_netcdf(p, format=fmt)
    return p


def _times(ds: xr.Dataset, order: list[int]) -> xr.Dataset:
    return ds.assign_coords(time=ds["time"].values[order])


def cases(tmp: Path) -> list[tuple[str, list[Path], str]]:
    """(id, files, pattern of the one error line after 'error: ')."""
    data = MONTH.read_bytes()
    out = []
    for k, frac in enumerate((0.5, 0.9, 0.999)):
        p = tmp / f"cut{k}.nc"
        p.write_bytes(data[: int(len(data) * frac)])
        out.append((f"cut-nc3-{k}", [p], rf"{re.escape(str(p))}: truncated or corrupt NetCDF-3"))
    nc4 = _changed(tmp, "nc4.nc", lambda d: d, fmt="NETCDF4")
    b = nc4.read_bytes()
    half4 = tmp / "half4.nc"
    half4.write_bytes(b[: len(b) // 2])
    out.append(("cut-nc4", [half4], r"half4\.nc: unreadable NetCDF file: truncated or corrupt"))
    # the second of two files cut: the message names that file
    out.append(("cut-second-file", [EXCERPT, tmp / "cut0.nc"], r"cut0\.nc: truncated or corrupt"))
    for k, (lat, n_out) in enumerate(
        ((np.linspace(100, 200, 4), 16), (np.array([44.5, 43.75, 43.0, 91.0]), 4))
    ):
        p = _changed(tmp, f"lat{k}.nc", lambda d, lat=lat: d.assign_coords(latitude=lat))
        out.append(
            (
                f"latitude-{k}",
                [p],
                rf"variable 'latitude': latitudes outside \[-90, 90\] deg at {n_out} of 16 grid "
                r"points",
            )
        )
    p = _changed(tmp, "lon.nc", lambda d: d.assign_coords(longitude=[-5.0, -4.25, 400.0, 401.0]))
    out.append(("longitude", [p], r"longitudes outside \[-180, 360\] deg at 8 of 16 grid points"))
    for k, (order, pat) in enumerate(
        (
            ([0, 1, 2, 3, 4, 4, 6, 7, 8, 9], r"time #6 \(2018-09-05T00:00Z\) repeats time #5"),
            ([0, 1, 2, 3, 4, 6, 5, 7, 8, 9], r"time #7 \(2018-09-06T00:00Z\) goes back before"),
            ([0, 0, 0, 0, 0, 0, 0, 0, 0, 0], r"time #2 .* repeats time #1 .*; 9 such step"),
            ([9, 8, 7, 6, 5, 4, 3, 2, 1, 0], r"time #2 .* goes back before time #1 .*; 9 such"),
        )
    ):
        p = _changed(tmp, f"t{k}.nc", lambda d, o=order: _times(d, o))
        out.append((f"times-{k}", [p], rf"variable 'time': {pat}"))
    # the same file twice: the files overlap in time
    out.append(
        (
            "same-file-twice",
            [EXCERPT, EXCERPT],
            r"cannot combine the files into one grid along time",
        )
    )
    return out


@pytest.fixture(scope="module")
def db(tmp_path_factory) -> str:
    return str(tmp_path_factory.mktemp("g") / "s.duckdb")


def _refused(db, tmp_path, every: int) -> None:
    failures = []
    for case_id, files, pattern in cases(tmp_path)[::every]:
        r = CliRunner().invoke(cli, ["--db", db, "grid", "add", case_id, *map(str, files)])
        err = r.stderr
        ok = (
            r.exit_code == 1
            and err.count("\n") == 1
            and err.startswith("error: ")
            and re.search(pattern, err)
            and "Traceback" not in r.output
        )
        if not ok:
            failures.append(f"{case_id}: exit {r.exit_code}: {err.strip()[:300]}")
    assert not failures, "\n".join(failures)
    r = CliRunner().invoke(cli, ["--db", db, "grid", "list", "--format", "json"])
    assert r.exit_code == 0 and r.stdout.strip() in ("[]", ""), r.output


def test_grid_add_refuses_impossible_files(db, tmp_path):
    _refused(db, tmp_path, every=3)  # every third case; the slow tier takes them all


@pytest.mark.slow
def test_grid_add_refuses_every_impossible_file(db, tmp_path):
    _refused(db, tmp_path, every=1)


def test_the_real_files_still_register(tmp_path):
    db = str(tmp_path / "s.duckdb")
    r = CliRunner().invoke(cli, ["--db", db, "grid", "add", "e", str(EXCERPT)])
    assert r.exit_code == 0, r.output
