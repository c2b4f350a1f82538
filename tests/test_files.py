"""Every file the CLI writes goes through one atomic writer (wxops.files, issue 23): on a full disk
the previous file is intact, no temporary file is left, and the one error line names the target."""

from __future__ import annotations

import errno
import io
import os

import pandas as pd
import pytest
from click.testing import CliRunner

from wxops import files
from wxops.cli import cli
from wxops.weather.errors import InputError

ENOSPC = OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


class _FullDisk(io.RawIOBase):
    """A file object whose writes fail as on a full disk (after the temporary file exists)."""

    def __init__(self, fd: int):
        self.fd = fd

    def writable(self) -> bool:
        return True

    def write(self, b) -> int:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def close(self) -> None:
        os.close(self.fd)
        super().close()


def _full_disk(monkeypatch) -> None:
    monkeypatch.setattr(files.os, "fdopen", lambda fd, *a, **k: _FullDisk(fd))


@pytest.mark.parametrize("where", ["write", "fsync", "replace"])
def test_full_disk_keeps_the_previous_file_and_names_the_target(tmp_path, monkeypatch, where):
    target = tmp_path / "r.html"
    files.write_file(target, "previous")
    if where == "write":
        _full_disk(monkeypatch)
    else:

        def fail(*a, **k):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

        monkeypatch.setattr(files.os, where, fail)
    with pytest.raises(InputError) as e:
        files.write_file(target, "new " * 1000)
    assert str(e.value) == (
        f"{target}: cannot write: no space left on device (disk full); the previous file is "
        "unchanged"
    )
    monkeypatch.undo()
    assert target.read_text() == "previous"
    assert [p.name for p in tmp_path.iterdir()] == ["r.html"]  # no temporary file left


def test_write_with_a_path_writer_is_atomic_too(tmp_path):
    target = tmp_path / "x.parquet"

    def half_then_full(p):
        p.write_bytes(b"PAR1 half a file")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    with pytest.raises(InputError, match=r"x.parquet: cannot write: no space left .* nothing was"):
        files.write_with(target, half_then_full)
    assert list(tmp_path.iterdir()) == []
    files.write_with(target, lambda p: pd.DataFrame({"a": [1.0]}).to_parquet(p))
    assert pd.read_parquet(target)["a"].tolist() == [1.0]
    with pytest.raises(InputError, match="nope/y.csv: cannot write: folder .* does not exist"):
        files.write_file(tmp_path / "nope" / "y.csv", "a")


@pytest.fixture(scope="module")
def small_db(tmp_path_factory):
    """Two days of hourly hs/tz at site 'buoy'."""
    from wxops.weather.ingest import ingest_files
    from wxops.weather.store import Store

    d = tmp_path_factory.mktemp("files")
    t = pd.date_range("2020-01-01", periods=48, freq="h", tz="UTC")
    pd.DataFrame({"time": t.strftime("%Y-%m-%dT%H:%MZ"), "hs": 1.0, "tz": 6.0}).to_csv(
        d / "b.csv", index=False
    )
    with Store(d / "w.duckdb") as s:
        ingest_files(s, [d / "b.csv"], site="buoy", kind="measured", progress=False)
    (d / "r.toml").write_text("[data]\n")
    return d


def _run(db, *args):
    return CliRunner().invoke(cli, ["--db", str(db), *args])


def test_report_on_a_full_disk_leaves_the_previous_html_and_names_it(
    small_db, tmp_path, monkeypatch
):
    out = tmp_path / "report.html"
    out.write_text("<html>the previous report</html>")
    _full_disk(monkeypatch)
    r = _run(
        small_db / "w.duckdb",
        "report",
        "buoy",
        "--config",
        str(small_db / "r.toml"),
        "--out",
        str(out),
    )
    monkeypatch.undo()
    assert r.exit_code == 1
    lines = [ln for ln in r.output.splitlines() if ln.startswith("error:")]
    assert lines == [
        f"error: {out}: cannot write: no space left on device (disk full); the previous file is "
        "unchanged"
    ]
    assert out.read_text() == "<html>the previous report</html>"
    assert [p.name for p in tmp_path.iterdir()] == ["report.html"]


def test_export_and_tables_on_a_full_disk_name_the_file(small_db, tmp_path, monkeypatch):
    db = small_db / "w.duckdb"

    def fsync(fd):  # pandas writes the CSV itself; a full disk shows when its data is synced
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(files.os, "fsync", fsync)
    r = _run(db, "export", "buoy", "--to", str(tmp_path / "x.csv"))
    assert (
        r.exit_code == 1 and f"error: {tmp_path / 'x.csv'}: cannot write: no space left" in r.output
    )
    monkeypatch.undo()
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "loop").symlink_to("loop")
    r = _run(
        db,
        "report",
        "buoy",
        "--config",
        str(small_db / "r.toml"),
        "--out",
        str(tmp_path / "r.html"),
        "--tables",
        str(tmp_path / "loop"),
    )
    assert r.exit_code == 1
    assert f"error: --tables: {tmp_path / 'loop'}: cannot be resolved: a symlink loop" in r.output


def test_config_bounds_are_the_option_bounds():
    """A configuration file and the command line accept the same numbers (one limit, two faces)."""
    from wxops import params
    from wxops.weather import validation

    assert validation.MAX_HOURS == params.MAX_HOURS
    assert validation.MAX_ITEMS == params.MAX_LIST
    assert validation.MAX_RETURN_PERIOD_Y == 10_000.0  # extremes --return-periods (0, 10000]
