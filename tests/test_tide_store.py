"""Tides in the store and on the command line (docs/tides.md): the real CO-OPS record ingests,
fits, predicts the next month and lists its tidal windows; a water-level-limited pull-in runs on
a site holding waves and a predicted tide (NDBC 44007 waves + the CO-OPS 9454460 tide: a
documented pairing), against the hour-by-hour reference of tests/simulate_reference.py; water
level criteria in windows and persistence against plain loops.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from simulate_reference import ref_base_steps, reference

from wxops.activities.network import load_network
from wxops.activities.simulate import simulate
from wxops.bundled import data_dir, examples_dir
from wxops.cli import cli
from wxops.weather.errors import DataError
from wxops.weather.ingest import ingest_files
from wxops.weather.persistence import persistence_table
from wxops.weather.store import Store
from wxops.weather.tide import predict_tide
from wxops.weather.tide.store import fit_site, fits, load_fit, pair_tide, store_prediction
from wxops.weather.windows import window_table

pytest.importorskip("utide")

COOPS = data_dir() / "coops_9454460_hourly_height_2005-09.csv.gz"
WAVES_ALL = data_dir() / "ndbc44007_A.txt.gz"
PULLIN = examples_dir() / "network_cable_pullin.toml"


@pytest.fixture(scope="module")
def waves(tmp_path_factory):
    """NDBC 44007 from 2004-07 to 2005-12: the bundled file's header and its last 13,000 rows."""
    import gzip

    with gzip.open(WAVES_ALL, "rt", newline="") as f:
        lines = f.read().splitlines(keepends=True)
    p = tmp_path_factory.mktemp("waves") / "ndbc44007_2004_2005.txt"
    p.write_text("".join(lines[:1] + lines[-13000:]), newline="")
    return p


@pytest.fixture(scope="module")
def tide_store(tmp_path_factory, waves):
    """A store with the CO-OPS record (site cg, fitted) and NDBC 44007 waves paired with its tide."""
    path = tmp_path_factory.mktemp("tide") / "t.duckdb"
    with Store(path) as s:
        ingest_files(s, [COOPS], site="cg", kind="measured", lat=61.0233, lon=-147.085)
        ingest_files(s, [waves], site="buoy", kind="measured", lat=43.525, lon=-70.141)
        fit_site(s, "cg", datum="station datum")
        pair_tide(s, "cg", onto="buoy", name="buoy+tide")
    return path


def test_fit_is_stored_with_its_record_and_the_surge_beside_the_level(tide_store):
    with Store(tide_store, read_only=True) as s:
        f = load_fit(s, "cg")
        rec = s.series("cg", dataset="measured")
        listed = fits(s, "cg")
    assert f.datum == "station datum" and f.lat == 61.0233 and f.n == 788
    assert f.start == rec.index[0] and f.end == rec.index[-1]
    assert {"M2", "S2", "N2", "K1", "O1"} <= set(f.constituents["name"])
    assert list(listed["fit_id"]) == [f.fit_id]
    # tide and surge stored beside the measured level: surge = level - tide, tide = prediction
    np.testing.assert_allclose(rec["tide"], predict_tide(f, rec.index), atol=1e-9)
    np.testing.assert_allclose(rec["surge"], rec["water_level"] - rec["tide"], atol=1e-9)
    assert np.std(rec["surge"].to_numpy()) == pytest.approx(f.residual_std, rel=1e-6)
    assert abs(rec["surge"].mean()) < 5e-3  # ~0: the mean is fitted (SNR < 2 terms left out)


def test_stored_constituents_predict_as_the_fresh_fit(tide_store):
    with Store(tide_store, read_only=True) as s:
        stored = load_fit(s, "cg")
        fresh = fit_site(s, "cg", save=False)
    t = pd.date_range("2031-01-01", periods=500, freq="37min", tz="UTC")
    np.testing.assert_allclose(predict_tide(stored, t), predict_tide(fresh, t), atol=1e-12)


def test_predicted_dataset_is_marked_and_refuses_a_taken_name(tmp_path):
    path = tmp_path / "p.duckdb"
    with Store(path) as s:
        ingest_files(s, [COOPS], site="cg", kind="measured", lat=61.0233, lon=-147.085)
        f = fit_site(s, "cg")
        t = pd.date_range("2030-01-01", "2030-01-31", freq="1h", tz="UTC")
        new_id = store_prediction(s, f, t, name="tide2030")
        got = s.series("cg", dataset="tide2030")
        row = s.one(
            "SELECT fit_id, n_tide_only FROM tide_predictions WHERE dataset_id = ?", [new_id]
        )
        with pytest.raises(DataError, match="already has a dataset 'tide2030'"):
            store_prediction(s, f, t, name="tide2030")
    assert row == (f.fit_id, len(t))
    np.testing.assert_allclose(got["tide"], predict_tide(f, t), atol=1e-12)
    assert (got["water_level"] == got["tide"]).all()


def test_pairing_puts_the_tide_beside_the_waves(tide_store):
    with Store(tide_store, read_only=True) as s:
        w = s.series("buoy", dataset="measured", regular=False)
        p = s.series("buoy", dataset="buoy+tide", regular=False)
        f = load_fit(s, "cg")
        row = s.one("SELECT n_measured, n_surge, n_tide_only FROM tide_predictions")
    assert p.index.equals(w.index)
    np.testing.assert_array_equal(p["hs"], w["hs"])
    np.testing.assert_allclose(p["tide"], predict_tide(f, p.index), atol=1e-12)
    # no measured level at the buoy's times (2005-09 is not on its grid? it is: hourly 1996-2005)
    overlap = p.index[(p.index >= f.start) & (p.index <= f.end)]
    assert row[0] == len(overlap) and row[2] == len(p) - len(overlap)
    with Store(tide_store, read_only=True) as s:
        rec = s.series("cg", dataset="measured")
    np.testing.assert_allclose(p.loc[overlap, "water_level"], rec.loc[overlap, "water_level"])
    rest = p.index.difference(overlap)
    np.testing.assert_array_equal(p.loc[rest, "water_level"], p.loc[rest, "tide"])


def test_water_level_pullin_matches_the_hour_by_hour_reference(tide_store):
    with Store(tide_store, read_only=True) as s:
        df = s.series(
            "buoy", ["hs", "water_level"], "2005-06-01", "2005-07-15", dataset="buoy+tide"
        )
    net = load_network(PULLIN)
    import tomllib

    spec = tomllib.loads(PULLIN.read_text())
    starts = list(range(0, len(df) - 24 * 10, 5))
    cols = {k: df[k].tolist() for k in ("hs", "water_level")}
    ref = reference(spec, cols, 1.0, starts, t_first=str(df.index[0].tz_localize(None)))
    res = simulate(df, net, starts=df.index[starts])
    want = np.array([np.nan if r is None else float(r - t0) for t0, r in zip(starts, ref)])
    np.testing.assert_array_equal(res.duration_h, want)
    base = ref_base_steps(spec, 1.0)
    assert np.nanmin(want) >= base
    done = ~np.isnan(want)
    assert done.sum() > len(starts) // 2  # the pull-in waits for high water, then completes
    # the water level binds: without its limit the same network is never slower
    spec2 = json.loads(json.dumps(spec))
    del spec2["activity"][1]["limits"]["water_level_min"]
    free = reference(spec2, cols, 1.0, starts, t_first=str(df.index[0].tz_localize(None)))
    free_d = np.array([np.nan if r is None else float(r - t0) for t0, r in zip(starts, free)])
    both = done & ~np.isnan(free_d)
    assert (want[both] >= free_d[both]).all() and (want[both] > free_d[both]).any()


def test_water_level_criteria_in_windows_and_persistence(tide_store):
    with Store(tide_store, read_only=True) as s:
        df = s.series("cg", dataset="measured")
    x = df["water_level"].to_numpy()
    ok = x >= 2.5
    # windows of 3 h: steps where 3 consecutive steps hold (plain loop)
    n = 3
    begins = sum(all(ok[i : i + n]) for i in range(len(ok) - n + 1))
    t = window_table(df, "water_level >= 2.5", [3.0], max_gap_h=0)
    assert t["n_windows"].iloc[0] >= 1
    assert t["p_window"].iloc[0] == pytest.approx(begins / len(ok), abs=1.0 / len(ok))
    # persistence: calm share and complete calm events (runs of ok not cut by the record's ends)
    n_ok = len(ok)
    run_ids = [(i, j) for i, j in _runs(ok)]
    complete = [(i, j) for i, j in run_ids if i > 0 and j < n_ok - 1]
    p = persistence_table(df, "water_level >= 2.5", max_gap_h=0).iloc[0]
    assert p["p_calm"] == pytest.approx(ok.mean())
    assert int(p["Nc"]) == len(complete)
    assert p["tau_c_h"] == pytest.approx(np.mean([j - i + 1 for i, j in complete]))
    surge = persistence_table(df, "surge < 0.2", max_gap_h=0)
    assert surge["p_calm"].iloc[0] == pytest.approx((df["surge"] < 0.2).mean())


def _runs(ok):
    """(first, last) index of each run of True (plain loop)."""
    out, i = [], 0
    while i < len(ok):
        if ok[i]:
            j = i
            while j + 1 < len(ok) and ok[j + 1]:
                j += 1
            out.append((i, j))
            i = j + 1
        else:
            i += 1
    return out


# ------------------------------------------------------------------ CLI


def run(db, *args):
    r = CliRunner().invoke(cli, ["--db", str(db), *args])
    return r


def test_cli_real_record_fit_predict_next_month_and_windows(tmp_path):
    db = tmp_path / "c.duckdb"
    r = run(
        db,
        "ingest",
        str(COOPS),
        "--site",
        "cg",
        "--kind",
        "measured",
        "--lat",
        "61.0233",
        "--lon",
        "-147.085",
    )
    assert r.exit_code == 0, r.output
    r = run(db, "tide", "fit", "cg", "--datum", "station datum", "--format", "json")
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    names = {c["name"]: c for c in out["constituents"]}
    for k in ("M2", "S2", "N2", "K1", "O1"):
        c = names[k]
        assert c["amplitude_m"] > 0.2 and c["amplitude_ci_m"] > 0 and c["phase_ci_deg"] > 0
        assert 0 <= c["phase_deg"] < 360
    assert out["record"]["datum"] == "station datum" and out["record"]["n"] == 788
    r = run(
        db,
        "tide",
        "predict",
        "cg",
        "--start",
        "2005-10-04",
        "--end",
        "2005-11-03",
        "--format",
        "csv",
    )
    assert r.exit_code == 0, r.output
    rows = r.stdout.strip().splitlines()
    assert rows[0] == "time,tide" and len(rows) == 1 + 30 * 24 + 1
    r = run(
        db,
        "tide",
        "windows",
        "cg",
        "--criterion",
        "water_level >= 2.5",
        "--duration-h",
        "2",
        "--start",
        "2005-10-04",
        "--end",
        "2005-11-03",
        "--tz",
        "America/Anchorage",
        "--format",
        "json",
    )
    assert r.exit_code == 0, r.output
    w = json.loads(r.stdout)
    assert len(w) > 40 and all(x["duration_h"] >= 2 for x in w)
    assert w[0]["start"].endswith("-08:00")
    r = run(db, "tide", "phase", "cg", "--date", "2005-10-15", "--format", "json")
    assert r.exit_code == 0, r.output
    ph = json.loads(r.stdout)
    assert 0 <= ph["phase"] < 1 and ph["spring_range_m"] > ph["neap_range_m"] > 0
    assert len(ph["periods"]) >= 2
    r = run(
        db,
        "tide",
        "predict",
        "cg",
        "--start",
        "2030-01-01",
        "--end",
        "2030-01-02",
        "--dataset",
        "tide2030",
    )
    assert r.exit_code == 0, r.output
    r = run(db, "tide", "fit", "nosuch")
    assert r.exit_code == 1 and r.output.startswith("error: ")


def test_cli_pair_and_simulate_a_water_level_limited_pullin(tmp_path, waves):
    db = tmp_path / "n.duckdb"
    for args in (
        (
            "ingest",
            str(COOPS),
            "--site",
            "cg",
            "--kind",
            "measured",
            "--lat",
            "61.0233",
            "--lon",
            "-147.085",
        ),
        ("ingest", str(waves), "--site", "buoy", "--kind", "measured"),
        ("tide", "fit", "cg"),
    ):
        r = run(db, *args)
        assert r.exit_code == 0, r.output
    r = run(
        db,
        "tide",
        "pair",
        "buoy",
        "--tide-site",
        "cg",
        "--dataset",
        "buoy+tide",
        "--format",
        "json",
    )
    assert r.exit_code == 0, r.output
    pair = json.loads(r.stdout)
    assert pair["n_tide_only"] > 0 and "tide alone" in r.stderr
    r = run(db, "simulate", "buoy", str(PULLIN), "--dataset", "buoy+tide", "--format", "json")
    assert r.exit_code == 0, r.output
    r = run(db, "tide", "pair", "buoy", "--tide-site", "cg", "--dataset", "buoy+tide")
    assert r.exit_code == 1 and "already has a dataset" in r.output


# ------------------------------------------------------------------ API and report


@pytest.mark.slow  # draws the figures (the CLI on the real record runs in the default tier)
def test_api_tide_results_and_plots(tmp_path):
    import wxops.api as wx

    path = tmp_path / "a.duckdb"
    with Store(path) as s:
        ingest_files(s, [COOPS], site="cg", kind="measured", lat=61.0233, lon=-147.085)
    site = wx.open(path).site("cg")
    r = site.tide_fit(datum="station datum")
    assert r.kind == "tide_fit" and {"M2", "S2"} <= set(r.table["name"])
    assert r.meta["datum"] == "station datum" and r.raw.fit_id == 1
    np.testing.assert_allclose(
        r.data["water_level"] - r.data["tide"], site.series(dataset="measured")["surge"]
    )
    p = site.tide_predict("2030-01-01", "2030-01-03")
    np.testing.assert_allclose(p.table["tide"], predict_tide(r.raw, p.table.index), atol=1e-12)
    w = site.tide_windows("water_level >= 2.5", "2030-01-01", "2030-01-08", duration_h=2)
    assert len(w.table) >= 7 and (w.table["duration_h"] >= 2).all()
    for res in (r, p, w):
        fig = res.plot()
        assert fig.axes and fig.axes[0].get_lines()


def test_report_tide_section(tide_store):
    from report_helpers import section_table

    from wxops.reports.build import build_report

    cfg = {"tide": {"criterion": "water_level >= 2.5", "duration_h": 2, "days": 10}}
    with Store(tide_store, read_only=True) as s:
        rep = build_report(s, "cg", cfg)
        f = load_fit(s, "cg")
    cons = section_table(rep, "tide", "constituents").frame
    np.testing.assert_allclose(
        cons.set_index("constituent").loc["M2", "amplitude_m"],
        f.constituents.set_index("name").loc["M2", "amplitude_m"],
    )
    win = section_table(rep, "tide", "windows").frame
    assert len(win) > 12 and (win["duration_h"] >= 2).all()
    sec = rep.section("tide")
    assert sec.figures[0].name == "prediction" and "spring range" in " ".join(sec.text)
