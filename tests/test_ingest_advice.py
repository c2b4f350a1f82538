"""A newcomer's ingest mistakes get a warning that names the fix (issue: the first hour).

Oracles are hand-made files whose mistake is known: a wave-height column under a name no
alias knows (``wave_height_sig``), Hs written in centimetres under a plain ``hs`` header, and
a clean file that must draw no warning at all.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from click.testing import CliRunner

from wxops.cli import cli
from wxops.weather.ingest import QC_WARN_SHARE, qc_advice, qc_counts
from wxops.weather.variables import VARIABLES


def _csv(path, **columns):
    n = len(next(iter(columns.values())))
    t = pd.date_range("2020-01-01", periods=n, freq="h")
    pd.DataFrame({"time": t.strftime("%Y-%m-%dT%H:%MZ"), **columns}).to_csv(path, index=False)
    return path


def _ingest(tmp_path, path, *extra):
    return CliRunner().invoke(
        cli,
        ["--db", str(tmp_path / "s.duckdb"), "ingest", str(path), "--site", "x", *extra],
        catch_exceptions=False,
    )


def _warnings(result) -> list[str]:
    return [line for line in result.stderr.splitlines() if line.startswith("warning: ")]


def test_an_unrecognised_hs_column_is_named_with_the_map_that_takes_it(tmp_path):
    rng = np.random.default_rng(1)
    path = _csv(tmp_path / "a.csv", wave_height_sig=rng.random(48) * 3, wind_speed=rng.random(48))
    r = _ingest(tmp_path, path)
    assert r.exit_code == 0, r.output
    w = _warnings(r)
    assert any("wave_height_sig" in line and "--map hs='wave_height_sig'" in line for line in w)
    assert any("hold no wave height" in line and "--map hs=COLUMN" in line for line in w)
    # the fix the warning names works, and then nothing is left to warn about
    fixed = _ingest(tmp_path, path, "--map", "hs=wave_height_sig", "--dataset", "fixed")
    assert fixed.exit_code == 0, fixed.output
    assert _warnings(fixed) == []


def test_hs_in_centimetres_is_flagged_with_the_likely_unit(tmp_path):
    rng = np.random.default_rng(2)
    hs_cm = 20 + rng.random(100) * 400  # 0.2-4.2 m written in cm
    r = _ingest(tmp_path, _csv(tmp_path / "cm.csv", hs=hs_cm, tp=6 + rng.random(100)))
    assert r.exit_code == 0, r.output
    (w,) = _warnings(r)
    n_out = int(np.count_nonzero(hs_cm > VARIABLES["hs"].valid_max))
    assert f"hs: {n_out} of 100 values" in w and "centimetres" in w and "'hs [cm]'" in w
    # the header the warning suggests is converted on reading: no flag, no warning
    ok = _ingest(tmp_path, _csv(tmp_path / "cm2.csv", **{"hs [cm]": hs_cm}), "--dataset", "cm")
    assert ok.exit_code == 0 and _warnings(ok) == [], ok.output
    # and an analysis of the first dataset says the missing values were flagged by QC
    win = CliRunner().invoke(
        cli,
        [
            "--db",
            str(tmp_path / "s.duckdb"),
            "windows",
            "x",
            "--hs",
            "2",
            "--durations",
            "6",
            "--dataset",
            "hindcast",
        ],
    )
    assert f"({n_out} hs values flagged by QC" in win.output


def test_a_clean_file_draws_no_warning(tmp_path):
    rng = np.random.default_rng(3)
    path = _csv(tmp_path / "ok.csv", hs=rng.random(48) * 3, tp=5 + rng.random(48) * 5)
    r = _ingest(tmp_path, path)
    assert r.exit_code == 0 and _warnings(r) == [], r.output


def test_qc_advice_threshold_and_units_by_hand():
    n = 1000
    hs = np.full(n, 1.5)
    hs[: int(QC_WARN_SHARE * n)] = 50.0  # exactly 1 %: not more than the share, no advice
    frame = pd.DataFrame({"hs": hs})
    assert qc_advice(frame, qc_counts(frame)) == []
    hs[: int(QC_WARN_SHARE * n) + 1] = 50.0
    frame = pd.DataFrame({"hs": hs})
    (note,) = qc_advice(frame, qc_counts(frame))
    # 11 of 1000 at 50 m: in centimetres all 1000 would be 0.015-0.5 m, inside 0..30 m
    assert note.startswith("hs: 11 of 1000 values (1.1 %)") and "centimetres" in note
    wind = pd.DataFrame({"wind_speed": np.full(10, 1e5)})  # no unit brings 1e5 m/s into range
    (note,) = qc_advice(wind, qc_counts(wind))
    assert "look like" not in note and note.startswith("wind_speed: 10 of 10 values")


def test_an_ensemble_archive_ingest_is_one_summary_row(tmp_path):
    import xarray as xr

    from wxops.bundled import examples_dir

    archive = examples_dir() / "ndbc44007_ens_archive.nc"
    ds = xr.open_dataset(archive)
    r = CliRunner().invoke(
        cli,
        ["--db", str(tmp_path / "e.duckdb"), "ingest", str(archive), "--site", "buoy"]
        + ["--kind", "forecast", "--dataset", "ens"],
        catch_exceptions=False,
    )
    assert r.exit_code == 0, r.output
    rows = r.stdout.strip().splitlines()
    assert len(rows) == 3  # header, rule, one row (not one per issue and member)
    cells = rows[2].split()
    head = rows[0].split()
    row = dict(zip(head, cells))
    # the archive's own dimensions (xarray) are the oracle
    assert int(row["issues"]) == ds.sizes["forecast_reference_time"]
    assert int(row["members"]) == ds.sizes["number"]
    assert row["lead_h"] == f"{ds['step'].values.min():g}..{ds['step'].values.max():g}"
    assert int(row["records"]) == ds["swh"].size
    assert "wxops forecasts buoy --dataset ens" in r.stderr


def test_every_hs_in_centimetres_the_analyses_error_says_flagged_by_qc(tmp_path):
    """Issue 21: Hs in cm under a plain 'hs' header, every value above 30 m: ``windows`` and
    ``persistence`` fail with their one-line error, which says the values were flagged by QC
    (not only "100.0 % missing")."""
    rng = np.random.default_rng(4)
    hs_cm = 100 + rng.random(60) * 300  # every value above the 30 m QC limit
    r = _ingest(tmp_path, _csv(tmp_path / "cm.csv", hs=hs_cm, tp=6 + rng.random(60)))
    assert r.exit_code == 0, r.output
    db = str(tmp_path / "s.duckdb")
    for args in (
        ["windows", "x", "--hs", "2", "--durations", "6"],
        ["persistence", "x", "--hs", "2"],
    ):
        out = CliRunner().invoke(cli, ["--db", db, *args])
        assert out.exit_code == 1, out.output
        (line,) = [ln for ln in out.output.splitlines() if ln.startswith("error:")]
        assert "60 hs values flagged by QC (outside its range), read as missing" in line, line
        assert "Traceback" not in out.output


def test_a_tide_gauge_draws_no_wave_height_or_map_warning(tmp_path):
    """A CO-OPS water-level file (the bundled real month) is a record of its own: its sigma
    column is known and not stored, and no wave height is expected there."""
    from pathlib import Path

    gauge = Path(__file__).parents[1] / "data" / "coops_9454460_hourly_height_2005-09.csv.gz"
    r = _ingest(tmp_path, gauge, "--kind", "measured")
    assert r.exit_code == 0, r.output
    assert _warnings(r) == []
    # a water-level record of its own (CSV) says nothing either
    path = _csv(tmp_path / "wl.csv", water_level=np.linspace(0, 1, 48))
    assert _warnings(_ingest(tmp_path, path, "--dataset", "wl")) == []
