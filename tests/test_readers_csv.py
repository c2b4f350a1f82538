"""CSV reader on hand-made edge cases: layouts, units and columns, errors (with line numbers), and
the fast (arrow) path against the pandas path.

Times (date and clock columns, time zones, issue times, duplicate times, unparseable times) are in
``tests/test_readers_csv_times.py``.
"""

from __future__ import annotations

import gzip

import numpy as np
import pandas as pd
import pytest
from helpers import read_one, utc, write_input
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.weather.errors import InputError
from wxops.weather.readers import read_file

# ---------------------------------------------------------------- layouts


@pytest.mark.parametrize("sep", [",", ";", "; ", "\t", "|", "  "])
@pytest.mark.parametrize("newline", ["\n", "\r\n"])
def test_delimiters_and_line_endings(tmp_path, sep, newline):
    text = (
        f"time{sep}hs{sep}tp\n2020-01-01 00:00{sep}1.5{sep}8.0\n2020-01-01 01:00{sep}1.25{sep}9.0\n"
        if sep.strip()
        else "time hs tp\n2020-01-01T00:00 1.5 8.0\n2020-01-01T01:00 1.25 9.0\n"
    )
    r = read_one(write_input(tmp_path, text, newline=newline))
    assert list(r.frame.columns) == ["hs", "tp"]
    assert (r.frame.index == utc("2020-01-01 00:00", "2020-01-01 01:00")).all()
    np.testing.assert_array_equal(r.frame["hs"], [1.5, 1.25])
    assert r.n_records == 2 and r.format == "csv"


def test_whitespace_file_with_date_and_clock_tokens(tmp_path):
    text = "time        Hs    Tp\n2020-01-01 00:00  1.5  8.0\n2020-01-01 03:00  2.0  9.0\n"
    r = read_one(write_input(tmp_path, text, "f.txt"))
    assert (r.frame.index == utc("2020-01-01 00:00", "2020-01-01 03:00")).all()
    np.testing.assert_array_equal(r.frame["tp"], [8, 9])
    assert r.ignored == []


def test_trailing_delimiter_on_data_lines(tmp_path):
    r = read_one(
        write_input(tmp_path, "time,hs,tp\n2020-01-01 00:00,1.5,8,\n2020-01-01 01:00,2,9,\n")
    )
    np.testing.assert_array_equal(r.frame["tp"], [8, 9])
    assert r.ignored == []


def test_decimal_comma_with_semicolons(tmp_path):
    r = read_one(write_input(tmp_path, "time;hs\n2020-01-01 00:00;1,5\n2020-01-01 01:00;2,25\n"))
    np.testing.assert_array_equal(r.frame["hs"], [1.5, 2.25])


def test_gzip(tmp_path):
    p = tmp_path / "f.csv.gz"
    p.write_bytes(gzip.compress(b"time,hs\r\n2020-01-01 00:00,1.5\r\n2020-01-01 01:00,2.0\r\n"))
    r = read_one(p)
    np.testing.assert_array_equal(r.frame["hs"], [1.5, 2.0])


@pytest.mark.parametrize("encoding", ["utf-8-sig", "utf-16", "latin-1"])
def test_encodings(tmp_path, encoding):
    p = tmp_path / "e.csv"
    p.write_bytes(
        "time;Hs (m);Dir (°)\r\n2020-01-01 00:00;1,5;270\r\n2020-01-01 01:00;2,0;360\r\n".encode(
            encoding
        )
    )
    r = read_one(p, mapping={"wave_dir": "Dir (°)"})
    np.testing.assert_array_equal(r.frame["hs"], [1.5, 2.0])
    np.testing.assert_array_equal(r.frame["wave_dir"], [270, 0])
    assert r.variables["wave_dir"] == {"source": "Dir (°)", "units": "°"}


def test_trailing_spaces_before_delimiter(tmp_path):
    r = read_one(
        write_input(
            tmp_path, "time ; hs ; tp \n2020-01-01 00:00 ; 1.5 ; 8 \n2020-01-01 01:00 ; 2.5 ; 9 \n"
        )
    )
    np.testing.assert_array_equal(r.frame["hs"], [1.5, 2.5])
    assert (r.frame.index == utc("2020-01-01 00:00", "2020-01-01 01:00")).all()


def test_corrupt_gzip(tmp_path):
    p = tmp_path / "f.csv.gz"
    p.write_bytes(gzip.compress(b"time,hs\n2020-01-01 00:00,1.5\n" * 50)[:30])
    with pytest.raises(InputError, match=r"f\.csv\.gz: corrupt or truncated gzip"):
        read_file(p)


def test_preamble_and_comments_and_position(tmp_path):
    text = (
        "Some model output\n LATITUDE: 54.5, LONGITUDE: -3.25\n\n# a comment\n"
        "time,Hs,Tp\n2020-01-01 00:00,1,5\n# mid comment\n\n2020-01-01 01:00,2,6\n2020-01-01 02:00,3,7\n"
    )
    r = read_one(write_input(tmp_path, text))
    np.testing.assert_array_equal(r.frame["hs"], [1, 2, 3])
    assert (r.lat, r.lon) == (54.5, -3.25)


# ---------------------------------------------------------------- units, mapping, directions


def test_units_from_headers_converted(tmp_path):
    text = (
        "time,Hs (cm),wind speed (knots),current speed [km/h],Tp(s),H_s (ft)\n"
        "2020-01-01 00:00,150,10,3.6,8,10\n2020-01-01 01:00,200,20,7.2,9,20\n"
    )
    r = read_one(write_input(tmp_path, text))
    np.testing.assert_allclose(r.frame["hs"], [1.5, 2.0])
    np.testing.assert_allclose(r.frame["wind_speed"], [5.14444, 10.28888])
    np.testing.assert_allclose(r.frame["current_speed"], [1.0, 2.0])
    assert r.variables["wind_speed"] == {"source": "wind speed (knots)", "units": "knots"}
    assert r.ignored == ["H_s (ft)"]  # hs already taken by the first Hs column
    r2 = read_one(write_input(tmp_path, text), mapping={"hs": "H_s (ft)"})
    np.testing.assert_allclose(r2.frame["hs"], [3.048, 6.096])


def test_unconvertible_units(tmp_path):
    p = write_input(tmp_path, "time,Hs (furlong)\n2020-01-01 00:00,1\n2020-01-01 01:00,2\n")
    with pytest.raises(
        InputError, match=r"f\.csv: column 'Hs \(furlong\)': cannot convert units 'furlong'"
    ):
        read_file(p)


def test_direction_360_becomes_0(tmp_path):
    r = read_one(
        write_input(tmp_path, "time,mwd,wdir\n2020-01-01 00:00,360,359.5\n2020-01-01 01:00,0,360\n")
    )
    np.testing.assert_array_equal(r.frame["wave_dir"], [0, 0])
    np.testing.assert_array_equal(r.frame["wind_dir"], [359.5, 0])


def test_u10_v10_to_speed_and_from_direction(tmp_path):
    # wind from the east blows west: u < 0, v = 0 -> FROM 90; from the north: v < 0 -> FROM 0;
    # u = 3, v = 4 blows towards the NE quadrant -> from 180 + atan(3/4) = 216.87 deg, speed 5
    text = (
        "time,u10,v10\n2020-01-01 00:00,-1,0\n2020-01-01 01:00,0,-2\n2020-01-01 02:00,3,4\n"
        "2020-01-01 03:00,0,0\n2020-01-01 04:00,1,0\n"
    )
    r = read_one(write_input(tmp_path, text))
    np.testing.assert_allclose(r.frame["wind_speed"], [1, 2, 5, 0, 1])
    np.testing.assert_allclose(
        r.frame["wind_dir"], [90, 0, 180 + np.degrees(np.arctan(3 / 4)), 0, 270]
    )
    assert r.variables["wind_dir"] == {"source": "u10,v10", "units": None}


def test_current_components_towards(tmp_path):
    text = "time,uo (cm/s),vo (cm/s)\n2020-01-01 00:00,100,0\n2020-01-01 01:00,0,-50\n"
    r = read_one(write_input(tmp_path, text))
    np.testing.assert_allclose(r.frame["current_speed"], [1.0, 0.5])
    np.testing.assert_allclose(r.frame["current_dir"], [90, 180])  # towards east, towards south


def test_direct_speed_wins_over_components(tmp_path):
    text = "time,u10,v10,wind_speed\n2020-01-01 00:00,-1,0,7\n2020-01-01 01:00,0,-2,8\n"
    r = read_one(write_input(tmp_path, text))
    np.testing.assert_allclose(r.frame["wind_speed"], [7, 8])
    np.testing.assert_allclose(r.frame["wind_dir"], [90, 0])


def test_mapping_by_normalised_name_and_extra_keys(tmp_path):
    text = "when,height (m),foo\n2020-01-01 00:00,1,2\n2020-01-01 01:00,3,4\n"
    r = read_one(write_input(tmp_path, text), mapping={"time": "when", "hs": "Height", "tp": "foo"})
    np.testing.assert_array_equal(r.frame["hs"], [1, 3])
    np.testing.assert_array_equal(r.frame["tp"], [2, 4])


def test_missing_markers(tmp_path):
    r = read_one(
        write_input(
            tmp_path,
            "time,hs,tp\n2020-01-01 00:00,,NaN\n2020-01-01 01:00,MM,9\n2020-01-01 02:00,NA,-\n",
        )
    )
    assert r.frame["hs"].isna().all() and r.frame["tp"].isna().sum() == 2


# ---------------------------------------------------------------- errors


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match=r"nope\.csv: no such file"):
        read_file(tmp_path / "nope.csv")


@pytest.mark.parametrize("content", [b"", b"\n\n  \r\n"])
def test_empty_file(tmp_path, content):
    p = tmp_path / "e.csv"
    p.write_bytes(content)
    with pytest.raises(InputError, match=r"e\.csv: empty file"):
        read_file(p)


def test_header_only(tmp_path):
    with pytest.raises(InputError, match=r"f\.csv: no data rows"):
        read_file(write_input(tmp_path, "time,hs\n"))


def test_binary_file(tmp_path):
    p = tmp_path / "x.bin"
    p.write_bytes(b"PK\x03\x04\x00\x00binary" * 10)
    with pytest.raises(InputError, match=r"x\.bin: unknown binary format"):
        read_file(p)


def test_no_time_column(tmp_path):
    with pytest.raises(
        InputError,
        match=r"f\.csv: no time column found \(.*; the header has 2 columns\); use --map time=COLUMN",
    ):
        read_file(write_input(tmp_path, "a,hs\n1,2\n3,4\n"))


def test_no_mapped_columns(tmp_path):
    with pytest.raises(
        InputError,
        match=r"f\.csv: no column maps to a known variable \(.*; the header has 3 columns\); "
        r"use --map canonical=column",
    ):
        read_file(
            write_input(tmp_path, "time,foo,bar\n2020-01-01 00:00,1,2\n2020-01-01 01:00,1,2\n")
        )


def test_mapping_unknown_column_and_variable(tmp_path):
    p = write_input(tmp_path, "time,hs\n2020-01-01 00:00,1\n2020-01-01 01:00,1\n")
    with pytest.raises(
        InputError, match=r"--map tp=period: no such column \(the header has 2 columns\)"
    ):
        read_file(p, mapping={"tp": "period"})
    with pytest.raises(InputError, match=r"--map height=hs: unknown variable 'height'"):
        read_file(p, mapping={"height": "hs"})


@pytest.mark.parametrize("sep", [",", " "])
def test_non_numeric_value(tmp_path, sep):
    text = f"# header comment\ntime{sep}hs{sep}tp\n" + "".join(
        f"2020-01-01T{h:02d}:00{sep}{'1.x' if h == 3 else '1.0'}{sep}5\n" for h in range(6)
    )
    with pytest.raises(
        InputError, match=r"f\.csv: line 6: column 'hs': not a number \(3 characters\)"
    ):
        read_file(write_input(tmp_path, text))


def test_non_numeric_in_ignored_column_is_fine(tmp_path):
    r = read_one(
        write_input(tmp_path, "time,hs,station\n2020-01-01 00:00,1,A\n2020-01-01 01:00,2,B\n")
    )
    assert r.ignored == ["station"]


@pytest.mark.parametrize(
    "tail", ["2020-01-01 02:00,1", "2020-01-01 02:0", "2020-01-01 02:00,", "2020-01-01 02:00,1\n"]
)
def test_truncated_last_line(tmp_path, tail):
    text = "time,hs,tp\n2020-01-01 00:00,1,5\n2020-01-01 01:00,1,5\n" + tail
    if not tail.endswith("\n"):
        with pytest.raises(
            InputError,
            match=r"f\.csv: line 4: the last line has no line end, so it may be cut short",
        ):
            read_file(write_input(tmp_path, text))
        text += "\n"
    with pytest.raises(InputError, match=r"f\.csv: line 4: truncated last line \(\d of 3 fields"):
        read_file(write_input(tmp_path, text))


def test_no_final_newline_is_refused_unless_fixed_width(tmp_path):
    # a file cut inside its last number keeps its field count: "1,6" may have been "1,65"
    with pytest.raises(InputError, match=r"line 3: the last line has no line end"):
        read_file(write_input(tmp_path, "time,hs,tp\n2020-01-01 00:00,1,5\n2020-01-01 01:00,1,6"))
    # fixed width (NORA10 ends so): a last line as long as the one before, fields in the same columns
    fixed = "YEAR  M  D  H   HS   TP\n2000  1  1  0  1.5 10.0\n2000  1  1  3  1.6  9.5"
    np.testing.assert_array_equal(read_one(write_input(tmp_path, fixed)).frame["tp"], [10.0, 9.5])
    with pytest.raises(InputError, match=r"line 3: the last line has no line end"):
        read_file(write_input(tmp_path, fixed[:-1]))


@pytest.mark.parametrize("bad,n", [("2020-01-01 02:00,1,7", 3), ("2020-01-01 02:00", 1)])
@pytest.mark.parametrize("comment", ["", "# a comment forces the pandas path\n"])
def test_wrong_field_count_in_a_line(tmp_path, bad, n, comment):
    text = f"time,hs\n2020-01-01 00:00,1\n2020-01-01 01:00,1\n{bad}\n2020-01-01 03:00,1\n{comment}"
    with pytest.raises(InputError, match=rf"f\.csv: line 4: {n} fields, the header has 2"):
        read_file(write_input(tmp_path, text))


def test_wrong_field_count_whitespace(tmp_path):
    text = "YEAR M D H HS TP\n2001 1 1 0 1.0 5\n\n2001 1 1 3 1.0\n2001 1 1 6 1.0 5\n"
    with pytest.raises(InputError, match=r"f\.txt: line 4: 5 fields, the header has 6"):
        read_file(write_input(tmp_path, text, "f.txt"))


def test_no_header(tmp_path):
    with pytest.raises(InputError, match=r"f\.csv: line 1: no header line"):
        read_file(write_input(tmp_path, "2020-01-01 00:00,1\n2020-01-01 01:00,2\n"))


# ---------------------------------------------------------------- fast path == pandas path


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(0, 20, allow_nan=False), st.one_of(st.none(), st.floats(0, 360))),
        min_size=1,
        max_size=40,
    ),
    st.sampled_from([",", ";", "\t"]),
    st.sampled_from(["%Y-%m-%d %H:%M:%S", "%Y-%m-%dT%H:%M", "%Y-%m-%d-%H"]),
)
def test_fast_path_equals_pandas_path(tmp_path_factory, rows, sep, fmt):
    d = tmp_path_factory.mktemp("fp")
    times = pd.date_range("1999-12-31 20:00", periods=len(rows), freq="7h")
    lines = [
        f"{t.strftime(fmt)}{sep}{a!r}{sep}{'' if b is None else repr(b)}"
        for t, (a, b) in zip(times, rows)
    ]
    header = f"time{sep}hs{sep}mwd"
    kw = {"time_format": fmt} if fmt == "%Y-%m-%d-%H" else {}
    fast = read_one(write_input(d, "\n".join([header, *lines]) + "\n", "a.csv"), **kw).frame
    slow = read_one(
        write_input(
            d,
            "\n".join([header, *lines, "# trailing comment disables the arrow path"]) + "\n",
            "b.csv",
        ),
        **kw,
    ).frame
    pd.testing.assert_frame_equal(fast, slow)
    np.testing.assert_array_equal(fast["hs"], [a for a, _ in rows])
    expect = np.array([np.nan if b is None else (0.0 if b == 360 else b) for _, b in rows])
    np.testing.assert_array_equal(fast["wave_dir"], expect)
    assert (fast.index == times.tz_localize("UTC")).all()


def test_plain_csv_takes_the_arrow_path(tmp_path, monkeypatch):
    """Smoke test of the fast kernel: a plain 50k-row CSV never touches the pandas parser or pandas time parsing."""
    import wxops.weather.readers.csv_reader as cr

    def boom(*a, **k):
        raise AssertionError("slow path used")

    monkeypatch.setattr(cr, "_parse", boom)
    monkeypatch.setattr(cr, "parse_times", boom)
    n = 50_000
    t = pd.date_range("1990-01-01", periods=n, freq="h")
    hs = np.round(np.random.default_rng(0).gamma(2, 0.7, n), 3)
    pd.DataFrame({"time": t.strftime("%Y-%m-%d %H:%M:%S"), "hs": hs}).to_csv(
        tmp_path / "big.csv", index=False
    )
    r = read_one(tmp_path / "big.csv")
    np.testing.assert_array_equal(r.frame["hs"].to_numpy(), hs)
    assert (r.frame.index == t.tz_localize("UTC")).all()
