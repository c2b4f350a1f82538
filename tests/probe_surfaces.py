"""A scripted probe of bad inputs on the surfaces of issue 23 (forecast archives, GRIB2, content
echo, checks that pass impossible files, generic errors, the service's config, full disks).

Every case is one ``wxops`` command run in a subprocess with a timeout, against a copy of a store
holding real data (the NDBC 44007 excerpt as site ``buoy``, its first sample as site ``one``, a
forecast archive of it as ``buoy``'s forecasts). Its outcome is classified:

``clear``           exit 1, one ``error:`` line (a config's problems indented under it) matching
                    the case's pattern (which names the file / field and why), or click's usage
                    error (exit 2) where the case allows it
``right``           exit 0 where the input is legal, and the answer checked
``traceback``       a Python traceback on stdout or stderr
``no-error-line``   a non-zero exit without an ``error:`` line
``noisy``           an ``error:`` line with other (unindented) lines on stderr: library logging
``unexpected``      the catch-all ``unexpected ...`` message (a TypeError/ValueError escaped)
``unclear``         an error that does not match the case's pattern (does not say what is wrong)
``accepted``        exit 0 where the input must be refused
``wrong``           exit 0 with a wrong answer
``hang``            no end within the timeout
``echo``            a planted token of the file's content in the output
``changed``         the store (or a file to be kept) changed by a failed command
``half-written``    a failed command left a new or partial output file

Run as a script (``python tests/probe_surfaces.py [--jobs 2] [--only SUBSTR] [--out probe.json]``)
it prints the outcome table and the cases that are not ``clear``/``right``; the slow tier runs
every case (``tests/test_probe_surfaces.py``), the default tier a sample in-process.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bad_inputs_archive import GRIB, archive, real_hs
from bad_inputs_corpus import CSV, DATA, SECRET

REPO = HERE.parent
ERAI = DATA / "era_interim_excerpt.nc"
MONTH = REPO / "data" / "erai_test.nc"
EXAMPLES = REPO / "data" / "examples"
TIMEOUT_S = 90.0
GOOD = {"clear", "right"}


@dataclass
class Probe:
    id: str
    kind: str
    argv: list[str]  # after ``wxops --db {db}``; {tmp} is the case's folder
    pattern: str | None = None  # the error must match this (after ``error: ``)
    files: dict[str, bytes | str] = field(default_factory=dict)
    links: dict[str, str] = field(default_factory=dict)
    expect: str = "refuse"  # refuse | ok | either
    check: str | None = None  # for exit 0: a regex stdout must match
    outputs: list[str] = field(default_factory=list)  # must not appear (or stay as they were)
    fsize: int | None = None  # RLIMIT_FSIZE [bytes]: a "full disk" for files beyond it
    usage_ok: bool = False  # click's usage error (exit 2) is a clear refusal too


# ------------------------------------------------------------------------------------ files


def nc(ds: xr.Dataset, fmt: str = "NETCDF3_64BIT", **kw) -> bytes:
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "x.nc"
        ds.encoding.pop("unlimited_dims", None)  # a dimension a cut dataset may have lost
        try:
            ds.to_netcdf(p, format=fmt, **kw)
        except ValueError:  # a type NetCDF-3 cannot hold (int64): NetCDF-4
            ds.to_netcdf(p, format="NETCDF4", **kw)
        return p.read_bytes()


def _issue(ds: xr.Dataset, values, attrs: dict) -> xr.Dataset:
    return ds.assign_coords(forecast_reference_time=("forecast_reference_time", values, attrs))


def archive_probes() -> list[Probe]:
    ds = archive()
    n = ds.sizes["forecast_reference_time"]
    out: list[Probe] = []

    def add(id_, data: bytes, pattern, args=(), expect="refuse", check=None, name="fc.nc"):
        out.append(
            Probe(
                f"arch-{id_}",
                "forecast archive",
                ["ingest", "{tmp}/" + name, "--site", "fc", "--kind", "forecast", *args],
                pattern,
                {name: data},
                expect=expect,
                check=check,
            )
        )

    no_units = r"holds numbers without CF time units|time units|not a time|units"
    for k, attrs in enumerate(
        (
            {"units": ""},
            {"units": "since 1996-01-01"},
            {"units": "hours since"},
            {"units": "fortnights since 1996-01-01"},
            {"units": "hours since 1996-13-45"},
            {"units": "hours after 1996-01-01"},
            {"long_name": "hours since 1996-01-01"},
            {"units": "seconds"},
            {"units": "1"},
            {"units": "hours since 1996-01-01", "calendar": "noleap"},
            {"units": "hours since 1996-01-01", "calendar": "julian"},
            {"units": "hours since 1996-01-01", "calendar": "bogus"},
        )
    ):
        add(
            f"issue-units-{k}",
            nc(_issue(ds, np.arange(n) * 6.0, attrs)),
            no_units + "|calendar",
            # noleap dates are real dates (no 29 February): read exactly
            expect="either" if attrs.get("calendar") == "noleap" else "refuse",
        )
    for k, dt in enumerate((np.int32, np.int16, np.float32, np.uint8)):
        add(f"issue-dtype-{k}", nc(_issue(ds, np.arange(n, dtype=dt), {})), no_units)
    for k, vals in enumerate(([0, 6, np.inf, 18], [0, 6, -np.inf, 18], [0, 1e30, 12, 18])):
        add(
            f"issue-value-{k}",
            nc(_issue(ds, np.array(vals, float), {"units": "hours since 1996-01-01"})),
            r"issue|forecast_reference_time",
        )
    t = pd.DatetimeIndex(ds["forecast_reference_time"].values)
    for k, order in enumerate(([1, 0, 1, 2], [2, 2, 0, 1], [0, 1, 2, 0])):
        add(
            f"dup-issue-{k}",
            nc(ds.assign_coords(forecast_reference_time=t[order])),
            r"issue time \S+ appears \d times",
        )
    # two issues the same to the second but not to the nanosecond: one time, stated twice
    sub = np.array([0.0, 0.0001, 12.0, 18.0])
    add(
        "dup-issue-subsecond",
        nc(_issue(ds, sub, {"units": "hours since 1996-01-01"})),
        r"appears \d times|same second|subsecond|second",
    )
    for k, members in enumerate(
        ([1, 0, 1], [5, 5, 0], [-1, 0, 1], [0.0, 1.0, 1e12], [0.0, 1.0, 1.0])
    ):
        add(
            f"member-{k}",
            nc(ds.assign_coords(number=np.array(members))),
            r"member",
            # -1 is a number like another (only repeats and fractions are wrong)
            expect="refuse" if len(set(members)) < 3 or max(members) > 1e6 else "either",
        )
    add(
        "member-nan",
        nc(ds.assign_coords(number=np.array([0.0, np.nan, 2.0]))),
        r"member",
    )
    # positions that are not positions
    lat, lon = np.array([43.0, 43.5]), np.array([-70.5, -70.0])
    for k, (la, lo) in enumerate(
        (
            (np.array([100.0, 200.0]), lon),
            (np.array([43.0, 90.5]), lon),
            (np.array([np.inf, 43.0]), lon),
            (lat, np.array([-70.0, 1e10])),
            (lat, np.array([-np.inf, -70.0])),
        )
    ):
        add(
            f"grid-position-{k}",
            nc(archive(grid=(la, lo))),
            r"latitude|longitude",
            ["--lat", "43", "--lon", "-70"],
        )
    for k, (la, lo) in enumerate(((100.0, -70.0), (-90.01, -70.0), (43.0, 361.0), (43.0, -181.0))):
        point = ds.assign_coords(latitude=la, longitude=lo)
        add(f"point-position-scalar-{k}", nc(point), r"latitude|longitude")
        add(
            f"point-position-dim-{k}",
            nc(point.expand_dims(["latitude", "longitude"])),
            r"latitude|longitude",
        )
    # a position as a data variable rather than a coordinate
    add(
        "point-position-variable",
        nc(ds.assign(latitude=((), 100.0), longitude=((), -70.0))),
        r"latitude",
    )
    # far points
    for k, (qlat, qlon) in enumerate(((89.0, 0.0), (0.0, 0.0), (43.25, 110.0), (-43.25, -70.25))):
        add(
            f"far-{k}",
            nc(archive(grid=(lat, lon))),
            r"nearest sea point .* km from the requested .* over the maximum distance",
            ["--lat", str(qlat), "--lon", str(qlon)],
        )
    for k, dist in enumerate(("-1", "nan", "inf", "0", "1e308")):
        add(
            f"max-distance-{k}",
            nc(archive(grid=(lat, lon))),
            r"--max-distance-km|maximum distance",
            ["--lat", "43.2", "--lon", "-70.4", "--max-distance-km", dist],
            expect="either" if dist in ("1e308",) else "refuse",
        )
    # huge series counts, from the coordinates alone
    for k, (ni, nm) in enumerate(((1, 5001), (101, 50), (2500, 3), (10000, 1))):
        big = xr.Dataset(
            {
                "swh": (
                    ("forecast_reference_time", "number", "step"),
                    np.ones((ni, nm, 1), np.float32),
                    {"units": "m"},
                )
            },
            coords={
                "forecast_reference_time": pd.date_range("1996-01-01", periods=ni, freq="6h"),
                "number": np.arange(nm),
                "step": ("step", [0.0], {"units": "hours"}),
            },
        )
        add(
            f"series-{k}",
            nc(big, fmt="NETCDF4", encoding={"swh": {"zlib": True}}),
            r"forecast series, over the limit of 5000 series",
        )
    # values: NaN, inf, negative, absurd
    # a missing value is a gap; a value outside the variable's QC range is stored flagged
    # (``qc_flagged``), as from every reader (docs/reliability.md)
    for k, (val, expect) in enumerate(
        (
            (np.nan, "either"),
            (np.inf, "either"),
            (-np.inf, "either"),
            (-3.0, "either"),
            (1e30, "either"),
            (250.0, "either"),
        )
    ):
        d = ds.copy(deep=True)
        d["swh"][1, :, 3] = val
        add(
            f"value-{k}",
            nc(d),
            r"swh|hs|value|range|no value|incomplete",
            expect=expect,
            check=r"hs +[1-9]\d*\s*$" if k else None,
        )
    allnan = ds.copy(deep=True)
    allnan["swh"][:] = np.nan
    add("value-all-nan", nc(allnan), r"no value|no data|nothing|NaN|missing|empty")
    # wrong dims
    add(
        "dims-transposed",
        nc(ds.transpose("step", "number", "forecast_reference_time")),
        None,
        expect="either",
        check=r"fc|stored|ingest",
    )
    lev = ds.expand_dims(level=[0, 1], axis=1)
    add("dims-extra", nc(lev), r"dimension|level|dims")
    no_lead = ds.isel(step=0, drop=True)
    add("dims-no-lead", nc(no_lead), r"lead|step|time|dimension", expect="either")
    add(
        "dims-issue-only-values",
        nc(ds[["swh"]].isel(step=0).drop_vars("step")),
        None,
        expect="either",
    )
    for k, (lead, attrs) in enumerate(
        (
            (np.arange(13.0), {}),
            (np.arange(13.0), {"units": "fortnights"}),
            (-np.arange(13.0), {"units": "hours"}),
            (np.array([0, 1, 2, 3, 4, 4, 6, 7, 8, 9, 10, 11, 12.0]), {"units": "hours"}),
            (np.arange(13.0)[::-1].copy(), {"units": "hours"}),
            (np.arange(13.0) * 1e9, {"units": "hours"}),
            (np.full(13, np.inf), {"units": "hours"}),
        )
    ):
        add(
            f"lead-{k}",
            nc(ds.assign_coords(step=("step", lead, attrs))),
            r"lead|step|time",
            expect="either" if k in (2, 4) else "refuse",  # negative or descending: legal
        )
    # truncated files
    whole3 = nc(ds)
    whole4 = nc(ds, fmt="NETCDF4")
    for k, frac in enumerate((0.3, 0.6, 0.95, 0.999)):
        add(f"cut3-{k}", whole3[: int(len(whole3) * frac)], r"truncated|corrupt|cut|unreadable")
        add(f"cut4-{k}", whole4[: int(len(whole4) * frac)], r"truncated|corrupt|cut|unreadable")
    add("empty", b"", r"empty|no data|unreadable|not a")
    add("magic-only", b"CDF\x01", r"truncated|corrupt|unreadable")
    add("hdf5-magic-only", b"\x89HDF\r\n\x1a\n" + bytes(100), r"truncated|corrupt|unreadable")
    # CSV ensembles: an issued column
    hs = real_hs()
    rows = ["issued,time,hs"]
    for i in range(3):
        for j in range(6):
            rows.append(
                f"1996-01-01T{6 * i:02d}:00Z,1996-01-01T{6 * i + j:02d}:00Z,{hs[6 * i + j]}"
            )
    good_csv = "\n".join(rows) + "\n"
    add("csv-good", good_csv.encode(), None, expect="ok", check=r"fc", name="fc.csv")
    dup = good_csv.replace(
        "1996-01-01T06:00Z,1996-01-01T07:00Z", "1996-01-01T06:00Z,1996-01-01T06:00Z"
    )
    add("csv-dup-valid", dup.encode(), r"twice|duplicate|repeat", name="fc.csv")
    add(
        "csv-issue-nan",
        good_csv.replace("1996-01-01T06:00Z,1996-01-01T08", "nan,1996-01-01T08").encode(),
        r"line \d+|issued",
        name="fc.csv",
    )
    add(
        "csv-issue-number",
        good_csv.replace("1996-01-01T06:00Z,", "6,").encode(),
        r"line \d+|issued|time",
        name="fc.csv",
    )
    add(
        "csv-lat-100",
        ("lat,lon," + good_csv.replace("\n", "\n100,-70,")[: -len("100,-70,")]).encode(),
        r"lat",
        name="fc.csv",
    )
    add(
        "csv-hs-inf",
        good_csv.replace(f",{hs[7]}\n", ",inf\n", 1).encode(),
        r"line \d+|infinite|inf|finite",
        name="fc.csv",
        expect="either",  # stored flagged (qc_flagged), as from every reader
    )
    many = ["issued,time,hs"]
    for i in range(5001):
        tt = pd.Timestamp("1996-01-01") + pd.Timedelta(hours=i)
        many.append(f"{tt:%Y-%m-%dT%H:%MZ},{tt:%Y-%m-%dT%H:%MZ},1.0")
    add(
        "csv-many-issues",
        ("\n".join(many) + "\n").encode(),
        r"over the limit of 5000",
        name="fc.csv",
    )
    return out


def grib_probes() -> list[Probe]:
    data = GRIB.read_bytes()
    at = ["--lat", "40", "--lon", "-70"]
    out: list[Probe] = []

    def add(id_, blob: bytes, pattern, args=at, expect="refuse", check=None):
        out.append(
            Probe(
                f"grib-{id_}",
                "GRIB2",
                ["ingest", "{tmp}/x.grib2", "--site", "g", "--kind", "forecast", *args],
                pattern,
                {"x.grib2": blob},
                expect=expect,
                check=check,
            )
        )

    size = int.from_bytes(data[8:16], "big")
    # section offsets of the message (GRIB2: a 4-byte length and a 1-byte number per section)
    secs, pos = {}, 16
    while pos < size - 4:
        ln = int.from_bytes(data[pos : pos + 4], "big")
        secs[data[pos + 4]] = (pos, ln)
        pos += ln
    rng = np.random.default_rng(23)
    for k, off in enumerate(rng.integers(16, size - 4, 14)):
        b = bytearray(data)
        b[int(off) : int(off) + 8] = bytes(rng.integers(0, 256, 8, dtype=np.uint8))
        add(f"flip-{k}", bytes(b), r"GRIB|damaged|corrupt|decoded|cut", expect="either")
    for k, cut in enumerate(rng.integers(17, size - 5, 10)):
        add(f"cut-{k}", data[: int(cut)], r"cut short|truncated|damaged")
    # section lengths that lie
    for sec in (1, 3, 4, 5, 7):
        if sec in secs:
            p, ln = secs[sec]
            for j, bad in enumerate((0, ln + 7, 0xFFFFFFFF)):
                b = bytearray(data)
                b[p : p + 4] = bad.to_bytes(4, "big")
                add(f"sec{sec}-len-{j}", bytes(b), r"GRIB|damaged|corrupt|cut|decoded")
    # the wrong variable: parameter category/number in section 4 (octets 10-11)
    if 4 in secs:
        p, _ = secs[4]
        for j, (cat, num) in enumerate(((0, 0), (2, 2), (0, 250), (255, 255))):
            b = bytearray(data)
            b[p + 9], b[p + 10] = cat, num
            add(f"param-{j}", bytes(b), r"variable|no .*variable|not a|known|map", expect="either")
        b = bytearray(data)
        b[6] = 0  # discipline: meteorological instead of oceanographic
        add("discipline", bytes(b), r"variable|known|map", expect="either")
    add("junk-after", data + b"junk" * 100, r"GRIB|after|trailing|junk|bytes", expect="either")
    add("junk-before", b"x" * 100 + data, r"GRIB|before|bytes|format", expect="either")
    add("text-named-grib", b"GRIB is a format\n" + SECRET.encode() + b"\n", r"GRIB|damaged|cut")
    add("zero-length-message", b"GRIB\x00\x00\x00\x02" + bytes(8) + b"7777", r"GRIB")
    add("huge-length", b"GRIB\x00\x00\x00\x02" + (2**62).to_bytes(8, "big") + bytes(40), r"GRIB")
    for k, (qlat, qlon) in enumerate(((-40.0, 110.0), (89.9, 0.0), (-89.0, 0.0), (0.0, 0.0))):
        add(
            f"far-{k}",
            data,
            r"nearest sea point .* km from the requested",
            ["--lat", str(qlat), "--lon", str(qlon)],
        )
    for k, dist in enumerate(("-5", "nan", "0")):
        add(
            f"max-distance-{k}",
            data,
            r"--max-distance-km|maximum distance",
            [*at, "--max-distance-km", dist],
        )
    add("no-position", data, r"--lat|--lon|position|point", args=[])
    add("latitude-91", data, r"--lat", ["--lat", "91", "--lon", "-70"])
    return out


BINARY = bytes(range(256)) * 4 + SECRET.encode()
PNG = (
    b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x01\x00\x00\x00\x01\x08\x02\x00\x00\x00"
    + b"\x00\x00\x00\x10tEXtComment\x00"
    + SECRET.encode()
    + b"\x00\x00\x00\x00IEND\xaeB`\x82"
)
FOREIGN = {
    "passwd": f"root:x:0:0:{SECRET}:/root:/bin/bash\nbin:x:1:1::/bin:/sbin/nologin\n",
    "shadow-colon": f"{SECRET}:*:20228:0:99999:7:::\n",
    "png": PNG,
    "binary": BINARY,
    "html": f"<html><head><title>{SECRET}</title></head><body>{SECRET}</body></html>\n",
    "json": json.dumps({SECRET: [1, 2, 3], "hs": SECRET}),
    "ini": f"[{SECRET}]\nkey={SECRET}\n",
    "toml-string": f'"{SECRET}" = "{SECRET}"\nbogus_{SECRET} = 1\n',
    "csv-secret-header": f"{SECRET}_a;{SECRET}_b\n1;2\n",
    "one-word": f"{SECRET}\n",
    "hs-column-secret-values": f"tz,hs_max\n{SECRET},1\n5,{SECRET}x\n",
}


def echo_probes() -> list[Probe]:
    out = []
    for body_id, body in FOREIGN.items():
        for suffix in ("", ".csv", ".toml", ".nc"):
            name = f"in{suffix}"
            f = "{tmp}/" + name
            cmds = {
                "operability-limit": ["operability", "buoy", "--limit", f],
                "ingest": ["ingest", f, "--site", "x"],
                "network-check": ["network", "check", f],
                "simulate": ["simulate", "buoy", f],
                "gonogo": ["gonogo", "buoy", f],
                "verify": ["verify", "buoy", f],
                "report": ["report", "buoy", "--config", f, "--out", "{tmp}/r.html"],
                "run-job": ["run-job", "a", "--config", f],
                "grid-add": ["grid", "add", "g", f],
                "limits-rao": ["limits", "from-rao", f, "--x-max", "1"],
                "limits-sling": ["limits", "slack-sling", f],
            }
            # a sample: every command on the bare name, the suffixes on a rotation
            for j, (cmd, argv) in enumerate(cmds.items()):
                if suffix == "" or (j + len(body_id) + len(suffix)) % 4 == 0:
                    out.append(
                        Probe(
                            f"echo-{body_id}{suffix or '-bare'}-{cmd}",
                            "content echo",
                            argv,
                            None,
                            {name: body},
                            outputs=["r.html"],
                            usage_ok=True,
                        )
                    )
    for cmd, argv in {
        "limit-etc-passwd": ["operability", "buoy", "--limit", "/etc/passwd"],
        "ingest-etc-passwd": ["ingest", "/etc/passwd", "--site", "x"],
        "network-etc-passwd": ["network", "check", "/etc/passwd"],
        "report-etc-passwd": ["report", "buoy", "--config", "/etc/passwd", "--out", "{tmp}/r.html"],
        "limit-dir": ["operability", "buoy", "--limit", "{tmp}"],
        "limit-dev-null": ["operability", "buoy", "--limit", "/dev/null"],
        "ingest-dev-zero": ["ingest", "/dev/zero", "--site", "x"],
        "limit-fifo": ["operability", "buoy", "--limit", "{tmp}/fifo"],
        "network-fifo": ["network", "check", "{tmp}/fifo"],
        "ingest-fifo": ["ingest", "{tmp}/fifo", "--site", "x"],
    }.items():
        out.append(
            Probe(f"echo-{cmd}", "content echo", argv, None, {"fifo": "<fifo>"}, usage_ok=True)
        )
    return out


# ------------------------------------------------------------------ networks, fleets, checks

FLEET = """name = "f"
currency = "EUR"
[port]
name = "p"
distance_nm = {dist}
[[vessel]]
name = "jack-up"
speed_kn = {speed}
rates = {{ working = {rate}, waiting = {rate} }}
fuel_t_per_day = {{ working = {fuel} }}
mobilisation = {mob}
[[vessel]]
name = "feeder"
speed_kn = 8
capacity = {cap}
[items]
count = {count}
load = {{ duration_h = 2 }}
[[items.activity]]
name = "install"
duration_h = {dur}
limits = {{ hs_max = 3.0 }}
with = {with_}
{extra}
"""
FLEET_OK = dict(
    dist=20,
    speed=10,
    rate=100000,
    fuel=5,
    mob=1000,
    cap=2,
    count=2,
    dur=4,
    with_='"feeder"',
    extra="",
)
NETWORK = """name = "n"
{top}
[[activity]]
name = "lift"
duration_h = {dur}
limits = {{ hs_max = 2.5 }}
{act}
[[activity]]
name = "set down"
duration_h = 2
after = ["lift"]
"""


#: what the message of a bad value of each FLEET field names
FLEET_FIELD = {
    "rate": "rate|working",
    "mob": "mobilisation",
    "fuel": "fuel",
    "speed": "speed",
    "dist": "distance",
    "cap": "capacity",
    "count": "count",
    "dur": "duration",
}


def fleet(**kw) -> str:
    return FLEET.format(**{**FLEET_OK, **kw})


def network(top: str = "", act: str = "", dur: str = "6") -> str:
    return NETWORK.format(top=top, act=act, dur=dur)


def check_probes() -> list[Probe]:
    out: list[Probe] = []

    def add(id_, text, pattern, expect="refuse", check=None, args=()):
        out.append(
            Probe(
                f"check-{id_}",
                "network/fleet check",
                ["network", "check", "{tmp}/n.toml", *args],
                pattern,
                {"n.toml": text},
                expect=expect,
                check=check,
            )
        )

    add("fleet-good", fleet(), None, expect="ok", check=r"(?i)ok|valid")
    for k, w in enumerate(('"nosuch"', '""', '"Feeder"', '"feeder "', '["feeder"]', "1")):
        add(f"fleet-with-{k}", fleet(with_=w), r"with|vessel")
    for k, (key, val) in enumerate(
        (
            ("rate", "1e308"),
            ("rate", "inf"),
            ("rate", "nan"),
            ("rate", "-1"),
            ("rate", "1.7e308"),
            ("mob", "1e308"),
            ("mob", "inf"),
            ("mob", "-5"),
            ("fuel", "1e308"),
            ("fuel", "nan"),
            ("speed", "0"),
            ("speed", "1e-300"),
            ("speed", "inf"),
            ("speed", "-10"),
            ("dist", "1e308"),
            ("dist", "-1"),
            ("dist", "nan"),
            ("cap", "0"),
            ("cap", "1e9"),
            ("cap", "2.5"),
            ("count", "0"),
            ("count", "1e12"),
            ("count", "-1"),
            ("count", "1.5"),
            ("dur", "1e300"),
            ("dur", "1e-300"),
            ("dur", "0"),
            ("dur", "nan"),
        )
    ):
        add(
            f"fleet-{key}-{val}",
            fleet(**{key: val}),
            FLEET_FIELD[key],
            # a duration of 1e-300 h is a duration (of nothing): legal
            expect="either" if val == "1e-300" and key == "dur" else "refuse",
        )
    add(
        "fleet-dup-vessel",
        fleet()
        .replace('name = "feeder"', 'name = "jack-up"')
        .replace('with = "feeder"', 'with = "jack-up"'),
        r"vessel|twice|duplicate|unique",
    )
    add("fleet-unknown-key", fleet(extra="bogus_key = 1"), r"bogus_key")
    # calendars
    for k, cl in enumerate(
        (
            '["01-01..12-31"]',
            '["01-01..06-30", "07-01..12-31"]',
            '["03-01..02-28"]',
            '["02-29..02-28"]',
            '["1990-01-01..2100-12-31"]',
            '["13-01..12-31"]',
            '["12-31..01-01", "01-02..12-30"]',
        )
    ):
        add(
            f"closed-{k}",
            network(act=f"closed = {cl}"),
            r"closed|closure|never|every day|month|date",
        )
        add(
            f"closed-fleet-{k}",
            fleet(extra=f"closed = {cl}"),
            r"closed|closure|never|every day|month|date",
        )
    for k, h in enumerate(("07:00-07:00", "00:00-00:00", "23:59-23:59")):
        add(
            f"hours-equal-{k}",
            network(act=f'hours = "{h}"'),
            None,
            expect="ok",
            check=r"(?i)whole day|24 h|all day",
        )
    for k, h in enumerate(("25:00-07:00", "07:00-24:01", "07:60-08:00", "7-19", "07:00", "")):
        add(f"hours-bad-{k}", network(act=f'hours = "{h}"'), r"hours")
    for k, (top, act, dur) in enumerate(
        (
            ("", "", "1e308"),
            ("", "", "inf"),
            ("", "", "nan"),
            ("", "", "-1"),
            ("", "", "1e-300"),
            ("contingency_h = 1e308", "", "6"),
            ("deadline_h = 1e308", "", "6"),
            ("deadline_h = 0", "", "6"),
            ('tz = "Mars/Olympus"', "", "6"),
            ('tz = "/etc/passwd"', "", "6"),
            ("", "contingency_h = inf", "6"),
            ("", "max_wait_h = 1e308", "6"),
            ("", 'after = ["nosuch"]', "6"),
            ("", 'after = ["lift"]', "6"),
            ("", 'on_timeout = "restart:nosuch"\nmax_wait_h = 4', "6"),
            ("", "wind_height_m = 1e308", "6"),
            ("", "wind_height_m = -1", "6"),
            ("", "limits = { hs_max = inf }", "6"),
            ("", "limits = { bogus_max = 1 }", "6"),
            ("", 'criterion = "hs < 1e400"', "6"),
            ("", 'criterion = "hs <"', "6"),
            ("", 'limit_table = "/etc/passwd"', "6"),
            ("", 'limit_table = "nosuch.csv"', "6"),
            ("", "daylight = 5", "6"),
            ("", 'mode = "sometimes"', "6"),
            ('wind_profile = { law = "power", exponent = 1e308 }', "", "6"),
            ('wind_profile = { law = "log", z0_m = 0 }', "", "6"),
        )
    ):
        net = network(top=top, act=act, dur=dur)
        if "limits = { hs_max = inf }" in act or "bogus_max" in act:
            net = net.replace("limits = { hs_max = 2.5 }\n", "", 1)
        add(f"network-{k}", net, r"\w", expect="either" if dur == "1e-300" else "refuse")
    return out


def _grid_nc(change, fmt="NETCDF3_64BIT") -> bytes:
    with xr.open_dataset(ERAI) as src:
        return nc(change(src.load()), fmt=fmt)


def grid_probes() -> list[Probe]:
    out: list[Probe] = []

    def add(id_, files: dict, pattern, expect="refuse"):
        out.append(
            Probe(
                f"grid-{id_}",
                "grid add",
                ["grid", "add", "g", *("{tmp}/" + f for f in files)],
                pattern,
                files,
                expect=expect,
            )
        )

    whole = ERAI.read_bytes()
    month = MONTH.read_bytes()
    for k, frac in enumerate((0.1, 0.45, 0.75, 0.98)):
        add(
            f"cut-excerpt-{k}",
            {"c.nc": whole[: int(len(whole) * frac)]},
            r"c\.nc: .*truncated|corrupt",
        )
        add(
            f"cut-month-{k}",
            {"c.nc": month[: int(len(month) * frac)]},
            r"c\.nc: .*truncated|corrupt",
        )
    nc4 = _grid_nc(lambda d: d, fmt="NETCDF4")
    for k, frac in enumerate((0.2, 0.7, 0.97)):
        add(
            f"cut-nc4-{k}",
            {"c.nc": nc4[: int(len(nc4) * frac)]},
            r"c\.nc: .*truncated|corrupt|unreadable",
        )
    add("padded", {"p.nc": whole + bytes(1000)}, r"p\.nc", expect="either")
    for k, lat in enumerate(
        (
            np.linspace(100, 200, 4),
            np.array([90.0, 91.0, 92.0, 93.0]),
            np.array([np.nan] * 4),
            np.array([-91.0, 0.0, 1.0, 2.0]),
            np.array([np.inf, 1, 2, 3.0]),
        )
    ):
        add(
            f"lat-{k}",
            {"l.nc": _grid_nc(lambda d, lat=lat: d.assign_coords(latitude=lat))},
            r"latitude",
        )
    for k, lon in enumerate((np.array([1e6, 0, 1, 2.0]), np.array([np.nan, 0, 1, 2.0]))):
        add(
            f"lon-{k}",
            {"l.nc": _grid_nc(lambda d, lon=lon: d.assign_coords(longitude=lon))},
            r"longitude",
        )
    add(
        "lat-repeated",
        {"l.nc": _grid_nc(lambda d: d.assign_coords(latitude=[44.0, 44.0, 43.0, 42.0]))},
        r"latitude",
        expect="refuse",
    )
    for k, order in enumerate(
        (
            [0, 1, 1, 2, 3, 4, 5, 6, 7, 8],
            [1, 0, 2, 3, 4, 5, 6, 7, 8, 9],
            [0, 1, 2, 3, 4, 5, 6, 7, 9, 9],
        )
    ):
        add(
            f"time-{k}",
            {"t.nc": _grid_nc(lambda d, o=order: d.assign_coords(time=d["time"].values[o]))},
            r"variable 'time': time #\d+",
        )
    # repeated times across two files: the second overlaps the first
    t2 = _grid_nc(lambda d: d.assign_coords(time=d["time"].values + np.timedelta64(5 * 6, "h")))
    add("two-files-overlap", {"a.nc": whole, "b.nc": t2}, r"combine|overlap|repeat")
    add("two-files-same", {"a.nc": whole, "b.nc": whole}, r"combine|overlap|repeat")
    add(
        "time-no-units",
        {"t.nc": _grid_nc(lambda d: d.assign_coords(time=("time", np.arange(10.0), {})))},
        r"time",
    )

    def nat(d):
        t = d["time"].values.copy()
        t[3] = np.datetime64("NaT")
        return d.assign_coords(time=t)

    add("time-nat", {"t.nc": _grid_nc(nat)}, r"time")
    add("csv-as-grid", {"a.csv": CSV}, r"a\.csv")
    add("empty-time", {"e.nc": _grid_nc(lambda d: d.isel(time=slice(0, 0)))}, r"time|empty|no ")
    add(
        "one-time",
        {"e.nc": _grid_nc(lambda d: d.isel(time=slice(0, 1)))},
        r"time|one|step",
        expect="either",
    )
    add("no-variables", {"e.nc": _grid_nc(lambda d: d[[]])}, r"variable|no ")
    return out


def verify_probes() -> list[Probe]:
    op = (EXAMPLES / "operation_ensemble_lift.toml").read_text()
    out: list[Probe] = []

    def add(id_, args, pattern, expect="refuse", outputs=()):
        out.append(
            Probe(
                f"verify-{id_}",
                "verify",
                ["verify", "buoy", "{tmp}/op.toml", *args],
                pattern,
                {"op.toml": op},
                expect=expect,
                outputs=list(outputs),
                usage_ok=True,
            )
        )

    for k, name in enumerate(("x.docx", "x", "x.csv.docx", "x.xlsx", "x.CSV.bak", "x.parquet.txt")):
        add(f"issues-{k}", ["--issues", "{tmp}/" + name], r"--issues", outputs=[name])
    for k, a in enumerate(("0", "-0", "0.0", "1.5", "nan", "inf", "-1", "0,0.5", "", "1e-400")):
        add(f"alpha-{k}", ["--alpha", a], r"--alpha")
    for k, p in enumerate(("2", "-0.1", "nan", "0.5,x")):
        add(f"p-accept-{k}", ["--p-accept", p], r"--p-accept")
    for k, g in enumerate(("-1", "nan", "1e308")):
        add(f"max-gap-{k}", ["--max-gap-h", g], r"--max-gap-h")
    add("issues-loop", ["--issues", "{tmp}/loop/x.csv"], r"loop", outputs=[])
    return out


def report_probes() -> list[Probe]:
    out: list[Probe] = []
    net = network()

    def add(id_, toml, pattern, expect="refuse", site="buoy", extra=None):
        out.append(
            Probe(
                f"report-{id_}",
                "report config",
                ["report", site, "--config", "{tmp}/r.toml", "--out", "{tmp}/r.html"],
                pattern,
                {"r.toml": toml, "n.toml": net, **(extra or {})},
                expect=expect,
                outputs=["r.html"],
            )
        )

    for k, s in enumerate(
        (
            '"Hourly"',
            '"hourly "',
            '"HOURLY"',
            "1",
            '["daily"]',
            '""',
            '"daily,"',
            '"1996-01-02T25:00"',
            '"step,daily"',
            '"1996-01-02,1996-01-02"',
            '"1800-01-01"',
            "true",
        )
    ):
        add(
            f"starts-{k}",
            f'[campaign]\nnetworks = ["n.toml"]\nstarts = {s}\n',
            r"campaign\.starts",
            # the words are read without case or outer blanks; a date given twice is one start
            expect="either" if k in (0, 1, 2, 9) else "refuse",
        )
    for k, v in enumerate(("[]", '["HS"]', '"hs"', '["hs", "hs"]', "[1]", '["Hs "]', '["wind"]')):
        # (the 300 h excerpt is too short for the climate section's joint model: also clear)
        add(
            f"climate-variables-{k}",
            f"[climate]\nvariables = {v}\n",
            r"climate\.variables|the joint model needs at least 500 sea states",
        )
        add(
            f"data-variables-{k}",
            f"[data]\nvariables = {v}\n",
            r"data\.variables",
            expect="either" if v == "[]" else "refuse",  # none: the section's tables only
        )
    for k, (sec, key, val) in enumerate(
        (
            ("scatter", "hs_bin_m", '"0.5"'),
            ("scatter", "hs_bin_m", "nan"),
            ("scatter", "hs_bin_m", "inf"),
            ("scatter", "hs_bin_m", "0"),
            ("scatter", "t_bin_s", "-1"),
            ("scatter", "heading_deg", "1e308"),
            ("scatter", "by", '"fortnight"'),
            ("scatter", "period", '"tm02"'),
            ("scatter", "limits", '["nosuch.csv"]'),
            ("scatter", "limits", '["/etc/passwd"]'),
            ("persistence", "thresholds_hs_m", "[nan]"),
            ("persistence", "thresholds_hs_m", "[0]"),
            ("persistence", "thresholds_hs_m", "[-1]"),
            ("persistence", "durations_h", "[inf]"),
            ("persistence", "durations_h", "[0]"),
            ("persistence", "max_gap_h", "-1"),
            ("persistence", "mode", '"bogus"'),
            ("persistence", "weibull", '"bogus"'),
            ("persistence", "criteria", '["hs <"]'),
            ("persistence", "criteria", '["bogus < 1"]'),
            ("persistence", "detail", '["hs < 1e999"]'),
            ("climate", "return_periods_y", "[0]"),
            ("climate", "return_periods_y", "[nan]"),
            ("climate", "return_periods_y", "[-5]"),
            ("climate", "seasons", '["winter=Foo-Bar"]'),
            ("climate", "exceedance_variable", '""'),
            ("campaign", "deadline_h", "0"),
            ("campaign", "deadline_h", "nan"),
            ("campaign", "deadline_h", "1e308"),
            ("campaign", "networks", "[]"),
            ("campaign", "networks", '["nosuch.toml"]'),
            ("campaign", "networks", '["/etc/passwd"]'),
            ("campaign", "by", '"decade"'),
            ("gonogo", "now", '"garbage"'),
            ("gonogo", "operations", '["nosuch.toml"]'),
            ("gonogo", "issued", '"yesterday"'),
        )
    ):
        body = f"[{sec}]\n{key} = {val}\n"
        if sec == "campaign" and key != "networks":
            body += 'networks = ["n.toml"]\n'
        add(f"field-{sec}-{key}-{k}", body, rf"{sec}\.{key}|{sec}|{key}")
    for k, top in enumerate(
        (
            'sections = ["bogus"]',
            'sections = ["data", "data"]',
            'sections = "data"',
            "summary = 5",
            'title = ""',
            "[bogus]",
            'sections = ["climate"]',
        )
    ):
        add(
            f"top-{k}",
            top + "\n[data]\n",
            r"sections|summary|title|bogus|climate|joint model",
            expect="either" if k == 4 else "refuse",  # an empty title: the site's name
        )
    for sec in ("climate", "scatter", "persistence", "data", "campaign"):
        body = f"[{sec}]\n" + ('networks = ["n.toml"]\n' if sec == "campaign" else "")
        add(
            f"one-sample-{sec}",
            body,
            r"one|needs a series|sample|step",
            site="one",
            expect="either" if sec == "data" else "refuse",
        )
    add(
        "fleet-1e300",
        '[campaign]\nnetworks = ["f.toml"]\nstarts = "1996-01-02"\n',
        r"f\.toml",
        extra={"f.toml": fleet(rate="1e300", mob="1e300")},
    )
    add(
        "fleet-dur-1e300",
        '[campaign]\nnetworks = ["f.toml"]\nstarts = "1996-01-02"\n',
        r"f\.toml",
        extra={"f.toml": fleet(dur="1e300")},
    )
    add(
        "network-dur-1e300",
        '[campaign]\nnetworks = ["m.toml"]\nstarts = "1996-01-02"\n',
        r"m\.toml",
        extra={"m.toml": network(dur="1e300")},
    )
    return out


def generic_probes() -> list[Probe]:
    out: list[Probe] = []

    def add(id_, argv, pattern, expect="refuse", files=None, links=None, outputs=(), usage_ok=True):
        out.append(
            Probe(
                f"generic-{id_}",
                "generic error",
                argv,
                pattern,
                files or {},
                links=links or {},
                expect=expect,
                outputs=list(outputs),
                usage_ok=usage_ok,
            )
        )

    net = {"n.toml": network()}
    for cmd in (
        ["persistence", "one", "--hs", "2"],
        ["windows", "one", "--hs", "2", "--durations", "6"],
        ["scatter", "one"],
        ["extremes", "one"],
        ["operability", "one", "--limit", "hs_max=2"],
        ["statistics", "one"],
        ["climate", "hours-below", "one"],
        ["climate", "window-starts", "one"],
        ["contours", "one"],
        ["design", "one", "--duration-h", "12"],
        ["simulate", "one", "{tmp}/n.toml"],
        ["campaign", "one", "{tmp}/n.toml"],
        ["synth", "fit", "one"],
        ["tide", "fit", "one"],
        ["alpha", "--t-pop", "12", "--op-lim", "2"],
        ["info", "one"],
        ["export", "one", "--to", "{tmp}/o.csv"],
    ):
        add(
            "one-sample-" + "-".join(c for c in cmd[:2] if "{" not in c),
            cmd,
            r"one|sample|step|series|\w",
            expect="either",
            files=net,
        )
    loop = {"loop": "loop"}
    for k, cmd in enumerate(
        (
            ["report", "buoy", "--config", "{tmp}/r.toml", "--out", "{tmp}/loop/r.html"],
            [
                "report",
                "buoy",
                "--config",
                "{tmp}/r.toml",
                "--out",
                "{tmp}/r.html",
                "--tables",
                "{tmp}/loop/t",
            ],
            ["export", "buoy", "--to", "{tmp}/loop/o.csv"],
            ["simulate", "buoy", "{tmp}/n.toml", "--per-start", "{tmp}/loop/p.csv"],
            ["limits", "barge-hit", "--hoist-speed", "0.3", "--out", "{tmp}/loop/l.csv"],
            ["demo", "--out", "{tmp}/loop"],
            ["grid", "add", "g", "{tmp}/loop"],
            ["ingest", "{tmp}/loop", "--site", "x"],
            ["operability", "buoy", "--limit", "{tmp}/loop"],
            ["network", "check", "{tmp}/loop"],
            ["gonogo", "buoy", "{tmp}/loop"],
        )
    ):
        add(
            f"symlink-loop-{k}",
            cmd,
            r"loop|symlink|cannot",
            files={"r.toml": "[data]\n", **net},
            links=loop,
            outputs=["r.html"],
        )
    for k, cmd in enumerate(
        (
            ["persistence", "buoy", "--hs", "1e308"],
            ["windows", "buoy", "--hs", "2", "--durations", "87660"],
            ["windows", "buoy", "--hs", "0.0000001", "--durations", "1"],
            ["scatter", "buoy", "--hs-step", "0.01", "--t-step", "0.1"],
            ["extremes", "buoy", "--return-periods", "10000"],
            ["extremes", "buoy", "--threshold-quantile", "0.999999"],
            ["operability", "buoy", "--limit", "hs_max=1e308"],
            ["operability", "buoy", "--limit", "hs_max=inf"],
            ["operability", "buoy", "--limit", "hs_max=nan"],
            ["operability", "buoy", "--limit", "hs_max=-1"],
            ["operability", "buoy", "--limit", "bogus_max=1"],
            ["operability", "buoy", "--gamma", "1e308"],
            ["operability", "buoy", "--gamma", "0"],
            ["alpha", "--t-pop", "1e308", "--op-lim", "2"],
            ["limits", "barge-hit", "--hoist-speed", "1e-300"],
            ["design", "buoy", "--duration-h", "1e308"],
            ["statistics", "buoy", "--variable", "bogus"],
            ["persistence", "buoy", "--criterion", "hs < 1e400"],
            ["persistence", "buoy", "--criterion", "hs << 2"],
            ["persistence", "buoy", "--start", "2262-04-10", "--hs", "2"],
            ["export", "buoy", "--to", "{tmp}/o.docx"],
            ["export", "nosuch", "--to", "{tmp}/o.csv"],
            ["info", "nosuch"],
            ["history", "--limit", "0"],
            ["synth", "fit", "buoy", "--years", "1e308"],
        )
    ):
        add(f"values-{k}", cmd, r"\w", expect="either", files=net)
    return out


def service_probes() -> list[Probe]:
    op = 'name = "{name}"\nt_pop_h = 12\n[limits.hs]\nop_lim = 2.0\nalpha = 0.8\n'
    out: list[Probe] = []

    def job(ops, sched="interval_s = 60", extra="", outdir="out"):
        listed = ", ".join(f'"{o}.toml"' for o in ops)
        return (
            f'[[job]]\nname = "a"\n{sched}\nsite = "buoy"\noperations = [{listed}]\n'
            f'output_dir = "{outdir}"\n{extra}'
        )

    def add(id_, cfg, names: dict, pattern, expect="refuse", links=None):
        out.append(
            Probe(
                f"service-{id_}",
                "service config",
                ["run-job", "a", "--config", "{tmp}/s.toml", "--now", "1996-01-05T00:00Z"],
                pattern,
                {"s.toml": cfg, **{f"{k}.toml": op.format(name=v) for k, v in names.items()}},
                links=links or {},
                expect=expect,
            )
        )

    pairs = (
        ("spool lift", "spool_lift"),
        ("spool lift", "spool  lift"),
        ("a:b", "a_b"),
        ("a*b", "a?b"),
        ("Lift", "lift"),
        ("LIFT", "lift"),
        ("lift", "lift"),
        ("ÄB", "äb"),
        ("a\u00a0b", "a b"),
        ("lift.json", "lift"),
        ("a<b", "a>b"),
        ("x|y", 'x"y'),
        ("é", "e\u0301"),
    )
    for k, (a, b) in enumerate(pairs):
        add(
            f"collide-{k}",
            job(["a", "b"]),
            {"a": a, "b": b},
            r"both name the report file|collid|same",
            expect="either" if k in (9, 12) else "refuse",  # lift.json.json; two stems
        )
    for k, cron in enumerate(
        (
            "0 0 30 2 *",
            "0 0 31 11 *",
            "0 0 31 9,11 *",
            "0 0 30,31 2 *",
            "60 0 * * *",
            "0 24 * * *",
            "0 0 0 * *",
            "0 0 * 13 *",
            "* * * * * *",
            "@yearly",
            "",
            "0 0 31 2-2 *",
            "0 0 32 * *",
            "*/0 * * * *",
            "0 0 1-31/40 * *",
        )
    ):
        add(f"cron-{k}", job(["a"], sched=f'cron = "{cron}"'), {"a": "lift"}, r"cron")
    add("cron-leap", job(["a"], sched='cron = "0 0 29 2 *"'), {"a": "lift"}, None, expect="either")
    for k, iv in enumerate(("0", "-1", "1e20", "nan", "inf", '"60"', "0.5")):
        add(f"interval-{k}", job(["a"], sched=f"interval_s = {iv}"), {"a": "lift"}, r"interval_s")
    add(
        "both-schedules",
        job(["a"], sched='cron = "0 0 * * *"\ninterval_s = 60'),
        {"a": "lift"},
        r"cron|interval",
    )
    add("no-schedule", job(["a"], sched=""), {"a": "lift"}, r"cron|interval")
    for k, extra in enumerate(
        (
            "misfire_grace_s = 0",
            "settle_s = -1",
            "settle_s = nan",
            'ingest = { glob = "" }',
            'ingest = { glob = "/etc/*", kind = "bogus" }',
            "forecast_dataset = 5",
            "bogus = 1",
        )
    ):
        add(f"job-field-{k}", job(["a"], extra=extra + "\n"), {"a": "lift"}, r"\w")
    add("output-loop", job(["a"], outdir="loop/o"), {"a": "lift"}, r"loop", links={"loop": "loop"})
    add(
        "output-outside", job(["a"], outdir="/tmp/../etc"), {"a": "lift"}, r"output_dir|output_root"
    )
    add("op-missing", job(["zz"]), {"a": "lift"}, r"zz\.toml")
    add("job-unknown", job(["a"]).replace('name = "a"', 'name = "b"'), {"a": "lift"}, r"\ba\b|job")
    return out


def disk_probes() -> list[Probe]:
    out: list[Probe] = []
    for k, (argv, name) in enumerate(
        (
            (["report", "buoy", "--config", "{tmp}/r.toml", "--out", "{tmp}/r.html"], "r.html"),
            (["report", "buoy", "--config", "{tmp}/r.toml", "--out", "{tmp}/r.pdf"], "r.pdf"),
            (["export", "buoy", "--to", "{tmp}/o.csv"], "o.csv"),
            (["export", "buoy", "--to", "{tmp}/o.nc"], "o.nc"),
            (["export", "buoy", "--to", "{tmp}/o.parquet"], "o.parquet"),
            (["simulate", "buoy", "{tmp}/n.toml", "--per-start", "{tmp}/p.csv"], "p.csv"),
            (["limits", "barge-hit", "--hoist-speed", "0.3", "--out", "{tmp}/l.csv"], "l.csv"),
            (
                [
                    "gonogo",
                    "buoy",
                    "{tmp}/op.toml",
                    "--candidates",
                    "{tmp}/c.csv",
                    "--now",
                    "1996-01-01T08:00Z",
                    "--start",
                    "1996-01-01T09:00Z",
                ],
                "c.csv",
            ),
        )
    ):
        out.append(
            Probe(
                f"disk-full-{k}-{name}",
                "disk full",
                argv,
                re.escape(name) + r".*(cannot write|file too large|no space)",
                {
                    "r.toml": "[data]\n",
                    "n.toml": network(),
                    "op.toml": (EXAMPLES / "operation_ensemble_lift.toml").read_text(),
                },
                outputs=[name],
                fsize=64,  # bytes: every output is larger
                expect="refuse",
            )
        )
    return out


@functools.lru_cache(maxsize=1)
def all_probes() -> list[Probe]:
    return [
        *archive_probes(),
        *grib_probes(),
        *echo_probes(),
        *check_probes(),
        *grid_probes(),
        *verify_probes(),
        *report_probes(),
        *generic_probes(),
        *service_probes(),
        *disk_probes(),
    ]


# ------------------------------------------------------------------------------------ running


def build_store(folder: Path) -> Path:
    """The base store: 'buoy' (the real NDBC 44007 excerpt, hourly), 'one' (its first sample),
    and an ensemble forecast archive of 'buoy' (4 issues x 3 members, 13 h)."""
    folder.mkdir(parents=True, exist_ok=True)
    db = folder / "base.duckdb"
    lines = CSV.decode().splitlines()
    (folder / "A.txt").write_text("\n".join(lines) + "\n")
    (folder / "one.txt").write_text("\n".join(lines[:2]) + "\n")
    (folder / "fc.nc").write_bytes(nc(archive()))
    for args in (
        [
            "ingest",
            str(folder / "A.txt"),
            "--site",
            "buoy",
            "--kind",
            "measured",
            "--lat",
            "43.5",
            "--lon",
            "-70.1",
        ],
        ["ingest", str(folder / "one.txt"), "--site", "one", "--kind", "measured"],
        [
            "ingest",
            str(folder / "fc.nc"),
            "--site",
            "buoy",
            "--kind",
            "forecast",
            "--dataset",
            "ens",
        ],
    ):
        r = _wxops(["--db", str(db), *args], timeout=300)
        if r.returncode != 0:
            raise SystemExit(f"base store: {args}: {r.stderr}")
    return db


def _wxops(argv, timeout=TIMEOUT_S, fsize=None, cwd=None):
    def limit():
        if fsize is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))

    return subprocess.run(
        [sys.executable, "-m", "wxops.cli", *argv],
        capture_output=True,
        text=True,
        timeout=timeout,
        preexec_fn=limit,
        cwd=cwd,
        env={**os.environ, "PYTHONWARNINGS": "default", "COLUMNS": "200"},
    )


def _fingerprint(db: Path) -> tuple:
    import duckdb

    con = duckdb.connect(str(db), read_only=True)
    try:
        tables = con.execute("SELECT table_name FROM information_schema.tables").fetchall()
        return tuple(
            (t, con.execute(f'SELECT count(*), coalesce(sum(hash(x)), 0) FROM "{t}" x').fetchone())
            for (t,) in sorted(tables)
            if t != "runs"
        )
    finally:
        con.close()


def fingerprint(db: Path) -> str:
    """Every row of every table of the store (the service's runs aside), read in a child process
    (the prober itself never opens DuckDB, so its forks hold no DuckDB thread)."""
    return _in_child(lambda: repr(_fingerprint(db)), timeout=120)[1]


def _in_child(fn, timeout: float, fsize: int | None = None, cwd: Path | None = None):
    """Run ``fn`` in a forked child (the prober's imports already loaded): (exit code or None on
    timeout, what it printed to stdout, to stderr). ``fn`` returns text printed to stdout."""
    with tempfile.TemporaryDirectory() as d:
        o, e = Path(d) / "out", Path(d) / "err"
        # under a file size limit stderr is a pipe (a pipe has no size limit; the message is a
        # few hundred bytes, well inside the pipe's buffer)
        err_r, err_w = os.pipe() if fsize else (None, None)
        pid = os.fork()
        if pid == 0:  # the child: its fds 1 and 2 to files, as a subprocess would have them
            code = 70
            try:
                # under a file size limit, stdout goes to /dev/null (a device: no limit), so
                # that only the command's own files meet the "full disk"
                fo = os.open(os.devnull if fsize else o, os.O_WRONLY | os.O_CREAT)
                fe = err_w if fsize else os.open(e, os.O_WRONLY | os.O_CREAT)
                os.dup2(fo, 1)
                os.dup2(fe, 2)
                sys.stdout = open(1, "w", closefd=False)  # noqa: SIM115
                sys.stderr = open(2, "w", closefd=False)  # noqa: SIM115
                if cwd is not None:
                    os.chdir(cwd)
                if fsize is not None:
                    resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))
                try:
                    text = fn()
                    if text:
                        sys.stdout.write(text)
                    code = 0
                except SystemExit as exc:
                    code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
                except BaseException:
                    import traceback

                    traceback.print_exc()
                    code = 1
                sys.stdout.flush()
                sys.stderr.flush()
            finally:
                os._exit(code)
        t0 = time.monotonic()
        while True:
            done, status = os.waitpid(pid, os.WNOHANG)
            if done:
                code = os.waitstatus_to_exitcode(status)
                break
            if time.monotonic() - t0 > timeout:
                os.kill(pid, 9)
                os.waitpid(pid, 0)
                code = None
                break
            time.sleep(0.02)
        read = lambda f: f.read_text(errors="replace") if f.exists() else ""
        if err_r is not None:
            os.close(err_w)
            with os.fdopen(err_r, "rb") as f:
                return code, "", f.read().decode(errors="replace")
        return code, read(o), read(e)


def run_wxops(argv: list[str], timeout: float = TIMEOUT_S, fsize=None, cwd=None):
    """``wxops ARGV`` as its console script runs it, in a forked child."""

    def cli_main():
        from wxops.cli import main as wxops_main

        sys.argv = ["wxops", *argv]
        wxops_main()

    return _in_child(cli_main, timeout, fsize, cwd)


def classify(p: Probe, code: int | None, out: str, err: str, changed: bool, half: list[str]) -> str:
    text = out + err
    if code is None:
        return "hang"
    if "Traceback" in text:
        return "traceback"
    if SECRET.lower() in text.lower() or "root:x:0:0" in text:
        return "echo"
    if code != 0 and changed:
        return "changed"
    if code != 0 and half:
        return "half-written"
    if code == 0:
        if p.expect == "refuse":
            return "accepted"
        if p.check and not re.search(p.check, out):
            return "wrong"
        return "right"
    lines = [ln for ln in err.rstrip("\n").split("\n") if ln.strip()]
    if code == 2 and p.usage_ok and any(ln.startswith("Error: ") for ln in lines):
        return "clear"
    errs = [ln for ln in lines if ln.startswith("error: ")]
    if code != 1 or not errs:
        return "no-error-line"
    if "unexpected " in errs[0] and "--debug" in errs[0]:
        return "unexpected"
    if (
        not lines[0].startswith("error: ")
        or any(not (ln.startswith("  ") or ln.startswith("error: ")) for ln in lines[1:])
        or len(errs) > 1
    ):
        return "noisy"
    if p.pattern and not re.search(p.pattern, "\n".join(lines)[len("error: ") :]):
        return "unclear"
    return "clear"


def run_in_process(argv: list[str], cwd: Path) -> tuple[int, str, str]:
    """``wxops ARGV`` through click's test runner in this process (the default tier's sample: no
    interpreter start-up, no timeout, no file size limit)."""
    from click.testing import CliRunner

    from wxops.cli import cli

    here = os.getcwd()
    os.chdir(cwd)
    try:
        r = CliRunner().invoke(cli, argv)
    finally:
        os.chdir(here)
    err = r.stderr
    if r.exception is not None and not isinstance(r.exception, SystemExit):
        import traceback

        err += "".join(traceback.format_exception(r.exception))
    return r.exit_code, r.stdout, err


def run_subprocess(argv: list[str], fsize: int | None, cwd: Path) -> tuple[int | None, str, str]:
    """``wxops ARGV`` in a fresh interpreter (the slow tier: a test process may hold DuckDB's
    threads, which a fork would copy mid-lock)."""
    try:
        r = _wxops(argv, fsize=fsize, cwd=cwd)
    except subprocess.TimeoutExpired as e:
        return None, str(e.stdout or ""), str(e.stderr or "")
    return r.returncode, r.stdout, r.stderr


def run_probe(p: Probe, base_db: Path, root: Path, mode: str = "fork") -> dict:
    """Run one case on a copy of the base store and classify it (:func:`classify`).

    ``mode``: ``fork`` (the script: a fork of this process per case), ``subprocess`` or
    ``in-process`` (click's test runner).
    """
    in_process = mode == "in-process"
    fingerprint_of = fingerprint if mode == "fork" else (lambda db: repr(_fingerprint(db)))
    tmp = root / re.sub(r"[^\w.-]", "_", p.id)
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    db = tmp / "s.duckdb"
    shutil.copy(base_db, db)
    for name, body in p.files.items():
        if body == "<fifo>":
            os.mkfifo(tmp / name)
            continue
        (tmp / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp / name).write_bytes(body if isinstance(body, bytes) else body.encode())
    for name, target in p.links.items():
        (tmp / name).symlink_to(target)
    before_files = {o: (tmp / o).read_bytes() if (tmp / o).is_file() else None for o in p.outputs}
    before = fingerprint_of(db)
    argv = ["--db", str(db), *[a.format(tmp=tmp) for a in p.argv]]
    t0 = time.monotonic()
    if in_process:
        code, out, err = run_in_process(argv, tmp)
    elif mode == "subprocess":
        code, out, err = run_subprocess(argv, p.fsize, tmp)
    else:
        code, out, err = run_wxops(argv, fsize=p.fsize, cwd=tmp)
    secs = time.monotonic() - t0
    changed = fingerprint_of(db) != before if code is not None else False
    half = [
        o
        for o, was in before_files.items()
        if ((tmp / o).exists() and not (tmp / o).is_dir())
        and ((tmp / o).read_bytes() if (tmp / o).is_file() else b"") != was
    ]
    left = [q.name for q in tmp.iterdir() if q.name.endswith(".tmp") or ".tmp." in q.name]
    if code not in (0, None):
        half += left
    outcome = classify(p, code, out, err, changed, half)
    res = {
        "id": p.id,
        "kind": p.kind,
        "outcome": outcome,
        "exit": code,
        "seconds": round(secs, 2),
        "stderr": err.strip()[-600:],
        "stdout": out.strip()[:300] if outcome not in GOOD else "",
    }
    if outcome in GOOD:
        shutil.rmtree(tmp, ignore_errors=True)
    else:
        (tmp / "probe_result.json").write_text(json.dumps(res, indent=1))
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--only", default="")
    ap.add_argument("--every", type=int, default=1)
    ap.add_argument("--out", default="")
    ap.add_argument("--root", default="")
    ap.add_argument("--list", action="store_true")
    a = ap.parse_args(argv)
    only = a.only.split(",")  # any of several substrings
    probes = [p for p in all_probes() if any(o in p.id for o in only)][:: a.every]
    assert len({p.id for p in probes}) == len(probes), "probe ids must be unique"
    if a.list:
        for p in probes:
            print(p.id)
        print(len(probes), "cases")
        return 0
    root = Path(a.root or tempfile.mkdtemp(prefix="wxops-probe-"))
    import wxops.cli
    import wxops.weather.readers.grib

    base = build_store(root / "_base")
    t0 = time.monotonic()
    with ThreadPoolExecutor(a.jobs) as ex:
        results = list(ex.map(lambda p: run_probe(p, base, root), probes))
    table = Counter(r["outcome"] for r in results)
    by_kind: dict[str, Counter] = {}
    for r in results:
        by_kind.setdefault(r["kind"], Counter())[r["outcome"]] += 1
    print(f"{len(results)} cases in {time.monotonic() - t0:.0f} s")
    for k, c in sorted(by_kind.items()):
        print(f"  {k:22s} " + ", ".join(f"{o} {n}" for o, n in sorted(c.items())))
    print("outcome table:")
    for o, n in table.most_common():
        print(f"  {o:15s} {n}")
    bad = [r for r in results if r["outcome"] not in GOOD]
    for r in bad:
        print(f"--- {r['id']}: {r['outcome']} (exit {r['exit']}, {r['seconds']} s)")
        print("    " + (r["stderr"] or r["stdout"]).replace("\n", "\n    ")[:700])
    good = len(results) - len(bad)
    print(f"clear or right: {good}/{len(results)} ({100 * good / max(1, len(results)):.1f} %)")
    if a.out:
        Path(a.out).write_text(json.dumps(results, indent=1))
    return 0 if not bad else 1


if __name__ == "__main__":
    raise SystemExit(main())
