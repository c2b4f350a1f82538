"""Probabilistic go/no-go on ensembles (docs/methods.md 11), daily start rules, planned-start defaults, and the
operation file's validation. Oracles: hand-counted members, a plain loop over members and windows."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.activities.gonogo.decision import GO, NO_GO, decide
from wxops.activities.gonogo.ensemble import ensemble_mean
from wxops.activities.gonogo.model import next_start_at
from wxops.activities.gonogo.operation import parse_operation
from wxops.weather.errors import ConfigError

ISSUED = pd.Timestamp("2026-12-14T18:00Z")
NOW = pd.Timestamp("2026-12-14T20:00Z")
START = pd.Timestamp("2026-12-15T06:00Z")


FIRST = pd.Timestamp("2026-12-15T00:00Z")


def _members(hs: np.ndarray, first: pd.Timestamp = FIRST) -> list[pd.DataFrame]:
    t = pd.date_range(first, periods=hs.shape[1], freq="1h", name="time")
    out = []
    for k, row in enumerate(hs):
        f = pd.DataFrame({"hs": row.astype(float)}, index=t)
        f.attrs = {"issued": ISSUED, "member": k}
        out.append(f)
    return out


def _op(**kw):
    d = {"name": "lift", "t_pop_h": 6, "t_c_h": 6, "limits": {"hs": {"op_lim": 2.0, "alpha": 0.8}}}
    d.update(kw)
    return parse_operation(d)


def test_p_exceed_hand_counted_and_rules():
    hs = np.full((10, 48), 1.0)  # T_R = 12 h: window 06:00 .. 18:00 both included
    hs[0, 6] = 2.0  # exactly OP_LIM at the start: reaches it
    hs[1, 18] = 2.5  # at the window's end
    hs[2, 12] = np.nan  # a missing value counts as reaching
    hs[3, 19] = 3.0  # just after the window: does not count
    members = _members(hs)
    mean = ensemble_mean(members)
    assert np.isnan(mean["hs"].iloc[12]) and mean["hs"].iloc[6] == pytest.approx(1.1)
    for p_accept, rule, want, why in [
        (0.3, "ensemble", GO, "3 of 10 members"),
        (0.2, "ensemble", NO_GO, "> p_accept 0.2"),
    ]:
        r = decide(_op(p_accept=p_accept, rule=rule), members=members, start=START, now=NOW)
        assert r.p_exceed == pytest.approx(0.3) and r.members == 10 and r.rule == rule
        assert r.decision == want and why in r.reason
        assert r.alpha_decision == NO_GO  # the ensemble mean is missing at 12:00: not below OP_WF
    r = decide(_op(p_accept=0.3), members=members, start=START, now=NOW)  # default rule both
    assert r.rule == "both" and r.decision == NO_GO and r.ensemble_decision == GO
    hs[2, 12] = 1.0
    r = decide(_op(p_accept=0.3), members=_members(hs), start=START, now=NOW)
    assert r.p_exceed == pytest.approx(0.2) and r.decision == GO and r.alpha_decision == GO
    d = r.to_dict()
    assert {d[k] is not None for k in ("p_exceed", "p_accept", "rule", "members")} == {True}
    assert "candidates" not in d
    # no p_accept: the alpha rule governs, p_exceed is still reported
    r = decide(_op(), members=_members(hs), start=START, now=NOW)
    assert r.rule == "alpha" and r.decision == GO and r.p_exceed == pytest.approx(0.2)


@settings(max_examples=60, deadline=None)
@given(
    st.integers(1, 6),
    st.integers(0, 20),
    st.integers(1, 6),
    st.floats(0, 1),
    st.sampled_from(["ensemble", "alpha", "both"]),
    st.data(),
)
def test_p_exceed_equals_plain_loop(n_mem, start_i, t_pop, p_accept, rule, data):
    n = 36
    vals = np.array(
        data.draw(
            st.lists(
                st.lists(
                    st.sampled_from([0.5, 1.0, 1.7, 2.0, 2.5, np.nan]), min_size=n, max_size=n
                ),
                min_size=n_mem,
                max_size=n_mem,
            )
        )
    )
    members = _members(vals)
    t = members[0].index
    op = _op(t_pop_h=t_pop, p_accept=p_accept, rule=rule)  # T_R = 2 T_POP... here t_c = 6
    t_r = t_pop + 6
    r = decide(op, members=members, start=t[start_i], now=NOW)
    c = r.candidates
    assert c["start"].iloc[0] == t[start_i]
    mean = np.array([np.nan if np.isnan(vals[:, j]).any() else vals[:, j].mean() for j in range(n)])
    for row in c.itertuples():
        i = t.get_loc(row.start)
        inside = range(i, i + t_r + 1)
        covered = i + t_r < n
        reach = [
            not covered or any(not (vals[m, j] < 2.0) for j in inside if j < n)
            for m in range(n_mem)
        ]
        assert row.p_exceed == pytest.approx(sum(reach) / n_mem)
        alpha_go = covered and all(mean[j] < 1.6 for j in inside)
        assert row.alpha_go == alpha_go
        ens_go = sum(reach) / n_mem <= p_accept
        want = {"ensemble": ens_go, "alpha": alpha_go, "both": alpha_go and ens_go}[rule]
        assert row.go == want


def test_start_at_next_local_time_after_issue():
    # 06:00 Oslo (UTC+1 in December) after an issue at 18:00Z: 05:00Z the next day
    assert next_start_at(ISSUED, "06:00", "Europe/Oslo") == pd.Timestamp("2026-12-15T05:00Z")
    # an issue exactly at the time: the next day (strictly after)
    assert next_start_at(pd.Timestamp("2026-12-15T05:00Z"), "06:00", "Europe/Oslo") == pd.Timestamp(
        "2026-12-16T05:00Z"
    )
    # spring DST gap in Oslo (2026-03-29 02:00 -> 03:00): 02:30 moves forward to 03:00 local = 01:00Z
    assert next_start_at(pd.Timestamp("2026-03-28T12:00Z"), "02:30", "Europe/Oslo") == pd.Timestamp(
        "2026-03-29T01:00Z"
    )
    # summer: UTC+2
    assert next_start_at(pd.Timestamp("2026-07-01T10:00Z"), "06:00", "Europe/Oslo") == pd.Timestamp(
        "2026-07-02T04:00Z"
    )
    many = next_start_at(pd.DatetimeIndex(["2026-12-14T18:00Z", "2026-12-15T03:00Z"]), "06:00")
    assert list(many) == [pd.Timestamp("2026-12-15T06:00Z"), pd.Timestamp("2026-12-15T06:00Z")]
    op = _op(start_at="06:00", tz="Europe/Oslo")
    r = decide(op, members=_members(np.full((1, 48), 1.0)), now=NOW)
    assert r.planned_start == pd.Timestamp("2026-12-15T05:00Z") and r.window_end == pd.Timestamp(
        "2026-12-15T17:00Z"
    )
    assert r.start_rule.startswith("start_at 06:00 Europe/Oslo")


def test_no_planned_start_decides_for_first_step_at_or_after_now():
    f = _members(np.full((1, 48), 1.0), first=pd.Timestamp("2026-12-14T18:00Z"))[0]
    r = decide(_op(), f, now=pd.Timestamp("2026-12-14T20:30Z"))
    assert r.planned_start == pd.Timestamp("2026-12-14T21:00Z")
    assert r.flags[0].startswith(
        "no planned start: the first forecast step at or after now (2026-12-14T21:00:00Z)"
    )


@pytest.mark.parametrize(
    "field, value, msg",
    [
        (
            "t_pop_h",
            1e300,
            "t_pop_h: must be a number in (0, 8760] h (got 1e+300)",
        ),  # the text test_options pins
        ("t_pop_h", float("nan"), "t_pop_h: must be a finite number"),
        ("t_c_h", float("inf"), "t_c_h: must be a finite number"),
        ("p_accept", 1.5, "p_accept: must be a probability in [0, 1]"),
        ("rule", "majority", "rule: 'majority' is not one of ensemble, alpha, both"),
        ("start_at", "6am", "start_at: must be a time of day"),
        ("tz", "Mars/Olympus", "tz: unknown time zone"),
        ("max_forecast_age_h", 0, "max_forecast_age_h: must be a number in (0, 8760] h (got 0)"),
        ("max_forecast_age_h", "12", "max_forecast_age_h: input should be a valid number"),
        ("nrt", {"action": "stop"}, "nrt.action: 'stop' is not one of flag, no-go"),
        ("nrt", {"max_age_h": -1}, "nrt.max_age_h: must be a number in (0, 8760] h (got -1)"),
        ("nrt", {"margin": {"hs": -0.1}}, "nrt.margin.hs: must be"),
        ("nrt", {"margins": {"hs": 0.1}}, "nrt.margins: unknown field"),
        ("nrt", [1, 2], "nrt: "),
    ],
)
def test_operation_file_refuses_bad_values(field, value, msg):
    with pytest.raises(ConfigError) as e:
        _op(**{field: value})
    text = str(e.value)
    assert text.startswith("1 problem in operation") and msg in text, text


def test_operation_nrt_table_reaches_the_operation():
    op = _op(nrt={"margin": {"hs": 0.25}, "action": "no-go", "max_age_h": 3}, max_forecast_age_h=6)
    assert (op.nrt_margin, op.nrt_action, op.nrt_max_age_h) == ({"hs": 0.25}, "no-go", 3.0)
    assert op.max_forecast_age_h == 6.0
    default = _op()
    assert (default.nrt_margin, default.nrt_action, default.nrt_max_age_h) == ({}, "flag", 5.0)
    assert default.max_forecast_age_h == 12.0


def test_rule_needs_p_accept_and_every_problem_at_once():
    with pytest.raises(ConfigError) as e:
        parse_operation(
            {
                "name": "x",
                "rule": "ensemble",
                "colour": 1,
                "start_at": "06:00",
                "planned_start": "2026-12-15T06:00Z",
                "limits": {"hs": {"op_lim": 2.0, "alpha": 0.8}},
            }
        )
    text = str(e.value)
    assert text.startswith("4 problems in operation")
    for m in (
        "colour: unknown field",
        "rule: rule 'ensemble' needs p_accept",
        "start_at: give planned_start",
        "t_pop_h: missing",
    ):
        assert m in text


def test_each_problem_once_and_good_fields_read_beside_a_bad_one():
    # a field the schema refuses is reported once (never also as "missing"); the good fields
    # beside it are still read, so their meaning checks run and report nothing spurious
    cases = [
        ({"t_pop_h": 1e300}, ["t_pop_h: must be a number in (0, 8760] h (got 1e+300)"]),
        ({"t_pop_h": "six"}, ["t_pop_h: input should be a valid number"]),
        ({"t_c_h": -1}, ["t_c_h: must be a number in [0, 8760] h (got -1)"]),
        ({"tz": "Mars/Olympus"}, ["tz: unknown time zone"]),
        ({"tz": "Mars/Olympus", "t_pop_h": None}, ["tz: unknown time zone", "t_pop_h: missing"]),
    ]
    for change, want in cases:
        d = {"name": "lift", "t_pop_h": 6, "limits": {"hs": {"op_lim": 2.0, "alpha": 0.8}}}
        d.update(change)
        d = {k: v for k, v in d.items() if v is not None}
        with pytest.raises(ConfigError) as e:
            parse_operation(d)
        lines = str(e.value).splitlines()[1:]
        assert len(lines) == len(want), (change, lines)
        for line, w in zip(sorted(lines), sorted(want)):
            assert line.strip().startswith(w), (change, line)


def test_validate_salvage_returns_the_good_fields():
    from wxops.activities.gonogo.schema import OperationFile
    from wxops.weather.validation import Problems, validate

    p = Problems("operation", "x.toml")
    got = validate(OperationFile, {"t_pop_h": 6, "tz": "Nowhere"}, what="operation",
                   where="x.toml", problems=p, salvage=True)  # fmt: skip
    assert got is not None and got.t_pop_h == 6 and got.tz == "UTC"
    assert len(p) == 1 and p.items[0].startswith("tz: unknown time zone")
    p2 = Problems("operation", "x.toml")
    assert validate(OperationFile, {"tz": "Nowhere"}, what="operation", where="x.toml",
                    problems=p2) is None  # fmt: skip


@pytest.mark.slow
def test_gonogo_cli_on_an_ensemble_archive(tmp_path):
    from click.testing import CliRunner
    from forecast_samples import write_netcdf_archive

    from wxops.cli import cli

    issues = pd.DatetimeIndex(["2026-12-14T12:00Z"])
    vals = np.full((1, 5, 49), 1.0)
    vals[0, :2, 20] = 2.2  # members 0, 1 reach OP_LIM 2.0 at 08:00 on the 15th
    nc = tmp_path / "ens.nc"
    write_netcdf_archive(
        nc, vals, issues=issues, leads_h=np.arange(49), ensemble=True, what="hand-made"
    )
    db = str(tmp_path / "s.duckdb")
    run = CliRunner().invoke(
        cli, ["--db", db, "ingest", str(nc), "--site", "f", "--kind", "forecast"]
    )
    assert run.exit_code == 0, run.output
    op = tmp_path / "op.toml"
    op.write_text(
        'name = "lift"\nt_pop_h = 6\np_accept = 0.3\nstart_at = "06:00"\n'
        "[limits.hs]\nop_lim = 2.0\nalpha = 0.8\n"
    )
    cands = tmp_path / "c.csv"
    run = CliRunner().invoke(
        cli,
        [
            "--db",
            db,
            "gonogo",
            "f",
            str(op),
            "--now",
            "2026-12-14T20:00Z",
            "--format",
            "json",
            "--candidates",
            str(cands),
        ],
    )
    assert run.exit_code == 0, run.output
    d = json.loads(run.stdout)
    assert d["planned_start"] == "2026-12-15T06:00:00Z" and d["members"] == 5
    assert d["p_exceed"] == pytest.approx(0.4) and d["p_accept"] == 0.3 and d["rule"] == "both"
    assert (
        d["decision"] == "NO-GO"
        and d["alpha_decision"] == "GO"
        and d["ensemble_decision"] == "NO-GO"
    )
    c = pd.read_csv(cands)
    assert list(c.columns) == ["start", "alpha_go", "p_exceed", "ensemble_go", "go"]
    assert c["start"].iloc[0] == "2026-12-15T06:00:00Z"
    # the first start whose 12 h window clears 08:00: 08:00 + 1 h -> 09:00
    assert c.loc[c["go"], "start"].iloc[0] == "2026-12-15T09:00:00Z"
    run = CliRunner().invoke(cli, ["--db", db, "forecasts", "f", "--format", "json"])
    assert json.loads(run.stdout)[0]["members"] == 5
