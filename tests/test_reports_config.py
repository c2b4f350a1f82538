"""REPORT.toml validation, missing variables, --keep-going, the CLI and deterministic figures."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "data" / "examples"


def _small_db(path: Path, tmp: Path) -> Path:
    """A 2-year hourly hs/tz site 'buoy' (real NDBC 44007 values, 1996-1997)."""
    from wxops.bundled import BUNDLED
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    ndbc = next(b for b in BUNDLED if b.site == "ndbc44007")
    raw = pd.read_csv(
        ndbc.paths()[0], sep=";", skiprows=1, names=["time", "hs", "tz"], skipinitialspace=True
    )
    raw["time"] = pd.to_datetime(raw["time"].str.strip(), format="%Y-%m-%d-%H", utc=True)
    raw = raw[raw["time"] < "1998-01-01"]
    raw.to_csv(tmp / "buoy.csv", index=False)
    with Store(path) as s:
        ingest_files(s, [tmp / "buoy.csv"], site="buoy", kind="measured", progress=False)
    return path


@pytest.fixture(scope="module")
def db(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("rcfg")
    return _small_db(d / "small.duckdb", d)


def test_example_config_is_valid():
    from wxops.reports.config import SECTIONS, load_config

    cfg = load_config(EXAMPLES / "report.toml")
    # every section but those that need a product of their own (a grid result, a forecast archive,
    # a tidal fit, a synthetic record)
    assert cfg.names() == [s for s in SECTIONS if s not in ("verify", "regional", "tide", "synth")]
    assert len(cfg.loaded) == 4  # limit table, two networks, one operation, all parsed


def test_every_problem_listed_with_dotted_paths(tmp_path):
    from wxops.reports.config import load_config
    from wxops.weather.errors import ConfigError

    (tmp_path / "r.toml").write_text("""
title = 3
[climat]
[scatter]
period = "hz"
limits = ["nope.csv", 5]
colour = "red"
[persistence]
durations_h = [6, -12]
criteria = ["hs < 2 and fog < 1", "hs <"]
[campaign]
networks = ["missing_network.toml"]
[gonogo]
""")
    with pytest.raises(ConfigError) as e:
        load_config(tmp_path / "r.toml")
    msg = str(e.value)
    for part in [
        "r.toml",
        "title: input should be a valid string (got 3)",  # the common form (issue 11)
        "climat: unknown section",
        "scatter.period: 'hz' is not one of tz, tp",
        "scatter.limits[0]: file",
        "nope.csv' not found",
        "scatter.limits[1]: expected a file path",
        "scatter.colour: unknown field (known: by, diagrams_by,",
        "persistence.durations_h[1]: must be a number in (0, 87660] h (got -12)",
        "persistence.criteria[0]:",
        "unknown variable 'fog'",
        "persistence.criteria[1]:",
        "campaign.networks[0]: file",
        "missing_network.toml' not found",
        "gonogo.operations: missing: list at least one operation file",
    ]:
        assert part in msg, part
    assert msg.count("\n  ") == 11 and "11 problems in report config" in msg  # one line per problem


def test_invalid_limit_table_and_network_named(tmp_path):
    from wxops.reports.config import load_config
    from wxops.weather.errors import ConfigError

    (tmp_path / "bad.csv").write_text("tz,hs_max\n5,1.0\n4,1.2\n")
    (tmp_path / "net.toml").write_text('name = "n"\n[[activity]]\nname = "a"\nduration_h = -1\n')
    (tmp_path / "r.toml").write_text(
        '[scatter]\nlimits = ["bad.csv"]\n[campaign]\nnetworks = ["net.toml"]\n'
    )
    with pytest.raises(ConfigError) as e:
        load_config(tmp_path / "r.toml")
    msg = str(e.value)
    assert "scatter.limits[0]:" in msg and "bad.csv" in msg
    assert "campaign.networks[0]:" in msg and "net.toml" in msg


def test_unknown_section_in_order(tmp_path):
    from wxops.reports.config import parse_config
    from wxops.weather.errors import ConfigError

    with pytest.raises(ConfigError, match=r"sections\[1\]: unknown section 'wind'"):
        parse_config({"sections": ["data", "wind"], "data": {}})
    with pytest.raises(ConfigError, match="no sections configured"):
        parse_config({"title": "x"})


@pytest.mark.slow  # a few seconds: the slow tier (CI runs it)
def test_site_lacking_variables(db):
    from wxops.reports.build import build_report
    from wxops.weather.errors import ConfigError
    from wxops.weather.store import Store

    cfg = {
        "data": {},
        "climate": {"variables": ["hs", "wind_speed"]},
        "campaign": {"networks": [str(EXAMPLES / "network_module_lift.toml")]},
        "persistence": {"criteria": ["wind_speed < 10"], "thresholds_hs_m": [1.0, 2.0]},
    }
    with Store(db, read_only=True) as s:
        with pytest.raises(ConfigError) as e:
            build_report(s, "buoy", cfg)
        msg = str(e.value)
        assert "section 'campaign' needs wind_speed; the site has hs, tz" in msg
        assert "section 'persistence' needs wind_speed" in msg
        assert "climate" not in msg  # optional climate variables are skipped, not required
        rep = build_report(s, "buoy", cfg, keep_going=True)
        assert [x.key for x in rep.failed()] == ["campaign", "persistence"]
        assert rep.section("data").error is None and rep.section("climate").error is None
        assert "Not in this site's data, so not shown: wind_speed" in rep.section("climate").text[0]
        page = rep.html()
        assert page.count("This section failed:") == 2
        assert "needs wind_speed; the site has hs, tz" in page
        rep.close()


def test_runtime_failure_shown_in_place_with_keep_going(db):
    from wxops.reports.build import build_report
    from wxops.weather.errors import DataError
    from wxops.weather.store import Store

    cfg = {"data": {}, "gonogo": {"operations": [str(EXAMPLES / "operation_spool_lift.toml")]}}
    with Store(db, read_only=True) as s:
        with pytest.raises(DataError, match="site 'buoy' has no forecast"):
            build_report(s, "buoy", cfg)
        rep = build_report(s, "buoy", cfg, keep_going=True)
        assert rep.section("gonogo").error.startswith("site 'buoy' has no forecast")
        assert rep.section("data").tables
        rep.close()


@pytest.mark.slow
def test_cli_report_html_pdf_xlsx(db, tmp_path):
    from wxops.cli import cli

    (tmp_path / "r.toml").write_text(
        f'[data]\n[scatter]\nperiod = "tz"\nlimits = ["{EXAMPLES / "limit_crane_tip.csv"}"]\n'
    )
    out = tmp_path / "rep.html"
    report = ["--db", str(db), "report", "buoy", "--config", str(tmp_path / "r.toml")]
    r = CliRunner().invoke(
        cli,
        [
            *report,
            "--out",
            str(out),
            "--out",
            str(tmp_path / "rep.pdf"),
            "--tables",
            str(tmp_path / "t.xlsx"),
        ],
    )
    assert r.exit_code == 0, r.output
    assert f"wrote {out} (3 sections)" in r.output  # the summary, data, scatter
    assert out.read_text().startswith("<!DOCTYPE html>")
    assert (tmp_path / "rep.pdf").read_bytes().startswith(b"%PDF")
    assert (tmp_path / "t.xlsx").stat().st_size > 0
    r = CliRunner().invoke(cli, [*report, "--out", str(out), "--tables", str(tmp_path / "csv")])
    assert r.exit_code == 0, r.output
    assert {p.name for p in (tmp_path / "csv").iterdir()} >= {
        "scatter_table_8_2.csv",
        "data_coverage.csv",
    }


def test_cli_errors_exit_1(db, tmp_path):
    from wxops.cli import cli

    (tmp_path / "r.toml").write_text(
        f'[data]\n[campaign]\nnetworks = ["{EXAMPLES / "network_module_lift.toml"}"]\n'
    )
    args = ["--db", str(db), "report", "buoy", "--config", str(tmp_path / "r.toml")]
    r = CliRunner().invoke(cli, args + ["--out", str(tmp_path / "x.html")])
    assert r.exit_code == 1
    assert "error:" in r.output and "section 'campaign' needs wind_speed" in r.output
    assert not (tmp_path / "x.html").exists()
    r = CliRunner().invoke(cli, args + ["--out", str(tmp_path / "x.html"), "--keep-going"])
    assert r.exit_code == 1 and (tmp_path / "x.html").exists()
    assert "1 section(s) failed" in r.output and "campaign:" in r.output
    r = CliRunner().invoke(cli, args + ["--out", str(tmp_path / "x.docx")])
    assert r.exit_code == 1 and "must end in .html or .pdf" in r.output
    r = CliRunner().invoke(cli, ["report", "--help"])
    assert r.exit_code == 0 and "Example:" in r.output
    # an option the chosen outputs do not use is refused, not ignored
    r = CliRunner().invoke(cli, args + ["--out", str(tmp_path / "x.pdf"), "--html-figures", "svg"])
    assert r.exit_code != 0 and "--html-figures applies to an .html --out" in r.output
    assert not (tmp_path / "x.pdf").exists()
    r = CliRunner().invoke(cli, args + ["--out", str(tmp_path / "y.html"), "--html-figures", "gif"])
    assert r.exit_code != 0 and "'gif' is not one of 'png', 'svg'" in r.output


@pytest.mark.slow
def test_figures_are_deterministic():
    from wxops.reports.plots.climate import exceedance_figure
    from wxops.reports.style import png_bytes, svg_text

    idx = pd.date_range("2000-01-01", periods=500, freq="h", tz="UTC")
    df = pd.DataFrame({"hs": np.random.default_rng(1).gamma(2.0, 0.7, 500)}, index=idx)
    a = exceedance_figure(df, "hs", "test · caption")
    b = exceedance_figure(df, "hs", "test · caption")
    assert svg_text(a) == svg_text(b) and png_bytes(a) == png_bytes(b)
    assert "<dc:date>" not in svg_text(a)  # no timestamp in the image
    # the exceedance curve drawn is P(X >= x) of the sorted sample, to the record's maximum
    line = a.axes[0].lines[0]
    x, y = line.get_data()
    v = np.sort(df["hs"].to_numpy())
    assert np.allclose(x, v) and np.allclose(y, 1 - np.arange(0, 500) / 500)
    assert x[-1] == df["hs"].max() and y[-1] == pytest.approx(1 / 500)


def test_cell_formatting():
    from wxops.reports.cells import cell_text, excel_value

    assert cell_text(float("nan")) == "\u2013" and cell_text(None) == "\u2013"
    assert cell_text(192741.0) == "192741" and cell_text(0.123456) == "0.1235"
    assert cell_text(pd.Timestamp("2020-01-02T03:00Z")) == "2020-01-02 03:00"
    assert cell_text({"a": 1}) == '{"a": 1}'
    assert excel_value(np.float64("nan")) is None and excel_value(np.int64(3)) == 3
    assert excel_value(pd.Timestamp("2020-01-02T03:00Z")).tzinfo is None
    from wxops.reports.cells import frame_rows

    f = pd.DataFrame(
        {"a": [0.0, 0.001, np.nan], "b": [0, 2, 0]}, index=pd.Index(["x", "y", "z"], name="hs")
    )
    assert frame_rows(f, "{:.2f}", True, zero_blank=True)[1] == [
        ["x", "", ""],
        ["y", "0.00", "2"],
        ["z", "\u2013", ""],
    ]
    assert frame_rows(f, "{:.2f}", True)[1][0] == ["x", "0.00", "0"]  # default: zeros shown


def test_operable_cells_brute_force():
    from wxops.operability.limits import LimitTable, conversion_factor
    from wxops.operability.scatter import ScatterDiagram
    from wxops.reports.sections.scatter import operable_cells

    rng = np.random.default_rng(5)
    for k in range(20):
        per = np.cumsum(rng.uniform(0.5, 2.0, 6)) + 3
        table = LimitTable(
            name="t",
            period_variable=["tz", "tp"][k % 2],
            periods_s=per,
            hs_max_m=rng.uniform(0.5, 4.0, 6),
        )
        he, te = np.arange(0, 6.5, 0.5), np.arange(2.0, 20.0, 1.0)
        diag = ScatterDiagram(
            period_variable="tp",
            hs_edges=he,
            t_edges=te,
            counts=np.zeros((1, 1, he.size - 1, te.size - 1), int),
            groups=["all"],
            by="all",
        )
        f = conversion_factor(table.period_variable, "tp")
        want = np.zeros((he.size - 1, te.size - 1), bool)
        for i in range(he.size - 1):
            for j in range(te.size - 1):
                tc, hc = (te[j] + te[j + 1]) / 2 * f, (he[i] + he[i + 1]) / 2
                inside = per[0] <= tc <= per[-1]
                want[i, j] = inside and hc < np.interp(tc, per, table.hs_max_m)
        assert np.array_equal(operable_cells(diag, table), want)


def test_svg_ids_scoped_per_figure():
    from wxops.reports.html import _scoped_svg

    svg = '<svg><defs><path id="g1"/></defs><use xlink:href="#g1"/><g clip-path="url(#c2)"/></svg>'
    out = _scoped_svg(svg, "f0-")
    assert 'id="f0-g1"' in out and 'xlink:href="#f0-g1"' in out and "url(#f0-c2)" in out


def test_keep_going_renders_past_config_problems(db, tmp_path):
    from wxops.cli import cli

    (tmp_path / "r.toml").write_text(
        '[data]\n[wind_rose]\n[scatter]\nperiod = "tz"\nlimits = ["no_such_table.csv"]\n'
        '[campaign]\nnetworks = ["missing.toml"]\n'
    )
    args = [
        "--db",
        str(db),
        "report",
        "buoy",
        "--config",
        str(tmp_path / "r.toml"),
        "--out",
        str(tmp_path / "x.html"),
    ]
    r = CliRunner().invoke(cli, args)
    assert r.exit_code == 1 and not (tmp_path / "x.html").exists()
    for part in (
        "wind_rose: unknown section",
        "scatter.limits[0]: file",
        "no_such_table.csv",
        "campaign.networks[0]: file",
    ):
        assert part in r.output, part
    r = CliRunner().invoke(cli, args + ["--keep-going"])
    assert r.exit_code == 1 and "3 section(s) failed" in r.output
    page = (tmp_path / "x.html").read_text()
    assert page.count("This section failed:") == 3
    assert "wind_rose: unknown section" in page and "no_such_table.csv" in page
    assert "Coverage per year" in page  # the data section rendered


def test_unreadable_config_named(tmp_path):
    from wxops.reports.config import load_config
    from wxops.weather.errors import ConfigError

    (tmp_path / "r.toml").write_text("[data\n")
    with pytest.raises(ConfigError, match=r"r\.toml: not valid TOML \(report config\)"):
        load_config(tmp_path / "r.toml")
    with pytest.raises(ConfigError, match="cannot read the report config"):
        load_config(tmp_path / "absent.toml")


def test_common_form_every_problem_nested_and_inf(tmp_path):
    """Issue 11: "N problems in report config FILE:", dotted paths, inf refused, a nested
    limit table's own problems indented under the option that names it."""
    from wxops.reports.config import load_config
    from wxops.weather.errors import ConfigError

    (tmp_path / "bad.csv").write_text("tz,hs_max\n5,1.0\n4,2\n6,inf\n")
    (tmp_path / "r.toml").write_text(
        'title = 3\n[scatter]\nlimits = ["bad.csv"]\n[persistence]\nthresholds_hs_m = [1.0, inf]\n'
    )
    with pytest.raises(ConfigError) as e:
        load_config(tmp_path / "r.toml")
    lines = str(e.value).splitlines()
    assert lines[0] == f"3 problems in report config {tmp_path / 'r.toml'}:"
    assert "  title: input should be a valid string (got 3)" in lines
    assert "  persistence.thresholds_hs_m[1]: must be a finite number (got inf)" in lines
    assert f"  scatter.limits[0]: 2 problems in limit table {tmp_path / 'bad.csv'}:" in lines
    assert "      line 4, hs_max: must be a finite number (got inf)" in lines
    assert any(ln.startswith("      line 3, tz: 4 does not increase") for ln in lines)


@pytest.mark.slow
def test_figure_workers_give_the_drawings_made_in_process(db, tmp_path, monkeypatch):
    """Figures drawn ahead by forked workers (queued, through files) equal the on-demand ones."""
    import glob
    import tempfile

    from wxops.reports.build import build_report
    from wxops.weather.store import Store

    cfg = {"data": {}, "summary": False}  # the fast tier: one section (the slow tier has them all)
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # the workers' folder goes here
    with Store(db, read_only=True) as store:
        ahead = build_report(store, "buoy", cfg, render=("html", "pdf"))
        r = ahead.renderer
        assert r is not None and r.enabled and r._started + len(r._queue) == 1  # one per section
        items = [f for s in ahead.sections for f in s.figures]
        assert items and all(f.renderer is r for f in items if not f.rendered)
        html_a, pdf_a = ahead.html(), ahead.pdf()
        assert all(f.renderer is None and {"png", "rgba"} <= set(f.rendered) for f in items)
        assert not glob.glob(str(tmp_path / "wxops-figures-*"))  # the folder is gone
        monkeypatch.setenv("WXOPS_REPORT_WORKERS", "0")
        serial = build_report(store, "buoy", cfg, render=("html", "pdf"))
        assert serial.renderer is None or not serial.renderer.enabled
        assert not any(f.made for s in serial.sections for f in s.figures)  # made when drawn
        assert serial.html() == html_a and serial.pdf() == pdf_a
        ahead.close(), serial.close()
