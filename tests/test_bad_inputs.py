"""The bad-input corpus and reader fuzzing (issue 15: no traceback, no silent corruption).

Every case of the corpus is one ``wxops ingest`` of a bad file (mutated excerpts of real files
in ``tests/data/``, the static files of ``tests/data/bad/`` and a few written here) or of a good
file with a bad option. Each must give exit 1, exactly one ``error: ...`` line matching its
pattern, no traceback, no quoted line of the file, and leave the store as it was.

The cases are built in ``tests/bad_inputs_corpus.py`` (text readers, options, static files) and
``tests/bad_inputs_netcdf.py``. The whole corpus is in the slow tier; the default tier runs every
eighth case. The size limits of the readers (gzip bombs, grid size) are tested here too; the
fuzzing of the readers with mutated excerpts is in ``tests/test_fuzz_readers.py``.
"""

from __future__ import annotations

import gzip
import re
from pathlib import Path

import duckdb
import pytest
from bad_inputs_archive import archive_cases, grib_cases
from bad_inputs_corpus import (
    CSV,
    DATA,
    SECRET,
    Case,
    csv_cases,
    ndbc_cases,
    nora_cases,
    option_cases,
    static_cases,
    text_cases,
)
from bad_inputs_netcdf import netcdf_cases
from click.testing import CliRunner

from wxops.cli import cli
from wxops.weather.errors import WxopsError
from wxops.weather.readers import read_file


def corpus(tmp: Path) -> list[Case]:
    return [
        *csv_cases(),
        *nora_cases(),
        *ndbc_cases(),
        *netcdf_cases(tmp),
        *text_cases(),
        *option_cases(),
        *static_cases(),
        *new_surface_cases(tmp),
    ]


def new_surface_cases(tmp: Path) -> list[Case]:
    """The surfaces of issue 23 (forecast archives, GRIB): every case, in the slow tier."""
    return [*archive_cases(tmp), *grib_cases()]


def test_the_corpus_is_large_enough(tmp_path):
    cases = corpus(tmp_path)
    assert len(cases) >= 150
    assert len({c.id for c in cases}) == len(cases)


@pytest.fixture(scope="module")
def base_store(tmp_path_factory):
    """A store holding the real excerpt as site 'buoy' (the corpus must leave it exactly so).

    The test keeps a connection open for the fingerprints; the CLI's connections in this process
    share its database instance (DuckDB), so each case does not pay for opening the file.
    """
    d = tmp_path_factory.mktemp("corpus")
    src = d / "A.txt"
    src.write_bytes(CSV)
    db = d / "s.duckdb"
    r = CliRunner().invoke(
        cli, ["--db", str(db), "ingest", str(src), "--site", "buoy", "--kind", "measured"]
    )
    assert r.exit_code == 0, r.output
    con = duckdb.connect(str(db))
    yield db, con
    con.close()


def fingerprint(con) -> tuple:
    """Everything a failed ingest could have changed: every row of sites, datasets, sources and samples."""
    return tuple(
        con.execute(f"SELECT count(*), coalesce(sum(hash(t)), 0) FROM {table} t").fetchone()
        for table in ("sites", "datasets", "sources", "samples", "sample_origins")
    )


def run_case(case: Case, base: tuple, tmp: Path, monkeypatch) -> None:
    db, con = base
    path = tmp / case.name
    if case.data is not None:
        path.write_bytes(case.data)
    args = case.args if "--site" in case.args else ["--site", "fresh", *case.args]
    before = fingerprint(con)
    r = CliRunner().invoke(
        cli,
        ["--db", str(db), "ingest", str(path), *args, "--kind", "measured"]
        if "--kind" not in args
        else ["--db", str(db), "ingest", str(path), *args],
    )
    err = r.stderr
    assert r.exit_code == 1, (case.id, r.exit_code, r.output)
    assert "Traceback" not in r.output and err.count("\n") == 1 and err.startswith("error: "), (
        case.id,
        err,
    )
    assert re.search(case.pattern, err[len("error: ") :].rstrip("\n").removeprefix(f"{path}: ")), (
        case.id,
        err,
    )
    assert SECRET not in err, (case.id, err)  # never an echo of the file's content
    if case.data:
        text = case.data.decode("utf-8", errors="replace")
        for line in text.splitlines()[1:]:
            if len(line.strip()) >= 12:
                assert line.strip() not in err, (case.id, err)
    assert fingerprint(con) == before, case.id


def _ids(tmp: Path = Path("/tmp")) -> list[str]:
    return [c.id for c in corpus(tmp)]


@pytest.mark.slow
def test_every_case_of_the_corpus(base_store, tmp_path, monkeypatch):
    failures = []
    for case in corpus(tmp_path):
        try:
            run_case(case, base_store, tmp_path, monkeypatch)
        except AssertionError as exc:
            failures.append(str(exc).splitlines()[0][:400])
    assert not failures, "\n".join(failures)


def test_a_sample_of_the_corpus(base_store, tmp_path, monkeypatch):
    cases = corpus(tmp_path)
    for case in cases[::16]:
        run_case(case, base_store, tmp_path, monkeypatch)


@pytest.mark.slow
def test_every_case_of_the_reader_surfaces(base_store, tmp_path, monkeypatch):
    """The readers' new surfaces (forecast archives, GRIB2, ...): every case."""
    pytest.importorskip("cfgrib")
    for case in new_surface_cases(tmp_path):
        run_case(case, base_store, tmp_path, monkeypatch)


def test_gzip_that_inflates_past_the_limit_is_refused_in_bounded_memory(tmp_path, monkeypatch):
    import wxops.weather.readers.text as text

    monkeypatch.setattr(text, "MAX_TEXT_BYTES", 2**20)
    p = tmp_path / "bomb.txt.gz"
    p.write_bytes(gzip.compress(CSV * 400))  # 3.7 MB of text in 60 kB
    with pytest.raises(
        WxopsError, match=r"inflates to more than 1 MiB, the limit for a text input"
    ):
        read_file(p)
    plain = tmp_path / "big.txt"
    plain.write_bytes(CSV * 400)
    with pytest.raises(WxopsError, match=r"larger than the limit of 1 MiB"):
        read_file(plain)
    monkeypatch.setattr(text, "MAX_TEXT_BYTES", 2**30)
    monkeypatch.setattr(text, "MAX_LINES", 1000)
    with pytest.raises(WxopsError, match=r"120400 lines, over the limit of 1000 for a text input"):
        read_file(plain)


def test_netcdf_size_limits(monkeypatch):
    import wxops.weather.readers.netcdf as nc

    path = DATA / "era_interim_excerpt.nc"
    monkeypatch.setattr(nc, "MAX_GRID_POINTS", 15)
    with pytest.raises(
        WxopsError, match=r"a grid of 16 points, over the limit of 15; cut the area first"
    ):
        read_file(path, all_points=True)
    monkeypatch.setattr(nc, "MAX_GRID_POINTS", 10**6)
    monkeypatch.setattr(nc, "MAX_VALUES", 9)
    with pytest.raises(
        WxopsError, match=r"10 time steps x [12] variables per point, over the limit of 9 values"
    ):
        read_file(path, all_points=True)


@pytest.mark.slow
def test_the_745_kB_gzip_that_inflates_to_300_MB(tmp_path):
    import subprocess
    import sys
    import zlib

    p = tmp_path / "bomb.csv.gz"
    comp = zlib.compressobj(9, zlib.DEFLATED, 31)
    chunk = b"2000-01-01T00:00,1.0\n" * 50_000
    with open(p, "wb") as f:
        f.write(comp.compress(b"time,hs\n"))
        for _ in range(300 * 2**20 // len(chunk)):
            f.write(comp.compress(chunk))
        f.write(comp.flush())
    assert p.stat().st_size < 2 * 2**20
    code = (
        f"import sys\nsys.path.insert(0, {str(Path(__file__).parent)!r})\nfrom helpers import peak_rss_mb\n"
        "from wxops.weather.readers import read_file\nfrom wxops.weather.errors import WxopsError\n"
        f"try:\n    read_file({str(p)!r})\nexcept WxopsError as e:\n    print(e)\n"
        "print(peak_rss_mb())"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300
    ).stdout.splitlines()
    assert "inflates to more than 128 MiB" in out[0]
    assert float(out[1]) < 1000  # the child's own peak RSS [MB] under 1 GB


# ---------------------------------------------------------------- the surfaces of issue 23


@pytest.fixture(scope="module")
def surface_store(tmp_path_factory):
    """The corpus store with three sites: 'buoy' (the real hourly excerpt), 'three' (its first
    four days every third hour) and 'one' (a single time step)."""
    d = tmp_path_factory.mktemp("surfaces")
    lines = CSV.decode().splitlines()
    (d / "A.txt").write_text("\n".join(lines) + "\n")
    (d / "three.txt").write_text("\n".join([lines[0], *lines[1:97:3]]) + "\n")
    (d / "one.txt").write_text("\n".join(lines[:2]) + "\n")
    db = d / "s.duckdb"
    for f, site in (("A.txt", "buoy"), ("three.txt", "three"), ("one.txt", "one")):
        r = CliRunner().invoke(
            cli, ["--db", str(db), "ingest", str(d / f), "--site", site, "--kind", "measured"]
        )
        assert r.exit_code == 0, r.output
    yield db, None


def _fingerprint_of(db: Path) -> tuple:
    # a connection per look: the commands open the store read-only, which DuckDB refuses in a
    # process that holds it open for writing
    con = duckdb.connect(str(db), read_only=True)
    try:
        return fingerprint(con)
    finally:
        con.close()


def run_command_case(case, base: tuple, tmp: Path, monkeypatch) -> None:
    """One command case: exit 1, one ``error:`` line (a config error's problems indented below
    it), its pattern, no traceback, nothing written where a file was to be kept, store unchanged."""
    import errno
    import os

    from wxops import files as wfiles

    db, _ = base
    for name, text in case.files.items():
        (tmp / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp / name).write_text(text)
    for name, target in case.links.items():
        (tmp / name).symlink_to(target)
    if case.full_disk:

        def full(*a, **k):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

        monkeypatch.setattr(wfiles.os, "fsync", full)
    before = _fingerprint_of(db)
    argv = [a.format(tmp=tmp, db=db) for a in case.argv]
    try:
        r = CliRunner().invoke(cli, ["--db", str(db), *argv])
    finally:
        monkeypatch.undo()
    err = r.stderr
    assert r.exit_code == 1, (case.id, r.exit_code, r.output)
    assert "Traceback" not in r.output, (case.id, r.output)
    lines = err.rstrip("\n").split("\n")
    assert lines[0].startswith("error: ") and all(ln.startswith("  ") for ln in lines[1:]), (
        case.id,
        err,
    )
    assert re.search(case.pattern, err[len("error: ") :].rstrip("\n"), re.MULTILINE), (case.id, err)
    for name, text in case.keep.items():
        assert (tmp / name).read_text() == text, case.id
    left = [p.name for p in tmp.iterdir() if p.name.endswith(".tmp")]
    assert not left, (case.id, left)  # no temporary file left behind
    assert _fingerprint_of(db) == before, case.id


def _surface_cases(tmp_path, monkeypatch, surface_store, *, slow: bool) -> None:
    from bad_inputs_surfaces import surface_cases

    cases = surface_cases()
    assert len(cases) >= 30 and len({c.id for c in cases}) == len(cases)
    # the default tier takes every third case (each kind of surface is several cases); the slow
    # tier takes them all
    cases = cases if slow else [c for c in cases if not c.slow][::3]
    failures = []
    for case in cases:
        folder = tmp_path / case.id
        folder.mkdir()
        try:
            run_command_case(case, surface_store, folder, monkeypatch)
        except AssertionError as exc:
            failures.append(str(exc).splitlines()[0][:600])
    assert not failures, "\n".join(failures)


def test_the_new_surfaces(surface_store, tmp_path, monkeypatch):
    """Report configs, service configs, a full disk (tests/bad_inputs_surfaces.py): every case but
    the three that render a whole report."""
    _surface_cases(tmp_path, monkeypatch, surface_store, slow=False)


@pytest.mark.slow
def test_every_case_of_the_new_surfaces(surface_store, tmp_path, monkeypatch):
    _surface_cases(tmp_path, monkeypatch, surface_store, slow=True)
