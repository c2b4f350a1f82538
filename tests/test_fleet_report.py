"""Fleet figures and the campaign section's fleet items (cost band, comparison, vessel timeline)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from simulate_strategies import frame_of

from wxops.activities.fleet.io import load_fleet, load_network_or_fleet
from wxops.activities.fleet.simulate import simulate_fleet, timeline
from wxops.activities.network import Network
from wxops.bundled import examples_dir
from wxops.reports.plots.fleet import campaign_items


def _record(days: int = 400) -> pd.DataFrame:
    rng = np.random.default_rng(2)
    n = 24 * days
    hs = np.clip(1.0 + 0.5 * np.abs(rng.standard_normal(n)), 0, None)
    return frame_of({"hs": hs, "wind_speed": 5 + 2 * hs}, 1.0)


def test_timeline_segments_cover_each_vessel_from_mobilisation_to_release():
    df = _record()
    fleet = load_fleet(examples_dir() / "campaign_fleet.toml")
    t0 = df.index[0]
    seg = timeline(df, fleet, t0)
    res = simulate_fleet(df, fleet, starts=pd.DatetimeIndex([t0]))
    for i, v in enumerate(res.vessels):
        g = seg[seg["vessel"] == v].sort_values("ready", kind="stable")
        # one segment starts when the one before it ends: no hour of the vessel is left out
        assert (g["ready"].iloc[1:].to_numpy() == g["end"].iloc[:-1].to_numpy()).all()
        hours = ((g["end"] - g["ready"]).dt.total_seconds() / 3600).sum()
        assert hours == res.state_h[i, :, 0].sum()
    assert seg["end"].max() == t0 + pd.Timedelta(hours=float(res.duration_h[0]))


@pytest.mark.slow  # five matplotlib figures: about 3 s
def test_campaign_items_give_tables_and_figures_and_the_comparison():
    df = _record()
    fleets = [
        load_network_or_fleet(examples_dir() / f)
        for f in ("campaign_fleet.toml", "campaign_one_vessel.toml")
    ]
    assert not any(isinstance(f, Network) for f in fleets)
    assert isinstance(load_network_or_fleet(examples_dir() / "network_module_lift.toml"), Network)
    starts = df.index[::24][:6]
    tables, figures = campaign_items(df, fleets, starts, by="month", max_gap_h=6, caption="test")
    assert len(tables) == 2 and len(figures) == 5
    assert "cost_p50" in tables[0].frame.columns
    assert [f.name for f in figures][-1] == "fleet_comparison"
