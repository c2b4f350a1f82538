"""The report's verification section (docs/methods.md 11) on a small store: a NetCDF ensemble archive built from a
REAL series (NDBC 44007 Hs, bundled) with the seeded AR(1)-in-lead-time error model of
tests/forecast_samples.py, and that real series as the truth.

Oracle: the section shows the library's numbers (verify_from_store, the library behind ``wxops verify``) and
those equal :func:`wxops.activities.verify.verify` on the archive built here in memory, which
tests/test_verify.py checks against a plain loop over issues calling the go/no-go itself."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from forecast_samples import ar1_archive, write_netcdf_archive
from test_verify import LEADS, _archive, truth

from wxops.activities.gonogo.operation import load_operation
from wxops.activities.verify import verify
from wxops.activities.verify_store import verify_from_store
from wxops.weather.errors import ConfigError

ISSUES = pd.date_range("2004-01-02", "2004-01-09", freq="12h", tz="UTC")
OP = 'name = "lift"\nt_pop_h = 6\np_accept = 0.2\nstart_at = "06:00"\n[limits.hs]\nop_lim = 0.95\nalpha = 0.8\n'


@pytest.fixture(scope="module")
def vstore(tmp_path_factory, truth):
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    d = tmp_path_factory.mktemp("vreport")
    vals = ar1_archive(truth["hs"], ISSUES, horizon_h=48, n_members=3, phi=0.9, sigma=0.15, seed=21)
    write_netcdf_archive(
        d / "ens.nc",
        vals,
        issues=ISSUES,
        leads_h=LEADS,
        ensemble=True,
        what="NDBC 44007 Hs + AR(1) lead-time errors, seed 21",
    )
    t = truth["2004-01-01":"2004-01-13"]
    t.rename_axis("time").to_csv(d / "truth.csv")
    (d / "lift.toml").write_text(OP)
    store = Store(d / "v.duckdb")
    ingest_files(
        store, [d / "truth.csv"], site="f", kind="measured", dataset="buoy", progress=False
    )
    ingest_files(store, [d / "ens.nc"], site="f", kind="forecast", dataset="ens", progress=False)
    yield store, d, _archive(t, ISSUES, vals), t
    store.close()


def _report(store, d, **opts):
    from wxops.reports.build import build_report

    cfg = {
        "dataset": "buoy",
        "summary": False,
        "verify": {
            "operations": [str(d / "lift.toml")],
            "forecast_dataset": "ens",
            "truth_dataset": "buoy",
        }
        | opts,
    }
    return build_report(store, "f", cfg)


def _table(section, name):
    return next(t for t in section.tables if t.name == name)


def test_section_shows_the_library_numbers(vstore):
    store, d, archive, t = vstore
    rep = _report(store, d, rule="ensemble", p_accept=[0.0, 0.2, 0.5, 1.0])
    try:
        sec = rep.section("verify")
        assert sec.error is None and rep.failed() == []
        op = load_operation(d / "lift.toml")
        lib = verify_from_store(
            store,
            "f",
            op,
            truth_dataset="buoy",
            forecast_dataset="ens",
            rule="ensemble",
            p_grid=(0.0, 0.2, 0.5, 1.0),
        )
        # the library on the store = verify on the archive as built in memory (test_verify's oracle)
        mem = verify(op, archive, t, rule="ensemble", p_grid=(0.0, 0.2, 0.5, 1.0), dataset="ens")
        assert lib.to_dict() == mem.to_dict()
        pd.testing.assert_frame_equal(_table(sec, "lift_contingency").frame, lib.table())
        pd.testing.assert_frame_equal(_table(sec, "lift_curve").frame, lib.curve)
        rates = _table(sec, "rates").frame.iloc[0]
        assert rates["n_issues"] == lib.n_issues and rates["n_no_truth"] == lib.n_no_truth
        assert rates["forecast_dataset"] == "ens"
        assert rates["lead_h_median"] == np.median(
            lib.issues.loc[lib.issues["truth"] != "none", "lead_h"]
        )
        assert rates["lost_opportunity_h"] == lib.lost_opportunity_h == lib.nogo_safe * op.t_r_h
        for k in ("exceed_rate", "lost_rate"):
            want = getattr(lib, k)
            assert np.isnan(rates[k]) if want is None else rates[k] == want
        # the question is a real one on this archive: every outcome but one occurs, issues all counted
        assert (
            lib.n_issues + lib.n_no_truth == len(ISSUES) and lib.nogo_exceed > 0 and lib.go_safe > 0
        )
        assert [f.name for f in sec.figures] == ["lift_tradeoff"]
        ax = sec.figures[0].figure.axes[0]
        assert ax.get_xlabel().startswith("lost opportunity")
        html = rep.html()
        assert "Decision verification</h2>" in html and "lift: trade-off over p_accept" in html
    finally:
        rep.close()


def test_alpha_sweep_and_the_operation_rule(vstore):
    store, d, _, _ = vstore
    rep = _report(store, d, rule="alpha", alpha=[0.6, 0.8, 1.0])
    try:
        sec = rep.section("verify")
        lib = verify_from_store(
            store,
            "f",
            load_operation(d / "lift.toml"),
            truth_dataset="buoy",
            forecast_dataset="ens",
            rule="alpha",
            alpha_grid=(0.6, 0.8, 1.0),
        )
        curve = _table(sec, "lift_curve").frame
        pd.testing.assert_frame_equal(curve, lib.curve)
        assert list(curve["alpha"]) == [0.6, 0.8, 1.0]
        assert _table(sec, "rates").frame.iloc[0]["rule"] == "alpha"
        # one p_accept value is the headline p_accept, as `wxops verify --p-accept 0.5` takes it
        rep2 = _report(store, d, p_accept=[0.5])
        lib2 = verify_from_store(
            store,
            "f",
            load_operation(d / "lift.toml"),
            truth_dataset="buoy",
            forecast_dataset="ens",
            p_accept=0.5,
        )
        pd.testing.assert_frame_equal(
            _table(rep2.section("verify"), "lift_contingency").frame, lib2.table()
        )
        rep2.close()
    finally:
        rep.close()


def test_config_problems_listed_at_once(vstore):
    _, d, _, _ = vstore
    from wxops.reports.config import parse_config

    with pytest.raises(ConfigError) as err:
        parse_config(
            {
                "verify": {
                    "operations": [str(d / "lift.toml")],
                    "alpha": [0.5, 1.5],
                    "p_accept": [0.2],
                    "rule": "sometimes",
                    "truth_kind": "guess",
                }
            }
        )
    msg = str(err.value)
    for part in (
        "verify.truth_dataset: missing",
        "verify.alpha[1]: must be a number in (0, 1] (got 1.5)",
        "verify: sweep alpha or p_accept, not both",
        "verify.rule: 'sometimes' is not one of",
        "verify.truth_kind: 'guess' is not one of",
    ):
        assert part in msg, msg
    assert "5 problems in report config" in msg


def test_unknown_truth_dataset_is_one_clear_error(vstore):
    from wxops.weather.errors import WxopsError

    store, d, _, _ = vstore
    with pytest.raises(WxopsError, match="nope"):
        _report(store, d, truth_dataset="nope")
