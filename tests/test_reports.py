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
from helpers import MONTH_ABBR, ingest_bundled

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "data" / "examples"
NOW = "1979-12-15T14:00:00Z"


@pytest.fixture(scope="session")
def rstore(tmp_path_factory):
    """Store with the bundled series and two forecast issues for nora10 (hindcast-as-forecast)."""
    from wxops.weather.hindcast_forecast import hindcast_as_forecast
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    d = tmp_path_factory.mktemp("reports")
    store = Store(d / "r.duckdb")
    ingest_bundled(store)
    fc = hindcast_as_forecast(
        store.series("nora10"),
        ["1979-12-15T06:00Z", "1979-12-15T12:00Z"],
        horizon_h=72,
        variables=["hs", "tp", "wind_speed"],
    )
    fc.drop(columns=["source", "lead_h"], errors="ignore").to_csv(d / "fc.csv", index=False)
    ingest_files(store, [d / "fc.csv"], site="nora10", kind="forecast", progress=False)
    yield store
    store.close()


@pytest.fixture(scope="session")
def config_path(tmp_path_factory) -> Path:
    """The example config with absolute paths and a second (Tp) limit table."""
    d = tmp_path_factory.mktemp("cfg")
    (d / "rov.csv").write_text(
        "# name: ROV launch\ntp,hs_max\n4,1.2\n6,1.8\n8,2.2\n12,2.4\n16,2.0\n"
    )
    text = (EXAMPLES / "report.toml").read_text()
    for f in (
        "limit_crane_tip.csv",
        "network_module_lift.toml",
        "network_campaign.toml",
        "operation_spool_lift.toml",
    ):
        text = text.replace(f'"{f}"', f'"{(EXAMPLES / f).as_posix()}"')
    text = text.replace(
        f'"{(EXAMPLES / "limit_crane_tip.csv").as_posix()}"]',
        f'"{(EXAMPLES / "limit_crane_tip.csv").as_posix()}", "{(d / "rov.csv").as_posix()}"]',
    )
    text = text.replace('# table_8_1_by = "month"', 'table_8_1_by = "month"')  # on request
    assert '\ntable_8_1_by = "month"' in text
    p = d / "report.toml"
    p.write_text(text)
    return p


@pytest.fixture(scope="session")
def report(rstore, config_path):
    from wxops.reports.build import build_report

    # figures drawn in forked workers while the next sections build (as `wxops report` does)
    rep = build_report(rstore, "nora10", config_path, render=("html", "pdf"))
    yield rep
    rep.close()


@pytest.fixture(scope="session")
def page(report) -> str:
    return report.html()


@pytest.fixture(scope="session")
def workbook(report):
    from openpyxl import load_workbook

    return load_workbook(io.BytesIO(report.excel()))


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
    raise AssertionError(
        f"no table {name!r} in {section}: {[t.name for t in report.section(section).tables]}"
    )


# ---------------------------------------------------------------- structure


def test_every_configured_section_present_and_ok(report, page, cfg):
    assert (
        [s.key for s in report.sections]
        == ["summary"] + cfg.names()
        == ["summary", "data", "climate", "scatter", "persistence", "campaign", "gonogo"]
    )
    assert report.failed() == []
    for s in report.sections:
        assert f'id="sec-{s.anchor}"' in page
        assert f"{s.title}</h2>" in page
        assert s.tables or s.figures


def test_registry_is_the_one_list_of_sections(cfg):
    from wxops.activities.aggregate import BY
    from wxops.reports.config import SECTION_KEYS, SECTIONS
    from wxops.reports.sections import builders
    from wxops.reports.sections.registry import all_specs
    from wxops.weather.events import MODES
    from wxops.weather.weibull import METHODS

    specs = all_specs()
    assert list(specs) == list(SECTIONS) == list(builders()) == list(SECTION_KEYS)
    assert SECTIONS == (
        "data",
        "climate",
        "scatter",
        "persistence",
        "campaign",
        "gonogo",
        "verify",
        "regional",
    )
    assert specs["persistence"].choices == {"mode": MODES, "weibull": METHODS}
    assert specs["campaign"].choices["by"] is BY
    for name, sp in specs.items():
        assert SECTION_KEYS[name] == sp.defaults() and callable(sp.builder())
        assert list(SECTION_KEYS[name]) == sp.fields() == list(sp.options.model_fields)


def test_a_new_section_is_one_module(tmp_path, monkeypatch, rstore):
    """A module with SPEC and build dropped into the sections package is a section: config,
    build and title come from it alone."""
    import wxops.reports.sections as pkg
    from wxops.reports.build import build_report
    from wxops.reports.config import parse_config
    from wxops.reports.sections import registry
    from wxops.weather.errors import ConfigError

    (tmp_path / "zz_hs_max.py").write_text(
        "import pandas as pd\n"
        "from wxops.reports.model import Section, Table\n"
        "from wxops.reports.sections.registry import SectionSpec\n"
        "from wxops.weather.validation import PositiveFloat, Schema\n"
        "class Options(Schema):\n"
        "    top: PositiveFloat = 3\n"
        "SPEC = SectionSpec(name='zz_hs_max', title='Largest Hs', order=99,\n"
        "                   options=Options, needs=lambda sec, cfg: [['hs']])\n"
        "def build(ctx, cfg):\n"
        "    s = Section('zz_hs_max', '')\n"
        "    top = ctx.series['hs'].nlargest(int(cfg['top']))\n"
        "    s.tables.append(Table('top', 'Largest Hs [m]', top.to_frame('hs_m')))\n"
        "    return s\n"
    )
    monkeypatch.setattr(pkg, "__path__", [*pkg.__path__, str(tmp_path)])
    monkeypatch.setattr(registry, "_SPECS", None)
    monkeypatch.syspath_prepend(str(tmp_path))
    try:
        with pytest.raises(ConfigError, match=r"zz_hs_max.colour: unknown field \(known: top\)"):
            parse_config({"zz_hs_max": {"colour": 1}})
        rep = build_report(rstore, "nora10", {"zz_hs_max": {"top": 2}, "summary": False})
        sec = rep.section("zz_hs_max")
        assert sec.title == "Largest Hs"
        got = sec.tables[0].frame["hs_m"].to_numpy()
        np.testing.assert_allclose(got, np.sort(rstore.series("nora10")["hs"].dropna())[::-1][:2])
    finally:
        import sys

        sys.modules.pop("wxops.reports.sections.zz_hs_max", None)


def test_figures_embedded_and_decode(report, page):
    from matplotlib.image import imread

    from wxops.reports.render import FIG_DPI

    imgs = re.findall(
        r'<figure id="[^"]+"><img src="data:image/png;base64,([A-Za-z0-9+/=]+)" '
        r'width="(\d+)" height="(\d+)"',
        page,
    )
    shown = sum(len(s.figures) for s in report.sections)
    assert len(imgs) == shown >= 15  # one embedded PNG per figure (html_figures="png")
    rasters = [f.rgba() for s in report.sections for f in s.figures]
    for (b64, w, h), rgba in zip(imgs, rasters, strict=True):
        img = imread(io.BytesIO(base64.b64decode(b64)), format="png")
        # the PDF's raster, pixel for pixel, shown at the figure's size in inches (96 px/in)
        assert img.shape[:2] == rgba.shape[:2]
        np.testing.assert_array_equal((img[..., :3] * 255).round().astype(np.uint8), rgba[..., :3])
        assert abs(int(w) - rgba.shape[1] * 96 / FIG_DPI) <= 1
        assert abs(int(h) - rgba.shape[0] * 96 / FIG_DPI) <= 1
        assert img[..., :3].std() > 0.02  # drawn content, not an empty frame
    ids = re.findall(r'\bid="([^"]+)"', page)
    assert len(ids) == len(set(ids))


def test_svg_figures_are_well_formed_with_unique_ids(report, page, rstore):
    """html_figures="svg": inline vector figures, valid XML, ids unique across figures."""
    from wxops.reports.build import build_report
    from wxops.weather.errors import ConfigError

    report.html_figures = "svg"
    try:
        svg_page = report.html()
    finally:
        report.html_figures = "png"
        for s in report.sections:
            for f in s.figures:
                f.rendered.pop("svg", None)
    assert report.html() == page  # the default page is unchanged
    svgs = re.findall(r"<svg\b.*?</svg>", svg_page, flags=re.DOTALL)
    assert len(svgs) == sum(len(s.figures) for s in report.sections) >= 15
    for svg in svgs:
        root = ET.fromstring(svg)  # well-formed XML
        assert root.tag.endswith("svg")
        assert len(list(root.iter())) > 20  # drawn content, not an empty frame
    assert "<figure" in svg_page and not re.search(r"<figure[^>]*><img", svg_page)
    ids = re.findall(r'\bid="([^"]+)"', svg_page)
    assert len(ids) == len(set(ids))
    with pytest.raises(ConfigError, match="html_figures 'gif'"):
        build_report(rstore, "nora10", {"data": {}}, html_figures="gif")


def test_no_external_urls_or_scripts(page):
    assert not re.search(
        r"""(?:src|href)\s*=\s*["']?\s*(?:[a-z]+:)?//""", page, flags=re.IGNORECASE
    )
    assert not re.search(r"""(?:src|href)\s*=\s*["']?\s*https?:""", page, flags=re.IGNORECASE)
    assert not re.search(r"url\(\s*['\"]?\s*(?:https?:)?//", page, flags=re.IGNORECASE)
    assert "<script" not in page.lower() and "<link" not in page.lower() and "@import" not in page
    for ref in re.findall(r"""(?:src|href)\s*=\s*["']([^"']*)""", page):
        assert ref.startswith(("#", "data:image/png;base64,")), ref  # anchors, embedded images
    # no URL at all but the SVG/XLink namespace names (identifiers, never fetched)
    assert set(re.findall(r"https?://[^\s\"'<>]*", page)) <= {
        "http://www.w3.org/2000/svg",
        "http://www.w3.org/1999/xlink",
    }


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
    assert len(w) == 1 and "COVERS ONLY 3.0 YEARS" in w[0]  # loud below 5 years (docs/methods.md 3)
    assert "COVERS ONLY 3.0 YEARS" in rep.html()
    rep.close()


# ---------------------------------------------------------------- climate


def test_climate_return_levels_equal_extremes(report, series, cfg):
    from wxops.weather.extremes import fit_extremes

    rps = cfg.section("climate")["return_periods_y"]
    want = fit_extremes(series, "hs", by="season", return_periods=rps).table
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
    pd.testing.assert_frame_equal(
        _table(report, "scatter", "table_8_2").frame, table_8_2(res, method="series", period="all")
    )
    wide = _table(report, "scatter", "operability_by_month").frame
    for _, r in res.iterrows():
        assert wide.loc[
            r["period"], f"{r['limit']}: operability % ({r['method']})"
        ] == pytest.approx(100.0 * r["operability"])
    assert list(wide.index) == [*MONTH_ABBR, "all"]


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
    # the calm fit in the CLI's tidy columns (wc_*), equal to the nested fit dicts
    np.testing.assert_allclose(
        got["wc_shape"], [f["shape"] for f in want["weibull_calm"]], rtol=1e-12
    )
    for crit in pc["detail"]:
        w = window_table(series, crit, pc["durations_h"], by="month")
        pw = _table(report, "persistence", f"p_window_{crit}").frame
        wait = _table(report, "persistence", f"waiting_{crit}").frame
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


# ---------------------------------------------------------------- campaign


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
    got = _table(report, "campaign", f"{net.name}_by_month").frame
    pd.testing.assert_frame_equal(got, want)
    med = _table(report, "campaign", f"{net.name}_median_start")
    ok = ~res.censored
    p50 = np.percentile(res.duration_h[ok], 50)
    dur = (med.frame["activity_end"].max() - med.frame["activity_start"].min()) / pd.Timedelta(
        hours=1
    )
    assert abs(dur - p50) <= np.min(np.abs(res.duration_h[ok] - p50)) + 1e-9
    # percentiles, exceedance, median-case Gantt and the probabilistic schedule (docs/methods.md 8)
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
    (b64,) = re.findall(r'<img src="data:image/png;base64,([A-Za-z0-9+/=]+)"', html)
    assert base64.b64decode(b64).startswith(b"\x89PNG\r\n\x1a\n")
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
    texts = {
        ax.get_ylabel(): [t.get_text() for t in ax.get_legend().get_texts()] for ax in fig.axes
    }
    assert "OP_WF 1.919 m" in texts["Hs [m]"] and "OP_LIM 2.5 m" in texts["Hs [m]"]
    assert (
        "OP_WF 12.75 m/s" in texts["wind speed [m/s]"]
        and "forecast wind speed" in texts["wind speed [m/s]"]
    )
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
    assert (
        fig.axes[0].get_title() == "Return-period Hs by season (shaded: 90 % confidence interval)"
    )
    assert (
        fig.axes[0].get_xlabel() == "return period [years]" and fig.axes[0].get_ylabel() == "Hs [m]"
    )


def test_caption_names_kind_and_dataset_once():
    from wxops.reports.build import caption_for

    info = {
        "site": "nora10",
        "kind": "hindcast",
        "dataset": "hindcast",
        "start": "1958-01-01T00:00:00Z",
        "end": "1979-12-31T21:00:00Z",
        "years": 22.0,
        "step_h": 3.0,
    }
    assert (
        caption_for(info)
        == "nora10 \u00b7 hindcast \u00b7 1958-01-01 to 1979-12-31 (22.0 y) \u00b7 step 3 h"
    )
    assert "hindcast nora10" in caption_for({**info, "dataset": "nora10"})


# ---------------------------------------------------------------- exports


def test_excel_workbook_has_every_table(report, workbook):
    from wxops.reports.tables import table_names

    wb = workbook
    names = table_names(report, limit=31)
    assert wb.sheetnames == ["index"] + names
    for name, (_, t) in zip(names, report.tables()):
        ws = wb[name]
        frame = t.display_frame().reset_index() if t.show_index() else t.display_frame()
        assert ws.max_row == len(frame) + 1
        assert [c.value for c in ws[1]] == [str(c) for c in frame.columns]
        num = [c for c in frame.columns if frame[c].dtype.kind in "if"]
        if num and len(frame):
            j = list(frame.columns).index(num[0])
            col = [ws.cell(row=i + 2, column=j + 1).value for i in range(len(frame))]
            want = frame[num[0]].to_numpy(dtype=float)
            np.testing.assert_allclose(
                np.array([np.nan if v is None else v for v in col], float), want, rtol=1e-12
            )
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


@pytest.mark.slow
def test_pdf_page_plan_matches_document(rstore):
    from wxops.reports.build import build_report
    from wxops.reports.pdf import page_plan

    rep = build_report(
        rstore, "ndbc44007", {"data": {}, "scatter": {"period": "tz", "diagrams_by": ["season"]}}
    )
    pdf = rep.pdf()
    assert pdf.startswith(b"%PDF")
    n_pages = len(re.findall(rb"/Type\s*/Page\b(?!s)", pdf))
    assert n_pages == len(page_plan(rep)) >= 3
    assert rep.pdf() == pdf  # deterministic
    rep.close()


# ---------------------------------------------------------------- issue 16: content

MONTHS = ["Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"]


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
    for m in MONTHS:
        t = _table(report, "scatter", f"table_8_1_{m}")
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
    for m, title in zip(MONTHS, titles):
        g = by_month.counts[by_month.groups.index(m)].sum(axis=0)
        share = 100.0 * (g * cells).sum() / g.sum()
        assert title == f"{m}: {share:.0f} % operable"


def test_persistence_per_month_table_and_ks(report, series, cfg):
    from scipy import stats

    from wxops.reports.sections.persistence import calm_durations
    from wxops.weather.persistence import persistence_table

    pc = cfg.section("persistence")
    for crit in pc["detail"]:
        want = persistence_table(series, crit, by="month")
        got = _table(report, "persistence", f"monthly_{crit}").frame
        assert list(got.index) == list(want["period"])
        for col in ("Nc", "tau_c_h", "tau_s_h", "p_calm"):
            np.testing.assert_allclose(got[col].astype(float), want[col].astype(float), rtol=1e-12)
    ks = _table(report, "persistence", "weibull_ks").frame.set_index("criterion")
    d, _, _ = calm_durations(series, "hs < 2", max_gap_h=6.0, mode="samples")
    row = ks.loc["hs < 2"]
    assert row["n"] == d.size and row["ks_crit_5pct"] == pytest.approx(1.36 / np.sqrt(d.size))
    # the KS distance against an independent computation (scipy) of the same fit
    ref = stats.kstest(d, stats.weibull_min(row["wc_shape"], scale=row["wc_scale_h"]).cdf).statistic
    assert row["ks_D"] == pytest.approx(ref, abs=0.02)
    assert row["ks_passes"] == (row["ks_D"] <= row["ks_crit_5pct"])


def test_calm_durations_on_weibull_paper():
    from wxops.reports.plots_persistence import calm_weibull_figure

    d = np.array([3.0, 6.0, 6.0, 9.0, 15.0, 30.0, 60.0])
    fit = {"scale_h": 20.0, "shape": 1.1, "ks": 0.2, "method": "mle"}
    fig = calm_weibull_figure(d, fit, 2, "hs < 2", "cap")
    ax = fig.axes[0]
    x, y = ax.lines[0].get_data()
    f = (np.arange(1, 8) - 0.3) / 7.4  # median ranks
    np.testing.assert_allclose(x, np.log(np.sort(d)))
    np.testing.assert_allclose(y, np.log(-np.log(1 - f)))
    xl, yl = ax.lines[1].get_data()
    np.testing.assert_allclose(yl, 1.1 * (xl - np.log(20.0)))  # F = 1 - exp(-(t/tc)^beta)
    legend = " ".join(t.get_text() for t in ax.get_legend().get_texts())
    assert f"critical {1.36 / np.sqrt(7):.3f}" in legend and "passes" in legend
    assert "censored, not plotted: 2" in legend
    assert ax.get_xlabel() == "ln t [ln h]" and ax.get_ylabel() == "ln(-ln(1 - F)) [-]"


def test_campaign_ranking_as_the_cli_prints_it(report, series, cfg):
    from wxops.activities.aggregate import rank_campaign
    from wxops.activities.simulate import simulate
    from wxops.activities.starts import select_starts

    net = cfg.loaded[str(cfg.section("campaign")["networks"][0])]
    res = simulate(series, net, starts=select_starts(series.index, "daily"))
    got = _table(report, "campaign", f"{net.name}_ranking").frame
    pd.testing.assert_frame_equal(got, rank_campaign(res, by="month"))
    assert list(got["rank"]) == list(range(1, 13))
    assert (got["p50_h"].diff().dropna() >= 0).all()  # best first


def test_exceedance_panels_per_season_and_wow_p50_visible(report):
    sec = report.section("campaign")
    fig = next(f for f in sec.figures if f.name.endswith("_exceedance")).figure
    titles = [ax.get_title() for ax in fig.axes if ax.get_visible()]
    assert titles == ["Dec-Feb", "Mar-May", "Jun-Aug", "Sep-Nov"]
    for ax in fig.axes:
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert labels[0] == "all starts" and len(labels) == 4  # the year and three months
    perc = next(f for f in sec.figures if f.name.endswith("_percentiles")).figure
    bx = perc.axes[1]
    p90, p50 = bx.containers[0], bx.containers[1]
    # the narrower P50 bar is drawn in front of the P90 one, never hidden behind it
    assert all(
        b.get_width() < a.get_width() and b.get_zorder() >= a.get_zorder() for a, b in zip(p90, p50)
    )
    assert all(b.get_height() <= a.get_height() + 1e-9 for a, b in zip(p90, p50))


def test_summary_page_numbers_equal_the_sections(report, page, series, cfg):
    from wxops.activities.aggregate import rank_campaign
    from wxops.activities.simulate import simulate
    from wxops.activities.starts import select_starts
    from wxops.weather.windows import window_table

    s = report.sections[0]
    assert s.key == "summary"
    head = _table(report, "summary", "headlines").frame
    net = cfg.loaded[str(cfg.section("campaign")["networks"][0])]
    best = rank_campaign(
        simulate(series, net, starts=select_starts(series.index, "daily")), by="month"
    ).iloc[0]
    v = head.loc[f"best start month, {net.name}", "value"]
    assert (
        v
        == f"{best['period']}: P50 {best['p50_h'] / 24:.1f} days, P90 {best['p90_h'] / 24:.1f} days"
    )
    t82 = _table(report, "scatter", "table_8_2").frame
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
    basis = _table(report, "summary", "data_basis").frame["value"]
    assert basis["time step"] == "3 h" and basis["segments"] == "1 runs of usable steps"
    assert basis["hs missing"] == "0.0 % of the steps"
    # every headline links to a table that is on the page
    for anchor in head["link"]:
        assert f'href="#{anchor}"' in page and f'id="{anchor}"' in page
    assert page.index('id="sec-summary"') < page.index('id="sec-data"')


def test_hs_exceedance_reaches_the_record_maximum(report, series):
    fig = next(f for f in report.section("climate").figures if f.name == "exceedance").figure
    x, y = fig.axes[0].lines[0].get_data()
    hs = series["hs"].dropna()
    assert x[-1] == hs.max() and y[-1] == pytest.approx((hs == hs.max()).sum() / hs.size)


# ---------------------------------------------------------------- issue 16: form


def test_one_number_format_per_column_no_exponent(report):
    from wxops.reports.cells import frame_rows

    for sec, t in report.tables():
        if t.export_only:
            continue
        f = t.display_frame()
        _, body = frame_rows(f, t.floatfmt, t.show_index(), t.formats, t.zero_blank)
        off = 1 if t.show_index() else 0
        for j, c in enumerate(f.columns):
            if f[c].dtype.kind != "f":
                continue
            cells = [r[j + off] for r in body if r[j + off] not in ("", "\u2013", "\u221e")]
            assert not any("e+" in x or "e-" in x or "," in x for x in cells), (
                t.name,
                c,
                cells[:5],
            )
            decimals = {len(x.split(".")[1]) if "." in x else 0 for x in cells}
            assert len(decimals) <= 1, (sec.key, t.name, c, cells[:8])


def test_activity_times_always_show_the_hour(report, page):
    t = next(
        t for s, t in report.tables() if t.name.endswith("_median_start") and not t.export_only
    )
    from wxops.reports.cells import frame_rows

    _, body = frame_rows(t.frame, t.floatfmt, False)
    assert all(re.fullmatch(r"\d{4}-\d\d-\d\d \d\d:\d\d", r[1]) for r in body)
    assert any(r[1].endswith("00:00") for r in body)  # midnight keeps its hour


def test_excel_sheet_names_say_what_they_hold(workbook):
    wb = workbook
    names = wb.sheetnames[1:]
    assert all(len(n) <= 31 for n in names) and len({n.lower() for n in names}) == len(names)
    assert "pers_wait_hs2+ws15" not in names  # the criterion's limits are kept
    assert "pers_wait_hs2.5+ws15" in names and "pers_wait_hs2" in names
    assert "scat_table_8_1_jan" in names
    index = {r[0].value: r[0].hyperlink.location for r in wb["index"].iter_rows(min_row=3)}
    assert set(index) == set(names) and all(index[n] == f"'{n}'!A1" for n in names)


def test_pdf_contents_give_the_page_of_each_section(report):
    from wxops.reports.pdf import page_plan

    pages = page_plan(report)
    toc = [b.data for b in pages[0].blocks if b.kind == "toc"]
    assert len(toc) == len(report.sections)
    for (text, pg), s in zip(toc, report.sections):
        n = int(pg.split()[1])
        heads = [b.data for b in pages[n - 1].blocks if b.kind == "h2"]
        assert any(h.endswith(s.title) for h in heads), (text, pg, heads)
    assert report.sections[0].key == "summary" and toc[0][1] == "page 1"  # with the contents


def test_pdf_figures_keep_their_aspect_and_pair_up():
    from wxops.reports.pdf import _H_PT, _W_PT, figure_size_pt
    from wxops.reports.style import FIG_H_IN, FIG_W_IN

    w, h = figure_size_pt(int(FIG_H_IN * 150), int(FIG_W_IN * 150))
    assert w == pytest.approx(_W_PT) and 2 * (h + 18) <= _H_PT  # two standard figures a page
    for hp, wp in ((900, 1125), (1400, 1125), (3000, 1125)):
        w, h = figure_size_pt(hp, wp)
        assert w / h == pytest.approx(wp / hp) and h <= _H_PT - 40 and w <= _W_PT + 1e-9


def test_pdf_headers_never_run_together(report):
    from wxops.reports.pdf import _CHAR_W, _TAB_PT, _table_blocks, wrap_header

    assert wrap_header("wait 24h P90 [h]", 8) == ["wait 24h", "P90 [h]"]
    assert wrap_header("tau_c_weibull_h", 7) == ["tau_c_", "weibull_", "h"]
    for _, t in report.tables():
        if t.export_only:
            continue
        for b in _table_blocks(t):
            if b.kind != "table":
                continue
            for lines, width in zip(b.data["header"], b.data["widths"]):
                # bold header text fits its column, with the 3 pt padding on each side
                assert max(len(x) for x in lines) * 1.12 * _TAB_PT * _CHAR_W <= width - 6 + 1e-6
            assert sum(b.data["widths"]) <= 8.27 * 72 - 100 + 1e-6 or len(b.data["widths"]) <= 2


def test_figure_workers_stop_when_the_build_fails(rstore, monkeypatch):
    """A section raising after others were handed to workers leaves no worker behind."""
    import multiprocessing as mp

    from wxops.reports.build import build_report
    from wxops.reports.sections import climate
    from wxops.weather.errors import DataError

    def boom(ctx, cfg):
        raise DataError("climate failed on purpose")

    monkeypatch.setattr(climate, "build", boom)
    before = set(mp.active_children())
    with pytest.raises(DataError, match="on purpose"):
        build_report(rstore, "nora10", {"data": {}, "climate": {}}, render=("html", "pdf"))
    assert set(mp.active_children()) <= before
