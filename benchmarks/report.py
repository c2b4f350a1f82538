"""Report benchmark (issues 7, 16): the full demo report on 40 years hourly, HTML + PDF + Excel
in under 15 s.

The record: the bundled NORA10 hindcast (22 years, 3-hourly) interpolated to
hourly and extended to 40 years (1958-1997, 350,640 steps) by repeating its
first 18 years, with hs, tp, wind_speed, wave_dir; two hindcast-as-forecast
issues for the go/no-go section. Every section of data/examples/report.toml
is built, then rendered to HTML, PDF and the Excel workbook as ``wxops report`` does
it (figures drawn once, in forked workers while the next sections build, and shared by
the HTML's PNGs and the PDF, :mod:`wxops.reports.render`); the figures are printed per
stage, with the total against the 15 s goal. In the same run, with the ratios: the
report with inline SVG figures (``--html-figures svg``, the form before: every figure
drawn twice), and the serial way (every figure drawn by the writer that needs it,
``WXOPS_REPORT_WORKERS=0``).

Reference: the two pieces of computation the report does itself (coverage per
year and the operable-cell shading of the scatter table) against plain loops
over time steps / cells, on the same data, with the ratio.

Run: ``python benchmarks/report.py`` (about 1-2 minutes including the set-up).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]

from wxops.bundled import BUNDLED
from wxops.reports.build import build_report
from wxops.reports.config import load_config
from wxops.reports.plots.data import coverage_table
from wxops.reports.sections.scatter import operable_cells
from wxops.weather.hindcast_forecast import hindcast_as_forecast
from wxops.weather.ingest import ingest_files
from wxops.weather.store import Store

GOAL_S = 15.0


def forty_years_hourly(store: Store, tmp: Path) -> pd.DataFrame:
    nora = next(b for b in BUNDLED if b.site == "nora10")
    ingest_files(
        store, nora.paths(), site="src", kind="hindcast", mapping=nora.mapping, progress=False
    )
    src = store.series("src", variables=["hs", "tp", "wind_speed", "wave_dir"])
    hourly = src.resample("1h").interpolate("linear")
    extra = hourly.loc[:"1975-12-31 23:00"].copy()
    extra.index = extra.index + (hourly.index[-1] + pd.Timedelta(hours=1) - extra.index[0])
    rec = pd.concat([hourly, extra])
    rec = rec.loc[:"1997-12-31 23:00"]
    rec.index.name = "time"
    rec.reset_index().to_csv(tmp / "forty.csv", index=False, float_format="%.3f")
    ingest_files(store, [tmp / "forty.csv"], site="nora10", kind="hindcast", progress=False)
    fc = hindcast_as_forecast(
        store.series("nora10"),
        ["1979-12-15T06:00Z", "1979-12-15T12:00Z"],
        horizon_h=72,
        variables=["hs", "tp", "wind_speed"],
    )
    fc.drop(columns=["source", "lead_h"], errors="ignore").to_csv(tmp / "fc.csv", index=False)
    ingest_files(store, [tmp / "fc.csv"], site="nora10", kind="forecast", progress=False)
    return store.series("nora10")


def coverage_loop(frame: pd.DataFrame) -> dict[int, float]:
    """Plain-loop reference of the coverage per year [%]."""
    vals = frame.to_numpy()
    years = frame.index.year
    tot: dict[int, int] = {}
    ok: dict[int, int] = {}
    for i in range(len(vals)):
        y = years[i]
        tot[y] = tot.get(y, 0) + 1
        good = True
        for v in vals[i]:
            if np.isnan(v):
                good = False
                break
        ok[y] = ok.get(y, 0) + good
    return {y: 100.0 * ok[y] / tot[y] for y in tot}


def cells_loop(diag, table) -> np.ndarray:
    """Plain-loop reference of the operable cells (centre convention)."""
    from wxops.operability.limits import conversion_factor

    f = conversion_factor(table.period_variable, diag.period_variable)
    he, te = diag.hs_edges, diag.t_edges
    out = np.zeros((he.size - 1, te.size - 1), bool)
    for i in range(he.size - 1):
        for j in range(te.size - 1):
            tc, hc = 0.5 * (te[j] + te[j + 1]), 0.5 * (he[i] + he[i + 1])
            h = table.hs_max_by_period(np.array([tc * f]))
            h = np.nan_to_num(h, nan=-np.inf).min()
            out[i, j] = hc < h
    return out


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        t0 = time.perf_counter()
        store = Store(tmp / "bench.duckdb")
        series = forty_years_hourly(store, tmp)
        print(
            f"set-up: {len(series)} hourly steps ({series.index[0]:%Y} to {series.index[-1]:%Y}), "
            f"{time.perf_counter() - t0:.1f} s (not timed)"
        )
        cfg = load_config(ROOT / "data" / "examples" / "report.toml")

        def cpu() -> tuple[float, float]:
            import resource

            me = resource.getrusage(resource.RUSAGE_SELF)
            kids = resource.getrusage(resource.RUSAGE_CHILDREN)
            return me.ru_utime + me.ru_stime, kids.ru_utime + kids.ru_stime

        def make(
            render: tuple[str, ...], html_figures: str = "png"
        ) -> tuple[dict[str, float], object, int]:
            times: dict[str, float] = {}
            c0 = cpu()
            t = time.perf_counter()
            rep = build_report(
                store,
                "nora10",
                cfg,
                render=render,
                html_figures=html_figures,
                on_section=lambda n, s: times.__setitem__(n, s),
            )
            times["build"] = time.perf_counter() - t
            t = time.perf_counter()
            n_html = len(rep.html())
            times["html"] = time.perf_counter() - t
            t = time.perf_counter()
            n_pdf = len(rep.pdf())
            times["pdf"] = time.perf_counter() - t
            t = time.perf_counter()
            n_xlsx = len(rep.excel())
            times["excel"] = time.perf_counter() - t
            times["total"] = times["build"] + times["html"] + times["pdf"] + times["excel"]
            c1 = cpu()
            # CPU seconds: the parent's and its workers' (wall time depends on the machine's load)
            times["cpu_self"], times["cpu_workers"] = c1[0] - c0[0], c1[1] - c0[1]
            times["sizes"] = (n_html, n_pdf, n_xlsx)
            return times, rep, sum(len(s.figures) for s in rep.sections)

        # warm-up, not timed: imports, font caches and the first layouts on two years of the
        # record, so that neither timed run pays for them
        from wxops.reports.config import parse_config
        from wxops.weather.tomlfile import read_toml

        path = ROOT / "data" / "examples" / "report.toml"
        warm = parse_config(
            read_toml(path, "report config") | {"start": "1990-01-01", "end": "1991-12-31"},
            source=path,
        )
        w = build_report(store, "nora10", warm, render=("html", "pdf"))
        w.html(), w.pdf(), w.excel()
        w.close()

        times, rep, n_fig = make(("html", "pdf"))
        for n in [s.key for s in rep.sections if s.key in times]:
            print(f"  section {n:<12} {times[n]:6.2f} s (figures drawn meanwhile)")
        n_html, n_pdf, n_xlsx = times["sizes"]
        print(f"build (load series + all sections): {times['build']:6.2f} s")
        print(f"HTML  {times['html']:6.2f} s ({n_html / 1e6:.1f} MB, waits for the last figures)")
        print(f"PDF   {times['pdf']:6.2f} s ({n_pdf / 1e6:.1f} MB)")
        print(f"Excel {times['excel']:6.2f} s ({n_xlsx / 1e3:.0f} kB, {len(rep.tables())} tables)")
        total = times["total"]
        print(
            f"TOTAL {total:6.2f} s for {len(rep.sections)} sections, {n_fig} figures "
            f"(goal < {GOAL_S:.0f} s: {'PASS' if total < GOAL_S else 'FAIL'})"
        )
        print(
            f"CPU   {times['cpu_self']:6.2f} s in this process + {times['cpu_workers']:.2f} s in the "
            f"figure workers (load average now {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)"
        )
        failed = rep.failed()
        if failed:
            print("FAILED sections:", [(s.key, s.error) for s in failed])
        html_a = rep.html()
        rep.close()

        svg, rep_svg, _ = make(("html", "pdf"), html_figures="svg")
        rep_svg.close()
        print(
            f"with --html-figures svg (inline vector figures, the form before this change: each "
            f"figure drawn twice): build {svg['build']:.2f} s, HTML {svg['html']:.2f} s "
            f"({svg['sizes'][0] / 1e6:.1f} MB), PDF {svg['pdf']:.2f} s, TOTAL {svg['total']:.2f} s "
            f"(CPU {svg['cpu_self'] + svg['cpu_workers']:.2f} s); ratio {svg['total'] / total:.2f}x"
        )

        os.environ["WXOPS_REPORT_WORKERS"] = "0"
        try:
            ref, rep0, _ = make(())
        finally:
            del os.environ["WXOPS_REPORT_WORKERS"]
        assert rep0.html() == html_a  # the same page, drawn either way
        print(
            f"serial reference (figures drawn by each writer): build {ref['build']:.2f} s, "
            f"HTML {ref['html']:.2f} s, PDF {ref['pdf']:.2f} s, Excel {ref['excel']:.2f} s, "
            f"TOTAL {ref['total']:.2f} s (CPU {ref['cpu_self']:.2f} s); ratio {ref['total'] / total:.2f}x "
            "(same HTML)"
        )
        rep0.close()

        # the user's view: the whole `wxops report` process (imports, store, report, files)
        store.close()
        out = tmp / "cli"
        out.mkdir()
        cmd = [
            shutil.which("wxops") or "wxops",
            "--db",
            str(tmp / "bench.duckdb"),
            "report",
            "nora10",
            "--config",
            str(ROOT / "data" / "examples" / "report.toml"),
            "--out",
            str(out / "r.html"),
            "--out",
            str(out / "r.pdf"),
            "--tables",
            str(out / "r.xlsx"),
        ]
        t = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        t_cli = time.perf_counter() - t
        assert proc.returncode == 0, proc.stderr[-2000:]
        print(
            f"whole process `wxops report ... --out r.html --out r.pdf --tables r.xlsx`: "
            f"{t_cli:.2f} s wall (goal < {GOAL_S:.0f} s: {'PASS' if t_cli < GOAL_S else 'FAIL'}; "
            f"imports and the store's opening included)"
        )
        store = Store(tmp / "bench.duckdb", read_only=True)

        # reference: the report's own computations against plain loops
        t = time.perf_counter()
        cov = coverage_table(series)
        t_v = time.perf_counter() - t
        t = time.perf_counter()
        ref = coverage_loop(series)
        t_l = time.perf_counter() - t
        assert np.allclose([ref[y] for y in cov.index], cov["coverage_pct"])
        print(
            f"coverage per year: vectorised {t_v * 1e3:.1f} ms, plain loop {t_l * 1e3:.0f} ms, "
            f"ratio {t_l / t_v:.0f}x (same values)"
        )
        from wxops.operability.scatter import scatter_diagram

        diag = scatter_diagram(series, period="tp")
        table = cfg.loaded[str(cfg.section("scatter")["limits"][0])]
        t = time.perf_counter()
        a = operable_cells(diag, table)
        t_v = time.perf_counter() - t
        t = time.perf_counter()
        b = cells_loop(diag, table)
        t_l = time.perf_counter() - t
        assert np.array_equal(a, b)
        print(
            f"operable cells ({a.size}): vectorised {t_v * 1e3:.2f} ms, plain loop "
            f"{t_l * 1e3:.1f} ms, ratio {t_l / t_v:.0f}x (same cells)"
        )
        store.close()


if __name__ == "__main__":
    main()
