"""End to end: ``wxops limits ...``, ``wxops scatter``, ``wxops operability`` on a store built from A.txt."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from wxops.cli import cli
from wxops.operability.limits import load_limit_table
from wxops.operability.operability import operability_series


def run(args, db=None):
    r = CliRunner().invoke(cli, (["--db", str(db)] if db else []) + args, catch_exceptions=False)
    return r


@pytest.fixture(scope="module")
def db(tmp_path_factory, real_data):
    path = tmp_path_factory.mktemp("cli") / "wx.duckdb"
    r = run(
        ["ingest", str(real_data / "omae2020" / "A.txt"), "--site", "a44007", "--kind", "measured"],
        path,
    )
    assert r.exit_code == 0, r.output
    return path


@pytest.fixture(scope="module")
def examples(repo_root):
    return repo_root / "data" / "examples"


def test_barge_hit_json():
    r = run(
        [
            "limits",
            "barge-hit",
            "--hoist-speed",
            "0.3",
            "--tz",
            "7",
            "--probability",
            "0.001",
            "--format",
            "json",
        ]
    )
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["tau"] == pytest.approx(2.94, abs=0.01)
    assert d["sigma_max_m"] == pytest.approx(0.72, abs=0.01)
    assert d["hs_max_m"] == pytest.approx(2.9, abs=0.05)


def test_barge_hit_table_out(tmp_path):
    out = tmp_path / "bh.csv"
    r = run(
        [
            "limits",
            "barge-hit",
            "--hoist-speed",
            "0.3",
            "--tz",
            "4:12:2",
            "--out",
            str(out),
            "--format",
            "json",
        ]
    )
    assert r.exit_code == 0, r.output
    t = load_limit_table(out)
    np.testing.assert_allclose(t.periods_s, [4, 6, 8, 10, 12])
    np.testing.assert_allclose(
        t.hs_max_m, [r_["hs_max_m"] for r_ in json.loads(r.stdout)], rtol=1e-5
    )


def test_from_rao_and_from_response(tmp_path, examples):
    out = tmp_path / "rao_limit.csv"
    r = run(
        [
            "limits",
            "from-rao",
            str(examples / "rao_heave_crane_tip.csv"),
            "--x-max",
            "1.0",
            "--tz",
            "5:13:1",
            "--out",
            str(out),
        ]
    )
    assert r.exit_code == 0, r.output
    t = load_limit_table(out)
    assert t.directional and t.directions_deg.tolist() == [0, 45, 90, 135, 180]
    resp = tmp_path / "resp.csv"
    resp.write_text("tz,x_per_hs\n4,0.1\n8,0.4\n")
    r = run(["limits", "from-response", str(resp), "--x-max", "0.5", "--format", "json"])
    assert r.exit_code == 0, r.output
    rows = json.loads(r.output)
    assert [x["hs_max"] for x in rows] == pytest.approx([5.0, 1.25])


def test_slack_sling(tmp_path, examples):
    out = tmp_path / "anchor.csv"
    r = run(
        ["limits", "slack-sling", str(examples / "object_suction_anchor.toml"), "--out", str(out)]
    )
    assert r.exit_code == 0, r.output
    from wxops.operability.slack_sling import slack_sling_table

    lib = slack_sling_table(str(examples / "object_suction_anchor.toml")).table
    np.testing.assert_allclose(load_limit_table(out).hs_max_m, lib.hs_max_m, rtol=1e-5)
    r = run(
        [
            "limits",
            "slack-sling",
            str(examples / "object_suction_anchor.toml"),
            "--details",
            "--format",
            "json",
        ]
    )
    assert {"stage", "tz", "hs_max", "f_hyd", "f_static_min"} <= set(json.loads(r.output)[0])


def test_scatter_json(db, examples):
    r = run(
        ["scatter", "a44007", "--format", "json", "--limit", str(examples / "limit_crane_tip.csv")],
        db,
    )
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert {"hs_edges", "t_edges", "counts", "period"} <= set(d)
    assert d["period"] == "tz"
    counts = np.array(d["counts"])
    assert counts.shape == (len(d["hs_edges"]) - 1, len(d["t_edges"]) - 1)
    assert counts.sum() == d["n_steps"] == 82805  # every A.txt record has Hs and Tz
    assert len(d["limits"][0]["hs_max_m"]) == counts.shape[1]
    r = run(["scatter", "a44007", "--by", "month", "--values", "ppt"], db)
    assert r.exit_code == 0 and "hs_max" not in r.output and "Jan" in r.output


def test_operability_json_matches_library(db, examples):
    lim = str(examples / "limit_crane_tip.csv")
    lim2 = str(examples / "limit_moonpool_zs075.csv")
    r = run(
        ["operability", "a44007", "--limit", lim, "--limit", lim2, "--combine", "--format", "json"],
        db,
    )
    assert r.exit_code == 0, r.output
    rows = json.loads(r.stdout)
    for row in rows:
        assert {"limit", "period", "method", "operability", "downtime"} <= set(row)
        assert 0.0 <= row["operability"] <= 1.0 and row["downtime"] == pytest.approx(
            1 - row["operability"]
        )
    from wxops.weather.store import Store

    with Store(db, read_only=True) as st:
        frame = st.series("a44007")
    lib = operability_series(frame, [load_limit_table(lim)], by="month")
    got = [
        x["operability"]
        for x in rows
        if x["limit"] == "crane tip 1.0 m" and x["method"] == "series"
    ]
    np.testing.assert_allclose(got, lib["operability"], rtol=1e-12)
    assert {x["limit"] for x in rows} == {
        "crane tip 1.0 m",
        "moonpool Zs 0.75 m",
        "crane tip 1.0 m & moonpool Zs 0.75 m",
    }
    r = run(["operability", "a44007", "--limit", lim, "--form", "8-2", "--by", "all"], db)
    assert r.exit_code == 0 and "operability_pct" in r.output


def test_errors_exit_1_with_file_named(tmp_path, db, examples):
    bad = tmp_path / "bad.csv"
    bad.write_text("tz,hs_max\n5,1\n4,2\n")
    r = run(["operability", "a44007", "--limit", str(bad)], db)
    assert (
        r.exit_code == 1 and "error:" in r.output and "bad.csv" in r.output and "line 3" in r.output
    )
    rao = tmp_path / "rao.csv"
    rao.write_text("x,rao\n1,1\n")
    r = run(["limits", "from-rao", str(rao), "--x-max", "1"])
    assert r.exit_code == 1 and "no frequency column" in r.output
    obj = tmp_path / "obj.toml"
    obj.write_text('name = "x"\n')
    r = run(["limits", "slack-sling", str(obj)])
    assert r.exit_code == 1 and "mass_kg: missing" in r.output and "stages: missing" in r.output
    r = run(["operability", "a44007", "--limit", str(examples / "limit_heading_tp.csv")], db)
    assert r.exit_code == 1 and "wave_dir" in r.output


@pytest.mark.parametrize(
    "cmd",
    [
        ["limits"],
        ["limits", "from-rao"],
        ["limits", "from-response"],
        ["limits", "barge-hit"],
        ["limits", "slack-sling"],
        ["scatter"],
        ["operability"],
    ],
)
def test_help_has_example(cmd):
    r = run(cmd + ["--help"])
    assert r.exit_code == 0 and "Example" in r.output


def test_scatter_table_states_limit_curve_conversion(db, tmp_path):
    tp_table = tmp_path / "tp.csv"
    tp_table.write_text("# name: tp limit\ntp,hs_max\n4,1.0\n20,3.0\n", encoding="utf-8")
    r = run(["scatter", "a44007", "--limit", str(tp_table)], db)
    assert r.exit_code == 0, r.output
    # the curve is drawn on the series' Tz axis: Tp = 1.4049 Tz (PM), and the output says so
    assert "note: tp limit: tp = 1.4049 tz (Pierson-Moskowitz)" in r.output
    r = run(["scatter", "a44007", "--sectors", "4"], db)
    assert r.exit_code == 1 and "error: direction sectors need 'wave_dir' in the series" in r.output


def test_out_in_a_missing_folder_is_one_error_line(tmp_path):
    r = run(
        ["limits", "barge-hit", "--hoist-speed", "0.3", "--out", str(tmp_path / "nope" / "t.csv")]
    )
    assert r.exit_code == 1
    assert r.output.startswith(
        f"error: {tmp_path / 'nope' / 't.csv'}: cannot write: folder {tmp_path / 'nope'} does not "
        "exist"
    )


def test_operability_with_a_scalar_limit(db, examples):
    lim = str(examples / "limit_crane_tip.csv")
    r = run(
        [
            "operability",
            "a44007",
            "--limit",
            lim,
            "--limit",
            "tz_min=5",
            "--combine",
            "--by",
            "all",
            "--format",
            "json",
        ],
        db,
    )
    assert r.exit_code == 0, r.output
    rows = {(x["limit"], x["method"]): x for x in json.loads(r.stdout)}
    from wxops.weather.store import Store

    with Store(db, read_only=True) as st:
        frame = st.series("a44007")
    hs, tz = frame["hs"].to_numpy(), frame["tz"].to_numpy()
    valid = np.isfinite(hs) & np.isfinite(tz)
    t = load_limit_table(lim)
    want = (tz >= 5) & (hs < t.hs_max(tz))
    assert rows[("tz >= 5", "series")]["operability"] == pytest.approx(
        (tz[valid] >= 5).mean(), abs=1e-12
    )
    assert rows[("crane tip 1.0 m & tz >= 5", "series")]["operability"] == pytest.approx(
        want[valid].mean(), abs=1e-12
    )
    assert rows[("tz >= 5", "scatter")]["operability"] is None
    r = run(["operability", "a44007", "--limit", "wind_speed_max=15"], db)
    assert r.exit_code == 1 and "error: limit 'wind_speed < 15' needs 'wind_speed'" in r.output
