"""CSV and Parquet outputs keep full precision (issue 22, "Verification and schedules"): a float in a
CSV file is the shortest text that reads back to the same binary64 value (1444166.6666666667, never
1.44417e+06), in every CLI CSV output through the one writer (wxops.output.write_table) and emit.

Oracles: Python's ``float()`` on the text against the value written (exact equality, under
hypothesis), ``repr`` for "shortest", and the Parquet file of the same run (binary values)."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.cli import cli
from wxops.output import emit, write_table
from wxops.weather.errors import InputError

FLEET = Path(__file__).resolve().parents[1] / "data" / "examples" / "campaign_fleet.toml"


def _read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _exact(text: str, value: float) -> bool:
    if text == "":
        return math.isnan(value)
    x = float(text)
    return x == value and repr(x) == text  # the same value, in its shortest text


floats = st.floats(allow_nan=True, allow_infinity=False, width=64)


@settings(max_examples=60, deadline=None)
@given(st.lists(floats, min_size=1, max_size=30), st.integers(0, 2**31))
def test_write_table_round_trips_every_float(tmp_path_factory, values, seed):
    tmp = tmp_path_factory.mktemp("rt")
    rng = np.random.default_rng(seed)
    n = len(values)
    t = pd.date_range("2027-05-02T02:00Z", periods=n, freq="1h")
    t = t.where(rng.random(n) > 0.2)  # NaT: a censored start
    df = pd.DataFrame({"start": t, "cost": values, "k": np.arange(n)})
    write_table(df, tmp / "a.csv", time_cols=["start"])
    write_table(df, tmp / "a.parquet", time_cols=["start"])
    rows = _read_csv(tmp / "a.csv")
    assert [r["k"] for r in rows] == [str(i) for i in range(n)]
    for r, v, ts in zip(rows, values, t):
        assert _exact(r["cost"], v), (r["cost"], v)
        assert r["start"] == ("" if pd.isna(ts) else ts.strftime("%Y-%m-%dT%H:%M:%SZ"))
    back = pd.read_parquet(tmp / "a.parquet")
    np.testing.assert_array_equal(back["cost"].to_numpy(), np.array(values, float))
    assert back["start"].equals(pd.Series(t, name="start"))


def test_the_issue_example_and_other_suffixes(tmp_path):
    df = pd.DataFrame({"cost": [1444166.6666666667, 0.1 + 0.2, 1e-300, 5e22]})
    write_table(df, tmp_path / "c.csv")
    text = (tmp_path / "c.csv").read_text()
    assert text == "cost\n1444166.6666666667\n0.30000000000000004\n1e-300\n5e+22\n"
    with pytest.raises(InputError, match=r"x\.docx.*\.csv or \.parquet"):
        write_table(df, tmp_path / "x.docx")
    assert not (tmp_path / "x.docx").exists()
    with pytest.raises(InputError, match="nope"):
        write_table(df, tmp_path / "nope" / "c.csv")


@settings(max_examples=40, deadline=None)
@given(st.lists(floats, min_size=1, max_size=10))
def test_emit_csv_round_trips_every_float(values):
    runner = CliRunner()
    import click

    @click.command()
    def show():
        emit(pd.DataFrame({"x": values}), "csv")

    out = runner.invoke(show).output
    rows = list(csv.DictReader(io.StringIO(out)))
    for r, v in zip(rows, values, strict=True):
        assert _exact(r["x"], v)


@pytest.fixture(scope="module")
def db(tmp_path_factory) -> Path:
    """A synthetic hourly record of one year (hs, wind_speed)."""
    d = tmp_path_factory.mktemp("prec")
    idx = pd.date_range("2001-01-01", periods=8760, freq="h", tz="UTC")
    rng = np.random.default_rng(3)
    hs = np.clip(
        1.0 + 0.4 * np.sin(np.arange(idx.size) / 37.0) + rng.normal(0, 0.1, idx.size), 0.1, None
    )
    csv_path = d / "s.csv"
    pd.DataFrame(
        {"time": idx.strftime("%Y-%m-%dT%H:%M:%SZ"), "hs": hs, "wind_speed": 4 + 3 * hs}
    ).to_csv(csv_path, index=False)
    path = d / "s.duckdb"
    r = CliRunner().invoke(cli, ["--db", str(path), "ingest", str(csv_path), "--site", "syn"])
    assert r.exit_code == 0, r.output
    return path


def test_fleet_per_start_csv_is_exact(db, tmp_path):
    """The per-start CSV of a fleet (costs, fuel, CO2) equals the Parquet of the same run exactly."""
    out = {}
    for suffix in (".csv", ".parquet"):
        out[suffix] = tmp_path / f"ps{suffix}"
        r = CliRunner().invoke(
            cli,
            [
                "--db",
                str(db),
                "simulate",
                "syn",
                str(FLEET),
                "--start-months",
                "May",
                "--per-start",
                str(out[suffix]),
                "--format",
                "json",
            ],
        )
        assert r.exit_code == 0, r.output
    rows = _read_csv(out[".csv"])
    par = pd.read_parquet(out[".parquet"])
    assert len(rows) == len(par) > 0
    floats_cols = [c for c in par.columns if par[c].dtype.kind == "f"]
    assert {"cost", "fuel_t", "co2_t"} <= set(floats_cols)
    cut = 0
    for c in floats_cols:
        for r, v in zip(rows, par[c].to_numpy()):
            assert _exact(r[c], float(v)), (c, r[c], v)
            cut += r[c] != "" and float(f"{float(v):.6g}") != v
    assert cut > 0  # values the old 6 significant digits lost
