"""Shared reader pieces against independent references: vector components, names, finishing, detection."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.weather.errors import InputError
from wxops.weather.readers import ReadResult, detect_format, read_file
from wxops.weather.readers.common import dedupe_names, finish, resolve_columns, uv_to_speed_dir

comp = st.floats(-50, 50, allow_nan=False, allow_infinity=False)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(comp, comp), min_size=1, max_size=30))
def test_uv_against_plain_loop(pairs):
    u = np.array([p[0] for p in pairs])
    v = np.array([p[1] for p in pairs])
    speed, frm = uv_to_speed_dir(u, v, towards=False)
    _, to = uv_to_speed_dir(u, v, towards=True)
    for i, (a, b) in enumerate(pairs):
        s = math.sqrt(a * a + b * b)
        assert speed[i] == pytest.approx(s, rel=1e-12, abs=1e-12)
        assert 0 <= frm[i] < 360 and 0 <= to[i] < 360
        if s > 1e-9:
            # the direction's unit vector (compass: x = sin, y = cos) points along (u, v) for TOWARDS,
            # against it for FROM
            ex, ey = math.sin(math.radians(to[i])), math.cos(math.radians(to[i]))
            assert ex * s == pytest.approx(a, abs=1e-9) and ey * s == pytest.approx(b, abs=1e-9)
            assert (frm[i] - to[i]) % 360 == pytest.approx(180, abs=1e-9)


def test_uv_compass_points():
    u = np.array([-1.0, 0.0, 1.0, 0.0, 0.0, -0.0])
    v = np.array([0.0, -1.0, 0.0, 1.0, 0.0, -0.0])
    _speed, frm = uv_to_speed_dir(u, v, towards=False)
    np.testing.assert_allclose(frm, [90, 0, 270, 180, 0, 0])  # from E, N, W, S; calm -> 0
    _, to = uv_to_speed_dir(u, v, towards=True)
    np.testing.assert_allclose(to, [270, 180, 90, 0, 0, 0])


def test_dedupe_names_like_pandas():
    assert dedupe_names(["HS", "TP", "HS", "HS", "TP", "HS.1"]) == [
        "HS",
        "TP",
        "HS.2",
        "HS.3",
        "TP.1",
        "HS.1",
    ]
    assert dedupe_names(["a", "a"]) == ["a", "a.1"]


def test_resolve_first_alias_wins_and_pairs():
    res = resolve_columns("f", ["time", "Hs", "hm0", "u10", "tp"], None, time_candidates=["time"])
    assert res.variables == {"hs": "Hs", "tp": "tp"}
    assert res.ignored == ["hm0", "u10"]  # u10 without v10 cannot be used
    res = resolve_columns(
        "f", ["time", "u10", "v10"], {"wind_u": "v10", "wind_v": "u10"}, time_candidates=["time"]
    )
    assert res.components == {"wind_u": "v10", "wind_v": "u10"}


def test_finish_sorts_drops_identical_keeps_issues():
    idx = pd.DatetimeIndex(["2020-01-01 02:00", "2020-01-01 00:00", "2020-01-01 02:00"], tz="UTC")
    frame, issued = finish(
        "f", idx, {"hs": np.array([2.0, 1.0, 2.0]), "wind_dir": np.array([360.0, 1, 360])}, None
    )
    assert (
        list(frame.index.hour) == [0, 2]
        and list(frame["wind_dir"]) == [1.0, 0.0]
        and issued is None
    )
    iss = pd.Series(
        pd.DatetimeIndex(["2020-01-01 00:00", "2019-12-31 12:00", "2019-12-31 12:00"], tz="UTC")
    )
    frame, issued = finish("f", idx, {"hs": np.array([2.0, 1.0, 3.0])}, iss)
    assert list(frame["hs"]) == [1.0, 3.0, 2.0]
    assert list(issued.dt.hour) == [12, 12, 0] and (issued.index == frame.index).all()
    with pytest.raises(
        InputError, match=r"f: duplicate times with different values at 2020-01-01T02:00:00\+00:00"
    ):
        finish("f", idx, {"hs": np.array([2.0, 1.0, 2.5])}, None)


def test_detection_and_contract(tmp_path):
    p = tmp_path / "x.dat"
    p.write_text("#YY  MM DD hh mm WVHT\n#yr  mo dy hr mn m\n2020 01 01 00 00 1.0\n")
    assert detect_format(p) == "ndbc"
    q = tmp_path / "y.txt"
    q.write_text("time;hs\n2020-01-01 00:00;1\n")
    assert detect_format(q) == "csv"
    [r] = read_file(q)
    assert isinstance(r, ReadResult) and r.source == str(q) and r.format == "csv"
    assert r.frame["hs"].dtype == np.float64 and str(r.frame.index.tz) == "UTC"
    with pytest.raises(InputError, match="unknown input format 'xls'"):
        read_file(q, format="xls")
    with pytest.raises(InputError, match=r"y\.txt: not a NetCDF file"):
        read_file(q, format="netcdf")


@settings(max_examples=150, deadline=None)
@given(
    st.lists(
        st.one_of(
            st.lists(st.sampled_from(["1", "2.5", "", " x "]), min_size=1, max_size=5),
            st.sampled_from(["", "   ", "# c,o,m"]),
        ),
        min_size=1,
        max_size=12,
    ),
    st.sampled_from([",", ";", None]),
    st.booleans(),
)
def test_field_count_check_against_plain_loop(rows, sep, final_newline):
    from wxops.weather.readers.text import check_field_counts, split_fields

    joiner = " " if sep is None else sep
    lines = [
        r if isinstance(r, str) else joiner.join(f.strip() or "0" if sep is None else f for f in r)
        for r in rows
    ]
    raw = ("\n".join(lines) + ("\n" if final_newline else "")).encode()
    n = 3
    expect = None
    for i, line in enumerate(
        lines
    ):  # plain reference: the first non-blank, non-comment line of another width
        if line.strip() and not line.lstrip().startswith("#") and len(split_fields(line, sep)) != n:
            expect = i + 1
            break
    if expect is None:
        check_field_counts("f", raw, 0, sep, n)
    else:
        with pytest.raises(InputError, match=rf"^f: line {expect}: "):
            check_field_counts("f", raw, 0, sep, n)


@pytest.mark.slow
def test_gzip_real_file_equals_plain(real_data, tmp_path):
    import gzip

    src = real_data / "omae2020" / "A.txt"
    gz = tmp_path / "A.txt.gz"
    gz.write_bytes(gzip.compress(src.read_bytes()))
    import pandas.testing as pdt

    pdt.assert_frame_equal(read_file(gz)[0].frame, read_file(src)[0].frame)
