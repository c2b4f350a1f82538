"""Reports on the bundled data: the sections, their registry and the HTML page.

One store per session (NORA10 + NDBC 44007 + two hindcast-as-forecast issues
cut from NORA10), one full report built from data/examples/report.toml plus a
second limit table (the session fixtures ``rstore`` and ``report`` of conftest.py);
each test calls the analysis function itself and compares.
The tables of each section: test_reports_tables.py; figures: test_reports_figures.py;
go/no-go: test_reports_gonogo.py; Excel, CSV and PDF: test_reports_exports.py.
"""

from __future__ import annotations

import base64
import io
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest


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
        "tide",
        "campaign",
        "gonogo",
        "verify",
        "regional",
        "synth",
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
