"""Peak memory of ingesting a text input at the line limit (``MAX_LINES``) into a store.

Each ingest runs in a child process that reports its own peak resident memory (``VmHWM``, see
``helpers.peak_rss_mb``), so the figure is the ingest's, not the pytest worker's. The bounds are
the measured peaks (``benchmarks/memory.py``) with ~200 MB of margin for other allocators.
"""

from __future__ import annotations

import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest

from wxops.weather.readers.text import MAX_LINES

pytestmark = pytest.mark.slow

TESTS = Path(__file__).resolve().parent

#: peak of a CSV at the line limit (Arrow parser): ~500 MB measured
CSV_BOUND_MB = 700
#: peak of whitespace-separated text at the line limit (pandas' C parser): ~620 MB measured
WHITESPACE_BOUND_MB = 850


def _limit_text(sep: str) -> bytes:
    """A header and ``MAX_LINES - 1`` of the shortest data lines: ``MAX_LINES`` lines in all.

    Lines ``1990-01-01T00:00,1.7`` (one-minute steps, hs 0.5-3.0 m), built as one byte array
    (21 bytes a line) rather than formatted line by line (seconds, not tens of seconds).
    """
    n = MAX_LINES - 1
    times = np.datetime64("1990-01-01T00:00") + np.arange(n).astype("timedelta64[m]")
    hs = np.round(np.random.default_rng(1).uniform(0.5, 3, n), 1).astype("S3")
    lines = np.empty((n, 21), dtype=np.uint8)
    lines[:, :16] = (
        np.datetime_as_string(times, unit="m").astype("S16").view(np.uint8).reshape(n, 16)
    )
    lines[:, 16] = ord(sep)
    lines[:, 17:20] = hs.view(np.uint8).reshape(n, 3)
    lines[:, 20] = ord("\n")
    return f"time{sep}hs\n".encode() + lines.tobytes()


def _gzip(path: Path, text: bytes) -> Path:
    comp = zlib.compressobj(1, zlib.DEFLATED, 31)
    path.write_bytes(comp.compress(text) + comp.flush())
    return path


def _ingest_peak(src: Path, db: Path) -> tuple[int, float]:
    """(rows inserted, the child's own peak RSS [MB]) of ingesting ``src`` into a new store."""
    code = (
        f"import sys\nsys.path.insert(0, {str(TESTS)!r})\nfrom helpers import peak_rss_mb\n"
        "from wxops.weather.store import Store\nfrom wxops.weather.ingest import ingest_files\n"
        f"s = Store({str(db)!r})\n"
        f"r = ingest_files(s, [{str(src)!r}], site='m', progress=False)\n"
        "n = s.one('SELECT count(*) FROM samples')[0]\ns.close()\n"
        "print(r[0].n_inserted, n)\nprint(peak_rss_mb())"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    counts, peak = out.stdout.split("\n")[:2]
    inserted, stored = (int(x) for x in counts.split())
    assert inserted == stored
    return inserted, float(peak)


def test_csv_at_the_line_limit_ingests_under_700_MB(tmp_path):
    src = _gzip(tmp_path / "limit.csv.gz", _limit_text(","))
    assert src.stat().st_size < 10 * 2**20  # a small file
    rows, peak = _ingest_peak(src, tmp_path / "a.duckdb")
    assert rows == MAX_LINES - 1
    assert peak < CSV_BOUND_MB, f"peak {peak:.0f} MB"


def test_whitespace_text_at_the_line_limit_ingests_under_850_MB(tmp_path):
    src = _gzip(tmp_path / "limit.txt.gz", _limit_text(" "))
    rows, peak = _ingest_peak(src, tmp_path / "b.duckdb")
    assert rows == MAX_LINES - 1
    assert peak < WHITESPACE_BOUND_MB, f"peak {peak:.0f} MB"
