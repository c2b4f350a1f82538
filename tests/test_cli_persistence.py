"""CLI: persistence, windows, extremes end to end on a store built from a real file."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from wxops.cli import cli

NORA3 = "nora3/NORA3_wind_wave_lon1.32_lat53.324_20000101_20001231.csv"


@pytest.fixture(scope="module")
def db(real_data, tmp_path_factory):
    path = tmp_path_factory.mktemp("cli") / "wx.duckdb"
    res = CliRunner().invoke(cli, ["--db", str(path), "ingest", str(real_data / NORA3),
                                   "--site", "n3"])
    assert res.exit_code == 0, res.output
    return path


def run(db, *args):
    return CliRunner().invoke(cli, ["--db", str(db), *args])


def test_persistence_json(db):
    res = run(db, "persistence", "n3", "--hs", "1,2", "--by", "month", "--format", "json")
    assert res.exit_code == 0, res.output
    rows = json.loads(res.stdout)
    assert isinstance(rows, list) and len(rows) == 24
    need = {"criterion", "period", "Ttot_h", "Nc", "Ns", "tau_c_h", "tau_s_h", "Tc_h", "Ts_h",
            "censored_calm", "censored_storm", "weibull_calm"}
    assert need <= rows[0].keys()
    assert set(rows[0]["weibull_calm"]) >= {"scale_h", "shape", "ks", "method"}
    assert rows[0]["criterion"] == "hs < 1" and rows[0]["period"] == "Jan"
    r = rows[0]
    assert r["Ttot_h"] == pytest.approx(r["Tc_h"] + r["Ts_h"])
    assert r["tau_c_h"] == pytest.approx(r["Tc_h"] / r["Nc"])
    assert "ONLY 1.0 YEARS OF DATA" in res.stderr


def test_persistence_table_and_criterion(db):
    res = run(db, "persistence", "n3", "--criterion", "hs < 2 and wind_speed < 12",
              "--by", "season", "--season", "summer=Apr-Sep", "--season", "winter=Oct-Mar",
              "--mode", "interpolate", "--weibull", "censored")
    assert res.exit_code == 0, res.output
    assert "summer" in res.stdout and "winter" in res.stdout
    assert "step 1 h, 8784 samples, 0.0 % missing, 1 segment(s); interpolate mode" in res.stdout


def test_windows_json(db):
    res = run(db, "windows", "n3", "--hs", "2", "--durations", "6,24", "--format", "json",
              "--by", "month")
    assert res.exit_code == 0, res.output
    rows = json.loads(res.stdout)
    assert len(rows) == 24
    need = {"criterion", "period", "duration_h", "p_window", "wait_mean_h", "wait_p50_h",
            "wait_p90_h", "n_windows", "censored", "p_year_with_window"}
    assert need <= rows[0].keys()
    six = {r["period"]: r for r in rows if r["duration_h"] == 6}
    day = {r["period"]: r for r in rows if r["duration_h"] == 24}
    assert all(day[m]["p_window"] <= six[m]["p_window"] for m in six)


def test_extremes_warns_loudly(db):
    res = run(db, "extremes", "n3", "--n-boot", "20", "--format", "csv")
    assert res.exit_code == 0, res.output
    assert res.stdout.splitlines()[0].startswith("period,return_period_y,value,ci_low,ci_high")
    assert "warning: RECORD COVERS ONLY 1.0 YEARS" in res.stderr


@pytest.mark.parametrize("args, msg", [
    (["persistence", "n3", "--hs", "-1"], "positive"),
    (["persistence", "n3", "--hs", "abc"], "not a number"),
    (["persistence", "n3", "--hs", "0"], "positive"),
    (["persistence", "n3", "--criterion", "hs <"], "expected a variable or a number"),
    (["persistence", "n3", "--criterion", "hz < 2"], "unknown variable 'hz'"),
    (["persistence", "n3", "--criterion", "__import__('os').system('id')"], "not allowed"),
    (["persistence", "n3", "--criterion", "hs < 2; rm -rf /"], "unexpected character ';'"),
    (["persistence", "n3", "--hs", "30"], "no complete calm or storm event"),
    (["persistence", "n3", "--hs", "2", "--start", "2010-01-01"], "empty period"),
    (["persistence", "n3", "--hs", "2", "--by", "season", "--season", "x=Jan-Feb",
      "--end", "2000-01-01 05:00"], "no complete"),
    (["windows", "n3", "--hs", "2", "--durations", "24", "--by", "season", "--season",
      "x=Jun-Aug", "--end", "2000-03-01"], "season 'x' has no data"),
    (["windows", "n3", "--hs", "2", "--durations", "0"], "positive"),
    (["windows", "n3", "--criterion", "current_speed < 1", "--durations", "6"],
     "available variables"),
    (["extremes", "n3", "--return-periods", "1,x"], "not a number"),
])
def test_errors_exit_1_with_one_line(db, args, msg):
    res = run(db, *args)
    assert res.exit_code == 1, res.output
    err = [ln for ln in res.stderr.splitlines() if ln.startswith("error:")]
    assert len(err) == 1 and msg in err[0], res.stderr


def test_usage_errors_exit_2(db):
    assert run(db, "persistence", "n3").exit_code == 2
    assert run(db, "windows", "n3", "--hs", "2", "--criterion", "hs < 1",
               "--durations", "6").exit_code == 2


def test_help_has_examples():
    for cmd in ("persistence", "windows", "extremes"):
        res = CliRunner().invoke(cli, [cmd, "--help"])
        assert res.exit_code == 0 and f"wxops {cmd} field" in res.output
