"""Decision verification: the truth's short-gap fill (docs/methods.md 1.3), the lead time of each
decision, the forecast it used, and the refusals of ``wxops verify`` (docs/methods.md 11).

Oracles: a truth with 1-2 missing hours against the same truth filled by hand (linear between the
neighbours, written out below); a plain loop over issues for the lead times; hand-built archives
with known values (tests/test_forecast_choice.py) for the dataset choice."""

from __future__ import annotations

import csv as csv_module
import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st
from test_forecast_choice import _store

from wxops.activities.gonogo.operation import parse_operation
from wxops.activities.verify import verify
from wxops.cli import cli
from wxops.weather.readers import read_file

DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.fixture(scope="module")
def truth() -> pd.DataFrame:
    """NDBC 44007 hourly Hs, January 2004 (real), its own gaps up to 3 h interpolated."""
    [r] = read_file(DATA / "ndbc44007_A.txt.gz")
    s = (
        r.frame["hs"]["2004-01-01":"2004-01-31"]
        .asfreq("1h")
        .interpolate(limit=3, limit_area="inside")
    )
    assert s.notna().all()
    return s.to_frame("hs")


def _archive(truth: pd.DataFrame, issues: pd.DatetimeIndex, leads: np.ndarray, bias: float = 0.15):
    """Long archive table (as Store.forecast_archive returns it): the truth + ``bias`` on even issues,
    - ``bias`` on odd ones (so GO into an exceedance and NO-GO on a safe window both occur); one
    member (member None: deterministic)."""
    issued = np.repeat(issues.as_unit("ns").asi8, leads.size)
    time = issued + np.tile(leads, issues.size) * 3_600_000_000_000
    t = pd.to_datetime(time, utc=True)
    sign = np.repeat(np.where(np.arange(issues.size) % 2 == 0, 1.0, -1.0), leads.size)
    return pd.DataFrame(
        {
            "issued": pd.to_datetime(issued, utc=True),
            "member": np.nan,
            "time": t,
            "hs": truth["hs"].reindex(t).to_numpy() + sign * bias,
        }
    )


def _op(**kw):
    d = {
        "name": "lift",
        "t_pop_h": 6,
        "t_c_h": 6,
        "start_at": "06:00",
        "limits": {"hs": {"op_lim": 0.8, "alpha": 0.9}},
    }
    d.update(kw)
    return parse_operation(d)


def test_truth_gaps_of_one_and_two_hours_are_filled_as_by_hand(truth):
    issues = pd.date_range("2004-01-02", "2004-01-28", freq="12h", tz="UTC")
    arch = _archive(truth, issues, np.arange(0, 49))
    gappy = truth.copy()
    one = pd.Timestamp("2004-01-10T09:00Z")  # inside the window 2004-01-10 06:00 .. 18:00
    two = pd.DatetimeIndex(["2004-01-14T14:00", "2004-01-14T15:00"], tz="UTC")
    gappy.loc[one, "hs"] = np.nan
    gappy.loc[two, "hs"] = np.nan
    hand = truth.copy()
    h = truth["hs"]
    hand.loc[one, "hs"] = (h[one - pd.Timedelta("1h")] + h[one + pd.Timedelta("1h")]) / 2
    x0, x3 = h[two[0] - pd.Timedelta("1h")], h[two[1] + pd.Timedelta("1h")]
    hand.loc[two, "hs"] = [x0 + (x3 - x0) / 3, x0 + 2 * (x3 - x0) / 3]
    filled = verify(_op(), arch, gappy)
    by_hand = verify(_op(), arch, hand)
    a, b = filled.to_dict(), by_hand.to_dict()
    assert a.pop("truth_filled_steps") == 3 and b.pop("truth_filled_steps") == 0
    assert a == b and filled.n_no_truth == 0
    pd.testing.assert_frame_equal(filled.issues, by_hand.issues)
    # not a trivial table: both outcomes and both decisions occur
    assert min(filled.go_safe, filled.nogo_exceed) > 0 and filled.go_exceed + filled.nogo_safe > 0
    # without the fill both windows have no truth: the 4 issues deciding for them (00Z and 12Z
    # of the day before both decide for 06:00) are left out
    raw = verify(_op(), arch, gappy, max_gap_h=0)
    assert raw.n_no_truth == 4 and raw.n_issues == filled.n_issues - 4
    none = raw.issues.loc[raw.issues["truth"] == "none", "start"]
    assert sorted(set(none)) == [
        pd.Timestamp("2004-01-10T06:00Z"),
        pd.Timestamp("2004-01-14T06:00Z"),
    ]


def test_a_gap_longer_than_max_gap_still_leaves_the_issue_out(truth):
    issues = pd.date_range("2004-01-02", "2004-01-20", freq="24h", tz="UTC")
    arch = _archive(truth, issues, np.arange(0, 49))
    gappy = truth.copy()
    gappy.loc["2004-01-08T07:00Z":"2004-01-08T13:00Z", "hs"] = np.nan  # 7 h > 6 h: stays missing
    v = verify(_op(), arch, gappy)
    none = v.issues[v.issues["truth"] == "none"]
    assert v.n_no_truth == 1 and list(none["start"]) == [pd.Timestamp("2004-01-08T06:00Z")]
    assert v.truth_filled_steps == 0
    assert verify(_op(), arch, gappy, max_gap_h=7).n_no_truth == 0


@settings(max_examples=30, deadline=None)
@given(
    every_h=st.integers(1, 30),
    first_lead=st.integers(0, 5),
    start_at=st.sampled_from([None, "00:00", "06:00", "17:00"]),
    offset_h=st.integers(0, 23),
)
def test_lead_time_equals_a_plain_loop(truth, every_h, first_lead, start_at, offset_h):
    issues = pd.date_range(
        pd.Timestamp("2004-01-02T00:00Z") + pd.Timedelta(hours=offset_h),
        periods=12,
        freq=f"{every_h}h",
    )
    arch = _archive(truth, issues, np.arange(first_lead, 49))
    kw = {"start_at": start_at} if start_at else {"start_at": None}
    v = verify(_op(**kw), arch, truth)
    want = []
    for t in issues:  # the plain loop: the next HH:MM strictly after the issue, else the first step
        if start_at is None:
            s = t + pd.Timedelta(hours=first_lead)
        else:
            hh, mm = map(int, start_at.split(":"))
            s = t.normalize() + pd.Timedelta(hours=hh, minutes=mm)
            while s <= t:
                s += pd.Timedelta(days=1)
        want.append((s - t) / pd.Timedelta(hours=1))
    np.testing.assert_array_equal(v.issues["lead_h"].to_numpy(), want)
    np.testing.assert_array_equal(
        v.issues["start"] - v.issues["issued"], pd.to_timedelta(want, unit="h")
    )


# -- on a store: the dataset, the lead printed, the refusals ---------------------------------------


@pytest.fixture(scope="module")
def db(tmp_path_factory):
    """The site of tests/test_forecast_choice.py ('ens' and 'det', issues 2026-12-14 06Z and
    18Z) and a measured truth: 1.0 m, 3.0 m from 2026-12-15 08:00 to 10:00, 12:00 missing."""
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    tmp = tmp_path_factory.mktemp("verify_store")
    path = _store(tmp)
    t = pd.date_range("2026-12-14T00:00Z", "2026-12-17T00:00Z", freq="1h")
    hs = np.full(t.size, 1.0)
    hs[(t >= "2026-12-15T08:00Z") & (t <= "2026-12-15T10:00Z")] = 3.0
    hs[t == pd.Timestamp("2026-12-15T12:00Z")] = np.nan  # inside both issues' window
    csv = tmp / "buoy.csv"
    pd.DataFrame({"time": t.strftime("%Y-%m-%dT%H:%M:%SZ"), "hs": hs}).to_csv(csv, index=False)
    with Store(path) as s:
        ingest_files(s, [csv], site="f", kind="measured", dataset="buoy", progress=False)
    return tmp, path


def _verify(db: str, op: Path, *args: str):
    return CliRunner().invoke(
        cli, ["--db", db, "verify", "f", str(op), "--truth-dataset", "buoy", *args]
    )


def _op_file(tmp: Path, text: str) -> Path:
    p = tmp / f"op{abs(hash(text))}.toml"
    p.write_text('name = "lift"\nt_pop_h = 6\n' + text + "[limits.hs]\nop_lim = 2.0\nalpha = 0.8\n")
    return p


def test_verify_names_the_dataset_and_refuses_ambiguity(db):
    tmp, path = db
    op = _op_file(tmp, 'p_accept = 0.1\nstart_at = "06:00"\n')
    r = _verify(path, op)
    assert r.exit_code == 1 and r.output.startswith("error: ") and r.output.count("\n") == 1
    assert "'det' (deterministic" in r.output and "'ens' (ensemble of 10 members" in r.output
    assert "--forecast-dataset" in r.output
    # the default rule (both, with p_accept) on the deterministic archive: an error, no fall-back
    r = _verify(path, op, "--forecast-dataset", "det")
    assert r.exit_code == 1 and "rule 'both' needs ensemble members" in r.output
    assert "forecast 'det'" in r.output and "--rule alpha" in r.output
    r = _verify(path, op, "--forecast-dataset", "det", "--rule", "alpha", "--p-accept", "0,0.5")
    assert r.exit_code == 1 and "p_accept sweep needs ensemble members" in r.output
    # on the ensemble: both issues decide for 2026-12-15 06:00 (leads 24 h and 12 h) and the truth
    # reaches 3.0 m in that window (exceeded). The 18Z issue: p_exceed 0.3 > 0.1 and the mean
    # 1.66 >= 1.6 (NO-GO); the 06Z issue's 2.5 m values (its lead 15) fall before the window, every
    # member is 1.3 m in it: GO into the exceedance
    r = _verify(path, op, "--forecast-dataset", "ens", "--format", "json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["forecast_dataset"] == "ens" and d["rule"] == "both"
    assert d["nogo_exceed"] == 1 and d["go_exceed"] == 1 and d["go_safe"] + d["nogo_safe"] == 0
    assert d["n_issues"] == 2 and d["n_no_truth"] == 0 and d["exceed_rate"] == 1.0
    assert d["lead_h"] == {"min": 12.0, "median": 18.0, "max": 24.0}
    assert d["truth_filled_steps"] == 1 and d["max_gap_h"] == 6.0
    same = _verify(
        path,
        _op_file(tmp, 'forecast_dataset = "ens"\np_accept = 0.1\nstart_at = "06:00"\n'),
        "--format",
        "json",
    )
    assert json.loads(same.output) == d
    raw = _verify(path, op, "--forecast-dataset", "ens", "--max-gap-h", "0", "--format", "json")
    assert json.loads(raw.output)["n_no_truth"] == 2  # the missing hour, not filled


def test_verify_prints_the_lead_time_of_a_fixed_planned_start(db):
    tmp, path = db
    op = _op_file(tmp, 'planned_start = "2026-12-15T06:00Z"\n')
    r = _verify(path, op, "--forecast-dataset", "det")
    assert r.exit_code == 0, r.output
    lines = r.output.splitlines()
    assert lines[0].startswith("lift: forecast 'det', rule alpha, T_R 12 h; 2 issues with truth")
    assert "the first forecast step of each issue" in lines[1]
    assert "planned_start 2026-12-15T06:00:00Z is one time and is not replayed" in lines[1]
    assert lines[1].endswith("lead time (planned start - issue): 0 h for every issue")
    r = _verify(path, _op_file(tmp, 'start_at = "06:00"\n'), "--forecast-dataset", "det")
    assert "lead time (planned start - issue): 12 .. 24 h (median 18 h)" in r.output


def test_verify_refuses_bad_alpha_and_output_suffix(db):
    tmp, path = db
    op = _op_file(tmp, 'start_at = "06:00"\n')
    for bad in ("0", "0.5,0", "1.5", "-0.1", "nan"):
        r = _verify(path, op, "--forecast-dataset", "det", "--alpha", bad)
        assert r.exit_code == 1 and r.output.startswith("error: --alpha"), (bad, r.output)
        assert "(0, 1]" in r.output
    r = _verify(path, op, "--forecast-dataset", "det", "--p-accept", "1.2")
    assert r.exit_code == 1 and "[0, 1]" in r.output
    out = tmp / "x.docx"
    r = _verify(path, op, "--forecast-dataset", "det", "--issues", str(out))
    assert r.exit_code == 1 and r.output.startswith("error: --issues")
    assert "x.docx" in r.output and ".csv or .parquet" in r.output and not out.exists()


def test_verify_issues_file_round_trips_exactly(db):
    tmp, path = db
    op = _op_file(tmp, 'p_accept = 0.1\nstart_at = "06:00"\n')
    csv, pq = tmp / "i.csv", tmp / "i.parquet"
    for f in (csv, pq):
        r = _verify(path, op, "--forecast-dataset", "ens", "--issues", str(f))
        assert r.exit_code == 0, r.output
    with open(csv, newline="") as f:
        back = pd.DataFrame(list(csv_module.DictReader(f)))
    for c in ("lead_h", "p_exceed"):
        back[c] = [float(x) for x in back[c]]  # Python's float(): exactly what the text says
    par = pd.read_parquet(pq)
    assert list(back["lead_h"]) == [24.0, 12.0] and list(par["lead_h"]) == [24.0, 12.0]
    assert list(back["issued"]) == ["2026-12-14T06:00:00Z", "2026-12-14T18:00:00Z"]
    np.testing.assert_array_equal(back["p_exceed"].to_numpy(), par["p_exceed"].to_numpy())
    assert list(par["truth"]) == ["exceeded", "exceeded"]


BAD_ARGS = [  # (command, extra arguments, pattern of the one error line)
    ("verify", ["--alpha", "0"], r"--alpha: .*\(0, 1\]"),
    ("verify", ["--alpha", "0.7,1.01"], r"--alpha: .*\(0, 1\]"),
    ("verify", ["--alpha", "inf"], r"--alpha: .*finite"),
    ("verify", ["--alpha", "0.5,,0.7"], r"--alpha: .*comma-separated"),
    ("verify", ["--p-accept", "-0.1"], r"--p-accept: .*\[0, 1\]"),
    ("verify", ["--issues", "{tmp}/x.docx"], r"--issues: .*\.csv or \.parquet.*x\.docx"),
    ("verify", ["--issues", "{tmp}/dir.csv"], r"--issues: .*folder"),
    ("verify", ["--max-gap-h", "-1"], r"--max-gap-h: "),
    ("verify", ["--forecast-dataset", "nope"], r"no archived forecasts in dataset 'nope'.*'det'"),
    ("gonogo", ["--dataset", "nope"], r"no forecast dataset 'nope'.*'det'.*'ens'"),
    ("gonogo", ["--candidates", "{tmp}/c.xlsx"], r"--candidates: .*\.csv or \.parquet"),
]


@pytest.mark.parametrize("command, extra, pattern", BAD_ARGS)
def test_bad_arguments_give_one_error_line(db, command, extra, pattern):
    tmp, path = db
    op = _op_file(tmp, 'start_at = "06:00"\n')
    args = ["--db", path, command, "f", str(op)]
    args += ["--truth-dataset", "buoy"] if command == "verify" else ["--now", "2026-12-14T20:00Z"]
    if command == "verify" and "--forecast-dataset" not in extra:
        args += ["--forecast-dataset", "det"]
    if command == "gonogo" and "--dataset" not in extra:
        args += ["--dataset", "det"]
    (tmp / "dir.csv").mkdir(exist_ok=True)
    r = CliRunner().invoke(cli, args + [x.replace("{tmp}", str(tmp)) for x in extra])
    err = r.stderr
    assert r.exit_code == 1 and "Traceback" not in r.output, (r.exit_code, r.output)
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert re.search(pattern, err), err
    assert not (tmp / "x.docx").exists() and not (tmp / "c.xlsx").exists()


def test_an_empty_forecast_dataset_in_the_operation_file_is_refused(tmp_path):
    from wxops.activities.gonogo.operation import load_operation
    from wxops.weather.errors import ConfigError

    p = _op_file(tmp_path, 'forecast_dataset = " "\nstart_at = "06:00"\n')
    with pytest.raises(ConfigError, match="forecast_dataset: must name a forecast dataset"):
        load_operation(p)
