"""The bad-input corpus of ``tests/test_bad_inputs.py``: its cases, and those of the text readers.

A case is one ``wxops ingest`` of a bad file (a mutated excerpt of a real file in ``tests/data/``,
a static file of ``tests/data/bad/`` or bytes written here) or of a good file with a bad option,
and the pattern its one error line must match. The NetCDF cases are in
``tests/bad_inputs_netcdf.py``; the excerpts below are also the bases of the reader fuzzing
(``tests/test_fuzz_readers.py``).
"""

from __future__ import annotations

import gzip
import re
from dataclasses import dataclass, field
from pathlib import Path

DATA = Path(__file__).parent / "data"
BAD = DATA / "bad"
CSV = (
    DATA / "ndbc44007_A_head.txt"
).read_bytes()  # NDBC 44007 (OMAE set A): '; ', CRLF, YYYY-MM-DD-HH
NORA = (DATA / "nora10_head.txt").read_bytes()  # NORA10: fixed width, split date columns
NDBC = (DATA / "ndbc46097_head.txt").read_bytes()  # NDBC 46097 stdmet, two header lines
NC = (DATA / "era_interim_excerpt.nc").read_bytes()  # ERA-Interim grid excerpt, NetCDF-3
SECRET = "s3cr3tZ"  # planted in bad fields: must never be echoed
HS_COL = r"'significant wave height \(m\)'"


@dataclass
class Case:
    id: str
    name: str  # file name
    data: bytes | None  # file content (None: the file is not created)
    pattern: str  # regex the one error line must match (after "error: ")
    args: list[str] = field(default_factory=list)


def lines_of(data: bytes, eol: bytes) -> list[bytes]:
    return data[: -len(eol)].split(eol)


def join(lines: list[bytes], eol: bytes) -> bytes:
    return eol.join(lines) + eol


def replace_field(line: bytes, i: int, value: bytes, sep: bytes | None) -> bytes:
    parts = line.split(sep) if sep else line.split()
    parts[i] = value
    return (sep or b"  ").join(parts)


def csv_cases() -> list[Case]:
    eol = b"\r\n"
    lines = lines_of(CSV, eol)
    n = len(lines)  # header + 300 data lines: the last is file line n
    out = []
    # a bad number anywhere: the line and the column are named, the value is not
    for line in (2, 3, 50, 151, 299):
        for k, token in enumerate([SECRET, "1.2.3", "0x1F", "1e", "--5", "5m", "one", "1 2"]):
            ls = list(lines)
            ls[line - 1] = replace_field(ls[line - 1], 1, b" " + token.encode(), b";")
            out.append(
                Case(
                    f"csv-number-{line}-{k}",
                    "a.txt",
                    join(ls, eol),
                    rf"line {line}: column {HS_COL}: not a number",
                )
            )
    # a line with a field too many or too few
    for line in (3, 60, 200):
        for k, (change, count) in enumerate(
            ((lambda s: s + b"; 7", 4), (lambda s: s.rsplit(b";", 1)[0], 2))
        ):
            ls = list(lines)
            ls[line - 1] = change(ls[line - 1])
            out.append(
                Case(
                    f"csv-fields-{line}-{k}",
                    "a.txt",
                    join(ls, eol),
                    rf"line {line}: {count} fields, the header has 3",
                )
            )
    # a file cut inside its last line, without a line end: refused, whatever the cut
    for cut in range(0, 20):
        data = CSV[: len(CSV) - 2 - cut] + (b"\r" if cut % 3 == 0 else b"")
        out.append(
            Case(f"csv-cut-{cut}", "a.txt", data, rf"line {n}: the last line has no line end")
        )
    # cut, then a line end: fewer fields than the header
    last = lines[-1]
    for k, keep in enumerate((last.split(b";")[0], b";".join(last.split(b";")[:2]), last[:8])):
        out.append(
            Case(
                f"csv-short-last-{k}",
                "a.txt",
                join(lines[:-1] + [keep], eol),
                rf"line {n}: truncated last line",
            )
        )
    # times: not a date, out of range (no rollover), outside what the store holds, empty
    for line in (3, 100):
        for k, (t, pat) in enumerate(
            [
                ("1996-13-01-00", "cannot parse the time"),
                ("1996-02-30-00", "cannot parse the time"),
                ("1996-01-01-25", "cannot parse the time"),
                ("3000-01-01-00", "year 3000 outside what the store holds"),
                ("1500-01-01-00", "year 1500 outside what the store holds"),
                ("yesterday", "cannot parse the time"),
                (SECRET, "cannot parse the time"),
            ]
        ):
            ls = list(lines)
            ls[line - 1] = replace_field(ls[line - 1], 0, t.encode(), b";")
            out.append(
                Case(
                    f"csv-time-{line}-{k}",
                    "a.txt",
                    join(ls, eol),
                    rf"line {line}: column 'time \(YYYY-MM-DD-HH\)': {pat}",
                )
            )
    # repeated times: different values refused; sub-second times that collide at 1 s refused
    ls = list(lines)
    ls[10] = replace_field(ls[9], 1, b" 9.99", b";")
    out.append(
        Case(
            "csv-duplicate-time",
            "a.txt",
            join(ls, eol),
            r"duplicate times with different values at 1996-01-01T\d\d:00",
        )
    )
    sub = b"time,hs\n2000-01-01T00:00:00.2,1\n2000-01-01T00:00:00.4,2\n2000-01-01T00:00:01,3\n"
    out.append(Case("csv-subsecond", "s.csv", sub, r"distinct times fall on the same second"))
    # units that are not what they look like
    for k, unit in enumerate([b"m m", b"furlongs", b"kg", b"mm mm"]):
        data = CSV.replace(
            b"significant wave height (m)", b"significant wave height (" + unit + b")", 1
        )
        out.append(
            Case(
                f"csv-units-{k}",
                "a.txt",
                data,
                rf"cannot convert units '{re.escape(unit.decode())}' to 'm' for hs",
            )
        )
    return out


def nora_cases() -> list[Case]:
    eol = b"\n"
    lines = lines_of(NORA, eol)
    out = []
    parts = [
        (0, "YEAR", "year", 3000, "1678-2261"),
        (0, "YEAR", "year", 1500, "1678-2261"),
        (1, "M", "month", 13, "1-12"),
        (1, "M", "month", 0, "1-12"),
        (2, "D", "day", 32, "1-31"),
        (2, "D", "day", 0, "1-31"),
        (3, "H", "hour", 25, "0-23"),
        (3, "H", "hour", -1, "0-23"),
        (3, "H", "hour", 1000000, "0-23"),
    ]
    for line in (5, 6, 120):
        for _k, (i, col, what, v, rng) in enumerate(parts):
            ls = list(lines)
            ls[line - 1] = replace_field(ls[line - 1], i, str(v).encode(), None)
            pat = rf"line {line}: column '{col}': {what} {v} out of range \({rng}\)"
            out.append(Case(f"nora-{what}-{v}-{line}", "n.txt", join(ls, eol), pat))
    ls = list(lines)
    ls[40] = replace_field(replace_field(ls[40], 1, b"2", None), 2, b"30", None)
    out.append(
        Case(
            "nora-feb-30",
            "n.txt",
            join(ls, eol),
            r"line 41: invalid date/time \(YEAR=1958 M=2 D=30 H=\d+\)",
        )
    )
    ls = list(lines)
    ls[1] = b" LATITUDE: 1000.0, LONGITUDE:   5.0"
    out.append(
        Case("nora-latitude", "n.txt", join(ls, eol), r"latitude 1000 out of range \(-90 .. 90\)")
    )
    out.append(Case("nora-cut", "n.txt", NORA[:-3], r"line 204: the last line has no line end"))
    return out


def ndbc_cases() -> list[Case]:
    eol = b"\n"
    lines = lines_of(NDBC, eol)
    out = []
    edits = [
        (3, b"25", r"column 'hh': hour 25 out of range \(0-23\)"),
        (4, b"61", r"column 'mm': minute 61 out of range \(0-59\)"),
        (1, b"13", r"column 'MM': month 13 out of range \(1-12\)"),
        (2, b"32", r"column 'DD': day 32 out of range \(1-31\)"),
        (0, b"3000", r"column 'YY': year 3000 out of range"),
        (8, SECRET.encode(), r"column 'WVHT': not a number"),
    ]
    for line in (3, 4, 100):
        for k, (i, v, pat) in enumerate(edits):
            ls = list(lines)
            ls[line - 1] = replace_field(ls[line - 1], i, v, None)
            out.append(Case(f"ndbc-{k}-{line}", "b.txt", join(ls, eol), rf"line {line}: {pat}"))
        ls = list(lines)
        ls[line - 1] = b" ".join(ls[line - 1].split()[:-1])
        out.append(
            Case(
                f"ndbc-fields-{line}",
                "b.txt",
                join(ls, eol),
                rf"line {line}: 17 fields, the header has 18",
            )
        )
    for cut in (1, 2, 4, 7):
        out.append(
            Case(
                f"ndbc-cut-{cut}",
                "b.txt",
                NDBC[: -1 - cut],
                r"line 202: the last line has no line end",
            )
        )
    return out


def text_cases() -> list[Case]:
    eol = b"\r\n"
    lines = lines_of(CSV, eol)
    utf16 = "\ufeff".encode("utf-16-le") + CSV.decode().encode("utf-16-le")
    shadow = (
        b"root:$6$" + SECRET.encode() + b"$abc:19000:0:99999:7:::\ndaemon:*:19000:0:99999:7:::\n"
    )
    wide = (
        b",".join(b"c%d" % i for i in range(2000))
        + b"\n"
        + b",".join(b"1" for _ in range(2000))
        + b"\n"
    )
    long_field = join(lines[:5] + [lines[5] + b"; " + b"9" * (200 * 1024)] + lines[6:], eol)
    cut_gzip = gzip.compress(CSV)[:-30]
    return [
        Case(
            "utf16-odd-bytes",
            "u.txt",
            utf16 + b"\x00",
            r"not valid UTF-16 text \(an odd number of bytes",
        ),
        Case(
            "utf16-bad-surrogate",
            "u.txt",
            "\ufeff".encode("utf-16-le") + b"\x00\xd8\x41\x00" * 4,
            r"not valid UTF-16 text",
        ),
        Case(
            "binary",
            "b.bin",
            b"\x7fELF\x02\x01\x01\x00" + bytes(range(256)) * 4,
            r"unknown binary format",
        ),
        Case("empty", "e.csv", b"", r"empty file"),
        Case("blank", "e.csv", b"\n  \n\t\n", r"empty file"),
        Case("header-only", "h.csv", b"time,hs\n", r"no data rows"),
        Case("shadow", "shadow", shadow, r"no data rows"),
        Case("too-many-columns", "w.csv", wide, r"line 1: 2000 columns, over the limit of 1000"),
        Case(
            "field-over-128KiB",
            "l.txt",
            long_field,
            r"line 6: \d+ bytes long, over the limit of 64 KiB per line",
        ),
        Case("corrupt-gzip", "a.txt.gz", cut_gzip, r"corrupt or truncated gzip file"),
        Case(
            "not-gzip-inside",
            "a.txt.gz",
            b"\x1f\x8b" + b"\x00" * 50,
            r"corrupt or truncated gzip file",
        ),
        Case("no-such-file", "missing.csv", None, r"^no such file"),
        Case(
            "no-time-column",
            "n.csv",
            b"a,hs\n1,1\n2,2\n",
            r"no time column found \(.*the header has 2 columns\)",
        ),
        Case(
            "no-variable",
            "n.csv",
            b"time,foo\n2000-01-01,1\n2000-01-02,2\n",
            r"no column maps to a known variable",
        ),
        Case(
            "empty-time",
            "n.csv",
            b"time,hs\n2000-01-01,1\n,2\n2000-01-03,3\n",
            r"line 3: column 'time': empty time",
        ),
    ]


def option_cases() -> list[Case]:
    good = CSV
    opt = [
        (["--tz", "+25:00"], r"time zone offset '\+25:00' out of range"),
        (["--tz", "-13:00"], r"time zone offset '-13:00' out of range"),
        (["--tz", "+05:75"], r"time zone offset '\+05:75' out of range"),
        (["--tz", "Mars/Olympus"], r"unknown time zone 'Mars/Olympus'"),
        (["--tz", "../../etc/passwd"], r"unknown time zone \(e\.g\."),
        (["--lat", "1000", "--lon", "0"], r"^--lat: '1000' must be a number in \[-90, 90\] deg"),
        (["--lat", "0", "--lon", "500"], r"^--lon: '500' must be a number in \[-180, 360\] deg"),
        (["--lat", "nan", "--lon", "0"], r"^--lat: 'nan' is not a finite number"),
        (["--depth", "-5"], r"^--depth: '-5' must be a positive number in \(0, 12000\] m"),
        (["--depth", "inf"], r"^--depth: 'inf' is not a finite number"),
        (["--site", ""], r"^site name is empty"),
        (["--site", "   "], r"^site name is empty"),
        (["--site", " x"], r"^site name ' x' is not usable"),
        (["--site", "a\nb"], r"^site name 'a\\nb' is not usable"),
        (["--site", "x" * 200], r"^site name 'x+' is not usable"),
        (["--dataset", ""], r"^dataset name is empty"),
        (
            ["--issued", "garbage", "--kind", "forecast"],
            r"--issued: must be an ISO 8601 time such as 2020-01-31 .*\(got 'garbage'\)",
        ),
        (["--kind", "forecast"], r"a forecast needs its issue time"),
        (["--map", "hs=nope"], r"--map hs=nope: no such column"),
        (["--input-format", "ndbc"], r"line 1: not an NDBC stdmet header"),
        (["--input-format", "netcdf"], r"not a NetCDF file \(no NetCDF signature\)"),
    ]
    out = []
    for k, (args, pat) in enumerate(opt):
        site = [] if "--site" in args else ["--site", "fresh"]
        out.append(Case(f"option-{k}", "a.txt", good, pat, [*site, *args]))
    # the store already holds 'buoy' from this file: different values at the same times conflict
    changed = lines_of(CSV, b"\r\n")
    changed[5] = replace_field(changed[5], 1, b" 7.5", b";")
    out.append(
        Case(
            "conflict",
            "c.txt",
            join(changed, b"\r\n"),
            r"values differ from those in the store at "
            r"1996-01-01T04:00:00Z \(hs 0\.\d+ in store vs 7\.5\)",
            ["--site", "buoy"],
        )
    )
    return out


def static_cases() -> list[Case]:
    """``tests/data/bad/``: one file per case, its pattern in ``expected.txt`` (``name<TAB>pattern``)."""
    out = []
    for row in (BAD / "expected.txt").read_text().splitlines():
        if row.strip() and not row.startswith("#"):
            name, pattern = row.split("\t", 1)
            out.append(Case(f"static-{name}", name, (BAD / name).read_bytes(), pattern))
    return out
