"""CLI end to end: a store built from the real NDBC 44007 buoy file (hourly Hs/Tz with gaps)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from wxops.activities.starts import MONTHS
from wxops.cli import cli

EXAMPLES = Path(__file__).resolve().parents[1] / "data" / "examples"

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


def _reference():
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "ref_sim", Path(__file__).resolve().parent / "test_simulate.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.reference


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
    ref = _reference()(tomllib.loads(NETWORK), cols, 1.0, pos)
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
    code, plain = run(db, "simulate", "buoy", str(net), "--by", "all", "--format", "json")
    code_a, red = run(
        db,
        "simulate",
        "buoy",
        str(net),
        "--by",
        "all",
        "--format",
        "json",
        "--alpha",
        "os-h101-4-1",
    )
    assert code == 0 and code_a == 0, red
    p, r = json.loads(plain), json.loads(red)
    # the reduced start limit can only delay: every percentile at least as long
    assert r["by_period"][0]["p50_h"] >= p["by_period"][0]["p50_h"]
    assert r["by_period"][0]["mean_h"] > p["by_period"][0]["mean_h"]
    assert any("OP_WF" in n for n in r["notes"])
    code, text = run(
        db,
        "simulate",
        "buoy",
        str(net),
        "--by",
        "all",
        "--format",
        "json",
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


def test_network_check_and_template(tmp_path):
    code, text = run(tmp_path / "x.duckdb", "network", "template")
    assert code == 0
    p = tmp_path / "t.toml"
    p.write_text(text, encoding="utf-8")
    code, text = run(tmp_path / "x.duckdb", "network", "check", str(p))
    assert code == 0, text
    assert (
        "critical path: load-out -> sea-fastening -> transit -> lift -> set-down -> return" in text
    )
    bad = tmp_path / "bad.toml"
    bad.write_text(
        'name = "b"\n[[activity]]\nname = "a"\nduration_h = 1\nafter = ["b"]\n'
        '[[activity]]\nname = "b"\nduration_h = 0\nafter = ["a"]\n',
        encoding="utf-8",
    )
    code, text = run(tmp_path / "x.duckdb", "network", "check", str(bad))
    assert code == 1
    assert "activity[2].duration_h ('b'): must be > 0 (got 0)" in text
    assert "cycle: " in text and str(bad) in text
    code, text = run(
        tmp_path / "x.duckdb",
        "network",
        "check",
        str(EXAMPLES / "network_campaign.toml"),
        "--format",
        "json",
    )
    assert code == 0 and json.loads(text)["n_activities"] == 302


@pytest.mark.parametrize(
    "cmd", [["network", "template"], ["network", "check"], ["simulate"], ["campaign"]]
)
def test_help_has_example(cmd):
    r = CliRunner().invoke(cli, [*cmd, "--help"])
    assert r.exit_code == 0 and "Example" in r.output and "wxops " in r.output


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
    code, text = run(
        db,
        "campaign",
        "buoy",
        str(net),
        "--start-months",
        "May-Jun",
        "--format",
        "json",
        "--perturb",
        "sd=0,bias=0,n=2,seed=1",
    )
    assert code == 0, text
    out = json.loads(text)
    assert out["perturbation"]["n"] == 2
    for row in out["ranking"]:  # no error: every realisation is the record itself
        assert row["p50_h_p10"] == row["p50_h_p90"] == row["p50_h"]
        assert row["p90_h_p10"] == row["p90_h_p90"] == pytest.approx(row["p90_h"])
    code, text = run(
        db,
        "campaign",
        "buoy",
        str(net),
        "--start-months",
        "May-Jun",
        "--format",
        "json",
        "--perturb",
        "sd=0,bias=0.5,n=2,seed=1",
    )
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


@pytest.fixture(scope="module")
def ndbc(tmp_path_factory) -> Path:
    """The bundled NDBC 44007 series (as ``wxops demo`` ingests it): 10 % missing, a 179-day outage."""
    from wxops.bundled import BUNDLED
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    path = tmp_path_factory.mktemp("ndbc") / "s.duckdb"
    b = next(b for b in BUNDLED if b.site == "ndbc44007")
    st = Store(path)
    try:
        ingest_files(
            st,
            b.paths(),
            site=b.site,
            kind=b.kind,
            provider=b.provider,
            mapping=b.mapping,
            lat=b.lat,
            lon=b.lon,
            progress=False,
        )
    finally:
        st.close()
    return path


def test_gap_rule_on_the_bundled_buoy(ndbc, tmp_path):
    """docs/methods.md 6 Gaps on real data: the 2015-02-07 start waits 4,718 h through the outage when
    missing data count as bad weather; by default it is censored `gap`, and every other start
    gives the same duration either way, so the statistics are those of the starts with data."""
    net = EXAMPLES / "network_buoy_lift.toml"
    docs, per = {}, {}
    for gaps in ("censor", "unworkable"):
        f = tmp_path / f"{gaps}.csv"
        code, text = run(
            ndbc,
            "simulate",
            "ndbc44007",
            str(net),
            "--gaps",
            gaps,
            "--per-start",
            str(f),
            "--format",
            "json",
        )
        assert code == 0, text
        docs[gaps] = json.loads(text)
        per[gaps] = pd.read_csv(f, keep_default_na=False).set_index("start")
    c, u = per["censor"], per["unworkable"]
    assert c.loc["2015-02-07T00:00:00Z", "censored"] == "gap"
    assert float(u.loc["2015-02-07T00:00:00Z", "duration_h"]) == 4718
    assert set(c["censored"]) == {"", "end", "gap"} and set(u["censored"]) == {"", "end"}
    d = docs["censor"]
    assert d["gaps"] == "censor" and d["n_censored_restarts"] == 0
    assert d["n_censored"] == d["n_censored_end"] + d["n_censored_gap"]
    assert d["n_censored_gap"] == int((c["censored"] == "gap").sum()) > 500
    kept = c["censored"] == ""
    # Starts that meet no gap: identical in both readings.
    np.testing.assert_array_equal(
        c.loc[kept, "duration_h"].astype(float).to_numpy(),
        u.loc[kept, "duration_h"].astype(float).to_numpy(),
    )
    months = pd.DatetimeIndex(c.index).month
    for p in d["by_period"]:
        sel = kept & (months == MONTHS.index(p["period"]) + 1)
        assert p["p90_h"] == pytest.approx(
            np.percentile(c.loc[sel, "duration_h"].astype(float), 90)
        )
        assert p["n_censored"] == p["n_censored_end"] + p["n_censored_gap"]
    code, text = run(ndbc, "simulate", "ndbc44007", str(net), "--start-months", "Feb")
    assert code == 0 and "censored (0 end, " in text and " gap)" in text
    code, text = run(
        ndbc, "simulate", "ndbc44007", str(net), "--start-months", "Feb", "--gaps", "unworkable"
    )
    assert "missing data counted as bad weather" in text
    code, text = run(ndbc, "campaign", "ndbc44007", str(net), "--format", "json")
    camp = json.loads(text)
    assert camp["n_censored_gap"] == d["n_censored_gap"]
    assert all("n_censored_gap" in r for r in camp["ranking"])


CAL_NET = """
name = "cal"
tz = "Europe/Oslo"
deadline_h = 100
[[activity]]
name = "lift"
duration_h = 10
daylight = true
limits = { hs_max = 1.5 }
[[activity]]
name = "survey"
duration_h = 6
hours = "07:00-19:00"
closed = ["12-20..01-05"]
mode = "interruptible"
"""


def test_calendar_network_check_simulate_and_deadline(ndbc, tmp_path):
    p = tmp_path / "cal.toml"
    p.write_text(CAL_NET, encoding="utf-8")
    # Daylight at 43.5 N lasts ~9.1 h in December (astral): a 10 h window cannot fit then.
    code, text = run(ndbc, "network", "check", str(p), "--site", "ndbc44007")
    assert code == 0, text
    assert (
        "warning: lift: its 10 h window (T_R) never fits its calendar (daylight) in Jan, Nov, Dec"
        in text
    )
    assert "survey      interruptible" in text
    code, text = run(
        ndbc, "network", "check", str(p), "--lat", "60", "--lon", "5", "--format", "json"
    )
    doc = json.loads(text)
    assert doc["tz"] == "Europe/Oslo" and doc["deadline_h"] == 100
    # Oracle: astral's day lengths at 60 N, 5 E in 2001 (a 10 h window needs >= 10 whole hours).
    import datetime as dt

    from astral import Observer
    from astral.sun import sunrise, sunset

    obs = Observer(60, 5)

    def whole_hours(d: dt.date) -> int:  # hourly steps wholly between sunrise and sunset
        r, s = sunrise(obs, d), sunset(obs, d)
        first = r.replace(minute=0, second=0, microsecond=0) + dt.timedelta(
            hours=r > r.replace(minute=0, second=0, microsecond=0)
        )
        return int((s - first).total_seconds() // 3600)

    days = pd.date_range("2001-01-01", "2001-12-31", freq="D")
    fit = {
        m for m in range(1, 13) if any(whole_hours(d.date()) >= 10 for d in days if d.month == m)
    }
    bad = [m for m in range(1, 13) if m not in fit]
    names = ", ".join(pd.Timestamp(2001, m, 1).strftime("%b") for m in bad)
    assert bad and 6 in fit
    assert doc["calendar_warnings"] == [
        f"lift: its 10 h window (T_R) never fits its calendar (daylight) in {names}"
    ]
    out = tmp_path / "ps.csv"
    code, text = run(
        ndbc,
        "simulate",
        "ndbc44007",
        str(p),
        "--start-months",
        "Jul",
        "--by",
        "all",
        "--deadline-h",
        "5",
        "--per-start",
        str(out),
        "--format",
        "json",
    )
    assert code == 0, text
    doc = json.loads(text)
    assert doc["deadline_h"] == 100  # the network file's own deadline overrides --deadline-h
    per = pd.read_csv(out, keep_default_na=False)
    done = per[per["censored"] == ""]
    assert {"calendar_h", "wow_h"} <= set(per.columns)
    d = done["duration_h"].astype(float)
    w, c = done["wow_h"].astype(float), done["calendar_h"].astype(float)
    np.testing.assert_array_equal(d, w + c + 16.0)  # duration = wow + calendar + base
    assert (w >= 0).all() and (c > 0).all()
    assert doc["by_period"][0]["calendar_mean_h"] == pytest.approx(c.mean())


def test_daylight_without_coordinates_and_bounds_are_errors(tmp_path):
    from wxops.weather.store import Store

    db = tmp_path / "s.duckdb"
    csv = tmp_path / "x.csv"
    idx = pd.date_range("2001-01-01", periods=200, freq="h", tz="UTC")
    pd.DataFrame({"time": idx.strftime("%Y-%m-%dT%H:%M:%SZ"), "hs": 1.0}).to_csv(csv, index=False)
    code, text = run(db, "ingest", str(csv), "--site", "nowhere")
    assert code == 0, text
    with Store(db, read_only=True) as st:
        assert st.site("nowhere")["lat"] is None
    p = tmp_path / "cal.toml"
    p.write_text(CAL_NET, encoding="utf-8")
    code, text = run(db, "simulate", "nowhere", str(p))
    assert (
        code == 1 and "lift work in daylight, which needs the site's latitude and longitude" in text
    )
    assert "Traceback" not in text
    net = tmp_path / "n.toml"
    net.write_text(NETWORK.replace("tz_min = 4", "tz_min = 0"), encoding="utf-8")
    code, text = run(db, "simulate", "nowhere", str(net), "--deadline-h", "nan")
    assert code == 1 and "--deadline-h: 'nan' is not a finite number" in text
    code, text = run(db, "simulate", "nowhere", str(net), "--perturb", "n=20000")
    assert code == 1 and "more than the 10,000 allowed" in text


def test_schedule_and_activity_summary_equal_the_per_activity_file(ndbc, tmp_path):
    net = EXAMPLES / "network_buoy_lift.toml"
    pa_f, summ_f = tmp_path / "pa.csv", tmp_path / "as.csv"
    code, text = run(
        ndbc,
        "simulate",
        "ndbc44007",
        str(net),
        "--schedule",
        "05-01",
        "--per-start",
        str(tmp_path / "ps.csv"),
        "--per-activity",
        str(pa_f),
        "--activity-summary",
        str(summ_f),
        "--format",
        "json",
    )
    assert code == 0, text
    doc = json.loads(text)
    assert doc["n_starts"] == 22 and doc["schedule_day"] == "05-01"  # one start per record year
    ps = pd.read_csv(tmp_path / "ps.csv", keep_default_na=False)
    assert set(pd.to_datetime(ps["start"]).dt.strftime("%m-%d %H:%M")) == {"05-01 00:00"}
    pa = pd.read_csv(pa_f, keep_default_na=False)
    assert list(pa.columns) == ["start", "activity", "attempt", "activity_start", "activity_end"]
    ok = set(ps.loc[ps["censored"] == "", "start"])
    pa = pa[pa["start"].isin(ok)]
    summ = pd.read_csv(summ_f)
    for item in doc["schedule"]:
        rows = pa[pa["activity"] == item["activity"]]
        t0 = pd.to_datetime(rows["start"])
        h_s = (pd.to_datetime(rows["activity_start"]) - t0).dt.total_seconds() / 3600
        h_e = (pd.to_datetime(rows["activity_end"]) - t0).dt.total_seconds() / 3600
        assert item["start_p90_h"] == pytest.approx(np.percentile(h_s, 90))
        assert item["end_p50_h"] == pytest.approx(np.percentile(h_e, 50))
        got = summ[summ["activity"] == item["activity"]].iloc[0]
        assert got["end_p10_h"] == pytest.approx(np.percentile(h_e, 10)) and got["period"] == "May"
        d = pd.Timestamp(item["end_p50_date"])
        assert (d.month, d.day) >= (5, 1) and d.hour * 60 + d.minute == round(
            item["end_p50_h"] * 60
        ) % 1440
    code, text = run(ndbc, "simulate", "ndbc44007", str(net), "--schedule", "05-01")
    assert code == 0 and "schedule for a start on 05-01 00:00 UTC (22 record years" in text
    code, text = run(ndbc, "simulate", "ndbc44007", str(net), "--schedule", "02-29")
    assert code == 1 and "not 02-29" in text
