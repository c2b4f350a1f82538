"""Fleets are networks too (docs/methods.md 9 on 8): daylight on the site's coordinates, the
calendar in ``network check``, every output a network has; censoring said where it may bias;
impossible fleet files refused with the field (issue 23)."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from fleet_reference import reference

from wxops.activities.aggregate import censoring_warnings
from wxops.activities.fleet.io import parse_fleet
from wxops.activities.fleet.simulate import nominal_calendar
from wxops.cli import cli
from wxops.weather.errors import ConfigError

ONE = Path(__file__).resolve().parents[1] / "data" / "examples" / "campaign_one_vessel.toml"


def _spec(**item) -> dict:
    """One vessel, two items of one activity (12 h continuous by default), 10 nm at 10 kn."""
    act = {"name": "lay", "duration_h": 12, "limits": {"hs_max": 2.0}, **item}
    return {
        "name": "cable",
        "port": {"distance_nm": 10},
        "vessel": [
            {"name": "clv", "speed_kn": 10, "capacity": 1, "rates": {"working": 24, "waiting": 12}}
        ],
        "items": {"count": 2, "load": {"duration_h": 2}, "activity": [act]},
    }


def _toml(spec: dict) -> str:
    lines = [f'name = "{spec["name"]}"']
    for k in ("tz", "deadline_h"):
        if k in spec:
            lines.append(f"{k} = {json.dumps(spec[k])}")
    lines += ["[port]", f"distance_nm = {spec['port']['distance_nm']}"]
    for v in spec["vessel"]:
        lines += ["[[vessel]]", f'name = "{v["name"]}"', f"speed_kn = {v['speed_kn']}"]
        lines.append(f"capacity = {v['capacity']}")
        rates = ", ".join(f"{k} = {x}" for k, x in v.get("rates", {}).items())
        lines.append(f"rates = {{ {rates} }}")
    it = spec["items"]
    lines += [
        "[items]",
        f"count = {it['count']}",
        f"load = {{ duration_h = {it['load']['duration_h']} }}",
    ]
    for a in it["activity"]:
        lines.append("[[items.activity]]")
        for k, x in a.items():
            if isinstance(x, dict):
                lines.append(
                    f"{k} = {{ " + ", ".join(f"{kk} = {vv}" for kk, vv in x.items()) + " }"
                )
            else:
                lines.append(f"{k} = {json.dumps(x)}")
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def db(tmp_path_factory) -> Path:
    """Two years hourly at 60 N 5 E (hs with a long gap in June of the first year), and the same
    record at a site without coordinates."""
    d = tmp_path_factory.mktemp("fleetcal")
    idx = pd.date_range("2001-01-01", periods=2 * 8760, freq="h", tz="UTC")
    rng = np.random.default_rng(2)
    hs = np.clip(
        1.2 + 0.5 * np.sin(np.arange(len(idx)) / 40) + rng.normal(0, 0.2, len(idx)), 0.1, None
    )
    hs[3700:3900] = np.nan
    csv = d / "s.csv"
    pd.DataFrame({"time": idx.strftime("%Y-%m-%dT%H:%M:%SZ"), "hs": hs.round(3)}).to_csv(
        csv, index=False
    )
    path = d / "s.duckdb"
    for args in (["--site", "north", "--lat", "60", "--lon", "5"], ["--site", "nowhere"]):
        r = CliRunner().invoke(cli, ["--db", str(path), "ingest", str(csv), *args])
        assert r.exit_code == 0, r.output
    return path


def run(db: Path, *args: str) -> tuple[int, str]:
    r = CliRunner().invoke(cli, ["--db", str(db), *args])
    return r.exit_code, r.output


def test_daylight_fleet_runs_where_the_site_has_coordinates(db, tmp_path):
    f = tmp_path / "day.toml"
    f.write_text(_toml(_spec(duration_h=8, daylight=True)))
    code, out = run(
        db, "simulate", "north", str(f), "--start-months", "Apr-Sep", "--format", "json"
    )
    assert code == 0, out
    doc = json.loads(out)
    assert any("calendar: daylight" in n for n in doc["notes"])
    assert all(r["calendar_mean_h"] >= 0 for r in doc["by_period"] if r["n"])
    code, out = run(db, "campaign", "north", str(f), "--start-months", "Apr-Sep")
    assert code == 0, out
    code, out = run(db, "simulate", "nowhere", str(f))
    assert code == 1 and "lay work in daylight, which needs the site's latitude" in out


def test_network_check_on_a_fleet_applies_the_calendar(db, tmp_path):
    """A 12 h continuous window in daylight at 60 N never fits in winter: the fleet's check
    names the same months as the same activity in a plain network (tested against astral in
    test_cli_networks.py), and its duration without weather keeps the calendar (oracle: the
    hour-by-hour fleet reference on an always-calm record)."""
    spec = _spec(daylight=True)
    f = tmp_path / "f.toml"
    f.write_text(_toml(spec))
    net = tmp_path / "n.toml"
    net.write_text(
        'name = "n"\n[[activity]]\nname = "lay"\nduration_h = 12\nlimits = { hs_max = 2.0 }\n'
        "daylight = true\n"
    )
    code, out = run(db, "network", "check", str(net), "--site", "north", "--format", "json")
    assert code == 0, out
    want = json.loads(out)["calendar_warnings"]
    assert want and "never fits" in want[0]
    code, out = run(db, "network", "check", str(f), "--site", "north", "--format", "json")
    assert code == 0, out
    doc = json.loads(out)
    assert doc["calendar_warnings"] == want
    by_month = doc["nominal_calendar_h"]
    assert by_month == nominal_calendar(parse_fleet(spec), 60, 5)
    n = 7000
    t0 = pd.Timestamp("2001-01-01", tz="UTC")
    firsts = [
        int((pd.Timestamp(2001, m, 1, tz="UTC") - t0) / pd.Timedelta(hours=1)) for m in (3, 6, 8)
    ]
    ref = reference(spec, {"hs": [0.0] * n}, 1.0, firsts, lat=60, lon=5, t_first="2001-01-01")
    for m, start, r in zip(("Mar", "Jun", "Aug"), firsts, ref):
        assert r["reason"] == "" and by_month[m] == r["completion"] - start, m
    assert by_month["Jun"] > doc["nominal_duration_h"]  # nights are calendar time
    code, out = run(db, "network", "check", str(f), "--site", "north")
    assert "warning: lay: its 12 h window (T_R) never fits its calendar (daylight) in" in out
    assert "without weather, calendars kept (a start on the 1st of each month): Jan" in out
    code, out = run(db, "network", "check", str(f))  # no coordinates: said, not guessed
    assert code == 0 and "daylight not checked (give --site or --lat/--lon)" in out


def test_fleet_outputs_of_a_network(db, tmp_path):
    """--per-activity rows name vessel, trip and item; a gap-censored start's rows are flagged
    and its reason names the activity and the step; --schedule dates are reached values on
    the record's step; the file's deadline_h gives p_deadline; the table has n_starts and
    calendar_p50_h."""
    spec = dict(_spec(duration_h=6, hours="06:00-18:00"), deadline_h=200)
    f = tmp_path / "f.toml"
    f.write_text(_toml(spec))
    pa, ps = tmp_path / "pa.parquet", tmp_path / "ps.parquet"
    code, out = run(
        db, "simulate", "north", str(f), "--start-months", "May-Jul",
        "--per-activity", str(pa), "--per-start", str(ps),
    )  # fmt: skip
    assert code == 0, out
    assert "n_starts" in out and "calendar_p50_h" in out and "p_deadline" in out
    rows, starts = pd.read_parquet(pa), pd.read_parquet(ps)
    assert list(rows.columns) == [
        "start", "vessel", "trip", "item", "activity", "activity_start", "activity_end",
        "censored", "met_gap",
    ]  # fmt: skip
    one = rows[rows["start"] == starts["start"].iloc[0]]
    assert list(one["activity"]) == [
        "load", "transit out", "lay", "transit back", "load", "transit out", "lay", "transit back",
    ]  # fmt: skip
    assert list(one["trip"]) == [1] * 4 + [2] * 4 and list(one["item"]) == [0, 0, 1, 0, 0, 0, 2, 0]
    assert (one["vessel"] == "clv").all()
    gap = starts[starts["censored"] == "gap"]
    assert len(gap) > 0
    for _, g in gap.iterrows():
        flagged = rows[(rows["start"] == g["start"]) & rows["met_gap"]]
        assert len(flagged) == 1 and (rows[rows["start"] == g["start"]]["censored"] == "gap").all()
        fl = flagged.iloc[0]
        assert g["censor_detail"].startswith(f"gap: {fl['activity']!r} (")
        at = pd.Timestamp(g["censor_detail"].rsplit(" at ", 1)[1].rstrip("Z"), tz="UTC")
        assert (
            pd.Timestamp("2001-06-04 04:00", tz="UTC")
            <= at
            < pd.Timestamp("2001-06-12 12:00", tz="UTC")
        )
    done = starts[starts["censored"] == ""]
    code, out = run(
        db, "simulate", "north", str(f), "--start-months", "May-Jul", "--format", "json"
    )
    doc = json.loads(out)
    want = (done["duration_h"] <= 200).groupby(pd.to_datetime(done["start"]).dt.month).mean()
    assert [r["p_deadline"] for r in doc["by_period"]] == pytest.approx(list(want))
    code, out = run(db, "simulate", "north", str(f), "--schedule", "05-01", "--format", "json")
    assert code == 0, out
    sched = {r["activity"]: r for r in json.loads(out)["schedule"]}
    assert list(sched)[:3] == ["trip 1 load", "trip 1 transit out", "item 1 lay"]
    assert all(
        d is None or d.endswith(":00Z")
        for r in sched.values()
        for c, d in r.items()
        if c.endswith("_date")
    )


def test_censoring_is_said_where_it_may_bias():
    """docs/methods.md 8: more than 10 % of a period's starts censored, or one start month
    censored more than twice as often as another; by hand."""
    start = pd.DatetimeIndex(
        [
            *pd.date_range("2001-01-01", periods=20, freq="D"),
            *pd.date_range("2001-08-01", periods=20, freq="D"),
        ],
        tz="UTC",
    )
    reason = np.array([""] * 40, dtype=object)
    reason[:4] = "gap"  # Jan 4 of 20 = 20 %
    reason[20] = "gap"  # Aug 1 of 20 = 5 %
    res = SimpleNamespace(start=start, reason=reason)
    w = censoring_warnings(res)
    assert w[0].startswith("Jan: 4 of 20 starts censored (20%; 4 gap)")
    assert (
        len(w) == 2
        and "uneven by start month: Jan 4 of 20 starts (20%) against Aug 1 of 20 (5.0%)" in w[1]
    )
    # the record's last starts (end) are left out of the comparison by month: a record that
    # ends in August censors August's last starts whatever the weather
    reason[20] = "end"
    assert "against Aug 0 of 20 (0%)" in censoring_warnings(res)[1]  # Aug's end not counted
    reason[:4] = "end"
    assert censoring_warnings(res) == [
        "Jan: 4 of 20 starts censored (20%; 4 end): its "
        "percentiles describe only the starts that completed "
        "and may be biased"
    ]
    reason[:4] = "gap"
    reason[20] = "gap"
    reason[21] = "gap"  # Aug 10 %: not more than 10 %, and 20 % is not more than twice 10 %
    assert censoring_warnings(res) == [w[0]]
    reason[:] = ""
    assert censoring_warnings(res) == []


def _fleet_problems(spec: dict) -> str:
    with pytest.raises(ConfigError) as exc:
        parse_fleet(spec)
    return str(exc.value)


def test_impossible_fleet_files_are_refused_with_the_field():
    big = _spec()
    big["vessel"][0]["rates"] = {"working": 1e308}
    assert "vessel[0].rates.working" in _fleet_problems(big)
    mob = _spec()
    mob["vessel"][0]["mobilisation"] = 1e300
    assert "vessel[0].mobilisation" in _fleet_problems(mob)
    shut = _spec(closed=["01-01..06-30", "07-01..12-31"])
    text = _fleet_problems(shut)
    assert "items.activity[1].closed" in text and "closes every day of the year" in text
    text = _fleet_problems(_spec(**{"with": "nosuch"}))
    assert "1 problem" in text and "items.activity[1].with: no vessel named" in text
    text = _fleet_problems(_spec(max_wait_h=12))
    assert "items.activity[1].max_wait_h: not available in fleet files yet" in text
    parse_fleet(_spec(closed=["01-01..02-27", "03-01..12-31"]))  # 02-28 open: it can run


def test_hours_with_equal_ends_are_said_to_be_the_whole_day(db, tmp_path):
    f = tmp_path / "f.toml"
    f.write_text(_toml(_spec(hours="07:00-07:00")))
    code, out = run(db, "network", "check", str(f))
    assert code == 0, out
    assert "note: lay: hours 07:00-07:00 have equal ends, which means the whole day" in out
    net = tmp_path / "n.toml"
    net.write_text('name = "n"\n[[activity]]\nname = "a"\nduration_h = 1\nhours = "07:00-07:00"\n')
    code, out = run(db, "network", "check", str(net), "--format", "json")
    assert json.loads(out)["calendar_notes"] == [
        "a: hours 07:00-07:00 have equal ends, which means the whole day (docs/methods.md 8); "
        "give the shift's end for working hours"
    ]


def test_alpha_on_a_fleet_scales_the_start_decisions_of_continuous_activities():
    """RP-H103 8.5.3.6 on a fleet: with one alpha the continuous activities decide on
    ``alpha * hs_max``; interruptible ones (the transits here) keep their limits. Oracle: the
    same fleet file with those limits scaled by hand, simulated without alpha."""
    from simulate_strategies import frame_of

    from wxops.activities.fleet.simulate import simulate_fleet

    rng = np.random.default_rng(4)
    df = frame_of({"hs": np.clip(1.5 + 0.6 * rng.standard_normal(24 * 90), 0.05, None)}, 1.0)
    spec = _spec(duration_h=5)
    spec["vessel"][0]["transit_limits"] = {"hs_max": 2.5}
    spec["items"]["load"] = {"duration_h": 2, "limits": {"hs_max": 2.2}}
    hand = _spec(duration_h=5, limits={"hs_max": 2.0 * 0.8})
    hand["vessel"][0]["transit_limits"] = {"hs_max": 2.5}
    hand["items"]["load"] = {"duration_h": 2, "limits": {"hs_max": 2.2 * 0.8}}
    st = df.index[::24][:60]
    a = simulate_fleet(df, parse_fleet(spec), starts=st, alpha=0.8)
    b = simulate_fleet(df, parse_fleet(hand), starts=st)
    np.testing.assert_array_equal(a.duration_h, b.duration_h)
    np.testing.assert_array_equal(a.cost, b.cost)
    assert a.method.startswith("alpha 0.8") and b.method == "record"
    assert np.nanmedian(a.duration_h) >= np.nanmedian(
        simulate_fleet(df, parse_fleet(spec), starts=st).duration_h
    )
