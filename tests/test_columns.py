"""Column sets defined once in the library and read by both the CLI and the report.

The persistence views (:mod:`wxops.weather.persistence_columns`) and the fleet summary columns
(:data:`wxops.activities.fleet.summaries.SUMMARY_COLUMNS`): each set names columns the tidy table really
has, and the report's persistence table is the CLI's main view plus its headline extras.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from wxops.weather.persistence_columns import REPORT_COLUMNS, VIEWS


def _series(n: int = 24 * 365 * 3) -> pd.DataFrame:
    t = pd.date_range("2001-01-01", periods=n, freq="h", tz="UTC")
    rng = np.random.default_rng(11)
    season = 1.6 + 0.9 * np.cos(2 * np.pi * (t.day_of_year.to_numpy() / 365.25))
    hs = season * (0.6 + 0.5 * np.abs(np.sin(np.arange(n) / 40.0))) + 0.1 * rng.random(n)
    return pd.DataFrame({"hs": hs}, index=t)


def test_every_view_column_is_a_column_of_the_tidy_table():
    from wxops.weather.persistence import persistence_table, tidy

    flat = tidy(persistence_table(_series(), ["hs < 1.5", "hs < 2"], by="month"))
    for view, cols in VIEWS.items():
        missing = [c for c in cols if c not in flat.columns and c not in ("note",)]
        # the spread view's across-year columns need n_years >= 2 (3 here), so all are present
        assert not missing, (view, missing)


def test_the_report_table_is_the_main_view_plus_its_extras():
    from wxops.reports.sections.persistence import persistence_display
    from wxops.weather.persistence import persistence_table

    shown = persistence_display(persistence_table(_series(), ["hs < 1.5", "hs < 2"]))
    assert list(shown.columns) == [c for c in REPORT_COLUMNS if c in shown.columns]
    main = [c for c in VIEWS["main"] if c not in ("period", "wc_supported", "note")]
    assert list(shown.columns[: len(main)]) == main
    assert {"tau_c_weibull_h", "p_calm", "tau_c_h_p50"} <= set(shown.columns)
    assert len(shown) == 2 and shown["Nc"].gt(0).all()


def test_fleet_summary_columns_are_columns_of_the_summary_and_rank_keys_too():
    from wxops.activities.fleet.io import load_fleet
    from wxops.activities.fleet.simulate import simulate_fleet
    from wxops.activities.fleet.summaries import RANK_KEYS, SUMMARY_COLUMNS, fleet_summary
    from wxops.bundled import examples_dir
    from wxops.weather.choices import RANK_BY

    df = _series(24 * 365 * 2)
    df["tp"], df["wind_speed"] = 4.0 + 2.0 * df["hs"], 6.0 + 2.0 * df["hs"]
    fleet = load_fleet(examples_dir() / "campaign_fleet.toml")
    summary = fleet_summary(simulate_fleet(df, fleet, starts=df.index[:: 24 * 15]), by="month")
    assert set(SUMMARY_COLUMNS) <= set(summary.columns)
    assert tuple(RANK_KEYS) == RANK_BY
    for keys in RANK_KEYS.values():
        assert set(keys) <= set(SUMMARY_COLUMNS)
