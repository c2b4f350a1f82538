"""CLI: ``forecasts``, ``alpha`` (lookup, tables, fit) and ``gonogo`` on hindcast-as-forecast data."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from wxops.cli import cli
from wxops.weather.alpha import load_alpha_table
from wxops.weather.alpha_fit import fit_site_alpha
from wxops.weather.hindcast_forecast import hindcast_as_forecast
from wxops.weather.ingest import ingest_files
from wxops.weather.store import Store


@pytest.fixture(scope="module")
def db(tmp_path_factory, real_data):
    d = tmp_path_factory.mktemp("cli_forecast")
    path = d / "w.duckdb"
    with Store(path) as s:
        ingest_files(
            s,
            [real_data / "nora10" / "NORA_test.txt"],
            site="field",
            kind="hindcast",
            dataset="nora10",
            progress=False,
        )
        h = s.series("field", ["hs", "tp", "wind_speed", "wave_dir"], "1979-01-01", "1979-12-31")
        fc = hindcast_as_forecast(h, ["1979-12-15T00:00Z", "1979-12-15T12:00Z"], horizon_h=84)
        fc.to_csv(d / "met.csv", index=False)
        ingest_files(
            s, [d / "met.csv"], site="field", kind="forecast", dataset="met", progress=False
        )
        iss = pd.date_range("1979-01-01T00Z", periods=40, freq="24h")
        a = hindcast_as_forecast(
            h,
            iss,
            horizon_h=72,
            variables=["hs"],
            bias_by_band_m={1: 0.2, 2: 0.1},
            std_by_lead_h={0: 0.1, 72: 0.6},
            seed=1,
        )
        a.to_csv(d / "arch.csv", index=False)
        ingest_files(
            s, [d / "arch.csv"], site="field", kind="forecast", dataset="arch", progress=False
        )
    return path


def _run(args):
    return CliRunner().invoke(cli, args, catch_exceptions=False)


def test_alpha_lookup_json():
    r = _run(["alpha", "--t-pop", "12", "--op-lim", "3.5", "--format", "json"])
    d = json.loads(r.output)
    assert r.exit_code == 0 and d["table"] == "os-h101-4-1"
    assert d["alpha"] == pytest.approx(0.7825) and d["op_wf"] == pytest.approx(2.73875)
    r = _run(["alpha", "--t-pop", "12", "--op-lim", "2.5", "--format", "json"])
    assert (
        '"alpha": 0.7675,' in r.output and '"op_wf": 1.91875,' in r.output
    )  # no 0.7675000000000001
    r = _run(
        [
            "alpha",
            "--t-pop",
            "24",
            "--op-lim",
            "15",
            "--table",
            "os-h101-4-6",
            "--column",
            "lt_0.5_10yr",
            "--format",
            "json",
        ]
    )
    assert json.loads(r.output)["op_wf"] == pytest.approx(12.0)
    r = _run(["alpha", "--t-pop", "80", "--op-lim", "2"])
    assert r.exit_code == 1 and r.output.startswith(
        "error: alpha table os-h101-4-1: T_POP 80 h is beyond"
    )
    r = _run(["alpha", "--t-pop", "12", "--op-lim", "0.5"])
    assert r.exit_code == 1 and "case by case" in r.output
    r = _run(["alpha", "tables", "--format", "json"])
    assert [t["name"] for t in json.loads(r.output)][0] == "os-h101-4-1"


def test_alpha_user_file(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("t_pop_h,1,2\n24,0.7,0.8\n")
    d = json.loads(
        _run(
            ["alpha", "--t-pop", "10", "--op-lim", "1.5", "--table", str(p), "--format", "json"]
        ).output
    )
    assert d["alpha"] == pytest.approx(0.75) and d["table"] == "t"


def test_forecasts_lists_issues(db):
    rows = json.loads(
        _run(["--db", str(db), "forecasts", "field", "--dataset", "met", "--format", "json"]).output
    )
    assert [r["issued"] for r in rows] == ["1979-12-15T00:00:00Z", "1979-12-15T12:00:00Z"]
    assert all(r["horizon_h"] == 84 and r["step_h"] == 3 and r["n_steps"] == 29 for r in rows)


def test_gonogo_json_and_exit_codes(db, repo_root):
    op = str(repo_root / "data" / "examples" / "operation_spool_lift.toml")
    gonogo = ["--db", str(db), "gonogo", "field", op, "--now", "1979-12-15T14:00Z"]
    r = _run([*gonogo, "--format", "json", "--exit-code"])
    assert r.exit_code == 10
    d = json.loads(r.output)
    for k in (
        "operation",
        "issued",
        "t_r_h",
        "limits",
        "decision",
        "planned_start",
        "reason",
        "earliest_go",
        "go_windows",
    ):
        assert k in d
    assert d["issued"] == "1979-12-15T12:00:00Z" and d["t_r_h"] == 18
    assert d["limits"]["hs"]["op_wf"] == pytest.approx(2.5 * 0.7675)
    assert d["limits"]["wind_speed"]["op_wf"] == pytest.approx(12.75)
    assert d["decision"] == "NO-GO" and d["earliest_go"] == "1979-12-16T03:00:00Z"
    # the earliest GO start is GO; the whole window 03:00 .. 21:00 is below OP_WF
    r = _run([*gonogo, "--start", "1979-12-16T03:00Z", "--format", "json", "--exit-code"])
    assert r.exit_code == 0 and json.loads(r.output)["decision"] == "GO"
    # replay as of 10:00: the 12:00 issue did not exist yet -> the 00:00 issue is used
    d = json.loads(
        _run(
            [
                "--db",
                str(db),
                "gonogo",
                "field",
                op,
                "--now",
                "1979-12-15T10:00Z",
                "--format",
                "json",
            ]
        ).output
    )
    assert d["issued"] == "1979-12-15T00:00:00Z"
    # stale: the 00:00 issue as of 14:00 is 14 h old
    d = json.loads(
        _run(
            [
                "--db",
                str(db),
                "gonogo",
                "field",
                op,
                "--issued",
                "1979-12-15T00:00Z",
                "--now",
                "1979-12-15T14:00Z",
                "--format",
                "json",
            ]
        ).output
    )
    assert d["decision"] == "NO-GO" and "stale forecast" in d["reason"] and d["earliest_go"] is None
    r = _run(["--db", str(db), "gonogo", "field", op, "--now", "1979-12-15T14:00Z"])
    assert r.exit_code == 0 and "NO-GO" in r.output and "earliest_go" in r.output


def test_gonogo_network_operation(db, repo_root):
    op = str(repo_root / "data" / "examples" / "operation_module_lift.toml")
    d = json.loads(
        _run(
            [
                "--db",
                str(db),
                "gonogo",
                "field",
                op,
                "--start",
                "1979-12-15T12:00Z",
                "--now",
                "1979-12-15T14:00Z",
                "--format",
                "json",
            ]
        ).output
    )
    assert d["decision"] == "NO-GO" and d["reason"].startswith("load-out: wind_speed forecast 13.6")
    checked = {a["name"]: a for a in d["activities"] if a["checked"]}
    assert set(checked) == {"load-out", "approach and rig", "lift", "set-down"}
    assert checked["set-down"]["start"] == "1979-12-18T04:00:00Z"  # 12+8+30+6+8 h after the start


#: `wxops alpha fit` of the archive 'arch' against the NORA10 hindcast of site 'field'
ALPHA_FIT = [
    "alpha",
    "fit",
    "field",
    "--forecast-dataset",
    "arch",
    "--truth-dataset",
    "nora10",
    "--min-count",
    "10",
]


def test_alpha_fit_matches_library(db):
    r = _run(["--db", str(db), *ALPHA_FIT, "--format", "json"])
    assert r.exit_code == 0, r.output
    rows = json.loads(r.output)
    with Store(db, read_only=True) as s:
        arch = s.forecast_archive("field", variables=["hs"], dataset="arch")
        truth = s.series("field", ["hs"], kind="hindcast", dataset="nora10", regular=False)
    ref = fit_site_alpha(arch, truth, min_count=10).table.to_frame()
    std = load_alpha_table().to_frame()
    assert [r["t_pop_h"] for r in rows] == [12, 24, 36, 48, 72]
    for row in rows:
        for c in ("1", "2", "4", "6"):
            v = ref.loc[row["t_pop_h"], c]
            assert (
                (row[f"{c} m site"] is None)
                if np.isnan(v)
                else row[f"{c} m site"] == pytest.approx(v)
            )
            assert row[f"{c} m 4-1"] == pytest.approx(std.loc[row["t_pop_h"], c])
    assert rows[0]["2 m site"] is not None


def test_alpha_fit_writes_a_user_table(db, tmp_path):
    out = tmp_path / "site.csv"
    r = _run(
        [
            "--db",
            str(db),
            *ALPHA_FIT,
            "--t-pop",
            "12,24",
            "--op-lim",
            "2,3",
            "--out",
            str(out),
            "--format",
            "json",
        ]
    )
    assert r.exit_code == 0, r.output
    rows = json.loads(r.output[r.output.index("[") :])
    t = load_alpha_table(out)
    assert t.rows_h.tolist() == [12.0, 24.0] and t.columns == (2.0, 3.0)
    # the file keeps every digit of the fit (shortest exact text), as the JSON does
    np.testing.assert_array_equal(t.values[:, 0], [rows[0]["2 m site"], rows[1]["2 m site"]])
    np.testing.assert_array_equal(t.values[:, 1], [rows[0]["3 m site"], rows[1]["3 m site"]])
    assert rows[0]["3 m 4-1"] == pytest.approx(0.775)  # Table 4-1 by its own rule at 3 m
    d = json.loads(
        _run(
            ["alpha", "--t-pop", "12", "--op-lim", "2.5", "--table", str(out), "--format", "json"]
        ).output
    )
    assert d["alpha"] == pytest.approx(t.values[0].mean(), abs=1e-4)
    r = _run(
        [
            "--db",
            str(db),
            "alpha",
            "fit",
            "field",
            "--forecast-dataset",
            "arch",
            "--truth-dataset",
            "nora10",
            "--out",
            str(tmp_path / "x.csv"),
        ]
    )
    assert r.exit_code == 1 and "not enough pairs" in r.output


def test_gonogo_bad_times_are_value_errors(db, repo_root):
    op = str(repo_root / "data" / "examples" / "operation_spool_lift.toml")
    for opt in (
        "--now",
        "--start",
        "--issued",
    ):  # a bad value: one error line, exit 1 (wxops/params.py)
        r = CliRunner().invoke(cli, ["--db", str(db), "gonogo", "field", op, opt, "garbage"])
        assert r.exit_code == 1 and r.output.startswith(f"error: {opt}: must be an ISO 8601 time")
        assert "Traceback" not in r.output
