"""CLI: network files (``wxops network check`` / ``template``) and, on the bundled NDBC 44007 buoy,
the features that need its outage or its coordinates: the gap rule (docs/methods.md 6),
calendars with daylight (7) and schedules (8).

``wxops simulate`` and ``wxops campaign`` statistics on the measured buoy file are in
``tests/test_cli_activities.py``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from helpers import bundled_store
from test_cli_activities import NETWORK, run

from wxops.activities.starts import MONTHS
from wxops.cli import cli

EXAMPLES = Path(__file__).resolve().parents[1] / "data" / "examples"


@pytest.fixture(scope="module")
def ndbc(tmp_path_factory) -> Path:
    """The bundled NDBC 44007 series (as ``wxops demo`` ingests it): 10 % missing, a 179-day outage."""
    return bundled_store(tmp_path_factory.mktemp("ndbc") / "s.duckdb", "ndbc44007")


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
    # docs/methods.md 8: censoring said where it may bias, from the per-start file's own counts
    share = (c["censored"] != "").groupby(months).mean()
    over = [MONTHS[m - 1] for m, x in share.items() if x > 0.10]
    assert over and [w.split(":")[0] for w in d["censoring_warnings"] if ":" in w[:4]] == over
    assert (share.max() > 2 * share.min()) == any("uneven" in w for w in d["censoring_warnings"])
    assert camp["censoring_warnings"] == d["censoring_warnings"]
    gap_rows = c[c["censored"] == "gap"]
    assert gap_rows["censor_detail"].str.match(r"gap: '.+' met a missing step at \d{4}-").all()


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
    assert list(pa.columns) == [
        "start", "activity", "attempt", "activity_start", "activity_end", "censored", "met_gap",
    ]  # fmt: skip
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
        # the dates take inverted_cdf (docs/methods.md 8 Schedule dates): a value a start reached
        d = pd.Timestamp(item["end_p50_date"])
        reached = np.percentile(h_e, 50, method="inverted_cdf")
        assert reached in set(h_e)
        assert (d.month, d.day) >= (5, 1) and d.hour * 60 + d.minute == round(reached * 60) % 1440
    code, text = run(ndbc, "simulate", "ndbc44007", str(net), "--schedule", "05-01")
    assert code == 0 and "schedule for a start on 05-01 00:00 UTC (22 record years" in text
    code, text = run(ndbc, "simulate", "ndbc44007", str(net), "--schedule", "02-29")
    assert code == 1 and "not 02-29" in text


def test_schedule_for_a_planned_year_pins_its_dates(ndbc):
    """``--schedule YYYY-MM-DD``: the same starts and hours as ``MM-DD``, dates for that day.

    Oracle: the ``MM-DD`` run's hours added to 2027-06-01 00:00 UTC by hand, and
    :func:`schedule` with two different ``today`` values giving the same pinned dates.
    """
    from wxops.activities.starts import parse_schedule_day

    net = EXAMPLES / "network_buoy_lift.toml"
    code, plain = run(
        ndbc, "simulate", "ndbc44007", str(net), "--schedule", "06-01", "--format", "json"
    )
    code2, pinned = run(
        ndbc, "simulate", "ndbc44007", str(net), "--schedule", "2027-06-01", "--format", "json"
    )
    assert code == 0 and code2 == 0, pinned
    a, b = json.loads(plain), json.loads(pinned)
    assert a["n_starts"] == b["n_starts"] == 22
    day0 = pd.Timestamp("2027-06-01", tz="UTC")
    for x, y in zip(a["schedule"], b["schedule"], strict=True):
        assert {k: v for k, v in x.items() if k.endswith("_h")} == {
            k: v for k, v in y.items() if k.endswith("_h")
        }
        # each date is the day plus a reached (inverted_cdf) hour: a whole multiple of the step
        end = pd.Timestamp(y["end_p50_date"])
        assert end >= day0 and (end - day0) / pd.Timedelta(hours=1) >= y["end_p10_h"] - 1
        assert x["end_p50_date"][4:] == y["end_p50_date"][4:]  # the same day and hour
    code, text = run(ndbc, "simulate", "ndbc44007", str(net), "--schedule", "2027-06-01")
    assert code == 0 and "schedule for a start on 06-01 00:00 UTC (22 record years" in text
    assert "dates for 2027-06-01:" in text and "2027-06-0" in text
    assert parse_schedule_day("2027-06-01") == (6, 1, 2027)
    assert parse_schedule_day("06-01") == (6, 1, None)
    code, text = run(ndbc, "simulate", "ndbc44007", str(net), "--schedule", "2027-02-30")
    assert code == 1 and "not a day of the year" in text and "Traceback" not in text
    code, text = run(ndbc, "simulate", "ndbc44007", str(net), "--schedule", "2028-02-29")
    assert code == 1 and "not 02-29" in text


def test_schedule_dates_do_not_depend_on_today_when_pinned(ndbc):
    from wxops.activities.aggregate import schedule
    from wxops.activities.network import load_network
    from wxops.activities.simulate import simulate
    from wxops.activities.starts import schedule_starts
    from wxops.weather.store import Store

    store = Store(Path(ndbc))
    try:
        series = store.series("ndbc44007")
    finally:
        store.close()
    net = load_network(EXAMPLES / "network_buoy_lift.toml")
    res = simulate(series, net, starts=schedule_starts(series.index, "06-01"), per_activity=True)
    june = schedule(res, "2027-06-01", today=pd.Timestamp("2027-07-15"))
    assert june == schedule(res, "2027-06-01", today=pd.Timestamp("2031-01-01"))
    nxt = schedule(res, "06-01", today=pd.Timestamp("2027-07-15"))  # the next 06-01: 2028
    assert [r["end_p50_date"][:4] for r in nxt] == ["2028"] * len(nxt)
    assert [r["end_p50_date"][4:] for r in nxt] == [r["end_p50_date"][4:] for r in june]
