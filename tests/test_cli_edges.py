"""CLI rough edges of issue 16: --by honoured by Table 8-2, unused options refused, --hs lists
for windows, headers that add up, one column style (each checked against the library)."""

from __future__ import annotations

import io
import json

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from helpers import MONTH_ABBR

from wxops.cli import cli


@pytest.fixture(scope="module")
def db(tmp_path_factory):
    """Two years of hourly hs/tz/wind (seeded), with a 4 h and a 30 h gap."""
    d = tmp_path_factory.mktemp("edges")
    idx = pd.date_range("2001-01-01", "2002-12-31 23:00", freq="h", tz="UTC")
    rng = np.random.default_rng(16)
    season = 1.0 + 0.6 * np.cos(2 * np.pi * (idx.day_of_year.to_numpy() - 15) / 365.25)
    hs = np.round(season * rng.gamma(2.2, 0.55, idx.size), 2)
    hs = np.round(pd.Series(hs).rolling(9, min_periods=1, center=True).mean().to_numpy(), 2)
    tz = np.round(3.5 + 1.4 * np.sqrt(hs) + rng.normal(0, 0.3, idx.size), 2)
    ws = np.round(4 + 3.5 * hs + rng.normal(0, 1.0, idx.size), 1)
    df = pd.DataFrame(
        {"time": idx.strftime("%Y-%m-%dT%H:%M:%SZ"), "hs": hs, "tz": tz, "wind_speed": ws}
    )
    df = df.drop(index=list(range(1000, 1004)) + list(range(5000, 5030)))
    df.to_csv(d / "s.csv", index=False)
    path = d / "e.duckdb"
    r = CliRunner().invoke(cli, ["--db", str(path), "ingest", str(d / "s.csv"), "--site", "s"])
    assert r.exit_code == 0, r.output
    (d / "lim.csv").write_text("# name: crane\ntz,hs_max\n3,1.0\n5,1.6\n7,2.0\n9,1.8\n12,1.5\n")
    return path, d / "lim.csv"


def run(db, *args):
    return CliRunner().invoke(cli, ["--db", str(db), *args])


def test_table_8_2_by_month_one_table_per_period(db):
    from wxops.operability.limits import load_limit_table
    from wxops.operability.operability import operability, table_8_2
    from wxops.weather.store import Store

    path, lim = db
    r = run(
        path,
        "operability",
        "s",
        "--limit",
        str(lim),
        "--form",
        "8-2",
        "--by",
        "month",
        "--method",
        "series",
        "--format",
        "csv",
    )
    assert r.exit_code == 0, r.output
    got = pd.read_csv(io.StringIO(r.stdout))
    assert list(got["period"]) == [*MONTH_ABBR, "all"]
    with Store(path, read_only=True) as st:
        frame = st.series("s")
    res = operability(frame, [load_limit_table(lim)], by="month", method="series")
    for p, row in got.set_index("period").iterrows():
        want = table_8_2(res, method="series", period=p).iloc[0]
        assert row["operability_pct"] == pytest.approx(want["operability_pct"], rel=1e-12)
        assert row["operability_pct"] + row["downtime_pct"] == pytest.approx(100.0)
    table = run(
        path,
        "operability",
        "s",
        "--limit",
        str(lim),
        "--form",
        "8-2",
        "--by",
        "season",
        "--method",
        "series",
    )
    assert table.exit_code == 0, table.output
    for s in ("DJF", "MAM", "JJA", "SON", "the record"):
        assert f"calculated operability, {s} (RP-H103 Table 8-2" in table.stdout
    # without --by: the record only, as before
    rec = run(path, "operability", "s", "--limit", str(lim), "--form", "8-2", "--format", "json")
    assert [x["period"] for x in json.loads(rec.stdout)] == ["all"]


@pytest.mark.parametrize(
    "args, flag",
    [
        (
            ["operability", "s", "--limit", "LIM", "--method", "series", "--cell", "conservative"],
            "--cell",
        ),
        (
            ["operability", "s", "--limit", "LIM", "--method", "series", "--hs-step", "0.25"],
            "--hs-step",
        ),
        (["operability", "s", "--limit", "LIM", "--combine"], "--combine"),
        (["operability", "s", "--limit", "LIM", "--form", "8-2", "--method", "both"], "--method"),
        (["scatter", "s", "--heading", "90"], "--heading"),
        (["persistence", "s", "--hs", "2", "--season", "summer=Apr-Sep"], "--season"),
        (["persistence", "s", "--hs", "2", "--format", "json", "--view", "fits"], "--view"),
        (["persistence", "s", "--hs", "2", "--format", "csv", "--all-columns"], "--all-columns"),
        (
            [
                "windows",
                "s",
                "--hs",
                "2",
                "--durations",
                "6",
                "--by",
                "month",
                "--season",
                "x=Jan-Feb",
            ],
            "--season",
        ),
        (
            ["windows", "s", "--hs", "2", "--durations", "6", "--format", "json", "--all-columns"],
            "--all-columns",
        ),
        (["extremes", "s", "--season", "x=Jan-Feb"], "--season"),
    ],
)
def test_unused_option_is_an_error(db, args, flag):
    path, lim = db
    r = run(path, *[str(lim) if a == "LIM" else a for a in args])
    assert r.exit_code == 2, r.output
    assert flag in r.output and "Error" in r.output


def test_windows_takes_an_hs_list_like_persistence(db):
    from wxops.weather.store import Store
    from wxops.weather.windows import window_table

    path, _ = db
    r = run(path, "windows", "s", "--hs", "1,1.5,2,2.5", "--durations", "12,24", "--format", "json")
    assert r.exit_code == 0, r.output
    rows = json.loads(r.stdout)
    with Store(path, read_only=True) as st:
        frame = st.series("s")
    want = window_table(frame, ["hs < 1", "hs < 1.5", "hs < 2", "hs < 2.5"], [12, 24])
    assert [x["criterion"] for x in rows] == list(want["criterion"])
    np.testing.assert_allclose([x["p_window"] for x in rows], want["p_window"], rtol=1e-12)
    # a stricter limit never has more windows
    p24 = [x["p_window"] for x in rows if x["duration_h"] == 24]
    assert p24 == sorted(p24)


def test_headers_add_up_and_name_censored_waits(db):
    import re

    path, _ = db
    r = run(path, "windows", "s", "--hs", "2", "--durations", "24")
    assert r.exit_code == 0, r.output
    head = r.stdout.splitlines()[0]
    m = re.search(
        r"([\d.]+) % missing, ([\d.]+) % filled \(gaps <= 6 h\): ([\d.]+) % usable = "
        r"([\d.]+) % present \+ ([\d.]+) % filled",
        head,
    )
    assert m, head
    missing, filled, usable, present, filled2 = map(float, m.groups())
    assert missing + present == pytest.approx(100.0, abs=0.05)
    assert present + filled == pytest.approx(usable, abs=0.15) and filled == filled2
    # 34 of 17520 steps absent; the 4 h gap (4 steps) is filled, the 30 h one is not
    assert missing == pytest.approx(100 * 34 / 17520, abs=0.05)
    assert filled == pytest.approx(100 * 4 / 17520, abs=0.05)
    assert "censored_waits" in r.stdout and " censored " not in r.stdout.splitlines()[1]
    js = json.loads(
        run(path, "windows", "s", "--hs", "2", "--durations", "24", "--format", "json").stdout
    )
    assert "censored" in js[0]  # JSON keys unchanged


def test_extremes_header_states_the_threshold(db):
    path, _ = db
    r = run(path, "extremes", "s", "--n-boot", "5")
    assert "threshold: the 0.99 quantile of the values" in r.stdout, r.output
    r = run(path, "extremes", "s", "--n-boot", "5", "--by", "season")
    assert (
        "threshold: the year's 0.99 quantile, for each season 1 - 0.01/(its share of the "
        "year): the same exceedance time per year"
    ) in r.stdout, r.output
    r = run(path, "extremes", "s", "--n-boot", "5", "--threshold-quantile", "0.98")
    assert "threshold: the 0.98 quantile of each period's values" in r.stdout, r.output


def test_spread_columns_put_the_quantile_before_the_unit(db):
    path, _ = db
    r = run(path, "persistence", "s", "--hs", "2", "--by", "year")
    assert r.exit_code == 0, r.output
    assert "tau_c_p10_h" in r.stdout and "tau_c_h_p10" not in r.stdout
    js = json.loads(run(path, "persistence", "s", "--hs", "2", "--format", "json").stdout)
    assert "tau_c_h_p10" in js[0]  # JSON keys unchanged


def test_extremes_table_headers_carry_units(db):
    path, _ = db
    r = run(path, "extremes", "s", "--n-boot", "5")
    header = r.stdout.splitlines()[1].split()
    assert {"value_m", "ci_low_m", "ci_high_m", "p99_m", "max_m"} <= set(header)
    js = json.loads(run(path, "extremes", "s", "--n-boot", "5", "--format", "json").stdout)
    assert {"value", "ci_low", "method"} <= set(js["rows"][0])  # JSON keys unchanged
