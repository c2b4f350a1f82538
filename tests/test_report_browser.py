"""The HTML report in headless Chromium (no console errors, a screenshot) and the PDF as PNG pages.

Needs the Debian packages ``chromium`` and ``poppler-utils`` (installed by
.ci/run); each test is skipped with the reason when its program is absent.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pandas as pd
import pytest

# headless Chromium and pdftoppm on a whole report: the slow tier
pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "data" / "examples"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
PDFTOPPM = shutil.which("pdftoppm")
_CONSOLE = re.compile(r":CONSOLE[(:]\d*\)?\]\s*(.*)")


def _chromium(args: list[str], profile: Path, timeout: float = 90) -> subprocess.CompletedProcess:
    cmd = [
        CHROMIUM,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={profile}",
        "--enable-logging=stderr",
        "--v=0",
        "--host-resolver-rules=MAP * ~NOTFOUND",
        *args,
    ]  # no name resolves: nothing leaves
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False)


def console_messages(stderr: str) -> list[str]:
    """Console messages (console.log/error, uncaught exceptions) Chromium logged to stderr."""
    return [m.group(1) for line in stderr.splitlines() if (m := _CONSOLE.search(line))]


@pytest.fixture(scope="module")
def small_report(tmp_path_factory):
    """Data, climate and scatter sections on two years of real NDBC 44007 data."""
    from wxops.bundled import BUNDLED
    from wxops.reports.build import build_report
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    d = tmp_path_factory.mktemp("browser")
    ndbc = next(b for b in BUNDLED if b.site == "ndbc44007")
    raw = pd.read_csv(
        ndbc.paths()[0], sep=";", skiprows=1, names=["time", "hs", "tz"], skipinitialspace=True
    )
    raw["time"] = pd.to_datetime(raw["time"].str.strip(), format="%Y-%m-%d-%H", utc=True)
    raw[raw["time"] < "1998-01-01"].to_csv(d / "buoy.csv", index=False)
    store = Store(d / "b.duckdb")
    ingest_files(store, [d / "buoy.csv"], site="buoy", kind="measured", progress=False)
    cfg = {
        "title": "Browser check",
        "data": {},
        "climate": {"variables": ["hs"]},
        "scatter": {"period": "tz", "limits": [str(EXAMPLES / "limit_crane_tip.csv")]},
    }
    rep = build_report(store, "buoy", cfg)
    yield rep, d
    rep.close()
    store.close()


@pytest.mark.skipif(
    CHROMIUM is None,
    reason="chromium not installed (Debian package 'chromium'; "
    ".ci/run installs it): browser check skipped",
)
def test_console_detection_works(tmp_path):
    # Negative control: the same parsing must see errors when a page has them.
    bad = tmp_path / "bad.html"
    bad.write_text(
        '<!DOCTYPE html><html><body><script>console.error("marker-x"); nope();'
        "</script></body></html>"
    )
    r = _chromium(["--dump-dom", bad.as_uri()], tmp_path / "p")
    msgs = console_messages(r.stderr)
    assert any("marker-x" in m for m in msgs) and any("nope is not defined" in m for m in msgs)


@pytest.mark.skipif(
    CHROMIUM is None,
    reason="chromium not installed (Debian package 'chromium'; "
    ".ci/run installs it): browser check skipped",
)
def test_html_loads_without_console_errors_and_screenshots(small_report, tmp_path):
    from matplotlib.image import imread

    rep, _ = small_report
    page = tmp_path / "report.html"
    rep.to_html(page)
    r = _chromium(["--dump-dom", page.as_uri()], tmp_path / "p1")
    assert r.returncode == 0, r.stderr[-2000:]
    assert console_messages(r.stderr) == []
    dom = r.stdout
    assert "<h1>Browser check</h1>" in dom
    n_fig = sum(len(s.figures) for s in rep.sections)
    assert len(re.findall(r'<figure id="[^"]+"><img src="data:image/png', dom)) == n_fig
    for s in rep.sections:
        assert f'id="sec-{s.anchor}"' in dom
    shot = tmp_path / "shot.png"
    r = _chromium(
        [f"--screenshot={shot}", "--window-size=1200,2400", "--hide-scrollbars", page.as_uri()],
        tmp_path / "p2",
    )
    assert r.returncode == 0 and shot.exists(), r.stderr[-2000:]
    assert console_messages(r.stderr) == []
    img = imread(shot)
    assert img.shape[:2] == (2400, 1200)
    assert img[..., :3].std() > 0.05  # rendered content, not a blank page


@pytest.mark.skipif(
    PDFTOPPM is None,
    reason="pdftoppm not installed (Debian package "
    "'poppler-utils'; .ci/run installs it): PDF check skipped",
)
def test_pdf_pages_render(small_report, tmp_path):
    from matplotlib.image import imread

    from wxops.reports.pdf import page_plan

    rep, _ = small_report
    pdf = tmp_path / "report.pdf"
    rep.to_pdf(pdf)
    expected = len(page_plan(rep))
    # title page + data (text/tables, coverage plot) + climate + scatter pages
    assert expected >= 1 + len(rep.sections)
    r = subprocess.run(
        [PDFTOPPM, "-r", "30", "-png", str(pdf), str(tmp_path / "pg")],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    pages = sorted(tmp_path.glob("pg-*.png"))
    assert len(pages) == expected
    for p in pages:
        img = imread(p)
        assert img.shape[0] > img.shape[1]  # A4 portrait
        assert img[..., :3].min() < 0.5  # something is printed on every page


_LAYOUT_JS = """
<script>
window.addEventListener('load', () => {
  const problems = [], scrolling = [];
  const page = document.body.getBoundingClientRect();
  document.querySelectorAll('.tablewrap').forEach((w, i) => {
    const t = w.querySelector('table'), box = w.getBoundingClientRect();
    if (box.right > page.right + 1) problems.push('box ' + i + ' wider than the page');
    if (t.scrollWidth > w.clientWidth + 1) {
      scrolling.push(i);
      if (getComputedStyle(w).overflowX !== 'auto') problems.push('table ' + i + ' cut');
    }
    const ths = [...t.querySelectorAll('thead th')];
    for (let k = 1; k < ths.length; k++) {
      const a = ths[k - 1].getBoundingClientRect(), b = ths[k].getBoundingClientRect();
      if (a.right > b.left + 0.5) problems.push('headers overlap ' + i + ':' + k);
    }
    t.querySelectorAll('th, td').forEach(c => {
      if (c.scrollWidth > c.clientWidth + 1) problems.push('text cut ' + i + ': ' + c.textContent);
    });
  });
  document.body.setAttribute('data-layout', JSON.stringify({problems, scrolling}));
});
</script>
"""


@pytest.mark.slow
@pytest.mark.skipif(
    CHROMIUM is None,
    reason="chromium not installed (Debian package 'chromium'; "
    ".ci/run installs it): browser check skipped",
)
def test_wide_tables_scroll_in_their_box_nothing_cut(small_report, tmp_path):
    """Laid out by Chromium at a narrow window: wide tables scroll inside their own box, no
    header runs into the next, no cell text is clipped (measured in the page, not guessed)."""
    import html as html_mod
    import json

    rep, _ = small_report
    page = rep.html().replace("</body>", _LAYOUT_JS + "</body>")
    f = tmp_path / "layout.html"
    f.write_text(page, encoding="utf-8")
    for width in (700, 1200):
        r = _chromium(
            [f"--window-size={width},1000", "--dump-dom", f.as_uri()], tmp_path / f"p{width}"
        )
        assert r.returncode == 0, r.stderr[-2000:]
        m = re.search(r'data-layout="([^"]*)"', r.stdout)
        assert m, "layout script did not run"
        got = json.loads(html_mod.unescape(m.group(1)))
        assert got["problems"] == [], got["problems"][:10]
        if width == 700:
            assert got["scrolling"], "at 700 px the Table 8-1 should scroll in its box"
    plain = rep.to_html(tmp_path / "plain.html")
    shot = tmp_path / "narrow.png"
    r = _chromium(
        [f"--screenshot={shot}", "--window-size=700,1600", "--hide-scrollbars", plain.as_uri()],
        tmp_path / "p3",
    )
    assert r.returncode == 0 and shot.exists(), r.stderr[-2000:]


@pytest.mark.skipif(
    PDFTOPPM is None,
    reason="pdftoppm not installed (Debian package "
    "'poppler-utils'; .ci/run installs it): PDF check skipped",
)
def test_pdf_pages_keep_their_margins(small_report, tmp_path):
    """Nothing is drawn into the right margin of any page: no table column runs off the paper."""
    from matplotlib.image import imread

    rep, _ = small_report
    pdf = tmp_path / "report.pdf"
    rep.to_pdf(pdf)
    r = subprocess.run(
        [PDFTOPPM, "-r", "40", "-png", str(pdf), str(tmp_path / "m")],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    for p in sorted(tmp_path.glob("m-*.png")):
        img = imread(p)[..., :3]
        margin = round(40 * 45 / 72)  # 45 of the 50 pt margin, in pixels at 40 dpi
        assert img[:, -margin:].min() > 0.97, f"{p.name}: ink in the right margin"
        assert img[:, :margin].min() > 0.97, f"{p.name}: ink in the left margin"
