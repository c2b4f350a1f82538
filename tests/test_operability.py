"""Operability from the series (vs brute force) and from the scatter diagram (vs binning bound)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_scatter import frame_from, read_a

from wxops.operability.limits import LimitTable, load_limit_table
from wxops.operability.operability import (
    operability,
    operability_scatter,
    operability_series,
    table_8_2,
)
from wxops.weather.errors import InputError


def interp_loop(x, xp, fp):
    if x != x or x < xp[0] or x > xp[-1]:
        return None
    for i in range(len(xp) - 1):
        if xp[i] <= x <= xp[i + 1]:
            return fp[i] + (x - xp[i]) / (xp[i + 1] - xp[i]) * (fp[i + 1] - fp[i])
    return fp[0]


def brute_series(df, table, months=True):
    """Operable / valid steps per calendar month and overall, plain loop."""
    ok = {m: 0 for m in range(1, 13)}
    n = {m: 0 for m in range(1, 13)}
    for t, h, p in zip(df.index, df["hs"], df[table.period_variable]):
        if h != h or p != p:
            continue
        n[t.month] += 1
        lim = interp_loop(p, list(table.periods_s), list(table.hs_max_m))
        if lim is not None and h < lim:
            ok[t.month] += 1
    per = [ok[m] / n[m] if n[m] else float("nan") for m in range(1, 13)]  # no data: NaN
    return per, sum(ok.values()) / sum(n.values()) if sum(n.values()) else float("nan")


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.one_of(st.floats(0, 6), st.just(float("nan"))),
            st.one_of(st.floats(2, 15), st.just(float("nan"))),
        ),
        min_size=5,
        max_size=300,
    ),
    st.lists(st.floats(0.2, 4), min_size=2, max_size=6),
)
def test_series_matches_brute_force(samples, hsmax):
    df = frame_from([s[0] for s in samples], [s[1] for s in samples], freq="61h")
    t = LimitTable("t", "tz", np.arange(len(hsmax), dtype=float) * 2 + 4, np.array(hsmax))
    res = operability_series(df, [t], by="month")
    per, overall = brute_series(df, t)
    got = res["operability"].to_numpy()
    np.testing.assert_allclose(got[:12], per, atol=1e-12)
    np.testing.assert_allclose(got[12], overall, atol=1e-12)
    np.testing.assert_allclose(res["downtime"], 1 - res["operability"])
    assert list(res["period"])[-1] == "all"


def brute_cells(df, table, hs_step=0.5, t_step=1.0):
    """Scatter method by hand: bin each valid step, judge each cell at its centre."""
    h = df["hs"].to_numpy()
    p = df["tz"].to_numpy()
    ok = np.isfinite(h) & np.isfinite(p)
    t0 = np.floor(p[ok].min() / t_step) * t_step
    good = 0
    for hv, pv in zip(h[ok], p[ok]):
        hc = (np.floor(hv / hs_step) + 0.5) * hs_step
        tc = t0 + (np.floor((pv - t0) / t_step) + 0.5) * t_step
        lim = interp_loop(tc, list(table.periods_s), list(table.hs_max_m))
        good += lim is not None and hc < lim
    return good / ok.sum()


@settings(max_examples=30, deadline=None)
@given(
    st.lists(st.tuples(st.floats(0.01, 6), st.floats(2.5, 14.5)), min_size=5, max_size=200),
    st.lists(st.floats(0.2, 4), min_size=2, max_size=6),
)
def test_scatter_matches_hand_binning_and_bound(samples, hsmax):
    df = frame_from([s[0] for s in samples], [s[1] for s in samples])
    t = LimitTable("t", "tz", np.arange(len(hsmax), dtype=float) * 2 + 3, np.array(hsmax))
    sc = operability_scatter(df, [t], by="all")
    assert sc["operability"].iloc[0] == pytest.approx(brute_cells(df, t), abs=1e-12)
    se = operability_series(df, [t], by="all")
    diff = abs(sc["operability"].iloc[0] - se["operability"].iloc[0])
    assert diff <= sc["binning_bound"].iloc[0] + 1e-12
    cons = operability_scatter(df, [t], by="all", cell="conservative")
    assert cons["operability"].iloc[0] <= se["operability"].iloc[0] + 1e-12


def test_real_data_series_and_scatter_agree_within_binning(real_data, repo_root):
    """NDBC 44007 (omae2020/A.txt), 10 years hourly. Tolerance: the binning bound, the probability
    mass of the cells the limit curve crosses (only they can be misjudged), per month and year.
    With fine bins (0.1 m x 0.25 s) the curve crosses little mass and the methods agree within 0.01."""
    df = read_a(real_data)
    tables = [
        load_limit_table(f) for f in sorted((repo_root / "data" / "examples").glob("limit_*.csv"))
    ]
    tables = [t for t in tables if not t.directional]  # A.txt has no wave direction
    assert len(tables) >= 4
    res = operability(df, tables, by="month", method="both")
    sc = res[res["method"] == "scatter"]
    assert np.all(np.abs(sc["difference"]) <= sc["binning_bound"] + 1e-12)
    fine = operability(df, tables, by="all", method="both", hs_step=0.1, t_step=0.25)
    fsc = fine[fine["method"] == "scatter"]
    assert np.all(np.abs(fsc["difference"]) < 0.01)
    assert np.all(
        fsc["binning_bound"].to_numpy() < sc[sc["period"] == "all"]["binning_bound"].to_numpy()
    )


def test_directional_series_with_heading_against_loop():
    rng = np.random.default_rng(5)
    n = 500
    df = frame_from(rng.uniform(0, 4, n), rng.uniform(4, 12, n))
    df["wave_dir"] = rng.uniform(0, 360, n)
    t = LimitTable(
        "d",
        "tz",
        np.array([4.0, 12.0]),
        np.array([[3.0, 2.0], [1.0, 1.5], [2.0, 2.5]]),
        directions_deg=np.array([0.0, 90.0, 180.0]),
        symmetric=True,
    )
    res = operability_series(df, [t], by="all", heading_deg=30.0)
    ok = 0
    for h, p, d in zip(df["hs"], df["tz"], df["wave_dir"]):
        rel = (d - 30.0) % 360.0
        rel = 360.0 - rel if rel > 180 else rel
        k = int(np.argmin([abs(rel - 0), abs(rel - 90), abs(rel - 180)]))
        ok += h < interp_loop(p, [4.0, 12.0], list(t.hs_max_m[k]))
    assert res["operability"].iloc[0] == pytest.approx(ok / n)
    sc = operability_scatter(df, [t], by="all", heading_deg=30.0)
    assert abs(sc["operability"].iloc[0] - ok / n) <= sc["binning_bound"].iloc[0] + 1e-12


def test_combined_is_and_and_table_8_2():
    rng = np.random.default_rng(2)
    df = frame_from(rng.uniform(0, 3, 2000), rng.uniform(4, 12, 2000))
    a = LimitTable("a", "tz", np.array([4.0, 12.0]), np.array([1.0, 2.5]))
    b = LimitTable("b", "tz", np.array([4.0, 12.0]), np.array([2.5, 1.0]))
    res = operability(df, [a, b, [a, b]], by="all", method="series")
    op = dict(zip(res["limit"], res["operability"]))
    h, p = df["hs"].to_numpy(), df["tz"].to_numpy()
    both = (h < np.interp(p, [4, 12], [1.0, 2.5])) & (h < np.interp(p, [4, 12], [2.5, 1.0]))
    assert op["a & b"] == pytest.approx(both.mean())
    t82 = table_8_2(res)
    np.testing.assert_allclose(t82["operability_pct"], 100 * res["operability"])
    np.testing.assert_allclose(t82["downtime_pct"] + t82["operability_pct"], 100.0)
    assert list(t82["criterion"]) == ["a", "b", "a & b"]


def test_tp_series_with_tz_table_notes_conversion():
    df = frame_from([1.0, 1.0], [5.0 * 1.4049, 20.0]).rename(columns={"tz": "tp"})
    t = LimitTable("t", "tz", np.array([4.0, 6.0]), np.array([1.5, 1.5]))
    res = operability(df, [t], by="all", method="both")
    assert res["operability"].tolist() == [0.5, 0.5]
    assert all("Tz = Tp / 1.4049" in n for n in res["note"])
    with pytest.raises(InputError, match="method"):
        operability(df, [t], method="magic")
    assert isinstance(res, pd.DataFrame)


def test_benchmark_kernel_smoke(repo_root):
    """The benchmark's vectorised path against its own plain loops on one synthetic year."""
    import runpy

    b = runpy.run_path(str(repo_root / "benchmarks" / "operability.py"), run_name="bench_smoke")
    df = b["synthetic"](years=1)
    tabs = b["tables"](3)
    ser = operability_series(df, tabs, by="month")
    for t in tabs:
        got = ser[(ser["limit"] == t.name) & (ser["period"] != "all")]["operability"].to_numpy()
        np.testing.assert_allclose(got, b["loop_series"](df, t), atol=1e-12)
    from wxops.operability.scatter import scatter_diagram

    sd = scatter_diagram(df, period="tz", by="month")
    assert np.array_equal(sd.counts[:, 0], b["loop_scatter"](df, sd.hs_edges, sd.t_edges))


def test_scalar_wind_limit_combined_with_a_table_against_plain_loop():
    from wxops.operability.operability import parse_limit

    rng = np.random.default_rng(7)
    n = 3000
    df = frame_from(rng.uniform(0, 3, n), rng.uniform(3, 13, n), freq="3h")
    wind = rng.uniform(0, 25, n)
    wind[rng.random(n) < 0.05] = np.nan  # missing wind: those steps are left out
    df["wind_speed"] = wind
    t = LimitTable("crane", "tz", np.array([4.0, 8.0, 12.0]), np.array([1.5, 2.5, 2.0]))
    w = parse_limit("wind_speed_max=15")
    assert (w.variable, w.bound, w.value, str(w)) == ("wind_speed", "max", 15.0, "wind_speed < 15")
    res = operability(df, [w, [t, w]], by="month", method="both")
    ok = {m: [0, 0] for m in range(1, 13)}
    both = {m: [0, 0] for m in range(1, 13)}
    for ts, h, p, u in zip(df.index, df["hs"], df["tz"], df["wind_speed"]):
        if u != u:
            continue
        ok[ts.month][1] += 1
        ok[ts.month][0] += u < 15
        lim = interp_loop(p, [4.0, 8.0, 12.0], [1.5, 2.5, 2.0])
        both[ts.month][1] += 1
        both[ts.month][0] += lim is not None and h < lim and u < 15
    for name, ref in (("wind_speed < 15", ok), ("crane & wind_speed < 15", both)):
        got = res[(res["limit"] == name) & (res["method"] == "series")].set_index("period")
        for m, lab in enumerate(
            ["Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"],
            start=1,
        ):
            if ref[m][1]:
                assert got.loc[lab, "operability"] == pytest.approx(
                    ref[m][0] / ref[m][1], abs=1e-12
                )
                assert got.loc[lab, "n_steps"] == ref[m][1]
        total = sum(v[0] for v in ref.values()) / sum(v[1] for v in ref.values())
        assert got.loc["all", "operability"] == pytest.approx(total, abs=1e-12)
        sc = res[(res["limit"] == name) & (res["method"] == "scatter")]
        assert sc["operability"].isna().all() and sc["note"].str.contains("not applicable").all()
    with pytest.raises(InputError, match="not a limit table file"):
        parse_limit("wave_hieght_max=2")
    from wxops.weather.errors import DataError

    with pytest.raises(DataError, match="needs 'current_speed'"):
        operability(df, [parse_limit("current_speed_max=1")], method="series")
