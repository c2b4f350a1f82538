"""Scatter diagrams: counts against a plain loop, cell convention, grouping, sectors, real data."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.operability.scatter import bin_index, scatter_diagram, sector_codes
from wxops.operability.scatter_summary import scatter_report
from wxops.weather.errors import DataError, InputError


def frame_from(hs, tz, start="2001-01-01", freq="h"):
    idx = pd.date_range(start, periods=len(hs), freq=freq, tz="UTC", name="time")
    df = pd.DataFrame({"hs": np.asarray(hs, float), "tz": np.asarray(tz, float)}, index=idx)
    df.attrs["step_h"] = 1.0
    return df


def read_a(real_data) -> pd.DataFrame:
    df = pd.read_csv(real_data / "omae2020" / "A.txt", sep=";", skipinitialspace=True)
    df.columns = ["time", "hs", "tz"]
    df.index = pd.to_datetime(df.pop("time"), format="%Y-%m-%d-%H", utc=True).rename("time")
    df = df.asfreq("h")
    df.attrs["step_h"] = 1.0
    return df


@settings(max_examples=50, deadline=None)
@given(
    st.lists(
        st.tuples(st.one_of(st.floats(0, 8), st.just(float("nan"))), st.floats(2, 14)),
        min_size=1,
        max_size=400,
    )
)
def test_counts_match_plain_loop(samples):
    hs = [s[0] for s in samples]
    tz = [s[1] for s in samples]
    df = frame_from(hs, tz, freq="37h")  # spans several months
    sd = scatter_diagram(df, by="month")
    ref = np.zeros_like(sd.counts)
    months = df.index.month
    for m, h, t in zip(months, hs, tz):
        if h != h:
            continue
        i = max(k for k in range(sd.hs_edges.size - 1) if sd.hs_edges[k] <= h)
        j = max(k for k in range(sd.t_edges.size - 1) if sd.t_edges[k] <= t)
        ref[m - 1, 0, i, j] += 1
    assert np.array_equal(sd.counts, ref)
    assert sd.n_missing == sum(h != h for h in hs)
    p = sd.probabilities()
    tot = sd.counts.sum(axis=(1, 2, 3))
    np.testing.assert_allclose(p.sum(axis=(1, 2, 3))[tot > 0], 1.0)
    np.testing.assert_allclose(sd.parts_per_thousand(), 1000 * p)


def test_cell_convention_left_closed():
    e = np.array([0.0, 0.5, 1.0])
    assert bin_index(np.array([0.0, 0.4999, 0.5, 0.9999, 1.0, -0.1, np.nan]), e).tolist() == [
        0,
        0,
        1,
        1,
        -1,
        -1,
        -1,
    ]
    df = frame_from([0.5, 1.0, 1.0], [4.0, 5.0, 5.999])
    sd = scatter_diagram(df)
    # Hs edges start at 0; T edges at the whole second below the minimum; 1.0 m goes to 1.0-1.5
    np.testing.assert_allclose(sd.hs_edges, [0, 0.5, 1.0, 1.5])
    np.testing.assert_allclose(sd.t_edges, [4, 5, 6])
    assert sd.total.tolist() == [[0, 0], [1, 0], [0, 2]]


def test_given_edges_count_outside():
    df = frame_from([0.2, 3.0, 0.7], [4.5, 5.5, 20.0])
    sd = scatter_diagram(df, hs_edges=np.array([0, 1, 2]), t_edges=np.array([4, 6, 8]))
    assert sd.n_outside == 2 and sd.total.sum() == 1


def test_sectors_north_centred():
    assert sector_codes(np.array([350.0, 22.4, 22.5, 359.99, 180.0, np.nan]), 8).tolist() == [
        0,
        0,
        1,
        0,
        4,
        -1,
    ]
    df = frame_from([1.0, 1.0, 1.0], [5.0, 5.0, 5.0])
    df["wave_dir"] = [10.0, 100.0, 200.0]
    sd = scatter_diagram(df, direction_sectors=4)
    assert sd.counts[0, :, 2, 0].tolist() == [1, 1, 1, 0]
    sd = scatter_diagram(df, direction_sectors=4, heading_deg=100.0)  # relative: 270, 0, 100
    assert sd.counts[0, :, 2, 0].tolist() == [1, 1, 0, 1]
    with pytest.raises(DataError):
        scatter_diagram(df.drop(columns="wave_dir"), direction_sectors=4)


def test_period_conversion_and_groups():
    df = frame_from([1.0, 2.0], [7.0, 14.049]).rename(columns={"tz": "tp"})
    sd = scatter_diagram(df, period="tz")
    assert "Tz = Tp / 1.4049" in sd.note
    tz = np.array([7.0, 14.049]) * 0.6673 + np.array([7.0, 14.049]) * (
        0.05037 - 0.006230 + 0.0003341
    )
    assert sd.t_edges[0] == np.floor(tz.min()) and sd.t_edges[-2] <= tz.max() < sd.t_edges[-1]
    years = scatter_diagram(frame_from([1.0] * 3, [5.0] * 3, freq="200D"), by="year")
    # 2001-01-01, 2001-07-20, 2002-02-05
    assert years.groups == ["2001", "2002"] and years.counts.sum(axis=(1, 2, 3)).tolist() == [2, 1]
    with pytest.raises(InputError, match="--by"):
        scatter_diagram(df, by="week")


def test_real_data_totals(real_data):
    df = read_a(real_data)
    sd = scatter_diagram(df, by="month")
    valid = int((df["hs"].notna() & df["tz"].notna()).sum())
    assert sd.counts.sum() == valid and sd.n_missing == len(df) - valid
    # every calendar month of 10 years holds data
    assert (sd.counts.sum(axis=(1, 2, 3)) > 0).all()
    mean_hs_from_bins = (sd.total.sum(axis=1) * (sd.hs_edges[:-1] + 0.25)).sum() / valid
    # the bin-centre mean differs from the sample mean by less than half a bin width
    assert abs(mean_hs_from_bins - df["hs"].mean()) < 0.25


def test_report_with_limit_curve(tmp_path):
    from wxops.operability.limits import LimitTable

    df = frame_from([1.0, 2.0, 0.3], [5.2, 7.5, 9.9])
    t = LimitTable("L", "tp", np.array([5.0, 15.0]), np.array([1.0, 3.0]))
    data, table = scatter_report(df, limits=[t], values="ppt")
    assert data["period"] == "tz" and data["counts"].sum() == 3
    tc = np.asarray(data["t_centres"])
    # curve in Tz axis: hs_max(Tp = 1.4049 Tz) of the Tp table, linear 1 -> 3 over Tp 5 -> 15
    expect = np.interp(tc * 1.4049, [5, 15], [1, 3], left=np.nan, right=np.nan)
    np.testing.assert_allclose(np.asarray(data["limits"][0]["hs_max_m"], float), expect, rtol=2e-3)
    assert table["hs"].iloc[-1] == "hs_max L"
    assert data["ppt"].sum() == pytest.approx(1000.0)


def test_report_table_by_sector_and_month_against_plain_count():
    # 6 steps over two months, directions in 4 sectors; the table has one block per (group, sector)
    df = frame_from(
        [0.2, 0.7, 0.7, 1.2, 0.2, 0.7], [5.5, 5.5, 6.5, 5.5, 5.5, 6.5], start="2001-01-31T21"
    )
    df.index = pd.DatetimeIndex(
        [
            "2001-01-31T21",
            "2001-01-31T22",
            "2001-01-31T23",
            "2001-02-01T00",
            "2001-02-01T01",
            "2001-02-01T02",
        ],
        tz="UTC",
        name="time",
    )
    df["wave_dir"] = [0.0, 80.0, 100.0, 275.0, 10.0, 350.0]
    data, table = scatter_report(df, by="month", sectors=4)
    assert list(table.columns[:3]) == ["group", "sector_deg", "hs"]
    months = {"Jan": [0, 1, 2], "Feb": [3, 4, 5]}
    for g, rows in months.items():
        for sec in (0.0, 90.0, 180.0, 270.0):
            block = table[(table["group"] == g) & (table["sector_deg"] == sec)]
            assert len(block) == len(data["hs_edges"]) - 1
            # plain count of the steps of this month and sector in every cell
            want = np.zeros((len(data["hs_edges"]) - 1, len(data["t_edges"]) - 1))
            for r in rows:
                d, h, t = df["wave_dir"].iloc[r], df["hs"].iloc[r], df["tz"].iloc[r]
                s = 90.0 * round(((d + 45.0) % 360.0) // 90.0)
                if s == sec:
                    want[int(h // 0.5), int(t - data["t_edges"][0])] += 1
            np.testing.assert_array_equal(block.iloc[:, 3:].to_numpy(dtype=float), want)
    # joint probabilities within a month: the month's sectors and cells sum to 1
    _, table = scatter_report(df, by="month", sectors=4, values="probability")
    for g in months:
        assert table[table["group"] == g].iloc[:, 3:].to_numpy(dtype=float).sum() == pytest.approx(
            1.0
        )
