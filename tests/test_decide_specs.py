"""Go/no-go, verify, decide and splice through their specs (issue 24): the API returns what the
CLI prints, and both check keywords and values by the same declaration.

The oracle of each comparison is the other face: the CLI's JSON (its own code path, click types
and output) against ``Site.<name>()`` (the spec's bind and the library result), on a real series
(NDBC 44007 Hs with a seeded AR(1)-in-lead forecast archive; the bundled NORA10 record).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from forecast_samples import ar1_archive, write_netcdf_archive
from helpers import bundled_store

import wxops
from wxops.activities.gonogo.analyses import DECIDE, GONOGO, VERIFY
from wxops.cli import cli
from wxops.weather.analyses import SPLICE
from wxops.weather.errors import InputError
from wxops.weather.readers import read_file

DATA = Path(__file__).resolve().parents[1] / "data"
NET = "data/examples/network_module_lift.toml"
OPERATION = (
    'name = "lift"\nt_pop_h = 6\np_accept = 0.2\nstart_at = "06:00"\n'
    "[limits.hs]\nop_lim = 2.0\nalpha = 0.8\n"
)


def _cli(db: Path, *argv: str) -> dict:
    r = CliRunner().invoke(cli, ["--db", str(db), *argv, "--format", "json"])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


@pytest.fixture(scope="module")
def archive(tmp_path_factory):
    """Site ``f``: NDBC 44007 Hs as the truth ``buoy`` (and a copy ``hc`` with an outage for
    the splice), a 3-member forecast archive ``ens`` (seeded AR(1) errors), an operation file."""
    tmp = tmp_path_factory.mktemp("decide_specs")
    [r] = read_file(DATA / "ndbc44007_A.txt.gz")
    hs = r.frame["hs"]["2004-01-01":"2004-01-12"].asfreq("1h").interpolate(limit=3)
    issues = pd.date_range("2004-01-02", "2004-01-08", freq="12h", tz="UTC")
    vals = ar1_archive(hs, issues, horizon_h=48, n_members=3, phi=0.9, sigma=0.15, seed=3)
    write_netcdf_archive(tmp / "ens.nc", vals, issues=issues, leads_h=np.arange(49),
                         ensemble=True, what="NDBC 44007 Hs + AR(1) lead-time errors, seed 3")  # fmt: skip
    hs.to_frame("hs").rename_axis("time").to_csv(tmp / "buoy.csv")
    cut = hs.to_frame("hs")
    cut.iloc[50:90] = np.nan  # an outage the splice fills from the buoy
    cut.rename_axis("time").to_csv(tmp / "gappy.csv")
    db = tmp / "s.duckdb"
    for f, kind, name in (("buoy.csv", "measured", "buoy"), ("ens.nc", "forecast", "ens"),
                          ("gappy.csv", "measured", "gappy")):  # fmt: skip
        r = CliRunner().invoke(cli, ["--db", str(db), "ingest", str(tmp / f), "--site", "f",
                                     "--kind", kind, "--dataset", name])  # fmt: skip
        assert r.exit_code == 0, r.output
    op = tmp / "op.toml"
    op.write_text(OPERATION)
    return db, op


def test_verify_the_api_returns_what_the_cli_prints(archive):
    db, op = archive
    argv = ["--forecast-dataset", "ens", "--truth-dataset", "buoy", "--alpha", "0.6,0.8,1",
            "--p-accept", "0.1"]  # fmt: skip
    want = _cli(db, "verify", "f", str(op), *argv)
    got = (
        wxops.open(db)
        .site("f")
        .verify(op, forecast_dataset="ens", truth_dataset="buoy", alpha=[0.6, 0.8, 1], p_accept=0.1)
    )
    assert got.meta == {k: v for k, v in want.items() if k != "curve"}
    pd.testing.assert_frame_equal(got.table, pd.DataFrame(want["curve"]))
    assert want["n_issues"] > 0 and [r["alpha"] for r in want["curve"]] == [0.6, 0.8, 1.0]


def test_gonogo_the_api_returns_what_the_cli_prints(archive):
    db, op = archive
    want = _cli(db, "gonogo", "f", str(op), "--now", "2004-01-05T01:00Z", "--dataset", "ens")
    got = wxops.open(db).site("f").gonogo(op, now="2004-01-05T01:00Z", dataset="ens")
    assert got.meta == want
    assert want["issued"].startswith("2004-01-05T00:00") and want["decision"] in ("GO", "NO-GO")


def test_splice_the_api_stores_what_the_cli_stores(archive):
    db, _op = archive
    want = _cli(db, "splice", "f", "--primary", "gappy", "--fill", "buoy", "--as", "by_cli")
    got = wxops.open(db).site("f").splice(primary="gappy", fill="buoy", name="by_api",
                                          variables=["hs"])  # fmt: skip
    assert got.meta == {**{k: v for k, v in want.items() if k != "variables"}, "dataset": "by_api"}
    table = got.table.replace({np.nan: None})
    assert table.to_dict(orient="records") == want["variables"]
    assert want["variables"][0]["n_fill"] == 40  # the outage, filled


@pytest.fixture(scope="module")
def nora10(tmp_path_factory):
    return bundled_store(tmp_path_factory.mktemp("decide_nora10") / "s.duckdb", "nora10")


def test_decide_the_api_returns_what_the_cli_prints(nora10):
    argv = ["--decide-on", "synthetic", "--error", "s0=0.15,s1=0.05,rho=0.8", "--members", "3",
            "--p-accept", "0.2", "--rule", "both", "--realisations", "2", "--seed", "5",
            "--start-months", "Jan", "--alpha", "0.8", "--by", "month"]  # fmt: skip
    want = _cli(nora10, "simulate", "nora10", NET, *argv)
    got = wxops.open(nora10).site("nora10").decide(
        NET, error="s0=0.15,s1=0.05,rho=0.8", members=3, p_accept=0.2, rule="both",
        realisations=2, seed=5, start_months="Jan", alpha=0.8, by="month",
    )  # fmt: skip
    rows = pd.DataFrame(want["by_period"])
    shared = [c for c in rows.columns if c in got.table.columns]
    assert len(shared) >= 8
    pd.testing.assert_frame_equal(
        got.table[shared].reset_index(drop=True), rows[shared], check_dtype=False
    )
    assert got.meta["rule"] == "both"


@pytest.mark.parametrize(
    ("method", "args", "wrong", "spec", "also"),
    [
        ("decide", (NET,), {"errors": "s0=0.1"}, DECIDE, ("alpha", "by", "starts")),
        ("verify", ("op.toml",), {"truth": "buoy"}, VERIFY, ()),
        ("gonogo", ("op.toml",), {"issue": "latest"}, GONOGO, ()),
        ("splice", (), {"primari": "buoy"}, SPLICE, ()),
    ],
)
def test_a_wrong_keyword_lists_the_declared_ones(nora10, method, args, wrong, spec, also):
    site = wxops.open(nora10).site("nora10")
    with pytest.raises(TypeError) as exc:
        getattr(site, method)(*args, **wrong)
    text = str(exc.value)
    assert f"Site.{spec.name}() got unexpected keyword(s) {next(iter(wrong))!r}" in text
    assert f"its keywords are {', '.join(spec.names)}" in text
    assert all(k in text for k in also)


def test_a_bad_value_is_refused_in_each_face_s_words(nora10):
    site = wxops.open(nora10).site("nora10")
    with pytest.raises(InputError, match=r"^members=500: must be a whole number in \[0, 200\]$"):
        site.decide(NET, error="s0=0.1", members=500)
    with pytest.raises(InputError, match=r"^rule ensemble needs p_accept P$"):
        site.decide(NET, error="s0=0.1", rule="ensemble")
    with pytest.raises(InputError, match=r"^forecasts synthetic needs error s0=S"):
        site.decide(NET)
    r = CliRunner().invoke(cli, ["--db", str(nora10), "simulate", "nora10", NET, "--decide-on",
                                 "synthetic", "--error", "s0=0.1", "--rule", "ensemble"])  # fmt: skip
    assert r.exit_code == 1 and "error: --rule ensemble needs --p-accept P" in r.output
    with pytest.raises(InputError, match=r"^issued='soon': must be 'latest' or an ISO 8601 time"):
        site.gonogo(DATA / "examples" / "operation_spool_lift.toml", issued="soon")
    with pytest.raises(InputError, match=r"^primary and fill are the same dataset 'gappy'$"):
        site.splice(primary="gappy", fill="gappy", name="x")
    r = CliRunner().invoke(cli, ["--db", str(nora10), "splice", "nora10", "--primary", "a",
                                 "--fill", "a", "--as", "x"])  # fmt: skip
    assert r.exit_code == 1 and "error: --primary and --fill are the same dataset 'a'" in r.output
