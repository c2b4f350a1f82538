"""The readers registry (issue 11) and the option names of ingest (--input-format, --format, --max-gap-h)."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
from click.testing import CliRunner

from wxops.cli import cli
from wxops.weather.errors import InputError
from wxops.weather.readers import (
    READERS,
    Reader,
    ReadResult,
    detect_format,
    input_formats,
    read_file,
    register_reader,
)
from wxops.weather.readers.common import check_time_range, round_times, tzinfo_of
from wxops.weather.variables import unit_factor

DATA = Path(__file__).parent / "data"


@pytest.fixture
def toy_format():
    """A binary format registered for one test (as the forecast work registers GRIB)."""

    def read(path, data, options):
        assert data is None  # binary readers open the file themselves
        t = pd.date_range("2000-01-01", periods=3, freq="h", tz="UTC", name="time")
        yield ReadResult(
            frame=pd.DataFrame({"hs": [1.0, 2.0, 3.0]}, index=t),
            variables={"hs": {"source": "x"}},
            format="toy",
            source=str(path),
        )

    register_reader(
        Reader(
            "toy",
            lambda path, head: head[:4] == b"TOY!",
            read,
            binary=True,
            suffixes=(".toy",),
            label="TOY",
        )
    )
    yield
    del READERS["toy"]


def test_registry_order_and_a_new_binary_format(tmp_path, toy_format):
    assert list(READERS)[-1] == "csv" and READERS["netcdf"].binary and not READERS["ndbc"].binary
    assert input_formats()[0] == "auto" and "toy" in input_formats()
    p = tmp_path / "a.bin"
    p.write_bytes(b"TOY!" + b"\x00" * 10)
    assert detect_format(p) == "toy"
    [r] = read_file(p)
    assert r.format == "toy" and r.frame["hs"].tolist() == [1.0, 2.0, 3.0]
    fake = tmp_path / "b.toy"
    fake.write_text("time,hs\n")
    with pytest.raises(
        InputError, match=r"b\.toy: not a TOY file \(no TOY signature\) although named \.toy"
    ):
        read_file(fake)
    with pytest.raises(
        InputError, match=r"a\.bin: is a TOY file, not csv: use --input-format toy or auto"
    ):
        read_file(p, format="csv")


def test_an_unforeseen_reader_exception_names_the_file(tmp_path, monkeypatch):
    def broken(path, data, options):
        raise KeyError("boom")
        yield  # pragma: no cover

    monkeypatch.setitem(READERS, "csv", Reader("csv", lambda p, h: True, broken))
    p = tmp_path / "x.csv"
    p.write_text("time,hs\n2000-01-01,1\n")
    with pytest.raises(
        InputError,
        match=r"x\.csv: cannot read this file \(KeyError from the builtins library\); "
        r"run with --debug",
    ) as e:
        read_file(p)
    assert isinstance(e.value.__cause__, KeyError)


def test_boundary_helpers_against_hand_values():
    assert tzinfo_of("f", "+14:00").utcoffset(None) == pd.Timedelta(hours=14)
    assert tzinfo_of("f", "-12:00").utcoffset(None) == pd.Timedelta(hours=-12)
    for bad in ("+25:00", "+14:01", "-12:30", "+05:60"):
        with pytest.raises(InputError, match="out of range"):
            tzinfo_of("f", bad)
    with pytest.raises(InputError, match="missing time"):
        check_time_range("f", pd.DatetimeIndex(["2000-01-01", None]))
    with pytest.raises(InputError, match="time #2: year 2262 outside"):
        check_time_range("f", pd.DatetimeIndex(["2000-01-01", "2262-01-01"]).as_unit("s"))
    t = pd.DatetimeIndex(["2000-01-01 00:00:00.4", "2000-01-01 00:00:01.6"])
    assert round_times("f", t).tolist() == [
        pd.Timestamp("2000-01-01"),
        pd.Timestamp("2000-01-01 00:00:02"),
    ]
    with pytest.raises(InputError, match="time #2: distinct times fall on the same second"):
        round_times("f", pd.DatetimeIndex(["2000-01-01 00:00:00.1", "2000-01-01 00:00:00.3"]))
    assert unit_factor("hs", "mm") == 0.001 and unit_factor("wind_speed", "m / s") == 1.0
    with pytest.raises(KeyError):
        unit_factor("hs", "m m")


def test_ingest_option_names(tmp_path):
    db = str(tmp_path / "s.duckdb")
    src = str(DATA / "ndbc46097_head.txt")
    runner = CliRunner()
    r = runner.invoke(cli, ["--db", db, "ingest", src, "--site", "b", "--format", "ndbc"])
    assert r.exit_code == 2 and "'ndbc' is an input format: use --input-format ndbc" in r.stderr
    ndbc = [
        "--db",
        db,
        "ingest",
        src,
        "--site",
        "b",
        "--input-format",
        "ndbc",
        "--kind",
        "measured",
    ]
    r = runner.invoke(cli, [*ndbc, "--format", "json"])
    assert r.exit_code == 0 and json.loads(r.stdout)[0]["records"] == 200
    r = runner.invoke(cli, [*ndbc, "--report", "csv"])
    assert (
        r.exit_code == 0 and r.stdout.startswith("file,site,dataset") and ",unchanged," in r.stdout
    )
    # the old name stays as a hidden alias
    r = runner.invoke(
        cli,
        [
            "--db",
            db,
            "windows",
            "b",
            "--hs",
            "2",
            "--durations",
            "1",
            "--max-gap",
            "1",
            "--format",
            "json",
        ],
    )
    assert r.exit_code == 0, r.output
    help_text = runner.invoke(cli, ["windows", "--help"]).stdout
    assert (
        "--max-gap-h" in help_text
        and "--max-gap," not in help_text
        and "--max-gap " not in help_text
    )


def test_a_start_that_is_not_a_time_is_one_line(tmp_path):
    db = str(tmp_path / "s.duckdb")
    runner = CliRunner()
    runner.invoke(
        cli,
        [
            "--db",
            db,
            "ingest",
            str(DATA / "ndbc46097_head.txt"),
            "--site",
            "b",
            "--kind",
            "measured",
        ],
    )
    for cmd in (
        ["export", "b", "--to", str(tmp_path / "x.csv")],
        ["windows", "b", "--hs", "2", "--durations", "1"],
    ):
        r = runner.invoke(cli, ["--db", db, *cmd, "--start", "garbage"])
        assert r.exit_code == 1 and r.stderr == (
            "error: --start: must be an ISO 8601 time such as 2020-01-31 or 2020-01-31T06:00Z, "
            "between 1677-09-22 and 2262-04-11 (got 'garbage')\n"
        ), r.output
