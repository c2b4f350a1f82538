"""Decision verification against a forecast archive built from a REAL series (NDBC 44007 Hs, bundled)
with the seeded AR(1)-in-lead-time error model of tests/forecast_samples.py.

Oracles: a plain loop over issues calling the go/no-go itself (decide) and checking the truth by hand;
the closed form of the error model's variance; a perfect forecast (closed-form counts); and the
calibration a model-exchangeable ensemble implies (E[truth exceeds] = E[p_exceed])."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from forecast_samples import ar1_archive, ar1_errors, ar1_variance, write_netcdf_archive

from wxops.activities.gonogo.decision import GO, decide
from wxops.activities.gonogo.operation import parse_operation
from wxops.activities.verify import verify
from wxops.weather.readers import read_file

DATA = Path(__file__).resolve().parents[1] / "data"
LEADS = np.arange(0, 49)


@pytest.fixture(scope="module")
def truth() -> pd.DataFrame:
    """NDBC 44007 hourly Hs, Jan-Mar 2004, gaps up to 3 h interpolated (longer ones stay missing)."""
    [r] = read_file(DATA / "ndbc44007_A.txt.gz")
    s = (
        r.frame["hs"]["2004-01-01":"2004-03-31"]
        .asfreq("1h")
        .interpolate(limit=3, limit_area="inside")
    )
    return s.to_frame("hs")


def _archive(truth, issues, values) -> pd.DataFrame:
    """Long archive table (as Store.forecast_archive returns it) from values (issues, members, leads)."""
    n_i, n_m, n_l = values.shape
    issued = np.repeat(issues.as_unit("ns").asi8, n_m * n_l)
    member = np.tile(np.repeat(np.arange(n_m), n_l), n_i)
    lead = np.tile(LEADS[:n_l], n_i * n_m)
    time = issued + lead * 3_600_000_000_000
    return pd.DataFrame(
        {
            "issued": pd.to_datetime(issued, utc=True),
            "member": member,
            "time": pd.to_datetime(time, utc=True),
            "hs": values.ravel(),
        }
    )


def _op(**kw):
    d = {
        "name": "lift",
        "t_pop_h": 6,
        "t_c_h": 6,
        "start_at": "06:00",
        "limits": {"hs": {"op_lim": 2.0, "alpha": 0.8}},
    }
    d.update(kw)
    return parse_operation(d)


def test_error_model_grows_with_lead_time_as_stated():
    from statsmodels.tsa.ar_model import AutoReg

    e = ar1_errors(3000, 1, 49, phi=0.9, sigma=0.1, seed=11)[:, 0, :]
    var = e.var(axis=0)
    np.testing.assert_allclose(var, ar1_variance(np.arange(49), 0.9, 0.1), rtol=0.08)
    assert var[48] > 4 * var[0]  # the error grows with lead time
    fit = AutoReg(e[0], lags=1, trend="n").fit()
    phis = [AutoReg(row, lags=1, trend="n").fit().params[0] for row in e[:60]]
    assert np.mean(phis) == pytest.approx(0.9, abs=0.06) and fit.params.size == 1


@pytest.mark.parametrize("members, rule", [(1, "alpha"), (6, "both"), (6, "ensemble")])
def test_counts_equal_a_plain_loop_over_issues(truth, members, rule):
    issues = pd.date_range("2004-01-02", "2004-01-31", freq="12h", tz="UTC")
    vals = ar1_archive(
        truth["hs"], issues, horizon_h=48, n_members=members, phi=0.9, sigma=0.15, seed=7
    )
    arch = _archive(truth, issues, vals)
    truth = truth.copy()
    truth.loc["2004-01-20 03:00":"2004-01-21 02:00", "hs"] = (
        np.nan
    )  # a day without truth: n_no_truth
    op = _op(p_accept=0.2, rule=rule) if rule != "alpha" else _op()
    v = verify(op, arch, truth)
    want = {"go_safe": 0, "go_exceed": 0, "nogo_safe": 0, "nogo_exceed": 0, "none": 0}
    for i, t in enumerate(issues):
        frames = []
        for k in range(members):
            f = pd.DataFrame({"hs": vals[i, k]}, index=t + pd.to_timedelta(LEADS, unit="h"))
            f.attrs["issued"] = t
            frames.append(f)
        d = decide(op, members=frames, now=t)
        assert v.issues["go"].iloc[i] == (d.decision == GO), (t, d.reason)
        if d.p_exceed is not None:
            assert v.issues["p_exceed"].iloc[i] == pytest.approx(d.p_exceed)
        win = truth["hs"][d.planned_start : d.planned_start + pd.Timedelta(hours=op.t_r_h)]
        if len(win) != op.t_r_h + 1 or win.isna().any():
            want["none"] += 1
            continue
        safe = bool((win < 2.0).all())
        want[("go_" if d.decision == GO else "nogo_") + ("safe" if safe else "exceed")] += 1
    got = {k: getattr(v, k) for k in ("go_safe", "go_exceed", "nogo_safe", "nogo_exceed")} | {
        "none": v.n_no_truth
    }
    assert got == want
    assert v.lost_opportunity_h == 12 * want["nogo_safe"]
    assert v.n_issues + v.n_no_truth == len(issues) and want["none"] > 0
    if v.exceed_rate is not None:
        assert v.exceed_rate == pytest.approx(
            want["go_exceed"] / (want["go_safe"] + want["go_exceed"])
        )


def test_perfect_forecast_closed_form_and_monotone_curve(truth):
    issues = pd.date_range("2004-01-02", "2004-03-20", freq="1D", tz="UTC")
    vals = ar1_archive(truth["hs"], issues, horizon_h=48, n_members=1, sigma=0.0, seed=1)
    arch = _archive(truth, issues, vals)
    v = verify(
        _op(limits={"hs": {"op_lim": 2.0, "alpha": 1.0}}),
        arch,
        truth,
        alpha_grid=(0.05, 0.5, 0.7, 0.9, 1.0),
    )
    assert v.go_exceed == 0 and v.nogo_safe == 0 and v.go_safe > 0 and v.nogo_exceed > 0
    c = v.curve.set_index("alpha")
    assert c.loc[1.0, "exceed_rate"] == 0 and c.loc[1.0, "lost_rate"] == 0
    assert (
        c.loc[0.05, "go_safe"] == 0
        and c.loc[0.05, "lost_rate"] == 1
        and np.isnan(c.loc[0.05, "exceed_rate"])
    )
    # a larger alpha only adds GO decisions
    assert c["go_safe"].is_monotonic_increasing and c["nogo_safe"].is_monotonic_decreasing
    total = c[["go_safe", "go_exceed", "nogo_safe", "nogo_exceed"]].sum(axis=1)
    assert (total == v.n_issues).all()


@pytest.mark.slow  # three years of daily issues x 20 members
def test_exchangeable_ensemble_is_calibrated():
    """Daily issues with disjoint windows (06:00-18:00 of the issue day). Over each window the truth
    is the real series + e_0 and member m the real series + e_m, e_0..e_M independent AR(1) paths: truth
    and members are exchangeable, so P(truth reaches OP_LIM) = E[p_exceed] (the model's implication),
    for all issues and for those the rule sent out (GO)."""
    from wxops.weather.gaps import fill_frame_gaps

    [r] = read_file(DATA / "ndbc44007_A.txt.gz")
    real = r.frame["hs"]["2002-01-01":"2004-12-31"].asfreq("1h")
    # verify fills the truth's short gaps (docs/methods.md 1.3) while a member's missing value
    # counts as reaching OP_LIM: build both from the filled series, so they stay exchangeable
    real = fill_frame_gaps(real.to_frame("hs"), ["hs"], 1.0)["hs"]
    issues = pd.date_range("2002-01-02", "2004-12-29", freq="1D", tz="UTC")
    m = 20
    e = ar1_errors(len(issues), m + 1, LEADS.size, phi=0.9, sigma=0.12, seed=5)
    base = ar1_archive(
        real, issues, horizon_h=48, n_members=1, sigma=0.0
    )  # the real values per lead
    vals = np.maximum(base + e[:, 1:, :], 0.0)
    truth = real.copy()
    w = slice(6, 19)  # leads of the window 06:00 .. 18:00
    ns = issues.as_unit("ns").asi8[:, None] + LEADS[w][None, :] * 3_600_000_000_000
    idx = pd.to_datetime(ns.ravel(), utc=True)
    truth.loc[idx] = np.maximum(base[:, 0, w] + e[:, 0, w], 0.0).ravel()
    op = _op(limits={"hs": {"op_lim": 1.5, "alpha": 0.8}}, p_accept=0.3, rule="ensemble")
    v = verify(op, _archive(truth, issues, vals), truth.to_frame("hs"))
    per = v.issues[v.issues["truth"] != "none"]
    hit = (per["truth"] == "exceeded").to_numpy(float)
    p = per["p_exceed"].to_numpy()
    assert len(per) > 600 and 0.1 < hit.mean() < 0.9  # the limit is a real question at this site
    assert abs(hit.mean() - p.mean()) < 3 * (hit - p).std() / np.sqrt(len(p))
    go = per["go"].to_numpy()
    assert v.exceed_rate == pytest.approx(hit[go].mean())
    assert abs(v.exceed_rate - p[go].mean()) < 3 * (hit[go] - p[go]).std() / np.sqrt(go.sum())


def test_cli_verify_on_store_and_plot(tmp_path, truth):
    from click.testing import CliRunner

    from wxops.cli import cli
    from wxops.reports.plots.verify import tradeoff_figure

    issues = pd.date_range("2004-01-02", "2004-01-08", freq="12h", tz="UTC")
    vals = ar1_archive(truth["hs"], issues, horizon_h=48, n_members=3, phi=0.9, sigma=0.15, seed=3)
    nc = tmp_path / "ens.nc"
    write_netcdf_archive(
        nc,
        vals,
        issues=issues,
        leads_h=LEADS,
        ensemble=True,
        what="NDBC 44007 Hs + AR(1) lead-time errors, seed 3",
    )
    csv = tmp_path / "truth.csv"
    truth["2004-01-01":"2004-01-12"].rename_axis("time").to_csv(csv)
    db = str(tmp_path / "s.duckdb")
    r = CliRunner()
    assert (
        r.invoke(
            cli,
            [
                "--db",
                db,
                "ingest",
                str(csv),
                "--site",
                "f",
                "--kind",
                "measured",
                "--dataset",
                "buoy",
            ],
        ).exit_code
        == 0
    )
    assert (
        r.invoke(
            cli,
            [
                "--db",
                db,
                "ingest",
                str(nc),
                "--site",
                "f",
                "--kind",
                "forecast",
                "--dataset",
                "ens",
            ],
        ).exit_code
        == 0
    )
    op = tmp_path / "op.toml"
    op.write_text(
        'name = "lift"\nt_pop_h = 6\np_accept = 0.2\nstart_at = "06:00"\n'
        "[limits.hs]\nop_lim = 2.0\nalpha = 0.8\n"
    )
    run = r.invoke(
        cli,
        [
            "--db",
            db,
            "verify",
            "f",
            str(op),
            "--forecast-dataset",
            "ens",
            "--truth-dataset",
            "buoy",
            "--format",
            "json",
            "--issues",
            str(tmp_path / "i.csv"),
        ],
    )
    assert run.exit_code == 0, run.output
    d = json.loads(run.stdout)
    for k in (
        "n_issues",
        "go_safe",
        "go_exceed",
        "nogo_safe",
        "nogo_exceed",
        "lost_opportunity_h",
        "curve",
        "n_no_truth",
    ):
        assert k in d
    assert {"p_accept", "exceed_rate", "lost_rate"} <= set(d["curve"][0])
    assert d["n_issues"] + d["n_no_truth"] == len(issues)
    direct = verify(
        parse_operation(
            {
                "name": "lift",
                "t_pop_h": 6,
                "p_accept": 0.2,
                "start_at": "06:00",
                "limits": {"hs": {"op_lim": 2.0, "alpha": 0.8}},
            }
        ),
        _archive(truth, issues, vals),
        truth["2004-01-01":"2004-01-12"],
    )
    assert d["go_safe"] == direct.go_safe and d["nogo_exceed"] == direct.nogo_exceed
    run = r.invoke(
        cli,
        [
            "--db",
            db,
            "verify",
            "f",
            str(op),
            "--truth-dataset",
            "buoy",
            "--rule",
            "alpha",
            "--alpha",
            "0.6,0.8,1.0",
        ],
    )
    assert run.exit_code == 0 and "exceed_rate" in run.output and "lost opportunity" in run.output
    fig = tradeoff_figure(direct)
    assert fig.axes[0].get_xlabel().startswith("lost opportunity")
    run = r.invoke(cli, ["--db", db, "verify", "f", str(op), "--truth-dataset", "nope"])
    assert run.exit_code == 1 and run.output.startswith("error: ")
