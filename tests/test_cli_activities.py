"""CLI simulate and campaign end to end on a store built from the real NDBC 44007 buoy file.

The file (OMAE 2020 set A: hourly Hs/Tz with gaps) is ingested once per module; each test runs
``wxops simulate`` or ``wxops campaign`` on it and checks the statistics and files they write
against the per-start results or the hour-by-hour reference. ``wxops network``, calendars, the gap
rule and schedules on the bundled buoy are in ``tests/test_cli_networks.py``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from simulate_reference import reference

from wxops.cli import cli

NETWORK = """
name = "buoy lift"
[[activity]]
name = "transit"
duration_h = 8
mode = "interruptible"
limits = { hs_max = 3.0 }
[[activity]]
name = "lift"
duration_h = 6
contingency_h = 6
limits = { hs_max = 1.5, tz_min = 4 }
[[activity]]
name = "return"
duration_h = 10
mode = "interruptible"
limits = { hs_max = 3.0 }
"""


@pytest.fixture(scope="module")
def db(tmp_path_factory, real_data) -> Path:
    path = tmp_path_factory.mktemp("act") / "s.duckdb"
    r = CliRunner().invoke(
        cli,
        [
            "--db",
            str(path),
            "ingest",
            str(real_data / "omae2020" / "A.txt"),
            "--site",
            "buoy",
            "--kind",
            "measured",
        ],
    )
    assert r.exit_code == 0, r.output
    return path


@pytest.fixture()
def net(tmp_path) -> Path:
    p = tmp_path / "net.toml"
    p.write_text(NETWORK, encoding="utf-8")
    return p


def run(db: Path, *args: str) -> tuple[int, str]:
    r = CliRunner().invoke(cli, ["--db", str(db), *args])
    return r.exit_code, r.output


def test_per_start_equals_hour_by_hour_reference(db, net, tmp_path):
    import tomllib

    from wxops.weather.store import Store

    starts = [f"{y}-05-01" for y in range(1996, 2006)] + ["1999-11-15T07", "2003-02-01"]
    out = tmp_path / "starts.csv"
    code, text = run(
        db,
        "simulate",
        "buoy",
        str(net),
        "--starts",
        ",".join(starts),
        "--per-start",
        str(out),
        "--format",
        "json",
    )
    assert code == 0, text
    doc = json.loads(text)
    assert doc["network"] == "buoy lift" and doc["n_starts"] == len(starts)
    got = pd.read_csv(out, keep_default_na=False)
    assert list(got.columns[:4]) == ["start", "end", "duration_h", "wow_h"]
    assert got["start"].iloc[0] == "1996-05-01T00:00:00Z"

    s = Store(db, read_only=True)
    try:
        series = s.series("buoy")
    finally:
        s.close()
    idx = series.index
    cols = {c: series[c].to_list() for c in ("hs", "tz")}
    pos = [int(idx.searchsorted(pd.Timestamp(t, tz="UTC"))) for t in starts]
    ref = reference(tomllib.loads(NETWORK), cols, 1.0, pos)
    want = [math.nan if r is None else float(r - p) for r, p in zip(ref, pos)]
    dur = pd.to_numeric(got["duration_h"].replace("", np.nan))
    np.testing.assert_array_equal(dur.to_numpy(), np.array(want))
    assert doc["n_censored"] == sum(r is None for r in ref)
    for row, r in zip(got.itertuples(), ref):
        if r is None:
            assert row.end == ""
        else:
            assert pd.Timestamp(row.end) == idx[0] + pd.Timedelta(hours=r)
    # wow = duration - 24 h (8 + 6 + 10 with every step workable)
    np.testing.assert_array_equal(
        pd.to_numeric(got["wow_h"].replace("", np.nan)).to_numpy(), np.array(want) - 24.0
    )


def test_by_month_json_statistics(db, net):
    code, text = run(
        db,
        "simulate",
        "buoy",
        str(net),
        "--start-months",
        "Apr-Sep",
        "--deadline-h",
        "48",
        "--format",
        "json",
    )
    assert code == 0, text
    doc = json.loads(text)
    periods = doc["by_period"]
    assert [p["period"] for p in periods] == ["Apr", "May", "Jun", "Jul", "Aug", "Sep"]
    assert sum(p["n"] for p in periods) == doc["n_starts"] - doc["n_censored"]
    for p in periods:
        assert p["p10_h"] <= p["p50_h"] <= p["p90_h"] and p["p10_h"] >= 24.0
        assert p["wow_p50_h"] == pytest.approx(p["p50_h"] - 24.0)
        assert 0.0 <= p["p_deadline"] <= 1.0
        curve = doc["exceedance"][p["period"]]
        assert curve[0]["duration_h"] == p["p10_h"] or curve[0]["duration_h"] <= p["p10_h"]
        assert all(a["p_exceed"] >= b["p_exceed"] for a, b in zip(curve, curve[1:]))


def test_table_csv_and_parquet_outputs(db, net, tmp_path):
    code, text = run(db, "simulate", "buoy", str(net), "--by", "all")
    assert code == 0, text
    assert "network 'buoy lift' on buoy:" in text and "p50_h" in text
    code, text = run(
        db,
        "simulate",
        "buoy",
        str(net),
        "--by",
        "all",
        "--format",
        "csv",
        "--per-start",
        str(tmp_path / "p.parquet"),
        "--per-activity",
        str(tmp_path / "a.csv"),
    )
    assert code == 0, text
    assert text.splitlines()[0].startswith(
        "period,n_starts,n,n_censored,n_censored_end,n_censored_gap,n_censored_restarts,mean_h"
    )
    pq = pd.read_parquet(tmp_path / "p.parquet")
    acts = pd.read_csv(tmp_path / "a.csv", keep_default_na=False)
    assert len(acts) == 3 * len(pq)
    first = acts[acts["start"] == acts["start"].iloc[0]]
    assert list(first["activity"]) == ["transit", "lift", "return"]
    ok = first["activity_end"] != ""
    ends = pd.to_datetime(first.loc[ok, "activity_end"])
    starts = pd.to_datetime(first.loc[ok, "activity_start"])
    assert (ends >= starts).all()


def test_alpha_and_perturb(db, net):
    whole = ["simulate", "buoy", str(net), "--by", "all", "--format", "json"]
    code, plain = run(db, *whole)
    code_a, red = run(db, *whole, "--alpha", "os-h101-4-1")
    assert code == 0 and code_a == 0, red
    p, r = json.loads(plain), json.loads(red)
    # the reduced start limit can only delay: every percentile at least as long
    assert r["by_period"][0]["p50_h"] >= p["by_period"][0]["p50_h"]
    assert r["by_period"][0]["mean_h"] > p["by_period"][0]["mean_h"]
    assert any("OP_WF" in n for n in r["notes"])
    code, text = run(
        db,
        *whole,
        "--starts",
        "2000-05-01,2001-05-01,2002-05-01",
        "--perturb",
        "sd=0.2,bias=0.1,n=4,seed=1",
    )
    assert code == 0, text
    pert = json.loads(text)["perturbation"]
    assert pert["n"] == 4 and pert["by_period"][0]["n_realisations"] == 4
    row = pert["by_period"][0]
    assert row["p50_h_p10"] <= row["p50_h_p50"] <= row["p50_h_p90"]


def test_campaign_ranking(db, net):
    code, text = run(db, "campaign", "buoy", str(net), "--format", "json")
    assert code == 0, text
    ranking = json.loads(text)["ranking"]
    assert [r["rank"] for r in ranking] == list(range(1, 13))
    p50 = [r["p50_h"] for r in ranking]
    assert p50 == sorted(p50)


def test_run_time_errors(db, net, tmp_path):
    wind = tmp_path / "wind.toml"
    wind.write_text(
        'name = "w"\n[[activity]]\nname = "a"\nduration_h = 2\nlimits = { wind_speed_max = 12 }\n',
        encoding="utf-8",
    )
    code, text = run(db, "simulate", "buoy", str(wind))
    assert code == 1
    assert "error: network 'w' needs wind_speed, which site 'buoy' lacks; it has hs, tz" in text
    code, text = run(db, "simulate", "buoy", str(net), "--starts", "2010-01-01")
    assert code == 1 and "outside the record (1996-01-01 00:00 to 2005-12-31 23:00 UTC)" in text
    code, text = run(db, "simulate", "buoy", str(net), "--starts", "2005-12-31T20")
    assert code == 1 and "no start can complete network 'buoy lift'" in text
    code, text = run(db, "simulate", "buoy", str(net), "--start-months", "Smarch")
    assert code == 1 and "'Smarch' is not a month" in text


def test_exceedance_file_equals_count_over_per_start(db, net, tmp_path):
    ex, ps = tmp_path / "ex.csv", tmp_path / "ps.csv"
    code, text = run(
        db,
        "simulate",
        "buoy",
        str(net),
        "--start-months",
        "Jan,Jul",
        "--by",
        "month",
        "--exceedance",
        str(ex),
        "--per-start",
        str(ps),
        "--format",
        "csv",
    )
    assert code == 0, text
    curves, starts = pd.read_csv(ex), pd.read_csv(ps, keep_default_na=False)
    assert list(curves.columns) == ["period", "duration_h", "p_exceed"]
    assert set(curves["period"]) == {"Jan", "Jul"}
    done = starts[starts["end"] != ""]
    month = pd.to_datetime(done["start"]).dt.strftime("%b")
    for (period, d), p in zip(
        curves[["period", "duration_h"]].itertuples(index=False), curves["p_exceed"]
    ):
        durations = done.loc[month == period, "duration_h"].astype(float)
        assert p == pytest.approx(
            float((durations > d).mean()), rel=1e-5
        )  # P(D > d); CSV has 6 digits


def test_standard_decides_which_activities_an_alpha_table_reduces(db, tmp_path):
    # T_POP 70 h, T_R 80 h: weather-restricted under OS-H101 2011 (T_R < 96 h and T_POP < 72 h),
    # unrestricted under RP-H103 2010 8.4.1.1 (T_R < 72 h), where no alpha applies.
    long_op = tmp_path / "long.toml"
    long_op.write_text(
        'name = "long"\n[[activity]]\nname = "lay"\nduration_h = 70\ncontingency_h = 10\n'
        "limits = { hs_max = 3.0 }\n",
        encoding="utf-8",
    )
    base = [
        "simulate",
        "buoy",
        str(long_op),
        "--by",
        "all",
        "--format",
        "json",
        "--start-months",
        "Jun",
    ]
    plain = json.loads(run(db, *base)[1])
    code, text = run(db, *base, "--alpha", "os-h101-4-1")
    assert code == 0, text
    os_h101 = json.loads(text)
    code, text = run(db, *base, "--alpha", "os-h101-4-1", "--standard", "rp-h103-2010")
    assert code == 0, text
    rp = json.loads(text)
    assert rp["by_period"] == plain["by_period"]
    assert any("no alpha (weather-unrestricted" in n for n in rp["notes"])
    assert os_h101["by_period"][0]["mean_h"] > plain["by_period"][0]["mean_h"]
    assert any("OP_WF" in n for n in os_h101["notes"])
    code, text = run(db, *base, "--standard", "nonsense")
    assert code == 1 and "unknown standard 'nonsense'" in text


def test_campaign_perturb_zero_error_reproduces_the_record(db, net):
    def campaign(perturb: str) -> tuple[int, str]:
        args = ["campaign", "buoy", str(net), "--start-months", "May-Jun", "--format", "json"]
        return run(db, *args, "--perturb", perturb)

    code, text = campaign("sd=0,bias=0,n=2,seed=1")
    assert code == 0, text
    out = json.loads(text)
    assert out["perturbation"]["n"] == 2
    for row in out["ranking"]:  # no error: every realisation is the record itself
        assert row["p50_h_p10"] == row["p50_h_p90"] == row["p50_h"]
        assert row["p90_h_p10"] == row["p90_h_p90"] == pytest.approx(row["p90_h"])
    code, text = campaign("sd=0,bias=0.5,n=2,seed=1")
    worse = json.loads(text)["ranking"]
    assert all(r["p50_h_p10"] >= r["p50_h"] for r in worse)  # Hs biased up: never faster


def test_period_conversion_is_stated(db, tmp_path):
    table = tmp_path / "tp_limit.csv"
    table.write_text("tp,hs_max\n3,2.0\n20,2.0\n", encoding="utf-8")
    p = tmp_path / "tp.toml"
    p.write_text(
        f'name = "tp table"\n[[activity]]\nname = "lift"\nduration_h = 4\n'
        f'limit_table = "{table.name}"\n',
        encoding="utf-8",
    )
    code, text = run(db, "simulate", "buoy", str(p), "--by", "all")
    assert code == 0, text
    assert (
        "limit table tp_limit.csv: tp converted from tz: Tp = 1.4049 Tz (Pierson-Moskowitz" in text
    )
    code, text = run(db, "campaign", "buoy", str(p), "--format", "json")
    assert any("Tp = 1.4049 Tz" in n for n in json.loads(text)["notes"])


def test_period_with_every_start_censored_is_explained(db, net):
    code, text = run(db, "simulate", "buoy", str(net), "--starts", "2005-06-01,2005-12-31T20")
    assert code == 0, text
    assert "2 starts, 1 censored (1 end); no forecast uncertainty" in text
    assert "no start in Dec completes inside the record (all censored)" in text
    code, text = run(
        db, "simulate", "buoy", str(net), "--starts", "2005-06-01,2005-12-31T20", "--format", "json"
    )
    dec = [r for r in json.loads(text)["by_period"] if r["period"] == "Dec"][0]
    assert dec["n"] == 0 and dec["n_censored"] == 1 and dec["p50_h"] is None


def test_output_in_a_missing_folder_is_one_error_line(db, net, tmp_path):
    for opt in ("--per-start", "--per-activity", "--exceedance"):
        code, text = run(db, "simulate", "buoy", str(net), opt, str(tmp_path / "nope" / "x.csv"))
        assert (
            code == 1 and "error: " in text and "does not exist" in text and "Traceback" not in text
        )
