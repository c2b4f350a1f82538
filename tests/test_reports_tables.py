"""Reports on the bundled data: every section's table equals the analysis result it renders.

One store per session (NORA10 + NDBC 44007 + two hindcast-as-forecast issues
cut from NORA10), one full report built from data/examples/report.toml plus a
second limit table (the session fixtures ``rstore`` and ``report`` of conftest.py);
each test calls the analysis function itself and compares.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from helpers import MONTH_ABBR
from report_helpers import section_table


def test_data_tables_equal_site_info(report, rstore):
    from wxops.weather.info import site_info

    info = site_info(rstore, "nora10")
    v = section_table(report, "data", "variables").frame.set_index("variable")
    for name, d in info["variables"].items():
        assert v.loc[name, "valid"] == d["count"]
        assert v.loc[name, "missing"] == d["missing"]
        assert v.loc[name, "qc_flagged"] == d["qc_flagged"]
    src = section_table(report, "data", "sources").frame
    assert list(src["file"]) == [s["file"] for s in info["sources"]]
    assert list(src["records"]) == [s["records"] for s in info["sources"]]


def test_data_coverage_and_record_length_warning(rstore):
    from wxops.reports.build import build_report

    rep = build_report(rstore, "ndbc44007", {"data": {}})
    s = rep.section("data")
    cov = section_table(rep, "data", "coverage").frame
    df = rstore.series("ndbc44007")
    ok = df.notna().all(axis=1)
    for year in (1996, 2005, 2015):
        sel = df.index.year == year
        assert cov.loc[year, "coverage_pct"] == pytest.approx(100.0 * ok[sel].mean())
        assert cov.loc[year, "steps"] == sel.sum()
    assert cov.loc[2015, "coverage_pct"] < 60  # the 179-day gap of 2015 shows
    assert s.warnings == []  # 21.8 years: no record-length warning
    rep.close()


def test_record_length_warning_in_place(store, series, tmp_path):
    from wxops.reports.build import build_report
    from wxops.weather.ingest import ingest_files

    short = series.loc["1970-01-01":"1972-12-31", ["hs", "tp"]].reset_index()
    short.to_csv(tmp_path / "short.csv", index=False)
    ingest_files(store, [tmp_path / "short.csv"], site="short", kind="hindcast", progress=False)
    rep = build_report(store, "short", {"data": {}})
    w = rep.section("data").warnings
    assert len(w) == 1 and "COVERS ONLY 3.0 YEARS" in w[0]  # loud below 5 years (docs/methods.md 3)
    assert "COVERS ONLY 3.0 YEARS" in rep.html()
    rep.close()


def test_climate_return_levels_equal_extremes(report, series, cfg):
    from wxops.weather.extremes.analysis import fit_extremes

    rps = cfg.section("climate")["return_periods_y"]
    want = fit_extremes(series, "hs", by="season", return_periods=rps).table
    wide = section_table(report, "climate", "return_hs").frame
    for _, r in want.iterrows():
        got = wide.loc[r["period"], f"hs_{r['return_period_y']:g}y"]
        assert got == pytest.approx(r["value"], rel=1e-12, nan_ok=True)
    long = section_table(report, "climate", "return_hs_detail").frame
    np.testing.assert_allclose(long["ci_low"], want["ci_low"], rtol=1e-12)
    assert list(wide.index) == ["all", "DJF", "MAM", "JJA", "SON"]


def test_scatter_table_8_1_equals_scatter_diagram(report, series):
    from wxops.operability.scatter import scatter_diagram

    want = scatter_diagram(series, period="tp", hs_step=0.5, t_step=1.0).to_frame(values="ppt")
    t = section_table(report, "scatter", "table_8_1_crane tip 1.0 m")
    pd.testing.assert_frame_equal(t.frame, want)
    assert t.frame.to_numpy().sum() == pytest.approx(1000.0)


def test_scatter_shading_matches_scatter_operability(report, series, cfg):
    from wxops.operability.operability import operability_scatter

    tables = [cfg.loaded[str(p)] for p in cfg.section("scatter")["limits"]]
    assert len(tables) == 2
    want = operability_scatter(series, tables, by="all")
    for tab in tables:
        t = section_table(report, "scatter", f"table_8_1_{tab.name}")
        shaded = (t.frame.to_numpy() / 1000.0 * t.shade.to_numpy()).sum()
        ref = want[(want["limit"] == tab.name) & (want["period"] == "all")]["operability"].item()
        assert shaded == pytest.approx(ref, abs=1e-12)
        assert 0.3 < shaded < 0.7  # the curve does cut the diagram


def test_table_8_2_equals_operability(report, series, cfg):
    from wxops.operability.operability import operability, table_8_2

    tables = [cfg.loaded[str(p)] for p in cfg.section("scatter")["limits"]]
    res = operability(series, tables, by="month", method="both")
    pd.testing.assert_frame_equal(
        section_table(report, "scatter", "table_8_2").frame,
        table_8_2(res, method="series", period="all"),
    )
    wide = section_table(report, "scatter", "operability_by_month").frame
    for _, r in res.iterrows():
        assert wide.loc[
            r["period"], f"{r['limit']}: operability % ({r['method']})"
        ] == pytest.approx(100.0 * r["operability"])
    assert list(wide.index) == [*MONTH_ABBR, "all"]


def test_monthly_tables_8_1_with_operable_cells(report, series, cfg):
    from wxops.operability.scatter import scatter_diagram
    from wxops.reports.sections.scatter import operable_cells

    whole = scatter_diagram(series, period="tp")
    by_month = scatter_diagram(
        series, period="tp", by="month", hs_edges=whole.hs_edges, t_edges=whole.t_edges
    )
    crane = cfg.loaded[str(cfg.section("scatter")["limits"][0])]
    cells = operable_cells(whole, crane)
    total = 0
    for m in MONTH_ABBR:
        t = section_table(report, "scatter", f"table_8_1_{m}")
        pd.testing.assert_frame_equal(t.frame, by_month.to_frame(values="ppt", group=m))
        assert t.frame.to_numpy().sum() == pytest.approx(1000.0)
        assert np.array_equal(t.shade.to_numpy(), cells)
        total += by_month.counts[by_month.groups.index(m)].sum()
    assert total == whole.total.sum()  # the months partition the record
    names = [f.name for f in report.section("scatter").figures]
    assert {"scatter_by_month", "scatter_by_season"} <= set(names)
    fig = next(f for f in report.section("scatter").figures if f.name == "scatter_by_month").figure
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    # each panel states its month's operable share by the shaded cells
    for m, title in zip(MONTH_ABBR, titles):
        g = by_month.counts[by_month.groups.index(m)].sum(axis=0)
        share = 100.0 * (g * cells).sum() / g.sum()
        assert title == f"{m}: {share:.0f} % operable"


def test_persistence_tables_equal_analysis(report, series, cfg):
    from wxops.weather.persistence import persistence_table
    from wxops.weather.windows import window_table

    pc = cfg.section("persistence")
    crits = [f"hs < {x:g}" for x in pc["thresholds_hs_m"]] + pc["criteria"]
    want = persistence_table(series, crits, by="all")
    got = section_table(report, "persistence", "calm_statistics").frame
    assert list(got["criterion"]) == crits
    for col in ("Ttot_h", "Nc", "Ns", "tau_c_h", "tau_s_h", "censored_calm", "tau_c_weibull_h"):
        np.testing.assert_allclose(got[col].astype(float), want[col].astype(float), rtol=1e-12)
    # the calm fit in the CLI's tidy columns (wc_*), equal to the nested fit dicts
    np.testing.assert_allclose(
        got["wc_shape"], [f["shape"] for f in want["weibull_calm"]], rtol=1e-12
    )
    for crit in pc["detail"]:
        w = window_table(series, crit, pc["durations_h"], by="month")
        pw = section_table(report, "persistence", f"p_window_{crit}").frame
        wait = section_table(report, "persistence", f"waiting_{crit}").frame
        for _, r in w.iterrows():
            assert pw.loc[r["period"], f"p_window_{r['duration_h']:g}h"] == pytest.approx(
                r["p_window"]
            )
            assert wait.loc[r["period"], f"wait {r['duration_h']:g}h P90 [h]"] == pytest.approx(
                r["wait_p90_h"], nan_ok=True
            )


def test_calm_histogram_uses_complete_events(series):
    from wxops.reports.sections.persistence import calm_durations
    from wxops.weather.persistence import persistence_table

    d, n_cens, step = calm_durations(series, "hs < 2", max_gap_h=6.0, mode="samples")
    row = persistence_table(series, "hs < 2").iloc[0]
    assert d.size == row["Nc"] and n_cens == row["censored_calm"] and step == 3.0
    assert d.sum() == pytest.approx(row["Tc_h"])


def test_persistence_per_month_table_and_ks(report, series, cfg):
    from scipy import stats

    from wxops.reports.sections.persistence import calm_durations
    from wxops.weather.persistence import persistence_table

    pc = cfg.section("persistence")
    for crit in pc["detail"]:
        want = persistence_table(series, crit, by="month")
        got = section_table(report, "persistence", f"monthly_{crit}").frame
        assert list(got.index) == list(want["period"])
        for col in ("Nc", "tau_c_h", "tau_s_h", "p_calm"):
            np.testing.assert_allclose(got[col].astype(float), want[col].astype(float), rtol=1e-12)
    ks = section_table(report, "persistence", "weibull_ks").frame.set_index("criterion")
    d, _, _ = calm_durations(series, "hs < 2", max_gap_h=6.0, mode="samples")
    row = ks.loc["hs < 2"]
    assert row["n"] == d.size and row["ks_crit_5pct"] == pytest.approx(1.36 / np.sqrt(d.size))
    # the KS distance against an independent computation (scipy) of the same fit
    ref = stats.kstest(d, stats.weibull_min(row["wc_shape"], scale=row["wc_scale_h"]).cdf).statistic
    assert row["ks_D"] == pytest.approx(ref, abs=0.02)
    assert row["ks_passes"] == (row["ks_D"] <= row["ks_crit_5pct"])


def test_campaign_table_equals_simulation(report, series, cfg):
    from wxops.activities.aggregate import summarise
    from wxops.activities.simulate import simulate
    from wxops.activities.starts import select_starts

    cc = cfg.section("campaign")
    net = cfg.loaded[str(cc["networks"][0])]
    res = simulate(series, net, starts=select_starts(series.index, "daily"))
    want = pd.concat(
        [
            summarise(res, by="month", deadline_h=cc["deadline_h"]),
            summarise(res, by="all", deadline_h=cc["deadline_h"]),
        ],
        ignore_index=True,
    )
    got = section_table(report, "campaign", f"{net.name}_by_month").frame
    pd.testing.assert_frame_equal(got, want)
    med = section_table(report, "campaign", f"{net.name}_median_start")
    ok = ~res.censored
    p50 = np.percentile(res.duration_h[ok], 50)
    dur = (med.frame["activity_end"].max() - med.frame["activity_start"].min()) / pd.Timedelta(
        hours=1
    )
    assert abs(dur - p50) <= np.min(np.abs(res.duration_h[ok] - p50)) + 1e-9
    # percentiles, exceedance, median-case Gantt and the probabilistic schedule (docs/methods.md 8)
    assert len(report.section("campaign").figures) == 4 * len(cc["networks"])


def test_campaign_ranking_as_the_cli_prints_it(report, series, cfg):
    from wxops.activities.aggregate import rank_campaign
    from wxops.activities.simulate import simulate
    from wxops.activities.starts import select_starts

    net = cfg.loaded[str(cfg.section("campaign")["networks"][0])]
    res = simulate(series, net, starts=select_starts(series.index, "daily"))
    got = section_table(report, "campaign", f"{net.name}_ranking").frame
    pd.testing.assert_frame_equal(got, rank_campaign(res, by="month"))
    assert list(got["rank"]) == list(range(1, 13))
    assert (got["p50_h"].diff().dropna() >= 0).all()  # best first


def test_summary_page_numbers_equal_the_sections(report, page, series, cfg):
    from wxops.activities.aggregate import rank_campaign
    from wxops.activities.simulate import simulate
    from wxops.activities.starts import select_starts
    from wxops.weather.windows import window_table

    s = report.sections[0]
    assert s.key == "summary"
    head = section_table(report, "summary", "headlines").frame
    net = cfg.loaded[str(cfg.section("campaign")["networks"][0])]
    best = rank_campaign(
        simulate(series, net, starts=select_starts(series.index, "daily")), by="month"
    ).iloc[0]
    v = head.loc[f"best start month, {net.name}", "value"]
    assert (
        v
        == f"{best['period']}: P50 {best['p50_h']:,.0f} h, P90 {best['p90_h']:,.0f} h"  # as the table
    )
    t82 = section_table(report, "scatter", "table_8_2").frame
    for _, r in t82.iterrows():
        assert (
            head.loc[f"operability for the year, {r['criterion']}", "value"]
            == f"{r['operability_pct']:.1f} % of the time"
        )
    w = window_table(series, "hs < 2", [24], by="month")
    w = w[w["period"] != "all"]
    worst, best = w.loc[w["wait_p90_h"].idxmax()], w.loc[w["wait_p90_h"].idxmin()]
    assert (
        head.loc["24 h window, P90 wait, hs < 2", "value"]
        == f"worst {worst['period']} {worst['wait_p90_h']:.0f} h, best {best['period']} {best['wait_p90_h']:.0f} h"
    )
    basis = section_table(report, "summary", "data_basis").frame["value"]
    assert basis["time step"] == "3 h" and basis["segments"] == "1 run of usable steps"
    assert basis["hs missing"] == "0.0 % of the steps"
    # every headline links to a table that is on the page
    for anchor in head["link"]:
        assert f'href="#{anchor}"' in page and f'id="{anchor}"' in page
    assert page.index('id="sec-summary"') < page.index('id="sec-data"')
