"""wxops splice: a measured series completed from a hindcast of the same site (docs/methods.md 6), on real data.

The oracle: NDBC 44007 (the bundled OMAE benchmark file A) with an outage cut out, completed from
the whole file, must give the whole file back, value for value, with the cut steps recorded as
coming from the fill; a fill with a known bias must be reported with that bias.
"""

from __future__ import annotations

import gzip
import json

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from wxops.cli import cli
from wxops.weather.errors import DataError
from wxops.weather.info import site_info
from wxops.weather.ingest import ingest_files
from wxops.weather.splice import overlap_stats, splice

N_LINES = 6000  # data lines of the real file used (250 days, hourly, with its own gaps)
CUT = slice(2000, 2600)  # an outage cut out of the primary [data lines]


@pytest.fixture(scope="module")
def real_lines(repo_root):
    raw = gzip.decompress((repo_root / "data" / "ndbc44007_A.txt.gz").read_bytes())
    lines = raw.split(b"\n")
    return lines[0], lines[1 : 1 + N_LINES]


def write(path, header, body):
    path.write_bytes(b"\n".join([header, *body]) + b"\n")
    return path


def biased(body, dh):
    out = []
    for line in body:
        t, hs, tz = line.rstrip(b"\r").split(b"; ")
        out.append(b"%s; %.4f; %s\r" % (t, float(hs) + dh, tz))
    return out


@pytest.fixture
def buoy(tmp_path, store, real_lines):
    header, body = real_lines
    primary = write(tmp_path / "primary.txt", header, body[: CUT.start] + body[CUT.stop :])
    full = write(tmp_path / "full.txt", header, body)
    ingest_files(store, [primary], site="buoy", kind="measured", dataset="buoy", progress=False)
    ingest_files(store, [full], site="buoy", kind="hindcast", dataset="hc", progress=False)
    return store


def test_splice_restores_the_cut_outage_exactly(buoy):
    res = splice(buoy, "buoy", primary="buoy", fill="hc", name="filled")
    full = buoy.series("buoy", dataset="hc", regular=False)
    got = buoy.series("buoy", dataset="filled", regular=False)
    pd.testing.assert_frame_equal(got, full, check_like=True, check_freq=False, check_names=False)
    t = res.table.set_index("variable")
    assert t.loc["hs", "n_fill"] == CUT.stop - CUT.start
    assert t.loc["hs", "n_primary"] == N_LINES - (CUT.stop - CUT.start)
    # identical values where both hold data: no difference, perfect correlation, nothing flagged
    assert t.loc["hs", "overlap_n"] == t.loc["hs", "n_primary"]
    assert t.loc["hs", "mean_diff"] == 0.0 and t.loc["hs", "corr"] == pytest.approx(1.0)
    assert not t["systematic"].any() and res.warnings == []
    # the origin of every stored value, per step and variable
    cut_times = full.index[CUT]
    rows = buoy.con.execute(
        "SELECT time, variable, origin_id FROM sample_origins WHERE dataset_id = "
        "(SELECT dataset_id FROM datasets WHERE name = 'filled')"
    ).df()
    hc_id = buoy.one("SELECT dataset_id FROM datasets WHERE name = 'hc'")[0]
    from_fill = pd.DatetimeIndex(
        rows.loc[(rows.variable == "hs") & (rows.origin_id == hc_id), "time"]
    )
    assert from_fill.sort_values().equals(cut_times.tz_localize(None).as_unit(from_fill.unit))


def test_info_counts_steps_per_source_and_analyses_take_the_dataset(buoy):
    splice(buoy, "buoy", primary="buoy", fill="hc", name="filled")
    info = site_info(buoy, "buoy", dataset="filled")
    n_cut = CUT.stop - CUT.start
    assert info["variables"]["hs"]["from"] == {"buoy": N_LINES - n_cut, "hc": n_cut}
    assert info["spliced_from"] == ["buoy", "hc"]
    assert "from" not in site_info(buoy, "buoy", dataset="buoy")["variables"]["hs"]


def test_a_biased_fill_is_reported_with_its_bias(tmp_path, store, real_lines):
    header, body = real_lines
    write(tmp_path / "p.txt", header, body[: CUT.start] + body[CUT.stop :])
    write(tmp_path / "f.txt", header, biased(body, 0.3))
    ingest_files(
        store, [tmp_path / "p.txt"], site="b", kind="measured", dataset="buoy", progress=False
    )
    ingest_files(
        store, [tmp_path / "f.txt"], site="b", kind="hindcast", dataset="hc", progress=False
    )
    res = splice(store, "b", primary="buoy", fill="hc", name="filled")
    t = res.table.set_index("variable")
    assert t.loc["hs", "mean_diff"] == pytest.approx(
        0.3, abs=1e-4
    )  # the bias we put in (4 decimals)
    assert t.loc["hs", "systematic"] and not t.loc["tz", "systematic"]
    assert len(res.warnings) == 1 and res.warnings[0].startswith("hs: 'hc' differs systematically")
    got = store.series("b", ["hs"], dataset="filled", regular=False)["hs"]
    full = store.series("b", ["hs"], dataset="hc", regular=False)["hs"]
    np.testing.assert_allclose(got.iloc[CUT], full.iloc[CUT])  # the filled steps carry the bias


def test_overlap_stats_against_hand_values():
    p = np.array([1.0, 2.0, 3.0, np.nan, 5.0] * 4)
    f = p + 0.5
    s = overlap_stats(p, f)
    assert (
        s["overlap_n"] == 16
        and s["mean_diff"] == pytest.approx(0.5)
        and s["rmse"] == pytest.approx(0.5)
    )
    assert s["corr"] == pytest.approx(1.0) and s["systematic"]  # 0.5 > 0.1 * std(p) = 0.148
    # directions: 350 vs 10 degrees is a 20 degree difference, not 340
    d = overlap_stats(np.full(12, 350.0), np.full(12, 10.0), circular=True)
    assert d["mean_diff"] == pytest.approx(20.0) and d["corr"] is None and d["systematic"]


def test_refusals(buoy, tmp_path):
    before = buoy.one("SELECT count(*), (SELECT count(*) FROM samples) FROM datasets")
    with pytest.raises(DataError, match="same dataset"):
        splice(buoy, "buoy", primary="buoy", fill="buoy", name="x")
    with pytest.raises(DataError, match="already has a dataset 'hc'"):
        splice(buoy, "buoy", primary="buoy", fill="hc", name="hc")
    with pytest.raises(DataError, match="no hindcast/measured 'nope' dataset"):
        splice(buoy, "buoy", primary="nope", fill="hc", name="x")
    wind = tmp_path / "wind.csv"
    wind.write_text("time,wind_speed\n1996-01-01T00:00,5\n1996-01-01T01:00,6\n")
    ingest_files(buoy, [wind], site="buoy", kind="hindcast", dataset="wind", progress=False)
    with pytest.raises(DataError, match="'wind' holds none of hs, tz"):
        splice(buoy, "buoy", primary="buoy", fill="wind", name="x")
    off = tmp_path / "off.csv"  # a fill whose times never fall on the primary's hourly steps
    off.write_text("time,hs\n1996-01-01T00:30,1\n1996-01-01T01:30,1\n")
    ingest_files(buoy, [off], site="buoy", kind="hindcast", dataset="off", progress=False)
    with pytest.raises(DataError, match="no time of dataset 'off' falls on a step of 'buoy'"):
        splice(buoy, "buoy", primary="buoy", fill="off", name="x")
    after = buoy.one("SELECT count(*) - 2, (SELECT count(*) - 4 FROM samples) FROM datasets")
    assert after == before  # only the two helper datasets were added; no splice was stored


def test_cli_splice_json_and_info(tmp_path, real_lines):
    header, body = real_lines
    write(tmp_path / "p.txt", header, body[: CUT.start] + body[CUT.stop :])
    write(tmp_path / "f.txt", header, body)
    db = str(tmp_path / "s.duckdb")
    runner = CliRunner()
    for f, kind, name in (("p.txt", "measured", "buoy"), ("f.txt", "hindcast", "hc")):
        assert (
            runner.invoke(
                cli,
                [
                    "--db",
                    db,
                    "ingest",
                    str(tmp_path / f),
                    "--site",
                    "s",
                    "--kind",
                    kind,
                    "--dataset",
                    name,
                ],
            ).exit_code
            == 0
        )
    r = runner.invoke(
        cli,
        [
            "--db",
            db,
            "splice",
            "s",
            "--primary",
            "buoy",
            "--fill",
            "hc",
            "--as",
            "filled",
            "--variables",
            "hs",
            "--format",
            "json",
        ],
    )
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert out["dataset"] == "filled" and [v["variable"] for v in out["variables"]] == ["hs"]
    assert out["variables"][0]["n_fill"] == CUT.stop - CUT.start
    r = runner.invoke(cli, ["--db", db, "info", "s", "--dataset", "filled"])
    assert r.exit_code == 0 and "from hc" in r.stdout
    r = runner.invoke(
        cli,
        [
            "--db",
            db,
            "windows",
            "s",
            "--dataset",
            "filled",
            "--hs",
            "2",
            "--durations",
            "12",
            "--format",
            "json",
        ],
    )
    assert r.exit_code == 0, r.output
    r = runner.invoke(
        cli, ["--db", db, "splice", "s", "--primary", "buoy", "--fill", "hc", "--as", "filled"]
    )
    assert r.exit_code == 1 and r.stderr.startswith(
        "error: site 's' already has a dataset 'filled'"
    )
