"""CSV reader, times: date and clock columns, time formats, time zones and offsets, issue times,
duplicate times, and times that cannot be parsed (with line numbers).

Layouts, units, the other errors and the fast path are in ``tests/test_readers_csv.py``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from helpers import read_one, utc, write_input

from wxops.weather.errors import InputError
from wxops.weather.readers import read_file

# ---------------------------------------------------------------- date and time columns


def test_split_date_columns_year_m_d_h(tmp_path):
    text = "YEAR  M  D  H   HS   TP\n2001  2 28 21  1.0  5.0\n2001  3  1  0  2.0  6.0\n"
    r = read_one(write_input(tmp_path, text, "f.txt"))
    assert (r.frame.index == utc("2001-02-28 21:00", "2001-03-01 00:00")).all()
    assert "YEAR" not in r.ignored and r.ignored == []


def test_split_date_columns_yy_mm_dd_hh_mm_two_digit_years(tmp_path):
    text = "YY,MM,DD,hh,mm,WVHT\n98,12,31,23,30,1.0\n99,01,01,00,30,2.0\n05,06,07,08,09,3.0\n"
    r = read_one(write_input(tmp_path, text))
    assert (r.frame.index == utc("1998-12-31 23:30", "1999-01-01 00:30", "2005-06-07 08:09")).all()


def test_invalid_split_date(tmp_path):
    p = write_input(tmp_path, "YEAR M D H HS\n2001 1 1 0 1.0\n2001 2 30 0 1.0\n2001 3 1 0 1.0\n")
    with pytest.raises(
        InputError, match=r"f\.csv: line 3: invalid date/time \(YEAR=2001 M=2 D=30 H=0\)"
    ):
        read_file(p)


def test_header_implies_time_format(tmp_path):
    r = read_one(
        write_input(
            tmp_path, "time (YYYY-MM-DD-HH); hs (m)\n1996-01-01-00; 1.0\n1996-01-01-23; 2.0\n"
        )
    )
    assert (r.frame.index == utc("1996-01-01 00:00", "1996-01-01 23:00")).all()


def test_explicit_time_format(tmp_path):
    p = write_input(tmp_path, "date,hs\n31.12.2020 23:00,1\n01.01.2021 00:00,2\n")
    r = read_one(p, time_format="%d.%m.%Y %H:%M")
    assert (r.frame.index == utc("2020-12-31 23:00", "2021-01-01 00:00")).all()


def test_unnamed_first_column_times(tmp_path):
    r = read_one(write_input(tmp_path, ",hs\n2020-01-01 00:00:00,1\n2020-01-01 03:00:00,2\n"))
    assert (r.frame.index == utc("2020-01-01 00:00", "2020-01-01 03:00")).all()


def test_separate_date_and_clock_columns(tmp_path):
    r = read_one(write_input(tmp_path, "Date,Time,Hs\n2020-01-31,23:00,1\n2020-02-01,00:30,2\n"))
    assert (r.frame.index == utc("2020-01-31 23:00", "2020-02-01 00:30")).all()
    assert r.ignored == []
    with pytest.raises(
        InputError, match=r"line 3: column 'Date Time': cannot parse the time \(16 characters"
    ):
        read_file(write_input(tmp_path, "Date,Time,Hs\n2020-01-31,23:00,1\n2020-02-31,00:30,2\n"))


# ---------------------------------------------------------------- time zones


@pytest.mark.parametrize(
    "label,first",
    [
        ("UTC", "2020-07-01 00:00"),
        ("UTC+02:00", "2020-06-30 22:00"),
        ("Europe/Oslo", "2020-06-30 22:00"),
    ],
)
def test_time_zone_in_header(tmp_path, label, first):
    r = read_one(
        write_input(tmp_path, f"time ({label}),hs\n2020-07-01 00:00,1\n2020-07-01 01:00,2\n")
    )
    assert r.frame.index[0] == pd.Timestamp(first, tz="UTC")


def test_offsets_in_strings_converted_to_utc(tmp_path):
    text = "time,hs\n2020-03-29 00:30+01:00,1\n2020-03-29 03:30+02:00,2\n2020-03-29 02:00Z,3\n"
    r = read_one(write_input(tmp_path, text))
    np.testing.assert_array_equal(r.frame["hs"], [1, 2, 3])
    assert (r.frame.index == utc("2020-03-28 23:30", "2020-03-29 01:30", "2020-03-29 02:00")).all()


def test_offsets_fast_path(tmp_path):
    r = read_one(
        write_input(tmp_path, "time,hs\n1995-01-01 01:00:00+02:00,1\n1995-01-01 02:00:00+02:00,2\n")
    )
    assert (r.frame.index == utc("1994-12-31 23:00", "1995-01-01 00:00")).all()


@pytest.mark.parametrize(
    "tz,first",
    [
        ("Europe/Oslo", "2020-06-30 22:00"),
        ("+01:00", "2020-06-30 23:00"),
        ("UTC-03:30", "2020-07-01 03:30"),
        (None, "2020-07-01 00:00"),
    ],
)
def test_tz_of_naive_times(tmp_path, tz, first):
    r = read_one(write_input(tmp_path, "time,hs\n2020-07-01 00:00,1\n2020-07-01 01:00,2\n"), tz=tz)
    assert r.frame.index[0] == pd.Timestamp(first, tz="UTC")


def test_local_time_across_dst(tmp_path):
    # Europe/Oslo, autumn 2020: 02:00-02:59 happens twice (CEST then CET)
    text = (
        "time,hs\n2020-10-25 01:00,1\n2020-10-25 02:00,2\n2020-10-25 02:00,3\n2020-10-25 03:00,4\n"
    )
    r = read_one(write_input(tmp_path, text), tz="Europe/Oslo")
    assert (
        r.frame.index
        == utc("2020-10-24 23:00", "2020-10-25 00:00", "2020-10-25 01:00", "2020-10-25 02:00")
    ).all()
    with pytest.raises(
        InputError, match=r"f\.csv: times in Europe/Oslo are ambiguous or do not exist"
    ):
        read_file(
            write_input(tmp_path, "time,hs\n2020-03-29 01:00,1\n2020-03-29 02:30,2\n"),
            tz="Europe/Oslo",
        )


def test_unknown_tz(tmp_path):
    with pytest.raises(InputError, match="unknown time zone 'Mars/Olympus'"):
        read_file(
            write_input(tmp_path, "time,hs\n2020-07-01 00:00,1\n2020-07-01 01:00,2\n"),
            tz="Mars/Olympus",
        )


def test_issued_column(tmp_path):
    text = (
        "issued,time,hs\n2020-01-01 00:00,2020-01-01 06:00,1\n2020-01-01 00:00,2020-01-01 12:00,2\n"
        "2020-01-01 12:00,2020-01-01 12:00,3\n2020-01-01 12:00,2020-01-01 18:00,4\n"
    )
    r = read_one(write_input(tmp_path, text))
    assert isinstance(r.issued, pd.Series) and len(r.issued) == 4
    assert (r.issued.index == r.frame.index).all()
    assert list(r.issued) == list(
        utc("2020-01-01 00:00", "2020-01-01 00:00", "2020-01-01 12:00", "2020-01-01 12:00")
    )
    # same valid time 12:00 in two issues: not a duplicate
    np.testing.assert_array_equal(r.frame["hs"], [1, 2, 3, 4])
    r1 = read_one(
        write_input(
            tmp_path,
            "time,hs,forecast_reference_time\n2020-01-01 06:00,1,2020-01-01 00:00\n"
            "2020-01-01 07:00,1,2020-01-01 00:00\n",
        )
    )
    assert r1.issued == pd.Timestamp("2020-01-01", tz="UTC")


# ---------------------------------------------------------------- duplicates


def test_identical_duplicate_rows_dropped(tmp_path):
    text = "time,hs\n2020-01-01 01:00,2\n2020-01-01 00:00,1\n2020-01-01 01:00,2\n2020-01-01 02:00,\n2020-01-01 02:00,\n"
    r = read_one(write_input(tmp_path, text))
    assert len(r.frame) == 3 and r.n_records == 5
    np.testing.assert_array_equal(r.frame["hs"].to_numpy()[:2], [1, 2])


def test_conflicting_duplicates(tmp_path):
    text = "time,hs\n2020-01-01 00:00,1\n2020-01-01 01:00,2\n2020-01-01 01:00,2.5\n"
    with pytest.raises(
        InputError,
        match=r"f\.csv: duplicate times with different values at 2020-01-01T01:00:00\+00:00",
    ):
        read_file(write_input(tmp_path, text))


@pytest.mark.parametrize(
    "body,line,value",
    [
        ("2020-01-01 00:00,1\n2020-01-01 01:00,1\n2020-13-01 02:00,1\n", 4, "2020-13-01 02:00"),
        (
            "2020-01-01 00:00,1\n2020-02-30 01:00,1\n2020-03-01 02:00,1\n",
            3,
            "2020-02-30 01:00",
        ),  # no roll-over
        ("2020-01-01 00:00,1\n# c\n\nyesterday,1\n2020-01-01 02:00,1\n", 5, "yesterday"),
    ],
)
def test_unparseable_dates(tmp_path, body, line, value):
    with pytest.raises(
        InputError,
        match=rf"f\.csv: line {line}: column 'time': cannot parse the time \({len(value)} characters",
    ):
        read_file(write_input(tmp_path, "time,hs\n" + body))


def test_unparseable_with_time_format(tmp_path):
    p = write_input(tmp_path, "time,hs\n2020-01-01-00,1\n2020-01-01 01,1\n")
    with pytest.raises(
        InputError,
        match=r"line 3: column 'time': cannot parse the time \(13 characters; "
        r"format '%Y-%m-%d-%H'\)",
    ):
        read_file(p, time_format="%Y-%m-%d-%H")
