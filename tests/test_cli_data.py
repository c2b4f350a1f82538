"""The store commands end to end: ingest, sites, info, export; errors as one line with exit 1."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from click.testing import CliRunner

from wxops.cli import cli


def run(db, *args):
    result = CliRunner().invoke(cli, ["--db", str(db), *map(str, args)], catch_exceptions=False)
    return result


def assert_one_line_error(result, *fragments):
    assert result.exit_code == 1, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    assert "Traceback" not in result.output
    for f in fragments:
        assert f in lines[0], (f, lines[0])


@pytest.fixture
def db(tmp_path):
    return tmp_path / "cli.duckdb"


def test_ingest_and_info_json_on_real_buoy_file(db, real_data):
    a = real_data / "omae2020" / "A.txt"
    r = run(db, "ingest", a, "--site", "ndbc44007", "--kind", "measured", "--report", "json")
    assert r.exit_code == 0, r.output
    (rep,) = json.loads(r.stdout)
    assert rep["status"] == "ingested" and rep["inserted"] == 82_805
    r = run(db, "info", "ndbc44007", "--format", "json")
    info = json.loads(r.stdout)
    assert info["site"] == "ndbc44007"
    assert info["start"] == "1996-01-01T00:00:00Z" and info["end"] == "2005-12-31T23:00:00Z"
    assert info["step_h"] == 1.0
    n_steps = 87_672  # hours from 1996-01-01 00 to 2005-12-31 23 inclusive
    assert info["n_steps"] == n_steps
    assert info["variables"]["hs"]["count"] == 82_805
    assert info["variables"]["hs"]["missing"] == n_steps - 82_805
    assert info["variables"]["tz"]["count"] == 82_805
    assert (
        info["sources"][0]["sha256"]
        == "c99b0191da514d94b3ca7df6bd4545463726238746945718a4baf80e28e97ccc"
    )
    # PROVENANCE.md: 5.55 % of time steps missing, largest gap 110 days
    assert info["variables"]["hs"]["missing"] / n_steps == pytest.approx(0.0555, abs=5e-4)
    assert info["gaps"][0]["length_h"] / 24 == pytest.approx(110, abs=1)
    table = run(db, "info", "ndbc44007")
    assert table.exit_code == 0 and "largest gaps" in table.stdout and "hs" in table.stdout


def test_reingest_is_idempotent_and_second_file_merges(db, real_data):
    a, ar = real_data / "omae2020" / "A.txt", real_data / "omae2020" / "Ar.txt"
    assert run(db, "ingest", a, "--site", "s", "--kind", "measured").exit_code == 0
    r = run(db, "ingest", a, ar, "--site", "s", "--kind", "measured", "--report", "json")
    reps = json.loads(r.stdout)
    assert [x["status"] for x in reps] == ["unchanged", "ingested"]
    info = json.loads(run(db, "info", "s", "--format", "json").stdout)
    assert info["variables"]["hs"]["count"] == 175_320  # PROVENANCE: A + Ar = 175,320 rows
    assert [d["dataset"] for d in info["datasets"]] == ["measured"] and len(info["sources"]) == 2
    assert info["end"] == "2017-10-02T05:00:00Z"


def test_sites_and_export_roundtrip(db, tmp_path, real_data):
    f = real_data / "wpto-hindcast" / "single_year_hindcast_multiparam.csv"
    assert (
        run(
            db,
            "ingest",
            f,
            "--site",
            "newport",
            "--lat",
            44.567,
            "--lon",
            -124.229,
            "--depth",
            67.74,
            "--notes",
            "WPTO hindcast gid 87",
        ).exit_code
        == 0
    )
    sites = json.loads(run(db, "sites", "--format", "json").stdout)
    assert sites[0]["site"] == "newport" and sites[0]["lat"] == pytest.approx(44.567)
    assert (
        sites[0]["depth_m"] == pytest.approx(67.74) and sites[0]["notes"] == "WPTO hindcast gid 87"
    )
    for suffix in ("csv", "parquet", "nc"):
        out = tmp_path / f"out.{suffix}"
        r = run(db, "export", "newport", "--to", out)
        assert r.exit_code == 0, r.output
    csv = pd.read_csv(tmp_path / "out.csv")
    assert len(csv) == 8_748 and list(csv.columns) == ["time", "hs", "tp", "wave_dir"]
    src = pd.read_csv(f)
    np.testing.assert_allclose(csv["hs"], src["significant_wave_height_0"])
    pq = pd.read_parquet(tmp_path / "out.parquet")
    np.testing.assert_allclose(pq["tp"], src["peak_period_0"])
    ds = xr.open_dataset(tmp_path / "out.nc")
    assert ds["hs"].attrs["standard_name"] == "sea_surface_wave_significant_height"
    np.testing.assert_allclose(ds["wave_dir"].values, src["mean_wave_direction_0"].to_numpy() % 360)
    ds.close()


def test_missing_file(db, tmp_path):
    assert_one_line_error(run(db, "ingest", tmp_path / "nope.csv", "--site", "x"), "nope.csv")


def test_empty_file(db, tmp_path):
    f = tmp_path / "empty.csv"
    f.write_text("")
    assert_one_line_error(run(db, "ingest", f, "--site", "x"), "empty.csv")


def test_unparseable_date_names_line(db, tmp_path):
    f = tmp_path / "dates.csv"
    f.write_text("time,hs\n2020-01-01T00:00Z,1.0\n2020-01-01T01:00Z,1.1\nyesterday,1.2\n")
    assert_one_line_error(
        run(db, "ingest", f, "--site", "x"), "dates.csv", "line 4", "cannot parse the time"
    )


def test_non_numeric_value_names_line_and_field(db, tmp_path):
    f = tmp_path / "values.csv"
    f.write_text("time,hs\n2020-01-01T00:00Z,1.0\n2020-01-01T01:00Z,abc\n")
    assert_one_line_error(
        run(db, "ingest", f, "--site", "x"), "values.csv", "line 3", "hs", "not a number"
    )


def test_unknown_columns_suggest_map(db, tmp_path):
    f = tmp_path / "cols.csv"
    f.write_text("time,foo,bar\n2020-01-01T00:00Z,1.0,2.0\n")
    assert_one_line_error(run(db, "ingest", f, "--site", "x"), "cols.csv", "--map")
    r = run(db, "ingest", f, "--site", "x", "--map", "hs=foo", "--report", "json")
    assert r.exit_code == 0 and json.loads(r.stdout)[0]["variables"] == "hs"


def test_no_time_column(db, tmp_path):
    f = tmp_path / "notime.csv"
    f.write_text("hs,tp\n1.0,8\n")
    assert_one_line_error(run(db, "ingest", f, "--site", "x"), "notime.csv")


def test_bad_file_leaves_store_unchanged(db, tmp_path, real_data):
    bad = tmp_path / "bad.csv"
    bad.write_text("time,hs\n2020-01-01T00:00Z,1.0\n2020-01-01T01:00Z,x\n")
    r = run(db, "ingest", real_data / "omae2020" / "A.txt", bad, "--site", "x")
    assert_one_line_error(r, "bad.csv")
    r = run(db, "sites", "--format", "json")
    assert json.loads(r.stdout) == []


def test_usage_errors_exit_2(db, tmp_path):
    assert run(db, "ingest", "x.csv").exit_code == 2  # --site missing
    assert run(db, "ingest", "x.csv", "--site", "s", "--map", "nonsense").exit_code == 2
    assert run(db, "info").exit_code == 2


def test_info_on_missing_store_and_site(db, tmp_path):
    assert_one_line_error(run(db, "info", "x"), "no store")
    f = tmp_path / "a.csv"
    f.write_text("time,hs\n2020-01-01T00:00Z,1.0\n2020-01-01T01:00Z,1.5\n")
    run(db, "ingest", f, "--site", "a")
    assert_one_line_error(run(db, "info", "b"), "unknown site 'b'", "a")


def test_every_command_has_help_with_example():
    runner = CliRunner()

    def walk(group, prefix):
        for name, cmd in group.commands.items():
            yield [*prefix, name], cmd
            if hasattr(cmd, "commands"):
                yield from walk(cmd, [*prefix, name])

    for path, cmd in walk(cli, []):
        r = runner.invoke(cli, [*path, "--help"])
        assert r.exit_code == 0, path
        if hasattr(cmd, "commands") and not getattr(cmd, "invoke_without_command", False):
            continue  # a plain group: its subcommands carry the examples
        assert "wxops" in (cmd.help or ""), f"`wxops {' '.join(path)}` help has no runnable example"


def test_tz_option_converts_naive_local_times(db, tmp_path):
    f = tmp_path / "local.csv"
    f.write_text("time,hs\n2020-07-01 02:00,1.0\n2020-07-01 03:00,1.5\n")
    assert run(db, "ingest", f, "--site", "x", "--tz", "Europe/Oslo").exit_code == 0
    info = json.loads(run(db, "info", "x", "--format", "json").stdout)
    assert info["start"] == "2020-07-01T00:00:00Z"  # CEST = UTC+2
