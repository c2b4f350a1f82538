"""`wxops demo` end to end on the bundled data: every step runs and writes what it says."""

from __future__ import annotations

import json
import re

import pandas as pd
import pytest
from click.testing import CliRunner

from wxops.cli import cli


@pytest.fixture(scope="module")
def demo_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    result = CliRunner().invoke(cli, ["demo", "--out", str(out)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return out, result.stdout


def test_demo_runs_every_step(demo_dir):
    out, stdout = demo_dir
    for title in (
        "ingest the bundled series",
        "persistence, weather windows",
        "scatter diagrams",
        "simulate activity networks",
        "forecast go/no-go",
        "write the report",
        "a real NWS GRIB2 wave forecast",
        "a campaign decided on forecasts",
    ):
        assert f"== {title}" in stdout
    assert "FAILED" not in stdout
    for name in (
        "wxops.duckdb",
        "info_nora10.json",
        "persistence_nora10.csv",
        "windows_nora10.csv",
        "extremes_nora10.csv",
        "scatter_ndbc44007.json",
        "table_8_2_ndbc44007.csv",
        "simulate_module_lift.json",
        "campaign_ranking.csv",
        "gonogo_spool_lift.json",
        "report_nora10.html",
        "report_nora10.pdf",
        "report_nora10_tables.xlsx",
        "decide_by_month.csv",
        "decide_tradeoff.csv",
    ):
        assert (out / name).stat().st_size > 0, name


def test_demo_results_match_the_bundled_data(demo_dir):
    out, _ = demo_dir
    info = json.loads((out / "info_nora10.json").read_text())
    # data/README.md: NORA10 1958-01-01 00 .. 1979-12-31 21, 3-hourly, 64,280 rows, complete
    assert (info["start"], info["end"], info["step_h"], info["n_steps"]) == (
        "1958-01-01T00:00:00Z",
        "1979-12-31T21:00:00Z",
        3.0,
        64_280,
    )
    assert info["variables"]["hs"]["missing"] == 0
    buoy = json.loads((out / "info_ndbc44007.json").read_text())
    assert buoy["variables"]["hs"]["count"] == 175_320  # A + Ar
    t82 = pd.read_csv(out / "table_8_2_ndbc44007.csv")
    assert ((t82["operability_pct"] + t82["downtime_pct"]).round(9) == 100).all()
    # a stricter moonpool limit can only lower the operability
    ops = t82.set_index("criterion")["operability_pct"]
    assert ops["moonpool Zs 0.50 m"] <= ops["moonpool Zs 0.75 m"] <= ops["moonpool Zs 1.00 m"]
    sim = json.loads((out / "simulate_module_lift.json").read_text())
    assert sim["n_starts"] == 8035  # one 00:00 UTC start per day of the record
    gonogo = json.loads((out / "gonogo_spool_lift.json").read_text())
    assert gonogo["decision"] in ("GO", "NO-GO") and gonogo["issued"] == "1979-12-15T12:00:00Z"
    # the real NWS GRIB2 file (data/README.md): issued 2023-11-30 16:00 UTC, step 14 h; the nearest sea
    # point to 40 N 70 W is the one tests/test_grib.py finds by brute force against ecCodes' decoding
    grib = json.loads((out / "grib_nws.json").read_text())
    assert (grib["issued"], grib["start"], grib["lead_h"]) == (
        "2023-11-30T16:00:00Z",
        "2023-12-01T06:00:00Z",
        14.0,
    )
    assert grib["variables"] == "wind_sea_hs"
    assert (round(grib["point"]["lat"], 4), round(grib["point"]["lon"], 4)) == (39.9495, -69.9866)
    html = (out / "report_nora10.html").read_text()
    assert not re.search(
        r"""(?:src|href)\s*=\s*["']?(?:https?:)?//""", html
    )  # nothing fetched from outside
    assert '<img src="data:image/png;base64,' in html and "Go/no-go" in html


def test_the_decided_campaign_is_worse_than_perfect_foresight(demo_dir):
    """Issue 26: January and July decided on forecasts beside perfect foresight; paired, the
    forecast never helps (a decision on the truth is perfect foresight), and risk grows with alpha."""
    out, stdout = demo_dir
    t = pd.read_csv(out / "decide_by_month.csv").set_index("period")
    for m in ("Jan", "Jul"):
        assert t.loc[m, "p50_h"] >= t.loc[m, "p50_h_perfect"]
        assert t.loc[m, "p90_h"] >= t.loc[m, "p90_h_perfect"]
        assert t.loc[m, "d_p50_h"] >= 0 and 0 <= t.loc[m, "p_exceed_start"] <= 1
        assert f"start in {m}: P50/P90 {t.loc[m, 'p50_h']:.0f}/" in stdout
    assert t.loc["Jan", "p_exceed_start"] > t.loc["Jul", "p_exceed_start"]  # winter is riskier
    curve = pd.read_csv(out / "decide_tradeoff.csv")
    assert list(curve["value"]) == [0.6, 0.8, 1.0]
    assert curve["p_exceed_start"].is_monotonic_increasing  # a higher alpha risks more
    assert curve["p90_h"].is_monotonic_decreasing  # and waits less
