"""Fleet files through the CLI: network check, simulate (--per-start), campaign --rank-by/--compare."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from wxops.cli import cli

EXAMPLES = Path(__file__).resolve().parents[1] / "data" / "examples"
FLEET = EXAMPLES / "campaign_fleet.toml"
ONE = EXAMPLES / "campaign_one_vessel.toml"


@pytest.fixture(scope="module")
def db(tmp_path_factory) -> Path:
    """A synthetic 3-year hourly record with hs and wind_speed (and one long gap)."""
    d = tmp_path_factory.mktemp("fleet")
    idx = pd.date_range("2001-01-01", periods=3 * 8760, freq="h", tz="UTC")
    rng = np.random.default_rng(5)
    season = 1 + 0.5 * np.cos(2 * np.pi * idx.day_of_year.to_numpy() / 365.25)
    hs = np.clip(
        season * (0.9 + 0.35 * np.abs(np.cumsum(rng.normal(0, 0.05, len(idx))) % 2)), 0.1, None
    )
    hs[5000:5400] = np.nan
    csv = d / "s.csv"
    pd.DataFrame(
        {
            "time": idx.strftime("%Y-%m-%dT%H:%M:%SZ"),
            "hs": hs.round(3),
            "wind_speed": (4 + 3 * hs).round(2),
        }
    ).to_csv(csv, index=False)
    path = d / "s.duckdb"
    r = CliRunner().invoke(cli, ["--db", str(path), "ingest", str(csv), "--site", "syn"])
    assert r.exit_code == 0, r.output
    return path


def run(db: Path, *args: str) -> tuple[int, str]:
    r = CliRunner().invoke(cli, ["--db", str(db), *args])
    return r.exit_code, r.output


def test_network_check_prints_trips_nominal_duration_and_cost(db):
    code, out = run(db, "network", "check", str(FLEET), "--format", "json")
    assert code == 0, out
    d = json.loads(out)
    assert d["nominal_duration_h"] == 1694
    assert {v["vessel"]: v["trips"] for v in d["vessels"]} == {"jack-up": 0, "feeder": 15}
    code, out = run(db, "network", "check", str(FLEET))
    assert code == 0 and "without weather (1 h steps): 1694 h, cost 16,470,417 EUR" in out


def test_simulate_json_and_per_start_columns(db, tmp_path):
    ps = tmp_path / "ps.csv"
    code, out = run(
        db,
        "simulate",
        "syn",
        str(FLEET),
        "--start-months",
        "Apr-May",
        "--format",
        "json",
        "--per-start",
        str(ps),
    )
    assert code == 0, out
    d = json.loads(out)
    assert d["n_censored"] == d["n_censored_end"] + d["n_censored_gap"]
    assert d["n_censored_gap"] > 0  # the 400 h gap in the first summer
    for key in ("cost_p10", "cost_p50", "cost_p90", "cost_mean", "co2_p50_t"):
        assert key in d["by_period"][0]
    df = pd.read_csv(ps, keep_default_na=False)
    for c in ("cost", "fuel_t", "co2_t", "jack-up_working_h", "feeder_waiting_h", "feeder_port_h"):
        assert c in df.columns
    assert set(df["censored"]) <= {"", "gap", "end"}
    ok = df[df["censored"] == ""]
    states = [c for c in df.columns if c.startswith("jack-up_")]
    # The installation vessel is mobilised at the start (mobilisation_h = 0) and released last
    # or with the feeder: its hours are at most the duration.
    assert (ok[states].astype(float).sum(axis=1) <= ok["duration_h"].astype(float) + 1e-9).all()


def test_campaign_rank_by_and_compare(db):
    code, out = run(
        db,
        "campaign",
        "syn",
        str(FLEET),
        "--start-months",
        "Apr-Jun",
        "--rank-by",
        "cost_p90",
        "--format",
        "json",
    )
    assert code == 0, out
    r = json.loads(out)["ranking"]
    assert [x["cost_p90"] for x in r] == sorted(x["cost_p90"] for x in r)
    code, out = run(
        db, "campaign", "syn", str(ONE), "--start-months", "May", "--compare", str(FLEET)
    )
    assert code == 0, out
    assert "uncensored in both (paired)" in out and "d_cost_p50" in out and "p_a_cheaper" in out


def test_compare_is_paired_against_the_per_start_rows(db, tmp_path):
    """docs/methods.md 9: the comparison's numbers by hand from the two per-start files: the
    starts uncensored in both, percentiles of A - B, shares where A is cheaper and faster."""
    rows = {}
    for name, f in (("a", ONE), ("b", FLEET)):
        path = tmp_path / f"{name}.parquet"  # full precision (the CSV's is another matter)
        code, out = run(
            db, "simulate", "syn", str(f), "--start-months", "Jun-Aug", "--per-start", str(path)
        )
        assert code == 0, out
        rows[name] = pd.read_parquet(path)
    a, b = rows["a"], rows["b"]
    assert (a["start"] == b["start"]).all()
    both = (a["censored"] == "") & (b["censored"] == "")
    month = pd.to_datetime(a["start"]).dt.month
    code, out = run(
        db,
        "campaign",
        "syn",
        str(ONE),
        "--start-months",
        "Jun-Aug",
        "--compare",
        str(FLEET),
        "--format",
        "json",
    )
    assert code == 0, out
    got = {r["period"]: r for r in json.loads(out)["comparison"]}
    for m, label in ((6, "Jun"), (7, "Jul"), (8, "Aug")):
        sel = both & (month == m)
        dd = (a["duration_h"] - b["duration_h"])[sel].to_numpy()
        dc = (a["cost"] - b["cost"])[sel].to_numpy()
        dco2 = (a["co2_t"] - b["co2_t"])[sel].to_numpy()
        r = got[label]
        assert r["n_paired"] == sel.sum() > 0
        for q in (10, 50, 90):
            assert r[f"d_duration_p{q}_h"] == pytest.approx(np.percentile(dd, q))
            assert r[f"d_cost_p{q}"] == pytest.approx(np.percentile(dc, q))
            assert r[f"d_co2_p{q}_t"] == pytest.approx(np.percentile(dco2, q), abs=1e-6)
        assert r["p_a_cheaper"] == pytest.approx((dc < 0).mean())
        assert r["p_a_faster"] == pytest.approx((dd < 0).mean())


def test_fleet_errors_exit_1_with_every_problem(db, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        'name = "b"\n[port]\n[[vessel]]\nname = "v"\nspeed_kn = 0\ncapacity = 0\n'
        '[items]\ncount = 1\n[[items.activity]]\nname = "x"\nduration_h = 1\n'
    )
    code, out = run(db, "simulate", "syn", str(bad))
    assert code == 1
    assert "3 problems in fleet file" in out and "port.distance_nm: missing" in out
    assert "vessel[0].speed_kn" in out and "vessel[0].capacity" in out
    assert "Traceback" not in out
    code, out = run(db, "simulate", "syn", str(FLEET), "--perturb", "sd=0.2,n=2,seed=1")
    assert code == 1 and "--perturb: not available for fleet files" in out


@pytest.mark.slow
def test_report_campaign_section_takes_fleet_files(db, tmp_path):
    cfg = tmp_path / "report.toml"
    cfg.write_text(
        f'sections = ["campaign"]\n[campaign]\nnetworks = ["{FLEET}", "{ONE}"]\n'
        'starts = "2001-04-01,2001-05-01,2002-04-01,2002-05-01"\n'
    )
    out = tmp_path / "r.html"
    code, text = run(db, "report", "syn", "--config", str(cfg), "--out", str(out))
    assert code == 0, text
    html = out.read_text()
    for title in (
        "cost by start month",
        "vessel states of the median start",
        "fleet options compared",
    ):
        assert title in html, title


def test_rank_by_p90_also_ranks_plain_networks_and_cost_needs_a_fleet(db, tmp_path):
    net = tmp_path / "n.toml"
    net.write_text(
        'name = "n"\n[[activity]]\nname = "lift"\nduration_h = 12\nlimits = { hs_max = 1.5 }\n'
    )
    code, out = run(db, "campaign", "syn", str(net), "--rank-by", "p90", "--format", "json")
    assert code == 0, out
    r = json.loads(out)["ranking"]
    assert [x["p90_h"] for x in r] == sorted(x["p90_h"] for x in r)
    assert [x["rank"] for x in r] == list(range(1, len(r) + 1))
    code, out = run(db, "campaign", "syn", str(net), "--rank-by", "cost_p50")
    assert code == 1 and "for fleet files" in out
