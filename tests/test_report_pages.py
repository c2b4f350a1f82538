"""The report as a client reads it (issue #21): headers in words with units, numbers and
positions written out, plurals that agree, sheet names, the schedule's start day, and PDF
pages that are not half empty (read back from the PDF's own content, tests/pdf_pages.py).

The page tests render whole reports (the session ``report`` of conftest.py, and one on a
measured buoy record): the slow tier.
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from pdf_pages import fill_fraction, pdf_pages

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "data" / "examples"
#: a field name with a unit suffix, as the CSV writes it (wait_p90_h, coverage_pct)
_FIELD = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)*_(h|m|s|pct|y|eur)$")


# ---------------------------------------------------------------- labels (one place)


@pytest.mark.parametrize(
    ("field", "label"),
    [
        ("wait_p90_h", "Wait P90 [h]"),
        ("hs_max_m", "Hs max [m]"),
        ("tp_at_hs_max_s", "Tp at Hs max [s]"),
        ("coverage_pct", "Coverage [%]"),
        ("tau_c_h_p10", "Calm duration P10 [h]"),  # the unit before a statistic
        ("tau_s_h", "Storm duration [h]"),
        ("p_window_12h", "P(window) 12 h"),
        ("p_deadline", "P(deadline)"),
        ("return_period_y", "Return period [years]"),
        ("t_r_h", "T_R [h]"),
        ("op_lim", "OP_LIM"),
        ("wow_p50_h", "WoW P50 [h]"),
        ("n_starts", "Starts"),
        ("n", "n"),
        ("wind_speed_100m_valid_pct", "Wind speed 100 m valid [%]"),
        ("wave_dir_valid_pct", "Wave direction valid [%]"),
        ("wind_sea_hs_valid_pct", "Wind-sea Hs valid [%]"),
        ("hs", "Hs [m]"),  # a bare variable: the registry's units
        ("wind_speed", "Wind speed [m/s]"),
        ("co2_t_p50", "CO2 P50 [t]"),
        ("ks_D", "KS D"),  # "D" is the statistic, not days
        ("Tc_h", "Tc [h]"),
        ("hs \\ tp", "Hs \\ Tp"),
        ("2-3", "2-3"),  # a bin: kept
        ("wait 12h P50 [h]", "wait 12h P50 [h]"),  # already written for a reader
    ],
)
def test_header_label(field, label):
    from wxops.reports.labels import header_label

    assert header_label(field) == label


def test_label_symbols_and_units_are_the_registrys():
    from wxops.reports.labels import SYMBOLS, header_label
    from wxops.weather.variables import VARIABLES

    assert set(SYMBOLS) <= set(VARIABLES)
    for name in VARIABLES:  # every variable has a label with its unit, none a field name
        lab = header_label(name)
        assert lab.endswith("]") and "_" not in lab, lab


def test_money_has_thousands_separators_hours_do_not():
    from wxops.reports.cells import frame_rows
    from wxops.reports.labels import is_money

    f = pd.DataFrame(
        {
            "cost_p50": [26_800_000.0, 1_234.0],
            "base_cost": [19_300_000, 5],
            "duration_h": [12_345.0, 7.0],
        }
    )
    header, body = frame_rows(f, "{:.0f}", False)
    assert header == ["Cost P50", "Base cost", "Duration [h]"]
    assert body == [["26,800,000", "19,300,000", "12345"], ["1,234", "5", "7"]]
    assert is_money("cost_p10") and is_money("day_rate_eur") and not is_money("costume_h")


def test_count_and_position_text():
    from wxops.reports.cells import count_text, latlon_text

    assert [count_text(n, "run") for n in (0, 1, 2, 1234)] == [
        "0 runs",
        "1 run",
        "2 runs",
        "1,234 runs",
    ]
    assert count_text(1, "record year") == "1 record year"
    assert count_text(np.int64(3), "entry", "entries") == "3 entries"
    assert latlon_text(44.5671, -124.2291) == "44.567 N 124.229 W"
    assert latlon_text(-33.9, 18.4) == "33.900 S 18.400 E"
    assert latlon_text(None, -89.7) == "89.700 W"


# ---------------------------------------------------------------- the workbook


def _long_report():
    from wxops.reports.model import Report, Section, Table

    f = pd.DataFrame({"period": ["Jan", "Feb"], "wait_p90_h": [1.5, 2.0], "n": [3, 4]})
    camp = Section("campaign", "Campaign")
    for net in ("array cable campaign (12 cables)", "export cable campaign (2 cables)"):
        for kind in ("by_month", "ranking", "exceedance", "median_start", "schedule"):
            camp.tables.append(Table(f"{net}_{kind}", f"{net}: {kind}", f))
    pers = Section("persistence", "Persistence")
    pers.tables.append(Table("waiting_hs < 2.5 and wind_speed < 15", "waiting", f))
    return Report("t", "site", "caption", [camp, pers])


def test_sheet_names_readable_unique_and_indexed():
    """Long network names: every sheet name fits Excel's 31 characters, is unique without a
    counter, ends with the table's kind, and the index sheet maps it to its section and
    table; the sheets' headers are labels, the CSV keeps the field names."""
    from openpyxl import load_workbook

    from wxops.reports.tables import table_names

    rep = _long_report()
    names = table_names(rep, limit=31)
    assert len({n.lower() for n in names}) == len(names)
    assert all(len(n) <= 31 for n in names), names
    assert not any(re.search(r"_\d$", n) for n in names), names  # no _2 .. _5 counters
    kinds = ["month", "ranking", "exc", "median", "schedule"] * 2
    assert [n.rsplit("_", 1)[1] for n in names[:10]] == kinds
    assert names[0] == "camp_array_cab_cam_12_month"
    assert names[-1] == "pers_wait_hs2.5+ws15"
    wb = load_workbook(io.BytesIO(rep.excel()))
    index = {r[0]: r[1:3] for r in wb["index"].iter_rows(min_row=3, values_only=True)}
    for name, (s, t) in zip(names, rep.tables()):
        assert index[name] == (s.title, t.title)
        assert [c.value for c in wb[name][1]] == ["Period", "Wait P90 [h]", "n"]
    csv = next(iter(rep.csv().values()))
    assert csv.splitlines()[0] == "period,wait_p90_h,n"


# ---------------------------------------------------------------- the schedule's start day


@pytest.mark.slow  # the report store (3 s)
def test_schedule_day_is_the_best_start_month_or_the_named_one(rstore):
    from wxops.activities.network import load_network
    from wxops.activities.simulate import simulate
    from wxops.activities.starts import select_starts
    from wxops.reports.sections.campaign import schedule_day

    df = rstore.series("nora10")
    net = load_network(EXAMPLES / "network_module_lift.toml")
    res = simulate(df, net, starts=select_starts(df.index, "daily"))
    # oracle: the month of lowest P50 duration over the completed starts, then P90
    ok = ~np.asarray(res.censored)
    months = pd.DatetimeIndex(res.start)[ok].month
    d = np.asarray(res.duration_h)[ok]
    stats = sorted(
        (float(np.percentile(d[months == m], 50)), float(np.percentile(d[months == m], 90)), m)
        for m in range(1, 13)
    )
    best = stats[0][2]
    day, why = schedule_day(res, None)
    assert day == f"{best:02d}-15"
    assert "best start month" in why and pd.Timestamp(2001, best, 1).strftime("%b") in why
    assert schedule_day(res, "06-01") == ("06-01", "the day [campaign] schedule names")


def test_schedule_day_config_checked():
    from wxops.reports.config import parse_config
    from wxops.weather.errors import ConfigError

    cfg = {"campaign": {"networks": [str(EXAMPLES / "network_module_lift.toml")]}}
    parse_config({**cfg, "campaign": {**cfg["campaign"], "schedule": "05-01"}})
    with pytest.raises(ConfigError, match=r"campaign\.schedule: .*'02-29'.*MM-DD"):
        parse_config({**cfg, "campaign": {**cfg["campaign"], "schedule": "02-29"}})


# ---------------------------------------------------------------- whole reports (slow)


def page_fill(pdf: bytes) -> list[tuple[float, bool]]:
    """Per page of a report PDF: (how far down its text area it is filled, whether it is the
    last page of a chapter). A chapter starts on the page with its 13 pt heading."""
    from wxops.reports import pdf as P

    pages = pdf_pages(pdf)
    top = P.PAGE_H_IN * 72 - P._MARGIN_PT
    bottom = P._MARGIN_PT + 14  # the footer's room
    starts = [any(abs(size - 13.0) < 0.01 for size, _, _ in p.texts) for p in pages]
    return [
        (fill_fraction(p, top, bottom), i + 1 == len(pages) or starts[i + 1])
        for i, p in enumerate(pages)
    ]


def assert_pages_filled(pdf: bytes) -> list[float]:
    fills = page_fill(pdf)
    thin = [(i + 1, round(f, 2)) for i, (f, last) in enumerate(fills) if not last and f < 0.5]
    assert not thin, f"pages less than half filled (page, fill) that do not end a chapter: {thin}"
    return [f for f, _ in fills]


@pytest.fixture(scope="session")
def report_pdf(report) -> bytes:
    return report.pdf()


def test_pdf_pages_at_least_half_filled(report, report_pdf):
    """Tables and figures flow: no page but a chapter's last is less than half filled (read
    from the PDF itself); every chapter starts a page; the reader finds every page."""
    from wxops.reports.pdf import page_plan

    fills = assert_pages_filled(report_pdf)
    assert len(fills) == len(page_plan(report))
    chapter_pages = [p for p in pdf_pages(report_pdf) if any(s == 13.0 for s, _, _ in p.texts)]
    assert len(chapter_pages) == len(report.sections)


def test_headers_are_words_with_units(report, report_pdf, page, workbook):
    """HTML, PDF and workbook headers are labels; the CSV keeps the field names."""
    from wxops.reports.labels import header_label
    from wxops.reports.tables import table_names

    ths = re.findall(r"<th[^>]*>([^<]*)</th>", page)
    assert "P50 [h]" in ths and "Coverage [%]" in ths and "Hs max [m]" in ths
    assert not [h for h in ths if _FIELD.match(h)]
    assert 'title="coverage_pct"' in page  # the field name on hover
    heads = set()
    for ws in workbook.worksheets[1:]:
        heads |= {str(c.value) for c in ws[1]}
    assert "Wait P90 [h]" in heads and not [h for h in heads if _FIELD.match(h)]
    texts = " ".join(t for p in pdf_pages(report_pdf) for _, _, t in p.texts)
    assert "wait_p90_h" not in texts and "[h]" in texts
    csv = report.csv()
    assert any("wait_p90_h" in text.splitlines()[0] for text in csv.values())
    for name, (_, t) in zip(table_names(report, limit=31), report.tables()):
        labels = [header_label(c) for c in t.display_frame().columns]
        assert len(set(labels)) == len(labels), (name, labels)  # no two columns read alike


def test_summary_uses_the_tables_hours_and_the_schedule_says_its_day(report):
    head = report.section("summary").tables[1].frame
    camp = report.section("campaign")
    for headline, value in head["value"].items():
        if headline.startswith("best start month"):
            net = headline.split(", ", 1)[1]
            ranked = next(t for t in camp.tables if t.name == f"{net}_ranking").frame
            best = ranked.iloc[0]
            assert (
                value == f"{best['period']}: P50 {best['p50_h']:,.0f} h, P90 {best['p90_h']:,.0f} h"
            )
    seg = report.section("summary").tables[0].frame.loc["segments", "value"]
    assert re.fullmatch(r"1 run of usable steps|\d+ runs of usable steps", seg)
    sched = [t for t in camp.tables if t.name.endswith("_schedule")]
    assert sched
    for t in sched:
        assert "the middle of the best start month" in t.note
        ranked = next(x for x in camp.tables if x.name == t.name[: -len("schedule")] + "ranking")
        month = pd.Timestamp(f"2001-{ranked.frame.iloc[0]['period']}-01")
        assert f"start on {month:%m}-15" in t.title
    figs = [f for f in camp.figures if f.name.endswith("_schedule")]
    assert figs and all("start day" in f.note for f in figs)


def test_figure_titles_not_cut(report):
    """The campaign's figures (the longest titles) drawn: every title inside the figure."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from wxops.reports.style import fit_titles, styled

    items = [
        f for f in report.section("campaign").figures if f.name.endswith(("_schedule", "_gantt"))
    ]
    assert items
    for item in items:
        with styled():
            fig = item.source() if callable(item.source) else item.figure
            fit_titles(fig)
            canvas = FigureCanvasAgg(fig)
            canvas.draw()
            r = canvas.get_renderer()
        width = fig.bbox.width
        for ax in fig.axes:
            for t in (ax.title, getattr(fig, "_suptitle", None)):
                if t is not None and t.get_text():
                    box = t.get_window_extent(r)
                    assert box.x0 >= -1 and box.x1 <= width + 1, (item.name, t.get_text())


@pytest.fixture(scope="module")
def measured_report(real_data, tmp_path_factory):
    """A report on a measured record: NDBC 44005 (Gulf of Maine), 2012, hourly at hh:50."""
    from wxops.reports.build import build_report
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    d = tmp_path_factory.mktemp("measured")
    store = Store(d / "m.duckdb")
    ingest_files(
        store,
        [real_data / "ndbc" / "buoy_44005_2012.dat"],
        site="b44005",
        kind="measured",
        lat=43.201,
        lon=-69.128,
        progress=False,
    )
    cfg = {
        "title": "NDBC 44005 buoy, 2012",
        "data": {},
        "climate": {"variables": ["hs", "wind_speed"], "return_periods_y": [1, 5]},
        "scatter": {"period": "tp", "limits": [str(EXAMPLES / "limit_crane_tip.csv")]},
        "persistence": {
            "thresholds_hs_m": [1.0, 2.0, 3.0],
            "criteria": ["hs < 2.5 and wind_speed < 15"],
            "detail": ["hs < 2"],
            "durations_h": [6, 12, 24],
        },
        "campaign": {"networks": [str(EXAMPLES / "network_module_lift.toml")]},
    }
    rep = build_report(store, "b44005", cfg)
    yield rep
    rep.close()
    store.close()


@pytest.mark.slow
def test_measured_record_report_reads_as_a_client_would(measured_report):
    rep = measured_report
    assert_pages_filled(rep.pdf())
    assert "43.201 N 69.128 W" in rep.section("summary").text[0]
    data = rep.section("data").tables[0].frame.set_index("item")["value"]
    assert data["longitude"] == "69.128 W" and data["latitude"] == "43.201 N"
    html = rep.html()
    assert "Missing steps" in html or "Length [h]" in html
    # the buoy reports at hh:50: its schedule starts at 00:50, and the report says so
    camp = rep.section("campaign")
    sched = [t for t in camp.tables if t.name.endswith("_schedule")]
    assert sched and not any("no probabilistic schedule" in t for t in camp.text)
    assert all("00:50 UTC, the record's first step after 00:00" in t.note for t in sched)
