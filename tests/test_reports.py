"""Reports on the bundled data: every table equals the analysis result it renders.

One store per session (NORA10 + NDBC 44007 + two hindcast-as-forecast issues
cut from NORA10), one full report built from data/examples/report.toml plus a
second limit table; each test calls the analysis function itself and compares.
"""

from __future__ import annotations

import base64
import io
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "data" / "examples"
NOW = "1979-12-15T14:00:00Z"


def _ingest_bundled(store) -> None:
    from wxops.weather.ingest import ingest_files
    from wxops.bundled import BUNDLED

    for b in BUNDLED:
        ingest_files(store, b.paths(), site=b.site, kind=b.kind, provider=b.provider,
                     mapping=b.mapping, lat=b.lat, lon=b.lon, progress=False)


@pytest.fixture(scope="session")
def rstore(tmp_path_factory):
    """Store with the bundled series and two forecast issues for nora10 (hindcast-as-forecast)."""
    from wxops.weather.hindcast_forecast import hindcast_as_forecast
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    d = tmp_path_factory.mktemp("reports")
    store = Store(d / "r.duckdb")
    _ingest_bundled(store)
    fc = hindcast_as_forecast(store.series("nora10"), ["1979-12-15T06:00Z", "1979-12-15T12:00Z"],
                              horizon_h=72, variables=["hs", "tp", "wind_speed"])
    fc.drop(columns=["source", "lead_h"], errors="ignore").to_csv(d / "fc.csv", index=False)
    ingest_files(store, [d / "fc.csv"], site="nora10", kind="forecast", progress=False)
    yield store
    store.close()


@pytest.fixture(scope="session")
def config_path(tmp_path_factory) -> Path:
    """The example config with absolute paths and a second (Tp) limit table."""
    d = tmp_path_factory.mktemp("cfg")
    (d / "rov.csv").write_text("# name: ROV launch\ntp,hs_max\n4,1.2\n6,1.8\n8,2.2\n12,2.4\n16,2.0\n")
    text = (EXAMPLES / "report.toml").read_text()
    for f in ("limit_crane_tip.csv", "network_module_lift.toml", "network_campaign.toml",
              "operation_spool_lift.toml"):
        text = text.replace(f'"{f}"', f'"{(EXAMPLES / f).as_posix()}"')
    text = text.replace(f'"{(EXAMPLES / "limit_crane_tip.csv").as_posix()}"]',
                        f'"{(EXAMPLES / "limit_crane_tip.csv").as_posix()}", "{(d / "rov.csv").as_posix()}"]')
    p = d / "report.toml"
    p.write_text(text)
    return p


@pytest.fixture(scope="session")
def report(rstore, config_path):
    from wxops.reports.build import build_report

    rep = build_report(rstore, "nora10", config_path)
    yield rep
    rep.close()


@pytest.fixture(scope="session")
def page(report) -> str:
    return report.html()


@pytest.fixture(scope="session")
def cfg(config_path):
    from wxops.reports.config import load_config

    return load_config(config_path)


@pytest.fixture(scope="session")
def series(rstore):
    return rstore.series("nora10")


def _table(report, section: str, name: str):
    for t in report.section(section).tables:
        if t.name == name:
            return t
    raise AssertionError(f"no table {name!r} in {section}: {[t.name for t in report.section(section).tables]}")


# ---------------------------------------------------------------- structure

def test_every_configured_section_present_and_ok(report, page, cfg):
    assert [s.key for s in report.sections] == cfg.names() == \
        ["data", "climate", "scatter", "persistence", "campaign", "gonogo"]
    assert report.failed() == []
    for s in report.sections:
        assert f'id="sec-{s.anchor}"' in page
        assert f"{s.title}</h2>" in page
        assert s.tables or s.figures


def test_figures_embedded_and_decode(report, page):
    svgs = re.findall(r"<svg\b.*?</svg>", page, flags=re.DOTALL)
    shown = sum(len(s.figures) for s in report.sections)
    assert len(svgs) == shown >= 15
    for svg in svgs:
        root = ET.fromstring(svg)  # well-formed XML
        assert root.tag.endswith("svg")
        assert len(list(root.iter())) > 20  # drawn content, not an empty frame
    from matplotlib.image import imread

    pngs = re.findall(r"data:image/png;base64,\s*([A-Za-z0-9+/=\s]+)", page)
    assert pngs  # colour bars are embedded raster images inside the SVG
    for b64 in pngs:
        assert imread(io.BytesIO(base64.b64decode(b64)), format="png").size > 0
    # ids are unique across the inline SVGs (prefixed per figure)
    ids = re.findall(r'\bid="([^"]+)"', page)
    assert len(ids) == len(set(ids))


def test_no_external_urls_or_scripts(page):
    assert not re.search(r"""(?:src|href)\s*=\s*["']?\s*(?:[a-z]+:)?//""", page, flags=re.IGNORECASE)
    assert not re.search(r"""(?:src|href)\s*=\s*["']?\s*https?:""", page, flags=re.IGNORECASE)
    assert not re.search(r"url\(\s*['\"]?\s*(?:https?:)?//", page, flags=re.IGNORECASE)
    assert "<script" not in page.lower() and "<link" not in page.lower() and "@import" not in page
    for ref in re.findall(r"""(?:src|href)\s*=\s*["']([^"']*)""", page):
        assert ref.startswith(("#", "data:image/png;base64,")), ref  # anchors, embedded images
    # no URL at all but the SVG/XLink namespace names (identifiers, never fetched)
    assert set(re.findall(r"https?://[^\s\"'<>]*", page)) == {"http://www.w3.org/2000/svg",
                                                            "http://www.w3.org/1999/xlink"}


def test_html_is_deterministic(report, page):
    assert report.html() == page


# ---------------------------------------------------------------- data

def test_data_tables_equal_site_info(report, rstore):
    from wxops.weather.info import site_info

    info = site_info(rstore, "nora10")
    v = _table(report, "data", "variables").frame.set_index("variable")
    for name, d in info["variables"].items():
        assert v.loc[name, "valid"] == d["count"]
        assert v.loc[name, "missing"] == d["missing"]
        assert v.loc[name, "qc_flagged"] == d["qc_flagged"]
    src = _table(report, "data", "sources").frame
    assert list(src["file"]) == [s["file"] for s in info["sources"]]
    assert list(src["records"]) == [s["records"] for s in info["sources"]]


def test_data_coverage_and_record_length_warning(rstore):
    from wxops.reports.build import build_report

    rep = build_report(rstore, "ndbc44007", {"data": {}})
    s = rep.section("data")
    cov = _table(rep, "data", "coverage").frame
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
    assert len(w) == 1 and "COVERS ONLY 3.0 YEARS" in w[0]  # loud below 5 years (METHODS 3)
    assert "COVERS ONLY 3.0 YEARS" in rep.html()
    rep.close()


# ---------------------------------------------------------------- climate

def test_climate_return_levels_equal_extremes(report, series, cfg):
    from wxops.weather.extremes import return_levels

    rps = cfg.section("climate")["return_periods_y"]
    want = pd.concat([return_levels(series, "hs", by="all", return_periods=rps),
                      return_levels(series, "hs", by="season", return_periods=rps)])
    wide = _table(report, "climate", "return_hs").frame
    for _, r in want.iterrows():
        got = wide.loc[r["period"], f"hs_{r['return_period_y']:g}y"]
        assert got == pytest.approx(r["value"], rel=1e-12, nan_ok=True)
    long = _table(report, "climate", "return_hs_detail").frame
    np.testing.assert_allclose(long["ci_low"], want["ci_low"], rtol=1e-12)
    assert list(wide.index) == ["all", "DJF", "MAM", "JJA", "SON"]


# ---------------------------------------------------------------- scatter

def test_scatter_table_8_1_equals_scatter_diagram(report, series):
    from wxops.operability.scatter import scatter_diagram

    want = scatter_diagram(series, period="tp", hs_step=0.5, t_step=1.0).to_frame(values="ppt")
    t = _table(report, "scatter", "table_8_1_crane tip 1.0 m")
    pd.testing.assert_frame_equal(t.frame, want)
    assert t.frame.to_numpy().sum() == pytest.approx(1000.0)


def test_scatter_shading_matches_scatter_operability(report, series, cfg):
    from wxops.operability.operability import operability_scatter

    tables = [cfg.loaded[str(p)] for p in cfg.section("scatter")["limits"]]
    assert len(tables) == 2
    want = operability_scatter(series, tables, by="all")
    for tab in tables:
        t = _table(report, "scatter", f"table_8_1_{tab.name}")
        shaded = (t.frame.to_numpy() / 1000.0 * t.shade.to_numpy()).sum()
        ref = want[(want["limit"] == tab.name) & (want["period"] == "all")]["operability"].item()
        assert shaded == pytest.approx(ref, abs=1e-12)
        assert 0.3 < shaded < 0.7  # the curve does cut the diagram


def test_table_8_2_equals_operability(report, series, cfg):
    from wxops.operability.operability import operability, table_8_2

    tables = [cfg.loaded[str(p)] for p in cfg.section("scatter")["limits"]]
    res = operability(series, tables, by="month", method="both")
    pd.testing.assert_frame_equal(_table(report, "scatter", "table_8_2").frame,
                                  table_8_2(res, method="series", period="all"))
    wide = _table(report, "scatter", "operability_by_month").frame
    for _, r in res.iterrows():
        assert wide.loc[r["period"], f"{r['limit']}: operability % ({r['method']})"] == \
            pytest.approx(100.0 * r["operability"])
    assert list(wide.index) == ["Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep",
                                "Oct", "Nov", "Dec", "all"]


# ---------------------------------------------------------------- persistence

def test_persistence_tables_equal_analysis(report, series, cfg):
    from wxops.weather.persistence import persistence_table
    from wxops.weather.windows import window_table

    pc = cfg.section("persistence")
    crits = [f"hs < {x:g}" for x in pc["thresholds_hs_m"]] + pc["criteria"]
    want = persistence_table(series, crits, by="all")
    got = _table(report, "persistence", "calm_statistics").frame
    assert list(got["criterion"]) == crits
    for col in ("Ttot_h", "Nc", "Ns", "tau_c_h", "tau_s_h", "censored_calm", "tau_c_weibull_h"):
        np.testing.assert_allclose(got[col].astype(float), want[col].astype(float), rtol=1e-12)
    np.testing.assert_allclose(got["beta"], [f["shape"] for f in want["weibull_calm"]], rtol=1e-12)
    for crit in pc["detail"]:
        w = window_table(series, crit, pc["durations_h"], by="month")
        pw = _table(report, "persistence", f"p_window_{crit}").frame
        wait = _table(report, "persistence", f"waiting_{crit}").frame
        for _, r in w.iterrows():
            assert pw.loc[r["period"], f"p_window_{r['duration_h']:g}h"] == pytest.approx(r["p_window"])
            assert wait.loc[r["period"], f"{r['duration_h']:g}h P90"] == \
                pytest.approx(r["wait_p90_h"], nan_ok=True)


def test_calm_histogram_uses_complete_events(series):
    from wxops.reports.sections.persistence import calm_durations
    from wxops.weather.persistence import persistence_table

    d, n_cens, step = calm_durations(series, "hs < 2", max_gap_h=6.0, mode="samples")
    row = persistence_table(series, "hs < 2").iloc[0]
    assert d.size == row["Nc"] and n_cens == row["censored_calm"] and step == 3.0
    assert d.sum() == pytest.approx(row["Tc_h"])


# ---------------------------------------------------------------- campaign

def test_campaign_table_equals_simulation(report, series, cfg):
    from wxops.activities.aggregate import summarise
    from wxops.activities.simulate import simulate
    from wxops.activities.starts import select_starts

    cc = cfg.section("campaign")
    net = cfg.loaded[str(cc["networks"][0])]
    res = simulate(series, net, starts=select_starts(series.index, "daily"))
    want = pd.concat([summarise(res, by="month", deadline_h=cc["deadline_h"]),
                      summarise(res, by="all", deadline_h=cc["deadline_h"])], ignore_index=True)
    got = _table(report, "campaign", f"{net.name}_by_month").frame
    pd.testing.assert_frame_equal(got, want)
    med = _table(report, "campaign", f"{net.name}_median_start")
    ok = ~res.censored
    p50 = np.percentile(res.duration_h[ok], 50)
    dur = (med.frame["activity_end"].max() - med.frame["activity_start"].min()) / pd.Timedelta(hours=1)
    assert abs(dur - p50) <= np.min(np.abs(res.duration_h[ok] - p50)) + 1e-9
    # percentiles, exceedance, median-case Gantt and the probabilistic schedule (METHODS 8)
    assert len(report.section("campaign").figures) == 4 * len(cc["networks"])


# ---------------------------------------------------------------- go/no-go

def test_gonogo_equals_decide(report, rstore, cfg):
    from wxops.activities.gonogo import decide

    op = cfg.loaded[str(cfg.section("gonogo")["operations"][0])]
    fc = rstore.series("nora10", kind="forecast", issued="1979-12-15T12:00Z")
    d = decide(op, fc, now=pd.Timestamp(NOW), issued=fc.attrs["issued"])
    dec = _table(report, "gonogo", "decisions").frame.iloc[0]
    assert dec["decision"] == d.decision and dec["reason"] == d.reason
    assert dec["earliest_go"] == d.earliest_go
    lim = _table(report, "gonogo", f"{op.name}_limits").frame.set_index("parameter")
    for p, v in d.limits.items():
        assert lim.loc[p, "op_wf"] == pytest.approx(v["op_wf"])
    assert f"Reason: {d.reason}" in report.section("gonogo").text


def test_render_gonogo_page(rstore, cfg):
    from wxops.activities.gonogo import decide
    from wxops.reports.sections.gonogo import render_gonogo_page

    op = cfg.loaded[str(cfg.section("gonogo")["operations"][0])]
    fc = rstore.series("nora10", kind="forecast", issued="1979-12-15T12:00Z")
    d = decide(op, fc, start="1979-12-16T03:00Z", now=pd.Timestamp(NOW))
    assert d.decision == "GO"
    html = render_gonogo_page(d, fc, site="nora10")
    assert html.startswith("<!DOCTYPE html>") and html.rstrip().endswith("</html>")
    assert '<span class="decision go">GO</span>' in html and d.reason in html.replace("&#x27;", "'")
    svg = re.findall(r"<svg\b.*?</svg>", html, flags=re.DOTALL)
    assert len(svg) == 1 and ET.fromstring(svg[0]) is not None
    assert not re.search(r"""(?:src|href)\s*=\s*["']?\s*(?:https?:)?//""", html)


def test_gonogo_figure_legend_beside_the_data_with_units(rstore, cfg, repo_root):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from wxops.activities.gonogo import decide
    from wxops.activities.gonogo_operation import load_operation
    from wxops.reports.plots_gonogo import forecast_figure

    fc = rstore.series("nora10", kind="forecast", issued="1979-12-15T12:00Z")
    op = cfg.loaded[str(cfg.section("gonogo")["operations"][0])]  # spool lift: OP_WF 0.7675 x 2.5 m
    d = decide(op, fc, now=pd.Timestamp(NOW))
    fig = forecast_figure(d, fc, "caption")
    FigureCanvasAgg(fig).draw()
    texts = {ax.get_ylabel(): [t.get_text() for t in ax.get_legend().get_texts()] for ax in fig.axes}
    assert "OP_WF 1.919 m" in texts["Hs [m]"] and "OP_LIM 2.5 m" in texts["Hs [m]"]
    assert "OP_WF 12.75 m/s" in texts["wind speed [m/s]"] and "forecast wind speed" in texts["wind speed [m/s]"]
    for ax in fig.axes:  # the legend sits right of the plotting area: it hides no forecast value
        assert ax.get_legend().get_window_extent().x0 >= ax.get_window_extent().x1
    assert fig.get_suptitle().startswith("spool lift: NO-GO for the start 1979-12-16 00:00 UTC")
    # a network: one shaded T_R window per continuous activity, at its place in the sequence
    net = load_operation(repo_root / "data" / "examples" / "operation_module_lift.toml")
    dn = decide(net, fc, start="1979-12-15T12:00Z", now=pd.Timestamp(NOW))
    fig = forecast_figure(dn, fc, "caption")
    checked = [a for a in dn.activities if a["checked"]]
    spans = [p for p in fig.axes[0].patches if p.get_height() == 1.0]  # full-height axvspans
    assert len(checked) >= 3 and len(spans) == len(checked)
    import matplotlib.dates as mdates

    x0 = sorted(mdates.num2date(p.get_x()).replace(tzinfo=None) for p in spans)
    assert x0 == sorted(pd.Timestamp(a["start"]).tz_localize(None).to_pydatetime() for a in checked)


def test_return_level_figure_names_its_band(report):
    fig = next(f for f in report.section("climate").figures if f.name == "return_hs").figure
    assert fig.axes[0].get_title() == "Return-period Hs by season (shaded: 90 % confidence interval)"
    assert fig.axes[0].get_xlabel() == "return period [years]" and fig.axes[0].get_ylabel() == "Hs [m]"


def test_caption_names_kind_and_dataset_once():
    from wxops.reports.build import caption_for

    info = {"site": "nora10", "kind": "hindcast", "dataset": "hindcast", "start": "1958-01-01T00:00:00Z",
            "end": "1979-12-31T21:00:00Z", "years": 22.0, "step_h": 3.0}
    assert caption_for(info) == "nora10 \u00b7 hindcast \u00b7 1958-01-01 to 1979-12-31 (22.0 y) \u00b7 step 3 h"
    assert "hindcast nora10" in caption_for({**info, "dataset": "nora10"})


# ---------------------------------------------------------------- exports

def test_excel_workbook_has_every_table(report):
    from openpyxl import load_workbook

    from wxops.reports.tables import table_names

    wb = load_workbook(io.BytesIO(report.excel()))
    names = table_names(report, limit=31)
    assert wb.sheetnames == ["index"] + names
    for name, (_, t) in zip(names, report.tables()):
        ws = wb[name]
        frame = t.frame.reset_index() if t.show_index() else t.frame
        assert ws.max_row == len(frame) + 1
        assert [c.value for c in ws[1]] == [str(c) for c in frame.columns]
        num = [c for c in frame.columns if frame[c].dtype.kind in "if"]
        if num and len(frame):
            j = list(frame.columns).index(num[0])
            col = [ws.cell(row=i + 2, column=j + 1).value for i in range(len(frame))]
            want = frame[num[0]].to_numpy(dtype=float)
            np.testing.assert_allclose(np.array([np.nan if v is None else v for v in col], float),
                                       want, rtol=1e-12)
    # shaded operable cells are filled in the sheet too
    t = _table(report, "scatter", "table_8_1_crane tip 1.0 m")
    ws = wb[names[[x for _, x in report.tables()].index(t)]]
    i, j = map(int, np.argwhere(t.shade.to_numpy())[0])
    assert ws.cell(row=i + 2, column=j + 2).fill.fgColor.rgb.endswith("CFE8CF")


def test_csv_export_round_trips(report):
    texts = report.csv()
    assert len(texts) == len(report.tables())
    got = pd.read_csv(io.StringIO(texts["scatter_table_8_2.csv"]))
    want = _table(report, "scatter", "table_8_2").frame
    np.testing.assert_allclose(got["operability_pct"], want["operability_pct"], rtol=1e-12)


def test_pdf_page_plan_matches_document(rstore):
    from wxops.reports.build import build_report
    from wxops.reports.pdf import page_plan

    rep = build_report(rstore, "ndbc44007", {"data": {}, "scatter": {"period": "tz"}})
    pdf = rep.pdf()
    assert pdf.startswith(b"%PDF")
    n_pages = len(re.findall(rb"/Type\s*/Page\b(?!s)", pdf))
    assert n_pages == len(page_plan(rep)) >= 3
    assert rep.pdf() == pdf  # deterministic
    rep.close()
