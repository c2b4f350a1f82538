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
    res = CliRunner().invoke(
        cli, ["--db", str(path), "ingest", str(real_data / NORA3), "--site", "n3"]
    )
    assert res.exit_code == 0, res.output
    return path


def run(db, *args):
    return CliRunner().invoke(cli, ["--db", str(db), *args])


def test_persistence_json(db):
    res = run(db, "persistence", "n3", "--hs", "1,2", "--by", "month", "--format", "json")
    assert res.exit_code == 0, res.output
    rows = json.loads(res.stdout)
    assert isinstance(rows, list) and len(rows) == 24
    need = {
        "criterion",
        "period",
        "Ttot_h",
        "Nc",
        "Ns",
        "tau_c_h",
        "tau_s_h",
        "Tc_h",
        "Ts_h",
        "censored_calm",
        "censored_storm",
        "weibull_calm",
    }
    assert need <= rows[0].keys()
    assert set(rows[0]["weibull_calm"]) >= {"scale_h", "shape", "ks", "method"}
    assert rows[0]["criterion"] == "hs < 1" and rows[0]["period"] == "Jan"
    r = rows[0]
    assert r["Ttot_h"] == pytest.approx(r["Tc_h"] + r["Ts_h"])
    assert r["tau_c_h"] == pytest.approx(r["Tc_h"] / r["Nc"])
    assert "ONLY 1.0 YEARS OF DATA" in res.stderr


def test_persistence_table_and_criterion(db):
    res = run(
        db,
        "persistence",
        "n3",
        "--criterion",
        "hs < 2 and wind_speed < 12",
        "--by",
        "season",
        "--season",
        "summer=Apr-Sep",
        "--season",
        "winter=Oct-Mar",
        "--mode",
        "interpolate",
        "--weibull",
        "censored",
    )
    assert res.exit_code == 0, res.output
    assert "summer" in res.stdout and "winter" in res.stdout
    assert (
        "step 1 h, 8784 samples, 0.0 % missing, 0.0 % filled (gaps <= 6 h): 100.0 % usable "
        "= 100.0 % present + 0.0 % filled, 1 segment(s); interpolate mode"
    ) in res.stdout


def test_windows_json(db):
    res = run(
        db, "windows", "n3", "--hs", "2", "--durations", "6,24", "--format", "json", "--by", "month"
    )
    assert res.exit_code == 0, res.output
    rows = json.loads(res.stdout)
    assert len(rows) == 24
    need = {
        "criterion",
        "period",
        "duration_h",
        "p_window",
        "wait_mean_h",
        "wait_p50_h",
        "wait_p90_h",
        "n_windows",
        "censored",
        "p_year_with_window",
    }
    assert need <= rows[0].keys()
    six = {r["period"]: r for r in rows if r["duration_h"] == 6}
    day = {r["period"]: r for r in rows if r["duration_h"] == 24}
    assert all(day[m]["p_window"] <= six[m]["p_window"] for m in six)


def test_extremes_warns_loudly(db):
    res = run(db, "extremes", "n3", "--n-boot", "20", "--format", "csv")
    assert res.exit_code == 0, res.output
    assert res.stdout.splitlines()[0].startswith("period,return_period_y,value,ci_low,ci_high")
    assert "warning: RECORD COVERS ONLY 1.0 YEARS" in res.stderr


def test_extremes_by_season_includes_the_year(db):
    res = run(
        db,
        "extremes",
        "n3",
        "--by",
        "season",
        "--return-periods",
        "1,10",
        "--n-boot",
        "10",
        "--format",
        "json",
    )
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    rows = out["rows"]
    assert isinstance(out["warnings"], list)
    assert [r["period"] for r in rows[:2]] == ["all", "all"]
    assert {r["period"] for r in rows} == {"all", "DJF", "MAM", "JJA", "SON"}
    from wxops.weather.errors import RecordLengthWarning
    from wxops.weather.extremes.analysis import return_levels
    from wxops.weather.store import Store

    with Store(db, read_only=True) as store, pytest.warns(RecordLengthWarning):
        year = return_levels(store.series("n3"), "hs", by="all", return_periods=[1, 10], n_boot=10)
    assert [r["value"] for r in rows[:2]] == pytest.approx(year["value"].tolist())


@pytest.mark.parametrize(
    "args, msg",
    [
        (["persistence", "n3", "--hs", "-1"], "positive"),
        (["persistence", "n3", "--hs", "abc"], "not a number"),
        (["persistence", "n3", "--hs", "0"], "positive"),
        (["persistence", "n3", "--criterion", "hs <"], "expected a variable or a number"),
        (["persistence", "n3", "--criterion", "hz < 2"], "unknown variable 'hz'"),
        (["persistence", "n3", "--criterion", "__import__('os').system('id')"], "not allowed"),
        (["persistence", "n3", "--criterion", "hs < 2; rm -rf /"], "unexpected character ';'"),
        (["persistence", "n3", "--hs", "30"], "no complete calm or storm event"),
        (["persistence", "n3", "--hs", "2", "--start", "2010-01-01"], "empty period"),
        (
            [
                "persistence",
                "n3",
                "--hs",
                "2",
                "--by",
                "season",
                "--season",
                "x=Jan-Feb",
                "--end",
                "2000-01-01 05:00",
            ],
            "no complete",
        ),
        (
            [
                "windows",
                "n3",
                "--hs",
                "2",
                "--durations",
                "24",
                "--by",
                "season",
                "--season",
                "x=Jun-Aug",
                "--end",
                "2000-03-01",
            ],
            "season 'x' has no data",
        ),
        (["windows", "n3", "--hs", "2", "--durations", "0"], "positive"),
        (
            ["windows", "n3", "--criterion", "current_speed < 1", "--durations", "6"],
            "available variables",
        ),
        (["extremes", "n3", "--return-periods", "1,x"], "not a number"),
    ],
)
def test_errors_exit_1_with_one_line(db, args, msg):
    res = run(db, *args)
    assert res.exit_code == 1, res.output
    err = [ln for ln in res.stderr.splitlines() if ln.startswith("error:")]
    assert len(err) == 1 and msg in err[0], res.stderr


def test_usage_errors_exit_2(db):
    assert run(db, "persistence", "n3").exit_code == 2
    assert (
        run(db, "windows", "n3", "--hs", "2", "--criterion", "hs < 1", "--durations", "6").exit_code
        == 2
    )


def test_help_has_examples():
    for cmd in ("persistence", "windows", "extremes"):
        res = CliRunner().invoke(cli, [cmd, "--help"])
        assert res.exit_code == 0 and f"wxops {cmd} field" in res.output


def test_default_table_is_compact_csv_has_everything(db):
    res = run(db, "persistence", "n3", "--hs", "1,2")
    assert res.exit_code == 0, res.output
    header = next(ln for ln in res.stdout.splitlines() if ln.startswith("criterion"))
    cols = header.split()
    assert cols == [
        "criterion",
        "period",
        "Ttot_h",
        "Nc",
        "Ns",
        "tau_c_h",
        "tau_s_h",
        "Tc_h",
        "Ts_h",
        "censored_calm",
        "censored_storm",
        "wc_scale_h",
        "wc_shape",
        "wc_ks",
        "wc_supported",
    ]
    assert "--view" in res.stdout  # says where the other columns are
    csv_res = run(db, "persistence", "n3", "--hs", "1,2", "--format", "csv")
    head = csv_res.stdout.splitlines()[0].split(",")
    assert {
        "wc_scale_h",
        "ws_shape",
        "graham_A_h",
        "tau_c_h_p90",
        "data_years",
        "tau_c_fhs_h",
    } <= set(head)
    js = json.loads(run(db, "persistence", "n3", "--hs", "1,2", "--format", "json").stdout)
    row = dict(zip(head, csv_res.stdout.splitlines()[1].split(",")))
    assert float(row["wc_scale_h"]) == pytest.approx(js[0]["weibull_calm"]["scale_h"])
    assert float(row["ws_shape"]) == pytest.approx(js[0]["weibull_storm"]["shape"])


def test_views_show_graham_fit_and_spread(db):
    js = json.loads(run(db, "persistence", "n3", "--hs", "1,1.5,2,3", "--format", "json").stdout)
    # independent regression of ln tau_c on ln(-ln F) over the four thresholds (docs/methods.md 2.3)
    import numpy as np

    x = np.log(-np.log([r["p_calm"] for r in js]))
    slope, icpt = np.polyfit(x, np.log([r["tau_c_h"] for r in js]), 1)
    res = run(db, "persistence", "n3", "--hs", "1,1.5,2,3", "--view", "approx", "--format", "csv")
    rows = [
        dict(zip(res.stdout.splitlines()[0].split(","), ln.split(",")))
        for ln in res.stdout.splitlines()[1:]
    ]
    assert len(rows) == 4
    assert float(rows[0]["graham_A_h"]) == pytest.approx(np.exp(icpt), rel=1e-9)
    assert float(rows[0]["graham_beta"]) == pytest.approx(-1 / slope, rel=1e-9)
    sp = run(db, "persistence", "n3", "--hs", "2", "--by", "month", "--view", "spread")
    assert sp.exit_code == 0 and "tau_c_h_p50" in sp.stdout


def test_t_prime_functions_fitted_and_empirical_from_cli(db):
    from scipy import integrate, stats

    res = run(db, "persistence", "n3", "--hs", "2", "--t-prime", "12,48", "--format", "json")
    assert res.exit_code == 0, res.output
    r = json.loads(res.stdout)[0]
    w = r["weibull_calm"]
    dist = stats.weibull_min(w["shape"], scale=w["scale_h"])
    mean = integrate.quad(lambda t: t * dist.pdf(t), 0, float("inf"))[0]
    assert [f["t_prime_h"] for f in r["duration_functions"]] == [12.0, 48.0]
    for f in r["duration_functions"]:
        part = integrate.quad(lambda t: t * dist.pdf(t), 0, f["t_prime_h"])[0]
        assert f["lambda_fit"] == pytest.approx(part / mean, rel=1e-6)
        assert f["n_shorter_fit"] == pytest.approx(dist.cdf(f["t_prime_h"]) * r["Nc"], rel=1e-9)
        assert f["tau_shorter_h_fit"] == pytest.approx(part / dist.cdf(f["t_prime_h"]), rel=1e-6)
        assert f["p_calm_longer_emp"] == pytest.approx(r["p_calm"] * (1 - f["lambda_emp"]))
        assert 0 < f["n_shorter_emp"] <= r["Nc"]
    table = run(db, "persistence", "n3", "--hs", "2", "--t-prime", "12,48")
    assert "8.5.2.5-6" in table.stdout and "lambda_emp" in table.stdout
    long = run(
        db,
        "persistence",
        "n3",
        "--hs",
        "2",
        "--t-prime",
        "12,48",
        "--view",
        "functions",
        "--format",
        "csv",
    ).stdout.splitlines()
    assert len(long) == 3 and long[0].split(",")[6:8] == ["t_prime_h", "lambda_fit"]
    assert float(long[2].split(",")[7]) == pytest.approx(r["duration_functions"][1]["lambda_fit"])


@pytest.mark.parametrize(
    "args, msg",
    [
        (["persistence", "n3", "--hs", "2", "--t-prime", "0"], "positive"),
        (["persistence", "n3", "--hs", "2", "--t-prime", "-5"], "positive"),
        (["persistence", "n3", "--hs", "2", "--t-prime", "x"], "not a number"),
        (["windows", "n3", "--hs", "0", "--durations", "6"], "positive"),
        (["windows", "n3", "--hs", "abc", "--durations", "6"], "not a number"),
    ],
)
def test_more_errors_exit_1(db, args, msg):
    res = run(db, *args)
    assert res.exit_code == 1, res.output
    err = [ln for ln in res.stderr.splitlines() if ln.startswith("error:")]
    assert len(err) == 1 and msg in err[0], res.stderr


def test_view_functions_needs_t_prime(db):
    assert run(db, "persistence", "n3", "--hs", "2", "--view", "functions").exit_code == 2


@pytest.fixture(scope="module")
def db10(real_data, tmp_path_factory):
    """NDBC 46097, August 2019: 10-min grid, waves only at hh:10 (83 % markers)."""
    path = tmp_path_factory.mktemp("cli10") / "wx.duckdb"
    res = CliRunner().invoke(
        cli,
        [
            "--db",
            str(path),
            "ingest",
            str(real_data / "ndbc" / "46097h201908qc.txt"),
            "--site",
            "b",
            "--kind",
            "measured",
        ],
    )
    assert res.exit_code == 0, res.output
    return path


def test_ten_minute_record(db10, real_data):
    import numpy as np
    import pandas as pd

    table = run(db10, "persistence", "b", "--hs", "1.5")
    # a 10-min grid holding hourly waves: the filled share says why usable exceeds present
    assert (
        "step 10 min, 4464 samples, 83.3 % missing, 83.2 % filled (gaps <= 6 h): 99.9 % "
        "usable = 16.7 % present + 83.2 % filled"
    ) in table.stdout, table.stdout
    res = run(db10, "persistence", "b", "--hs", "1.5", "--format", "json")
    assert res.exit_code == 0, res.output
    r = json.loads(res.stdout)[0]
    assert r["step_h"] == pytest.approx(1 / 6)
    # the length warning counts the usable (gap-filled) month, not the 17 % raw wave samples
    assert "ONLY 0.08 YEARS (31 DAYS) OF DATA" in res.stderr
    # oracle: read the file with pandas, interpolate hs inside gaps <= 6 h in time
    d = pd.read_csv(real_data / "ndbc" / "46097h201908qc.txt", sep=r"\s+", skiprows=2, header=None)
    t = pd.to_datetime(dict(year=d[0], month=d[1], day=d[2], hour=d[3], minute=d[4]))
    hs = pd.Series(d[8].where(d[8] < 99).to_numpy(), index=t)
    filled = hs.interpolate(method="time", limit_area="inside", limit=36)
    known = filled.notna().to_numpy()
    assert r["p_calm"] == pytest.approx(float((filled[known] < 1.5).mean()), rel=1e-12)
    # every known step lies in exactly one (complete or censored) event
    total = r["Tc_h"] + r["Ts_h"] + r["censored_calm_h"] + r["censored_storm_h"]
    assert total == pytest.approx(known.sum() / 6)
    ext = run(db10, "extremes", "b", "--n-boot", "0", "--annual", "fit", "--format", "json")
    assert ext.exit_code == 0 and "31 DAYS" in ext.stderr
    e = json.loads(ext.stdout)["rows"][0]
    # the rate is per year of covered time (hourly waves count 1 h each, not 10 min)
    assert e["n_peaks"] / e["rate_per_year"] == pytest.approx(known.sum() / 6 / 8765.82, rel=1e-9)
    assert "no fit" in e["note"]
    w = run(db10, "windows", "b", "--hs", "1.5", "--durations", "6,24", "--format", "json")
    assert w.exit_code == 0, w.output
    p6, p24 = (x["p_window"] for x in json.loads(w.stdout))
    assert 0 < p24 < p6 < 1
    assert np.isfinite(p6)


def test_by_year_table_ends_with_the_spread(db):
    res = run(db, "persistence", "n3", "--hs", "2", "--by", "year")
    assert res.exit_code == 0, res.output
    assert "across the years" in res.stdout and "tau_c_p50_h" in res.stdout  # pXX before the unit
    js = json.loads(
        run(db, "persistence", "n3", "--hs", "2", "--by", "year", "--format", "json").stdout
    )
    assert [r["period"] for r in js] == ["2000"]  # JSON: the years only
    a = json.loads(run(db, "persistence", "n3", "--hs", "2", "--format", "json").stdout)[0]
    # one complete year: its value is every percentile
    assert a["n_years"] == 1 and a["tau_c_h_p10"] == pytest.approx(js[0]["tau_c_h"])
    last = res.stdout.strip().splitlines()[-1].split()
    assert float(last[last.index("all") + 3]) == pytest.approx(a["tau_c_h_p10"], rel=1e-4)
