"""Bounded memory from small inputs (issue 15): peak RSS of reading / ingesting files under 10 MB.

Each case runs in a child process, so its peak RSS is its own:

1. The gzip bomb: a ~0.8 MB gzip that inflates to 300 MB. wxops refuses it after reading at most
   ``MAX_TEXT_BYTES`` + 1 bytes; the reference is what the reader did before
   (``gzip.decompress`` of the whole file, then parsing: 2.5 GB in the issue's report; here the
   decompression alone is measured).
2. The worst plain text under 10 MB for memory: 10 MB of the shortest possible lines
   (``time,hs``), ingested into a store.
3. A CSV at the line limit (``MAX_LINES``, 2 million rows, from a gzip under 10 MB), ingested
   into a store (Arrow's parser).
4. The same lines whitespace-separated (pandas' C parser, the path of NORA10 / NDBC text).

Goal: every wxops figure under 1 GB; case 3 under 700 MB (``tests/test_ingest_memory.py``
asserts 3 and 4). Run: ``python benchmarks/memory.py``.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import zlib
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]


def peak(code: str) -> tuple[float, str]:
    """Run ``code`` in a child; (peak RSS [MB], its last stdout line)."""
    full = (
        f"import sys\nsys.path.insert(0, {str(ROOT / 'tests')!r})\nfrom helpers import peak_rss_mb\n"
        + code
        + "\nprint(peak_rss_mb())\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", full], capture_output=True, text=True, timeout=900, cwd=ROOT
    )
    lines = out.stdout.strip().splitlines()
    if out.returncode != 0 or not lines:
        raise RuntimeError(out.stderr[-2000:])
    return float(lines[-1]), (lines[-2] if len(lines) > 1 else "")


def bomb(path: Path, text_mb: int = 300) -> None:
    comp = zlib.compressobj(9, zlib.DEFLATED, 31)
    chunk = b"2000-01-01T00:00,1.0\n" * 50_000
    with open(path, "wb") as f:
        f.write(comp.compress(b"time,hs\n"))
        for _ in range(text_mb * 2**20 // len(chunk)):
            f.write(comp.compress(chunk))
        f.write(comp.flush())


def short_lines(n: int) -> bytes:
    t = pd.date_range("1990-01-01", periods=n, freq="min").strftime("%Y-%m-%dT%H:%M")
    hs = np.round(np.random.default_rng(1).uniform(0.5, 3, n), 1).astype(str)
    return ("time,hs\n" + "\n".join(a + "," + b for a, b in zip(t, hs)) + "\n").encode()


INGEST = (
    "from wxops.weather.store import Store\nfrom wxops.weather.ingest import ingest_files\n"
    "from wxops.weather.errors import WxopsError\n"
    "try:\n    s = Store({db!r}); r = ingest_files(s, [{src!r}], site='m', progress=False); s.close()\n"
    "    print(f'ingested {{r[0].n_inserted}} rows')\n"
    "except WxopsError as e:\n    print('refused:', str(e)[-90:])\n"
)


def main() -> None:
    from wxops.weather.readers.text import MAX_LINES, MAX_TEXT_BYTES

    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        b = tmp / "bomb.csv.gz"
        bomb(b)
        mb, msg = peak(INGEST.format(db=str(tmp / "a.duckdb"), src=str(b)))
        ref, _ = peak(
            f"import gzip\ndata = gzip.decompress(open({str(b)!r}, 'rb').read())\nprint(len(data))"
        )
        print(
            f"1. gzip bomb {b.stat().st_size / 1e6:.2f} MB -> 300 MB of text (limit {MAX_TEXT_BYTES >> 20} MiB)"
        )
        print(f"   wxops ingest       peak {mb:7.0f} MB   {msg}")
        print(
            f"   reference          peak {ref:7.0f} MB   (gzip.decompress of the whole file, as before)"
        )
        print(f"   ratio              {ref / mb:7.1f} x less memory")

        plain = tmp / "short.csv"
        data = short_lines(10 * 2**20 // 21)
        plain.write_bytes(data[: 10 * 2**20 - 1][: data[: 10 * 2**20].rfind(b"\n") + 1])
        mb, msg = peak(INGEST.format(db=str(tmp / "b.duckdb"), src=str(plain)))
        ref, _ = peak(f"import pandas as pd\ndf = pd.read_csv({str(plain)!r})\nprint(len(df))")
        print(f"2. plain text {plain.stat().st_size / 1e6:.1f} MB of short lines")
        print(f"   wxops ingest       peak {mb:7.0f} MB   {msg}   (goal < 1024 MB)")
        print(f"   reference          peak {ref:7.0f} MB   (pandas read_csv alone)")

        text = short_lines(MAX_LINES - 1)
        for case, name, sep, goal in (
            (3, "limit.csv.gz", b",", 700),
            (4, "limit.txt.gz", b" ", 1024),
        ):
            gz = tmp / name
            comp = zlib.compressobj(9, zlib.DEFLATED, 31)
            gz.write_bytes(comp.compress(text.replace(b",", sep)) + comp.flush())
            mb, msg = peak(INGEST.format(db=str(tmp / f"{case}.duckdb"), src=str(gz)))
            what = "CSV" if sep == b"," else "whitespace-separated text"
            print(
                f"{case}. gzip {gz.stat().st_size / 1e6:.1f} MB, {what} at the line limit "
                f"({MAX_LINES:,} lines)"
            )
            print(f"   wxops ingest       peak {mb:7.0f} MB   {msg}   (goal < {goal} MB)")


if __name__ == "__main__":
    main()
