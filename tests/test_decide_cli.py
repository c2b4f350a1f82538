"""``wxops simulate --decide-on`` end to end on the bundled NORA10 (docs/methods.md 13).

The JSON and the per-start file are checked against each other and against the
perfect-foresight simulation (zero error, alpha 1: identical, paired differences 0); an
archive cut from the hindcast itself (a forecast without error) decides exactly as perfect
foresight wherever it covers the candidates, and censors ``no_forecast`` elsewhere.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from helpers import ingest_bundled

from wxops.cli import cli

NET = """
name = "lift"
[[activity]]
name = "transit"
duration_h = 12
mode = "interruptible"
limits = { hs_max = 3.5 }
[[activity]]
name = "lift"
duration_h = 6
contingency_h = 6
limits = { hs_max = 2.0, wind_speed_max = 14 }
[[activity]]
name = "return"
duration_h = 12
mode = "interruptible"
limits = { hs_max = 4.0 }
"""


@pytest.fixture(scope="module")
def db(tmp_path_factory) -> Path:
    from wxops.weather.hindcast_forecast import hindcast_as_forecast
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    d = tmp_path_factory.mktemp("decide")
    path = d / "s.duckdb"
    store = Store(path)
    ingest_bundled(store, ("nora10",))
    issued = pd.date_range("1978-12-31 12:00", "1979-02-28", freq="12h", tz="UTC")
    fc = hindcast_as_forecast(
        store.series("nora10"), issued, horizon_h=72, variables=["hs", "wind_speed"]
    )
    fc.drop(columns=["source", "lead_h"], errors="ignore").to_csv(d / "fc.csv", index=False)
    ingest_files(store, [d / "fc.csv"], site="nora10", kind="forecast", progress=False)
    store.close()
    return path


@pytest.fixture(scope="module")
def net(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("net") / "lift.toml"
    p.write_text(NET, encoding="utf-8")
    return p


def run(db: Path, *args: str) -> tuple[int, str]:
    r = CliRunner().invoke(cli, ["--db", str(db), *args])
    return r.exit_code, r.output


def test_zero_error_alpha_one_equals_perfect_foresight(db, net, tmp_path):
    ps = tmp_path / "ps.csv"
    code, out = run(
        db, "simulate", "nora10", str(net), "--start-months", "Jan,Jul", "--decide-on",
        "synthetic", "--error", "s0=0,s1=0,rho=0,bias=0", "--alpha", "1", "--realisations",
        "2", "--per-start", str(ps), "--format", "json",
    )  # fmt: skip
    assert code == 0, out
    data = json.loads(out)
    assert [r["period"] for r in data["by_period"]] == ["Jan", "Jul"]
    for r in data["by_period"]:
        assert r["p50_h"] == r["p50_h_perfect"] and r["p90_h"] == r["p90_h_perfect"]
        assert r["d_p50_h"] == 0 and r["d_p90_h"] == 0
        assert r["p_exceed_start"] == 0 and r["n_exceed_mean"] == 0
        assert r["lost_opportunity_h_mean"] == 0
        assert r["n"] == 2 * r["n_perfect"]
    f = pd.read_csv(ps)
    assert len(f) == 2 * data["n_starts"]
    np.testing.assert_array_equal(f["duration_h"], f["duration_h_perfect"])
    # the same numbers as the plain simulate command
    code, out2 = run(db, "simulate", "nora10", str(net), "--start-months", "Jan,Jul",
                     "--format", "json")  # fmt: skip
    plain = {r["period"]: r for r in json.loads(out2)["by_period"]}
    for r in data["by_period"]:
        assert r["p50_h_perfect"] == plain[r["period"]]["p50_h"]


def test_summary_recomputed_from_the_per_start_file(db, net, tmp_path):
    ps = tmp_path / "ps.csv"
    code, out = run(
        db, "simulate", "nora10", str(net), "--start-months", "Jan", "--decide-on", "synthetic",
        "--error", "s0=0.2,s1=0.05,rho=0.8", "--realisations", "3", "--seed", "5",
        "--per-start", str(ps), "--format", "json", "--by", "all",
    )  # fmt: skip
    assert code == 0, out
    row = json.loads(out)["by_period"][0]
    f = pd.read_csv(ps, keep_default_na=False, na_values=[""])
    ok = f["censored"].isna() | (f["censored"] == "")
    d = f.loc[ok, "duration_h"].to_numpy(dtype=float)
    assert row["p50_h"] == pytest.approx(np.percentile(d, 50))
    assert row["p90_h"] == pytest.approx(np.percentile(d, 90))
    assert row["p_exceed_start"] == pytest.approx((f.loc[ok, "n_exceed"] > 0).mean())
    assert row["lost_opportunity_h_mean"] == pytest.approx(f.loc[ok, "lost_opportunity_h"].mean())
    pair = ok & f["censored_perfect"].isna()
    diff = (f["duration_h"] - f["duration_h_perfect"])[pair]
    assert row["d_p50_h"] == pytest.approx(np.percentile(diff, 50))
    assert row["p_exceed_start"] > 0  # 20 % errors do exceed now and then
    assert set(f["realisation"]) == {0, 1, 2}


def test_sweep_table_and_plot(db, net, tmp_path):
    png = tmp_path / "t.png"
    code, out = run(
        db, "simulate", "nora10", str(net), "--start-months", "Jan", "--decide-on", "synthetic",
        "--error", "s0=0.2,s1=0.05,rho=0.8", "--sweep", "alpha=0.7:1.0:0.15", "--sweep-plot",
        str(png), "--format", "json", "--by", "all",
    )  # fmt: skip
    assert code == 0, out
    rows = [r for r in json.loads(out)["sweep"] if r["period"] == "all"]
    assert [r["value"] for r in rows] == [0.7, 0.85, 1.0]
    assert rows[0]["p_exceed_start"] <= rows[-1]["p_exceed_start"]
    assert png.stat().st_size > 1000
    code, out = run(
        db, "simulate", "nora10", str(net), "--start-months", "Jan", "--decide-on", "synthetic",
        "--error", "s0=0.2", "--sweep", "alpha=0.7:1.0:0.3",
    )  # fmt: skip
    assert code == 0 and "trade-off over alpha" in out and "p_exceed_start" in out


def test_sweep_table_by_period_follows_the_json_and_the_plot_carries_its_words(db, net, tmp_path):
    """``--sweep`` with ``--by month`` given: the table has the curve over all starts, then each
    start month's, in the JSON's values; the plot's PNG holds its words (wxops.figures)."""
    from PIL import Image

    args = [
        "simulate", "nora10", str(net), "--start-months", "Jan,Jul", "--decide-on", "synthetic",
        "--error", "s0=0.2,s1=0.05,rho=0.8", "--realisations", "2", "--seed", "3",
        "--sweep", "alpha=0.7:1.0:0.3", "--by", "month",
    ]  # fmt: skip
    png = tmp_path / "t.png"
    code, out = run(db, *args, "--sweep-plot", str(png))
    assert code == 0, out
    rows = [line.split() for line in out.splitlines()[3:]]
    assert [(r[2], r[1]) for r in rows] == [
        ("all", "0.7"), ("all", "1"), ("Jan", "0.7"), ("Jan", "1"), ("Jul", "0.7"), ("Jul", "1"),
    ]  # fmt: skip
    code, js = run(db, *args, "--format", "json")
    sweep = {(r["period"], r["value"]): r for r in json.loads(js)["sweep"]}
    for r in rows:
        want = sweep[(r[2], float(r[1]))]
        assert int(r[3]) == want["n"] and float(r[8]) == pytest.approx(want["p50_h"])
        assert float(r[9]) == pytest.approx(want["p90_h"], rel=1e-4)
    with Image.open(png) as im:
        words = im.text["Description"]
    assert "lift: risk against delay over alpha" in words and "P50 decided" in words
    # without --by on the command line: the curve over all starts only
    code, out = run(db, *args[:-2], "--sweep-plot", str(png))
    assert code == 0 and {line.split()[2] for line in out.splitlines()[3:]} == {"all"}


def test_archive_without_error_decides_as_perfect_foresight(db, net):
    code, out = run(
        db, "simulate", "nora10", str(net), "--starts", "1979-01-01,1979-01-05,1979-01-10,"
        "1979-01-20,1979-02-10,1979-06-01", "--decide-on", "forecast",
        "--alpha", "1", "--format", "json", "--by", "all",
    )  # fmt: skip
    assert code == 0, out
    data = json.loads(out)
    assert data["n_censored_no_forecast"] >= 1  # June: no issue covers it
    code, out = run(db, "simulate", "nora10", str(net), "--starts", "1979-01-01,1979-01-05,"
                    "1979-01-10,1979-01-20", "--format", "json", "--by", "all")  # fmt: skip
    perfect = json.loads(out)["by_period"][0]
    code, out = run(
        db, "simulate", "nora10", str(net), "--starts", "1979-01-01,1979-01-05,1979-01-10,"
        "1979-01-20", "--decide-on", "forecast", "--alpha", "1", "--format", "json",
        "--by", "all",
    )  # fmt: skip
    row = json.loads(out)["by_period"][0]
    assert row["n"] == perfect["n"] == 4
    assert row["p50_h"] == perfect["p50_h"] and row["d_p90_h"] == 0
    assert row["p_exceed_start"] == 0


@pytest.mark.parametrize(
    "args,code,msg",
    [
        (["--decide-on", "synthetic"], 1, "needs --error"),
        (["--error", "s0=0.1"], 2, "need --decide-on"),
        (["--decide-on", "nope"], 1, "has no forecast dataset of that name"),
        (["--decide-on", "synthetic", "--error", "s0=0.1", "--p-accept", "0.1"], 1,
         "needs ensemble members"),
        (["--decide-on", "synthetic", "--error", "s0=0.1", "--sweep", "beta=1"], 1, "--sweep"),
        (["--decide-on", "synthetic", "--error", "s0=0.1", "--perturb", "sd=0.1"], 2,
         "not available with --decide-on"),
    ],
)  # fmt: skip
def test_refusals(db, net, args, code, msg):
    c, out = run(db, "simulate", "nora10", str(net), "--start-months", "Jan", *args)
    assert c == code, out
    assert msg in out
    assert "Traceback" not in out


def test_realisations_on_the_dask_engine(db, net, cluster):
    """--scheduler: the same realisations on the grid's Dask engine (and the context a worker
    receives survives pickling, as it must for worker processes)."""
    import pickle

    from wxops.activities.decide import ErrorModel, SyntheticForecasts, prepare
    from wxops.activities.decide.run import realisation
    from wxops.activities.network import load_network
    from wxops.weather.store import Store

    args = ["simulate", "nora10", str(net), "--start-months", "Jul", "--decide-on", "synthetic",
            "--error", "s0=0.2,s1=0.05,rho=0.8", "--realisations", "3", "--format", "json"]  # fmt: skip
    code, local = run(db, *args)
    assert code == 0, local
    code, remote = run(db, *args, "--scheduler", cluster)
    assert code == 0, remote
    assert json.loads(local)["by_period"] == json.loads(remote)["by_period"]
    store = Store(db, read_only=True)
    s = store.series("nora10")
    store.close()
    ctx, _, _ = prepare(
        s, load_network(net), SyntheticForecasts(ErrorModel(0.2)), starts=s.index[:200:8]
    )
    a, b = realisation(ctx, 1), realisation(pickle.loads(pickle.dumps(ctx)), 1)
    np.testing.assert_array_equal(a.completion, b.completion)
    np.testing.assert_array_equal(a.n_exceed, b.n_exceed)
