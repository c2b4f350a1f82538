"""The service picks up GRIB2 ensembles and NDBC realtime (NRT) files, decides on the ensemble with the
NRT check, and writes the per-service index page (checked in headless Chromium when installed)."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from forecast_samples import write_grib

from wxops.weather.readers import read_file

REPO = Path(__file__).resolve().parents[1]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
SITE = (43.525, -70.141)  # NDBC 44007
ISSUED = pd.Timestamp("2026-12-14T12:00Z")
NOW = pd.Timestamp("2026-12-14T18:00Z")


def _nrt_file(path: Path) -> Path:
    """Real NDBC 46097 realtime2 rows (newest first, bundled), re-stamped so the newest is 17:00Z on the
    decision day."""
    lines = (REPO / "data" / "ndbc46097_realtime_head.txt").read_text().splitlines()
    head, rows = lines[:2], [ln for ln in lines[2:] if ln.split()[8] != "MM"][:12]
    t0 = pd.Timestamp(
        " ".join(rows[0].split()[:5]).replace(" ", "-", 2).replace(" ", "T", 1).replace(" ", ":")
    )
    shift = pd.Timestamp("2026-12-14T17:00") - t0
    out = []
    for ln in rows:
        f = ln.split()
        t = pd.Timestamp(f"{f[0]}-{f[1]}-{f[2]}T{f[3]}:{f[4]}") + shift
        out.append(f"{t:%Y %m %d %H %M} " + " ".join(f[5:]))
    path.write_text("\n".join(head + out) + "\n")
    return path


def _setup(tmp: Path) -> Path:
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    (tmp / "incoming" / "nrt").mkdir(parents=True)
    (tmp / "ops").mkdir()
    [r] = read_file(REPO / "data" / "ndbc44007_A.txt.gz")
    hs = r.frame["hs"]["2005-01-10":"2005-01-14"].asfreq("1h").interpolate(limit=3)
    leads = np.arange(0, 49, 3)
    real = hs.reindex(
        pd.Timestamp("2005-01-11T12:00Z") + pd.to_timedelta(leads, unit="h")
    ).to_numpy()
    vals = (real[None, :] * (0.8 + 0.1 * np.arange(5))[:, None])[
        None
    ]  # 5 members: 0.8 .. 1.2 x the real Hs
    write_grib(
        tmp / "incoming" / "ens.grib2",
        vals,
        issues=pd.DatetimeIndex([ISSUED]),
        leads_h=leads,
        site=SITE,
        members=5,
        what="NDBC 44007 Hs of 2005-01-11, re-stamped",
    )
    _nrt_file(tmp / "incoming" / "nrt" / "46097.txt")
    csv = tmp / "site.csv"
    pd.DataFrame({"time": ["2005-01-01T00:00Z"], "hs": [1.0]}).to_csv(csv, index=False)
    with Store(tmp / "w.duckdb") as st:
        ingest_files(st, [csv], site="maine", kind="measured", lat=SITE[0], lon=SITE[1])
    (tmp / "ops" / "lift.toml").write_text(
        'name = "spool lift"\nt_pop_h = 6\np_accept = 0.2\nstart_at = "06:00"\n'
        "[limits.hs]\nop_lim = 2.5\nalpha = 0.8\n[nrt]\nmargin = { hs = 0.3 }\n"
    )
    (tmp / "ops" / "tow.toml").write_text(
        'name = "tow"\nt_pop_h = 12\nrule = "ensemble"\np_accept = 0.5\nstart_at = "06:00"\n'
        "[limits.hs]\nop_lim = 3.0\nalpha = 0.8\n"
    )
    cfg = tmp / "service.toml"
    cfg.write_text(
        '[[job]]\nname = "nightly"\ncron = "0 18 * * *"\nsite = "maine"\n'
        'ingest = [{ glob = "incoming/*.grib2", kind = "forecast", dataset = "ens" },\n'
        '          { glob = "incoming/nrt/*.txt", kind = "nrt", dataset = "46097" }]\n'
        'operations = ["ops/lift.toml", "ops/tow.toml"]\noutput_dir = "out"\n'
        "settle_s = 0\n"
    )  # files written just now are complete
    return cfg


# the whole service on a GRIB ensemble and a near-real-time buoy (about 10 s): the slow tier
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    from wxops.service.config import load_service_config
    from wxops.service.job import run_job

    tmp = tmp_path_factory.mktemp("svc")
    cfg = load_service_config(_setup(tmp))
    first = run_job(cfg, "nightly", db=tmp / "w.duckdb", now=NOW - pd.Timedelta(days=1, hours=-1))
    res = run_job(cfg, "nightly", db=tmp / "w.duckdb", now=NOW)
    return tmp, first, res


def test_service_ingests_grib_ensemble_and_nrt_then_decides(ran):
    tmp, first, res = ran
    assert res.status == "ok", res.error
    kinds = {Path(f["file"]).name: f["status"] for f in first.files}
    assert kinds == {"ens.grib2": "ingested", "46097.txt": "ingested"}
    d = json.loads((tmp / "out" / "spool_lift.json").read_text())
    assert (
        d["members"] == 5 and d["rule"] == "both" and d["planned_start"] == "2026-12-15T06:00:00Z"
    )
    assert d["p_exceed"] is not None and d["issued"] == "2026-12-14T12:00:00Z"
    [row] = d["nrt"]
    assert row["parameter"] == "hs" and row["time"] == "2026-12-14T17:00:00Z"
    assert row["disagree"] == (abs(row["difference"]) > 0.3)
    if row["disagree"]:
        assert any("disagree" in f or "underestimates" in f for f in d["flags"])


def test_index_page_lists_operations_and_recent_decisions(ran):
    tmp, _, res = ran
    page = (tmp / "out" / "index.html").read_text()
    assert str(tmp / "out" / "index.html") in res.outputs
    assert page.count('<a href="spool_lift.html">') == 1 and '<a href="tow.html">' in page
    hist = page.split('id="history"')[1]
    assert hist.count("<tr>") == 1 + 4  # header + two runs x two operations (both within 14 days)
    assert "<script" not in page


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (the CI image installs it)")
def test_index_page_in_headless_chromium(ran, tmp_path):
    tmp, _, _ = ran
    cmd = [
        CHROMIUM,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        "--disable-background-networking",
        f"--user-data-dir={tmp_path / 'profile'}",
        "--host-resolver-rules=MAP * ~NOTFOUND",
        "--enable-logging=stderr",
        "--v=0",
        "--dump-dom",
        (tmp / "out" / "index.html").as_uri(),
    ]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=90, check=False)
    assert p.returncode == 0, p.stderr[-2000:]
    dom = p.stdout
    assert 'id="latest"' in dom and "spool lift" in dom and "tow" in dom
    assert ":CONSOLE" not in p.stderr
