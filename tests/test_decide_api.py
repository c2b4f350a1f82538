"""``Site.decide`` (docs/methods.md 13): the API's Result is the library's, with its plots."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import bundled_store
from matplotlib.figure import Figure

from wxops.activities.decide import ErrorModel, SyntheticForecasts, decide
from wxops.activities.network import load_network

NET = "data/examples/network_module_lift.toml"


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    import wxops.api as api

    db = bundled_store(tmp_path_factory.mktemp("api") / "wxops.duckdb", "nora10")
    return api.open(db).site("nora10")


def test_site_decide_is_the_library_and_plots(site):
    r = site.decide(NET, error="s0=0.15,s1=0.05,rho=0.8", realisations=2, seed=2,
                    start_months="Jan", alpha=0.8)  # fmt: skip
    s = site.series()
    from wxops.activities.starts import select_starts

    lib = decide(
        s,
        load_network(NET),
        SyntheticForecasts(ErrorModel(0.15, 0.05, 0.8), seed=2),
        starts=select_starts(s.index, "daily", "Jan"),
        realisations=2,
        alpha=0.8,
    )
    np.testing.assert_array_equal(r.raw.duration_h, lib.duration_h)
    assert list(r.table["period"]) == ["Jan"]
    assert len(r.data) == 2 * lib.n_starts
    assert isinstance(r.plot.decided(), Figure)
    with pytest.raises(AttributeError, match="no plot 'tradeoff'"):
        r.plot.tradeoff()


def test_site_decide_sweep(site):
    r = site.decide(NET, error="s0=0.15,s1=0.05,rho=0.8", realisations=2, start_months="Jul",
                    sweep="alpha=0.7:1.0:0.3", by="all")  # fmt: skip
    t = r.diagnostics
    assert sorted(set(t["value"])) == [0.7, 1.0]
    assert isinstance(r.plot.tradeoff(), Figure)
