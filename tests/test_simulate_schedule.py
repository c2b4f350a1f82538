"""Schedules (docs/methods.md 8): activity_summary by hand, schedule dates, the probabilistic Gantt chart."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from helpers import ingest_bundled
from simulate_strategies import frame_of

from wxops.activities.aggregate import activity_summary, schedule
from wxops.activities.network import parse_network
from wxops.activities.simulate import simulate


def _case():
    # hs hourly: a lift (2 h, hs < 1) after a 1 h mobilisation; starts 0, 1, 2.
    hs = np.array([2, 0.5, 0.5, 2, 2, 0.5, 0.5, 0.5, 2, 2], dtype=float)
    df = frame_of({"hs": hs}, 1.0)
    net = parse_network(
        {
            "name": "s",
            "activity": [
                {"name": "mob", "duration_h": 1},
                {"name": "lift", "duration_h": 2, "limits": {"hs_max": 1}},
            ],
        }
    )
    return df, net, simulate(df, net, starts=df.index[:3], per_activity=True)


def test_activity_summary_by_hand():
    _df, _net, res = _case()
    # start 0: mob 0-1, lift 1-3; start 1: mob 1-2, lift window 5-7; start 2: mob 2-3, lift 5-7.
    # hours from each start: lift starts 1, 4, 3 and ends 3, 6, 5.
    t = activity_summary(res, by="all").set_index("activity")
    assert t.loc["lift", "n"] == 3
    assert t.loc["lift", "start_p50_h"] == 3 and t.loc["lift", "end_p50_h"] == 5
    assert t.loc["lift", "start_p10_h"] == np.percentile([1, 4, 3], 10)
    assert t.loc["mob", "end_p90_h"] == 1


def test_schedule_dates_and_gantt_bars():
    from wxops.reports.plots.gantt import probabilistic_gantt

    _df, _net, res = _case()
    items = schedule(res, "03-01", today=pd.Timestamp("2030-02-10", tz="UTC"))
    lift = [i for i in items if i["activity"] == "lift"][0]
    assert lift["end_p50_date"] == "2030-03-01T05:00Z"  # next 03-01 plus 5 h
    later = schedule(res, "03-01", today=pd.Timestamp("2030-03-02", tz="UTC"))
    assert later[1]["end_p50_date"] == "2031-03-01T05:00Z"
    fig = probabilistic_gantt(pd.DataFrame(items), "s", "caption")
    ax = fig.axes[0]
    bars = list(ax.patches)
    # first the P10-P90 bars (one per activity), then the P50 bars
    p90 = bars[: len(items)]
    assert np.isclose(p90[1].get_x(), lift["start_p10_h"] / 24)
    assert np.isclose(p90[1].get_x() + p90[1].get_width(), lift["end_p90_h"] / 24)
    p50 = bars[len(items) :]
    assert np.isclose(p50[1].get_width(), (lift["end_p50_h"] - lift["start_p50_h"]) / 24)


def test_schedule_dates_are_reached_values_on_the_record_step():
    """docs/methods.md 8 Schedule dates: numpy's inverted_cdf, so a date is one a start
    reached (by hand: lift starts 1, 4, 3 h after the start date; P10 linear 1.4 h, on the
    step 1 h; ends 3, 6, 5 h: P90 linear 5.8 h, on the step 6 h), the hours stay linear."""
    _df, _net, res = _case()
    lift = schedule(res, "03-01", today=pd.Timestamp("2030-02-10", tz="UTC"))[1]
    assert lift["start_p10_h"] == pytest.approx(1.4) and lift["end_p90_h"] == pytest.approx(5.8)
    assert lift["start_p10_date"] == "2030-03-01T01:00Z"
    assert lift["end_p90_date"] == "2030-03-01T06:00Z"
    reached = {f"2030-03-01T{h:02d}:00Z" for h in (1, 3, 4, 5, 6)}
    assert {lift[c] for c in lift if c.endswith("_date")} <= reached


@pytest.mark.slow  # a few seconds: the slow tier (CI runs it)
def test_campaign_report_section_keeps_each_networks_deadline(tmp_path):
    """The report's campaign section: per-network deadline_h (docs/methods.md 8), the ranking as
    `wxops campaign` gives it, gap-censored counts, and the probabilistic schedule."""
    from wxops.activities.aggregate import rank_campaign, summarise
    from wxops.activities.starts import select_starts
    from wxops.reports.build import build_report
    from wxops.weather.store import Store

    store = Store(tmp_path / "s.duckdb")
    try:
        ingest_bundled(store, ("ndbc44007",))
        net_a = tmp_path / "a.toml"
        net_a.write_text(
            'name = "A"\ndeadline_h = 50\n[[activity]]\nname = "lift"\nduration_h = 6\n'
            "limits = { hs_max = 1.5 }\n",
            encoding="utf-8",
        )
        net_b = tmp_path / "b.toml"
        net_b.write_text(
            'name = "B"\n[[activity]]\nname = "lift"\nduration_h = 6\nlimits = { hs_max = 1.5 }\n',
            encoding="utf-8",
        )
        cfg = tmp_path / "r.toml"
        cfg.write_text(
            'title = "t"\nsections = ["campaign"]\n[campaign]\n'
            f'networks = ["{net_a.as_posix()}", "{net_b.as_posix()}"]\n'
            'by = "month"\ndeadline_h = 100\n',
            encoding="utf-8",
        )
        rep = build_report(store, "ndbc44007", cfg)
        try:
            sec = rep.section("campaign")
            tables = {t.name: t for t in sec.tables}
            series = store.series("ndbc44007")
            from wxops.activities.network import load_network

            for name, path, deadline in (("A", net_a, 50.0), ("B", net_b, 100.0)):
                res = simulate(
                    series, load_network(path), starts=select_starts(series.index, "daily")
                )
                want = summarise(res, by="month", deadline_h=deadline)
                got = tables[f"{name}_by_month"].frame.iloc[:12]
                np.testing.assert_allclose(got["p_deadline"], want["p_deadline"])
                assert got["n_censored_gap"].sum() == res.n_censored_by("gap") > 0
                pd.testing.assert_frame_equal(
                    tables[f"{name}_ranking"].frame, rank_campaign(res, by="month")
                )
                assert f"{name}_schedule" in tables
            assert any(f.name == "A_schedule" for f in sec.figures)
        finally:
            rep.close()
    finally:
        store.close()
