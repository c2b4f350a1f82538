"""The service cannot be turned against its host (issue 15): what it reads. Regular files only,
errors that never quote a foreign file, a file still changing waits for its settle time, a
changed file replaces its earlier version.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from service_helpers import ISSUED, NOW, forecast_file, nora10, service_setup

from wxops.service.config import load_service_config
from wxops.service.files import Candidate, redact, regular_files, settled
from wxops.service.job import run_job
from wxops.weather.store import Store

SECRET = (
    "root:$6$Zq9SECRETSALT$Wv1tThisIsAHashThatMustNeverLeakIntoAnyLog0123456789:19000:0:99999:7:::\n"
    "daemon:*:19000:0:99999:7:::\nwxops-api-token=sk_live_ABCDEF123456\n"
)


def test_glob_takes_regular_files_only(tmp_path, real_data):
    h = nora10(real_data)
    cfg = service_setup(tmp_path, real_data, planned=ISSUED + pd.Timedelta(hours=12))
    real = forecast_file(h, "1979-12-15T12:00Z", ISSUED, tmp_path / "elsewhere.csv")
    (tmp_path / "incoming" / "link.csv").symlink_to(real)
    os.mkfifo(tmp_path / "incoming" / "fifo.csv")  # opening it would block the job for ever
    files, skipped = regular_files(str(tmp_path / "incoming" / "*.csv"))
    assert files == [] and sorted(p.name for p in skipped) == ["fifo.csv", "link.csv"]
    r = run_job(load_service_config(cfg), "nightly", db=tmp_path / "w.duckdb", now=NOW)
    assert r.status == "ok" and r.files == []
    assert r.decisions[0]["reason"].startswith(
        "cannot decide"
    )  # nothing was ingested through the link


def test_errors_never_quote_a_foreign_file(tmp_path, real_data, caplog):
    """A glob matching files that are not forecasts: each is named, with a reason, never quoted."""
    cfg = service_setup(tmp_path, real_data, planned=ISSUED)
    cfg.write_text(cfg.read_text().replace('glob = "incoming/*.csv"', 'glob = "incoming/*"'))
    (tmp_path / "incoming" / "shadow").write_text(SECRET)
    (tmp_path / "incoming" / "shadow.csv").write_text("time,hs\n" + SECRET)
    (tmp_path / "incoming" / "bad.nc").write_bytes(b"\x89HDF\r\n" + SECRET.encode())
    db = tmp_path / "w.duckdb"
    with caplog.at_level("INFO"):
        r = run_job(load_service_config(cfg), "nightly", db=db, now=NOW)
    assert r.status == "ok" and {f["status"] for f in r.files} == {"failed"} and len(r.files) == 3
    with Store(db, read_only=True) as s:
        stored = json.dumps(
            s.con.execute("SELECT * FROM runs").fetchall(), default=str
        ) + json.dumps(s.con.execute("SELECT * FROM ingested_files").fetchall(), default=str)
    for text in (stored, caplog.text, json.dumps(r.files)):
        for piece in (
            "SECRETSALT",
            "Wv1tThisIsAHash",
            "sk_live",
            "ABCDEF123456",
            "19000:0:99999",
            "daemon",
        ):
            assert piece not in text, (piece, text[:2000])
    assert all(Path(f["file"]).name in f["error"] for f in r.files)  # named, with a reason


@pytest.mark.slow  # reads all of /etc (10-20 s); tests/test_content_echo.py is the fast check
def test_etc_glob_stores_no_line_of_a_system_file(tmp_path, real_data):
    """The issue's case: ingest.glob = "/etc/*" (whatever /etc holds here), history holds no line of it."""
    cfg = service_setup(tmp_path, real_data, planned=ISSUED)
    cfg.write_text(cfg.read_text().replace('glob = "incoming/*.csv"', 'glob = "/etc/*"'))
    db = tmp_path / "w.duckdb"
    r = run_job(load_service_config(cfg), "nightly", db=db, now=NOW)
    assert r.status == "ok"
    with Store(db, read_only=True) as s:
        stored = json.dumps(
            s.con.execute("SELECT * FROM runs").fetchall(), default=str
        ) + json.dumps(
            s.con.execute("SELECT path, error FROM ingested_files").fetchall(), default=str
        )
    for f in r.files:
        try:
            lines = Path(f["file"]).read_text(errors="replace").splitlines()
        except OSError:
            continue
        for line in lines[:200]:
            line = line.strip()
            if len(line) >= 12 and not line.startswith("#"):
                assert line not in stored, (f["file"], line)


def test_redact_keeps_the_name_and_the_reason():
    import tempfile

    with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
        f.write("date;wave\n2020-01-01;1.5\n")
    p = Path(f.name)
    try:
        msg = redact(f"{p}: line 2: field 'date;wave' is not a time: '2020-01-01;1.5'", p)
        assert msg.startswith(f"{p}: line 2: field") and "is not a time" in msg
        assert "2020-01-01" not in msg and "wave" not in msg
        assert (
            redact("no data rows (header 'date;wave;x' only)", p)
            == "no data rows (header '[...]' only)"
        )
        assert len(redact("x" * 5000, p)) <= 500 and "\n" not in redact("a\nb", p)
    finally:
        p.unlink()


@settings(max_examples=40, deadline=None)
@given(
    lines=st.lists(
        st.text(
            alphabet=st.characters(min_codepoint=33, max_codepoint=126), min_size=3, max_size=40
        ),
        min_size=1,
        max_size=5,
    ),
    picks=st.lists(st.integers(0, 4), min_size=1, max_size=4),
)
def test_redact_leaves_no_piece_of_the_file_under_hypothesis(tmp_path_factory, lines, picks):
    """Whatever the file holds and however a message quotes it, no word of 3+ characters survives."""
    p = tmp_path_factory.mktemp("r") / "f.txt"
    p.write_text("\n".join(lines))
    quoted = [lines[i % len(lines)] for i in picks]
    msg = f"{p}: line 3: " + "; ".join(f"field {q!r} is not a number" for q in quoted)
    out = redact(msg, p)
    assert out.startswith(f"{p}: line 3: ")
    import re as _re

    for word in _re.findall(r"[^\s'\"`:,;=()\[\]{}<>|]{3,}", out[len(str(p)) :]):
        assert word.encode() not in p.read_bytes() or word in ("[...]", "..."), (word, out)


@pytest.mark.slow
def test_a_file_still_changing_waits_for_its_settle_time(tmp_path, real_data):
    h = nora10(real_data)
    cfg = service_setup(tmp_path, real_data, planned=ISSUED + pd.Timedelta(hours=12), settle_s=30)
    f = forecast_file(h, "1979-12-15T12:00Z", ISSUED, tmp_path / "incoming" / "a.csv")
    config, db = load_service_config(cfg), tmp_path / "w.duckdb"
    assert config.job("nightly").settle_s == 30
    r = run_job(config, "nightly", db=db, now=NOW)
    assert r.status == "ok" and r.files == []  # written just now: not yet
    old = time.time() - 31
    os.utime(f, (old, old))
    r = run_job(config, "nightly", db=db, now=NOW)
    assert [x["status"] for x in r.files] == ["ingested"]
    st = os.lstat(f)
    c = Candidate(f, st.st_size, st.st_mtime_ns)
    assert settled(c, 30) and not settled(c, 30, now_s=old + 29)
    with open(f, "a") as fh:  # appended to after the listing: not stable, whatever its age
        fh.write("\n")
    assert not settled(c, 0)


@pytest.mark.slow
def test_a_file_that_changes_after_ingest_replaces_its_earlier_version(tmp_path, real_data):
    """The truncated-then-complete forecast: re-ingested as a replacement, both versions in provenance."""
    h = nora10(real_data)
    cfg = service_setup(tmp_path, real_data, planned=ISSUED + pd.Timedelta(hours=12))
    f = forecast_file(h, "1979-12-15T12:00Z", ISSUED, tmp_path / "incoming" / "a.csv")
    full = f.read_text().splitlines(keepends=True)
    cut = full[:12]
    cut[-1] = (
        cut[-1].rsplit(",", 2)[0] + ",9.9,9.9\n"
    )  # the half-written last row, differing values
    f.write_text("".join(cut))
    config, db = load_service_config(cfg), tmp_path / "w.duckdb"
    r1 = run_job(config, "nightly", db=db, now=NOW)
    assert [x["status"] for x in r1.files] == ["ingested"]
    f.write_text("".join(full))  # the writer finishes: the same file, now complete
    r2 = run_job(config, "nightly", db=db, now=NOW)
    assert r2.status == "ok" and [x["status"] for x in r2.files] == ["replaced"], r2.files
    with Store(db, read_only=True) as s:
        n = s.one("SELECT count(*) FROM samples")[0]
        srcs = s.con.execute(
            "SELECT file_path, sha256 FROM sources ORDER BY ingested_at"
        ).fetchall()
        files = s.con.execute(
            "SELECT status, error FROM ingested_files ORDER BY ingested_at"
        ).fetchall()
        notes = s.one("SELECT notes FROM runs ORDER BY run_id DESC LIMIT 1")[0]
    assert n == len(full) - 1  # every row of the complete file
    assert len(srcs) == 2 and srcs[0][0] == srcs[1][0] == str(f) and srcs[0][1] != srcs[1][1]
    assert [x[0] for x in files] == ["ingested", "replaced"] and srcs[0][1][:12] in files[1][1]
    assert "replaces the earlier version" in notes
    fc = r2.decisions[0]
    assert (
        fc["decision"] == "NO-GO" and fc["earliest_go"] == "2030-01-11T03:00:00Z"
    )  # the complete forecast
    r3 = run_job(config, "nightly", db=db, now=NOW)
    assert r3.files == []  # and then nothing more to do
