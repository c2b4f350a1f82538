"""NDBC stdmet reader on hand-made files: old layouts, markers, realtime order, errors."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from wxops.weather.errors import InputError
from wxops.weather.readers import detect_format, read_file

MODERN = """#YY  MM DD hh mm WDIR WSPD GST  WVHT   DPD   APD MWD   PRES  ATMP  WTMP  DEWP  VIS  TIDE
#yr  mo dy hr mn degT m/s  m/s     m   sec   sec degT   hPa  degC  degC  degC  nmi    ft
2019 08 01 00 50 231  1.6 99.0  1.20  8.30  5.10 295 1017.3  15.7  13.5 999.0 99.0 99.00
2019 08 01 01 50 999 99.0 99.0 99.00 99.00 99.00 999 9999.0  15.8  13.4 999.0 99.0 99.00
2019 08 01 02 50 360  2.5  3.0  1.40  9.10  5.30 360 1017.2  15.9  13.6 999.0 99.0 99.00
"""


def write(tmp_path, text, name="b.txt"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_modern_two_header_lines_markers(tmp_path):
    p = write(tmp_path, MODERN)
    assert detect_format(p) == "ndbc"
    [r] = read_file(p)
    f = r.frame
    assert r.format == "ndbc" and r.n_records == 3
    assert (
        f.index
        == pd.DatetimeIndex(["2019-08-01 00:50", "2019-08-01 01:50", "2019-08-01 02:50"], tz="UTC")
    ).all()
    np.testing.assert_array_equal(f["hs"], [1.2, np.nan, 1.4])
    np.testing.assert_array_equal(f["tp"], [8.3, np.nan, 9.1])
    np.testing.assert_array_equal(f["tz"], [5.1, np.nan, 5.3])
    np.testing.assert_array_equal(f["wave_dir"], [295, np.nan, 0])  # 999 marker; 360 -> 0
    np.testing.assert_array_equal(f["wind_dir"], [231, np.nan, 0])
    np.testing.assert_array_equal(f["wind_speed"], [1.6, np.nan, 2.5])
    assert r.variables["tp"] == {"source": "DPD", "units": "sec"}
    assert r.ignored == ["GST", "PRES", "ATMP", "WTMP", "DEWP", "VIS"]
    # TIDE is NDBC's water level above MLLW [ft]: 99.00 is its marker
    assert f["water_level"].isna().all()
    assert r.variables["water_level"] == {"source": "TIDE", "units": "ft", "datum": "MLLW"}


def test_tide_column_is_the_water_level_above_mllw_in_feet(tmp_path):
    text = MODERN.replace("99.0 99.00\n2019 08 01 01", "99.0  3.50\n2019 08 01 01")
    [r] = read_file(write(tmp_path, text))
    np.testing.assert_allclose(r.frame["water_level"], [3.5 * 0.3048, np.nan, np.nan])
    assert "tide" not in r.frame


def test_pre_2005_no_minutes_and_old_names(tmp_path):
    text = (
        "YYYY MM DD hh  WD WSPD  GST WVHT  DPD  APD MWD  BAR  ATMP WTMP DEWP  VIS\n"
        "2003 01 01 00 270  5.0  6.0 1.50 10.0  6.0 999 1012.0  5.0  6.0  1.0 99.0\n"
        "2003 01 01 01 280  5.5  6.5 1.60 11.0  6.1 999 1012.1  5.0  6.0  1.0 99.0\n"
    )
    [r] = read_file(write(tmp_path, text))
    assert (
        r.frame.index == pd.DatetimeIndex(["2003-01-01 00:00", "2003-01-01 01:00"], tz="UTC")
    ).all()
    np.testing.assert_array_equal(r.frame["wind_dir"], [270, 280])
    assert r.frame["wave_dir"].isna().all()


def test_two_digit_years_are_1900s(tmp_path):
    text = (
        "YY MM DD hh  WD  WSPD GST  WVHT  DPD   APD  MWD  BAR    ATMP  WTMP  DEWP  VIS\n"
        "98 12 31 23 180  7.0  8.0  2.00 11.00  7.00 999 1010.0  4.0   5.0  999.0 99.0\n"
        "99 01 01 00 190  7.5  8.5  2.10 11.50  7.10 999 1010.2  4.0   5.0  999.0 99.0\n"
    )
    [r] = read_file(write(tmp_path, text))
    assert (
        r.frame.index == pd.DatetimeIndex(["1998-12-31 23:00", "1999-01-01 00:00"], tz="UTC")
    ).all()


def test_realtime_mm_newest_first(tmp_path):
    text = (
        "#YY  MM DD hh mm WDIR WSPD GST  WVHT   DPD   APD MWD   PRES  ATMP  WTMP  DEWP  VIS PTDY  TIDE\n"
        "#yr  mo dy hr mn degT m/s  m/s     m   sec   sec degT   hPa  degC  degC  degC  nmi  hPa    ft\n"
        "2019 04 02 13 50 120  2.0   MM    MM    MM    MM  MM 1007.7  10.7  11.1    MM   MM   MM    MM\n"
        "2019 04 02 13 40 130  3.0   MM   1.5    15    MM 261 1007.8  10.7  11.1    MM   MM   MM    MM\n"
    )
    [r] = read_file(write(tmp_path, text))
    assert list(r.frame.index.strftime("%H:%M")) == ["13:40", "13:50"]
    np.testing.assert_array_equal(r.frame["hs"], [1.5, np.nan])
    np.testing.assert_array_equal(r.frame["wind_speed"], [3.0, 2.0])


def test_truncated_last_line(tmp_path):
    text = MODERN + "2019 08 01 03 50 231  1.6 99.0  1.20"
    with pytest.raises(InputError, match=r"b\.txt: line 6: the last line has no line end"):
        read_file(write(tmp_path, text))


def test_short_line_in_the_middle(tmp_path):
    lines = MODERN.splitlines()
    lines.insert(3, "2019 08 01 00 55 231  1.6")
    with pytest.raises(InputError, match=r"b\.txt: line 4: 7 fields, the header has 18"):
        read_file(write(tmp_path, "\n".join(lines) + "\n"))


def test_non_numeric(tmp_path):
    text = MODERN.replace(" 1.40 ", " x.40 ")
    with pytest.raises(InputError, match=r"b\.txt: line 5: column 'WVHT': not a number"):
        read_file(write(tmp_path, text))


def test_bad_date(tmp_path):
    text = MODERN.replace("2019 08 01 01 50", "2019 08 32 01 50")
    with pytest.raises(
        InputError, match=r"b\.txt: line 4: column 'DD': day 32 out of range \(1-31\)"
    ):
        read_file(write(tmp_path, text))


def test_forced_format_on_wrong_file(tmp_path):
    with pytest.raises(InputError, match=r"c\.csv: line 1: not an NDBC stdmet header"):
        read_file(write(tmp_path, "time,hs\n2020-01-01 00:00,1\n", "c.csv"), format="ndbc")


def test_mapping_override(tmp_path):
    [r] = read_file(write(tmp_path, MODERN), mapping={"wind_speed": "GST"})
    np.testing.assert_array_equal(r.frame["wind_speed"], [np.nan, np.nan, 3.0])  # GST 99.0 marker
    assert "WSPD" in r.ignored
