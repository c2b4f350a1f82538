"""Reports on the bundled data: the exports (Excel, CSV, PDF) and the number formats of the
tables.

One store per session (NORA10 + NDBC 44007 + two hindcast-as-forecast issues
cut from NORA10), one full report built from data/examples/report.toml plus a
second limit table (the session fixtures ``rstore`` and ``report`` of conftest.py);
each test calls the analysis function itself and compares.
"""

from __future__ import annotations

import io
import re

import numpy as np
import pandas as pd
import pytest
from report_helpers import section_table


def test_excel_workbook_has_every_table(report, workbook):
    from wxops.reports.labels import header_label
    from wxops.reports.tables import table_names

    wb = workbook
    names = table_names(report, limit=31)
    assert wb.sheetnames == ["index"] + names
    for name, (_, t) in zip(names, report.tables()):
        ws = wb[name]
        frame = t.display_frame().reset_index() if t.show_index() else t.display_frame()
        assert ws.max_row == len(frame) + 1
        # the sheet's headers read as words with units; the CSV keeps the field names
        assert [c.value for c in ws[1]] == [header_label(c) for c in frame.columns]
        num = [c for c in frame.columns if frame[c].dtype.kind in "if"]
        if num and len(frame):
            j = list(frame.columns).index(num[0])
            col = [ws.cell(row=i + 2, column=j + 1).value for i in range(len(frame))]
            want = frame[num[0]].to_numpy(dtype=float)
            np.testing.assert_allclose(
                np.array([np.nan if v is None else v for v in col], float), want, rtol=1e-12
            )
    # shaded operable cells are filled in the sheet too
    t = section_table(report, "scatter", "table_8_1_crane tip 1.0 m")
    ws = wb[names[[x for _, x in report.tables()].index(t)]]
    i, j = map(int, np.argwhere(t.shade.to_numpy())[0])
    assert ws.cell(row=i + 2, column=j + 2).fill.fgColor.rgb.endswith("CFE8CF")


def test_excel_sheet_names_say_what_they_hold(workbook):
    wb = workbook
    names = wb.sheetnames[1:]
    assert all(len(n) <= 31 for n in names) and len({n.lower() for n in names}) == len(names)
    assert "pers_wait_hs2+ws15" not in names  # the criterion's limits are kept
    assert "pers_wait_hs2.5+ws15" in names and "pers_wait_hs2" in names
    assert "scat_table_8_1_jan" in names
    index = {r[0].value: r[0].hyperlink.location for r in wb["index"].iter_rows(min_row=3)}
    assert set(index) == set(names) and all(index[n] == f"'{n}'!A1" for n in names)


def test_csv_export_round_trips(report):
    texts = report.csv()
    assert len(texts) == len(report.tables())
    got = pd.read_csv(io.StringIO(texts["scatter_table_8_2.csv"]))
    want = section_table(report, "scatter", "table_8_2").frame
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
