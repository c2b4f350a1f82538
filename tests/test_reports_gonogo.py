"""Reports on the bundled data: the go/no-go section, page and figure equal ``decide``.

One store per session (NORA10 + NDBC 44007 + two hindcast-as-forecast issues
cut from NORA10), one full report built from data/examples/report.toml plus a
second limit table (the session fixtures ``rstore`` and ``report`` of conftest.py);
each test calls the analysis function itself and compares.
"""

from __future__ import annotations

import base64
import re

import pandas as pd
import pytest
from report_helpers import section_table

NOW = "1979-12-15T14:00:00Z"


def test_gonogo_equals_decide(report, rstore, cfg):
    from wxops.activities.gonogo.decision import decide

    op = cfg.loaded[str(cfg.section("gonogo")["operations"][0])]
    fc = rstore.series("nora10", kind="forecast", issued="1979-12-15T12:00Z")
    d = decide(op, fc, now=pd.Timestamp(NOW), issued=fc.attrs["issued"])
    dec = section_table(report, "gonogo", "decisions").frame.iloc[0]
    assert dec["decision"] == d.decision and dec["reason"] == d.reason
    assert dec["earliest_go"] == d.earliest_go
    lim = section_table(report, "gonogo", f"{op.name}_limits").frame.set_index("parameter")
    for p, v in d.limits.items():
        assert lim.loc[p, "op_wf"] == pytest.approx(v["op_wf"])
    assert f"Reason: {d.reason}" in report.section("gonogo").text


def test_render_gonogo_page(rstore, cfg):
    from wxops.activities.gonogo.decision import decide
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

    from wxops.activities.gonogo.decision import decide
    from wxops.activities.gonogo.operation import load_operation
    from wxops.reports.plots.gonogo import forecast_figure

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
