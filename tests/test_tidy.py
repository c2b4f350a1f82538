"""One tidy form per analysis (issue 11): the CLI's table/CSV, ``Result.table`` and the report
read the columns the library's ``tidy`` gives; nothing flattens a second time."""

from __future__ import annotations

import io
import json
import math

import pandas as pd
import pytest
from click.testing import CliRunner

from wxops.cli import cli

pytestmark = pytest.mark.filterwarnings("ignore::wxops.weather.errors.WxopsWarning")

NORA3 = "nora3/NORA3_wind_wave_lon1.32_lat53.324_20000101_20001231.csv"


@pytest.fixture(scope="module")
def db(real_data, tmp_path_factory):
    path = tmp_path_factory.mktemp("tidy") / "wx.duckdb"
    res = CliRunner().invoke(
        cli, ["--db", str(path), "ingest", str(real_data / NORA3), "--site", "n3"]
    )
    assert res.exit_code == 0, res.output
    return path


@pytest.fixture(scope="module")
def series(db):
    from wxops.weather.store import Store

    with Store(db, read_only=True) as s:
        return s.series("n3")


def run(db, *args):
    res = CliRunner().invoke(cli, ["--db", str(db), *args])
    assert res.exit_code == 0, res.output
    return res.stdout


def _same(a, b) -> bool:
    """Equal values, NaN/None/'' all meaning 'none' (CSV text against frame values)."""
    none = lambda v: v is None or v == "" or (isinstance(v, float) and math.isnan(v))
    if none(a) or none(b):
        return none(a) and none(b)
    try:
        return float(a) == pytest.approx(float(b), rel=1e-9)
    except (TypeError, ValueError):
        return str(a) == str(b)


def test_tidy_spreads_every_fit_key_and_keeps_the_rest(series):
    from wxops.weather.persistence import FIT_KEYS, persistence_table, tidy

    nested = persistence_table(series, ["hs < 1", "hs < 2"], by="season", t_prime_h=[12, 24])
    flat = tidy(nested)
    assert "weibull_calm" not in flat and "weibull_storm" not in flat
    # the other columns unchanged, in their order; wc_*/ws_* appended
    kept = [c for c in nested.columns if c not in ("weibull_calm", "weibull_storm")]
    assert list(flat.columns[: len(kept)]) == kept
    assert list(flat.columns[len(kept) :]) == [f"{p}_{k}" for p in ("wc", "ws") for k in FIT_KEYS]
    # the oracle: the nested dicts themselves
    for i, row in nested.iterrows():
        for col, pre in (("weibull_calm", "wc"), ("weibull_storm", "ws")):
            fit = row[col]
            for k in FIT_KEYS:
                want = fit[k] if isinstance(fit, dict) else None
                assert _same(flat.loc[i, f"{pre}_{k}"], want)
    assert tidy(flat) is flat  # already tidy: returned as it is
    # several t': the list stays (one row per t' is tidy_functions); one t': dropped
    assert "duration_functions" in flat
    one = tidy(persistence_table(series, "hs < 2", t_prime_h=12))
    assert "duration_functions" not in one and "lambda_fit" in one


def test_tidy_functions_one_row_per_t_prime(series):
    from wxops.weather.persistence import FUNCTION_KEYS, persistence_table, tidy, tidy_functions

    nested = persistence_table(series, ["hs < 1.5", "hs < 2.5"], by="season", t_prime_h=[6, 24, 48])
    long = tidy_functions(nested)
    assert len(long) == 3 * len(nested)
    assert list(long.columns) == [
        "criterion",
        "period",
        "Nc",
        "p_calm",
        "wc_scale_h",
        "wc_shape",
    ] + list(FUNCTION_KEYS)
    k = 0
    for _, row in nested.iterrows():  # the oracle: each row's list of dicts, in order
        for f in row["duration_functions"]:
            got = long.iloc[k]
            assert got["criterion"] == row["criterion"] and got["period"] == row["period"]
            fit = row["weibull_calm"]
            assert _same(got["wc_scale_h"], fit["scale_h"] if fit else None)
            for key in FUNCTION_KEYS:
                assert _same(got[key], f[key])
            k += 1
    pd.testing.assert_frame_equal(tidy_functions(tidy(nested)), long)
    one = persistence_table(series, "hs < 2", t_prime_h=24)
    pd.testing.assert_frame_equal(tidy_functions(one), tidy_functions(tidy(one)))
    with pytest.raises(ValueError, match="t_prime_h"):
        tidy_functions(persistence_table(series, "hs < 2"))


def test_cli_csv_and_api_table_are_the_library_tidy_form(db, series):
    import wxops
    from wxops.weather.persistence import persistence_table, tidy

    want = tidy(persistence_table(series, ["hs < 1", "hs < 2"], by="month"))
    csv = pd.read_csv(
        io.StringIO(run(db, "persistence", "n3", "--hs", "1,2", "--by", "month", "--format", "csv"))
    )
    assert list(csv.columns) == list(want.columns)
    for col in ("Nc", "tau_c_h", "wc_scale_h", "wc_shape", "wc_ks", "ws_scale_h", "p_calm"):
        assert all(_same(a, b) for a, b in zip(csv[col], want[col])), col
    got = wxops.open(db).site("n3").persistence(hs=[1, 2], by="month")
    assert list(got.table.columns) == list(want.columns)
    pd.testing.assert_frame_equal(
        got.table.drop(columns=["start", "end"]), want.drop(columns=["start", "end"])
    )
    # the nested form stays the JSON (keys pinned) and the Result's .raw
    rows = json.loads(
        run(db, "persistence", "n3", "--hs", "1,2", "--by", "month", "--format", "json")
    )
    assert "weibull_calm" in rows[0] and "wc_scale_h" not in rows[0]
    assert "weibull_calm" in got.raw.columns
    # .fits from the tidy columns: scipy Weibull with the table's shape and scale
    fit = got.fits[("hs < 2", "Jan")]
    jan = want[(want.criterion == "hs < 2") & (want.period == "Jan")].iloc[0]
    assert fit.kwds["scale"] == jan["wc_scale_h"] and fit.args[0] == jan["wc_shape"]


def test_report_tables_read_the_tidy_columns(series):
    from wxops.reports.sections.persistence import ks_table, persistence_display, waiting_table
    from wxops.weather.persistence import persistence_table, tidy
    from wxops.weather.windows import HEADERS, MAIN_COLUMNS, window_table

    nested = persistence_table(series, ["hs < 1.5", "hs < 2.5"])
    flat = tidy(nested)
    shown = persistence_display(nested)
    pd.testing.assert_frame_equal(shown, persistence_display(flat))
    for col in ("wc_scale_h", "wc_shape", "wc_ks"):
        assert list(shown[col]) == list(flat[col])
    ks = ks_table(flat)
    assert list(ks["ks_crit_5pct"]) == list(flat["wc_ks_critical"])
    assert list(ks["ks_passes"]) == list(flat["wc_supported"])
    assert list(ks["n"]) == list(flat["Nc"])  # MLE: the complete calms are fitted
    w = window_table(series, "hs < 2", [12, 24], by="month")
    wt = waiting_table(w)
    assert "censored_waits" in wt and "censored" not in wt
    assert list(wt.columns) == [
        HEADERS.get(c, c) for c in MAIN_COLUMNS if c in w and c not in ("criterion", "note")
    ]
    assert list(wt["censored_waits"]) == list(w["censored"])
