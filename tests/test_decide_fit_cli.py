"""``wxops verify --fit-errors`` on a synthetic archive with known errors (docs/methods.md 13).

The archive is cut from the bundled NORA10 hindcast and multiplied by ``exp(b + e)`` with the
AR(1) errors of known ``(s0, s1, rho, bias)``; the fit must recover them within four of
their standard errors, store them, and ``simulate --decide-on synthetic --error fitted`` must
draw with them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from helpers import ingest_bundled

from wxops.activities.decide import ErrorModel
from wxops.activities.decide.error_model import draw_errors
from wxops.cli import cli

TRUE = ErrorModel(s0=0.12, s1=0.06, rho=0.8, bias=0.04)


@pytest.fixture(scope="module")
def db(tmp_path_factory) -> Path:
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    d = tmp_path_factory.mktemp("fit")
    path = d / "s.duckdb"
    store = Store(path)
    ingest_bundled(store, ("nora10",))
    s = store.series("nora10", ["hs"])
    issued = pd.date_range("1978-01-01", periods=500, freq="12h", tz="UTC")
    n_lead = 25  # 0 .. 72 h every 3 h
    i0 = s.index.get_indexer(issued)
    x = s["hs"].to_numpy()[i0[:, None] + np.arange(n_lead)]
    e = draw_errors(np.random.default_rng(11), x.shape, TRUE, 3.0)
    f = x * np.exp(TRUE.bias + e)
    times = s.index[(i0[:, None] + np.arange(n_lead)).ravel()]
    pd.DataFrame(
        {
            "issued": np.repeat(issued, n_lead).strftime("%Y-%m-%dT%H:%MZ"),
            "time": times.strftime("%Y-%m-%dT%H:%MZ"),
            "hs": f.ravel(),
        }
    ).to_csv(d / "fc.csv", index=False)
    ingest_files(store, [d / "fc.csv"], site="nora10", kind="forecast", progress=False)
    store.close()
    return path


def run(db: Path, *args: str) -> tuple[int, str]:
    r = CliRunner().invoke(cli, ["--db", str(db), *args])
    return r.exit_code, r.output


def test_fit_errors_recovers_and_stores_known_errors(db, tmp_path):
    op = "data/examples/operation_ensemble_lift.toml"
    code, out = run(db, "verify", "nora10", op, "--truth-dataset", "hindcast", "--fit-errors",
                    "--format", "json")  # fmt: skip
    assert code == 0, out
    fit = json.loads(out)["fits"][0]
    assert fit["variable"] == "hs" and fit["n_issues"] == 500
    for k in ("s0", "s1", "rho", "bias"):
        assert abs(fit[k] - getattr(TRUE, k)) < 4 * fit[f"{k}_se"] + 1e-3, (k, fit)
    # stored, and used by the synthetic forecasts of simulate
    net = tmp_path / "n.toml"
    net.write_text(
        'name = "n"\n[[activity]]\nname = "lift"\nduration_h = 6\ncontingency_h = 6\n'
        "limits = { hs_max = 2.0 }\n",
        encoding="utf-8",
    )
    code, out = run(db, "simulate", "nora10", str(net), "--start-months", "Jul", "--decide-on",
                    "synthetic", "--error", "fitted", "--format", "json")  # fmt: skip
    assert code == 0, out
    d = json.loads(out)
    assert f"hs: s0={fit['s0']:g}" in d["forecast"]
    assert d["by_period"][0]["lost_opportunity_h_mean"] > 0  # errors: NO-GO on good windows


def test_fitted_errors_missing(tmp_path):
    from wxops.weather.store import Store

    path = tmp_path / "e.duckdb"
    store = Store(path)
    ingest_bundled(store, ("nora10",))
    store.close()
    net = tmp_path / "n.toml"
    net.write_text('name = "n"\n[[activity]]\nname = "a"\nduration_h = 6\n'
                   "limits = { hs_max = 2.0 }\n", encoding="utf-8")  # fmt: skip
    code, out = run(path, "simulate", "nora10", str(net), "--decide-on", "synthetic", "--error",
                    "fitted")  # fmt: skip
    assert code == 1 and "no fitted forecast errors" in out
