"""The service cannot be turned against its host (issue 15): what it writes and where (exclusive
temp files, output confinement, safe names), its config and its store named explicitly.

What it reads (regular files, no content leaks, settling): test_service_inputs.py; signals and
the real service on a file being written: test_service_signals.py.
"""

from __future__ import annotations

import json
import os

import pandas as pd
import pytest
from click.testing import CliRunner
from service_helpers import ISSUED, NOW, forecast_file, nora10, service_setup

from wxops.cli import cli
from wxops.service.config import load_service_config
from wxops.service.files import output_path, write_replace
from wxops.service.job import run_job
from wxops.weather.errors import ConfigError, InputError


def test_a_planted_symlink_is_never_written_through(tmp_path, real_data):
    """Symlinks at the old predictable temp name and at the report name itself: the victim stays intact."""
    h = nora10(real_data)
    cfg = service_setup(tmp_path, real_data, planned=ISSUED + pd.Timedelta(hours=12))
    forecast_file(h, "1979-12-15T12:00Z", ISSUED, tmp_path / "incoming" / "a.csv")
    out = tmp_path / "out"
    out.mkdir()
    victim_tmp, victim_json = tmp_path / "victim_tmp.txt", tmp_path / "victim_json.txt"
    victim_tmp.write_text("precious 1")
    victim_json.write_text("precious 2")
    (out / ".spool_lift.json.tmp").symlink_to(victim_tmp)  # where the old code wrote its temp file
    (out / ".spool_lift.html.tmp").symlink_to(victim_tmp)
    (out / "spool_lift.json").symlink_to(victim_json)  # the report's own name
    r = run_job(load_service_config(cfg), "nightly", db=tmp_path / "w.duckdb", now=NOW)
    assert r.status == "ok", r.error
    assert victim_tmp.read_text() == "precious 1" and victim_json.read_text() == "precious 2"
    report = out / "spool_lift.json"
    assert not report.is_symlink() and json.loads(report.read_text())["decision"] == "NO-GO"
    assert (out / ".spool_lift.json.tmp").is_symlink()  # left alone, not followed, not reused
    assert sorted(p.name for p in out.iterdir()) == [
        ".spool_lift.html.tmp",
        ".spool_lift.json.tmp",
        "index.html",
        "spool_lift.html",
        "spool_lift.json",
    ]  # no stray temp files


def test_an_output_dir_swapped_for_a_symlink_after_load_is_refused(tmp_path, real_data):
    cfg = service_setup(tmp_path, real_data, planned=ISSUED)
    config = load_service_config(cfg)  # out/ resolved here (it does not exist yet)
    outside = tmp_path.parent / f"{tmp_path.name}-victim"
    outside.mkdir()
    (tmp_path / "out").symlink_to(outside)  # planted afterwards
    r = run_job(config, "nightly", db=tmp_path / "w.duckdb", now=NOW)
    assert r.status == "failed" and "refusing to write reports through a symlink" in r.error
    assert list(outside.iterdir()) == []
    with pytest.raises(InputError, match="x.json: cannot write: "):  # the writer refuses it too
        write_replace(tmp_path / "out" / "x.json", "{}")
    assert list(outside.iterdir()) == []


def test_write_replace_is_atomic_and_cleans_up(tmp_path):
    target = tmp_path / "r.json"
    write_replace(target, "one")
    umask = os.umask(0o022)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask  # not mkstemp's 0600
    write_replace(target, "two")
    assert target.read_text() == "two" and [p.name for p in tmp_path.iterdir()] == ["r.json"]
    with pytest.raises(TypeError):
        write_replace(target, 123)  # type: ignore[arg-type]  # fails after the temp file exists
    assert target.read_text() == "two" and [p.name for p in tmp_path.iterdir()] == ["r.json"]


@pytest.mark.parametrize(
    "name, why",
    [
        (".", "not a file name"),
        ("..", "not a file name"),
        ("a/b", "path separator"),
        ("..\\x", "path separator"),
        (".hidden", "starts with a dot"),
        ("", "is empty"),
        ("bell\x07", "control character"),
        ("x" * 121, "longer than 120"),
    ],
)
def test_operation_names_that_are_not_safe_file_names_are_refused(tmp_path, name, why):
    with pytest.raises(ConfigError, match=why):
        output_path(tmp_path, name, ".json")


def test_operation_name_dot_is_a_config_error(tmp_path, real_data):
    cfg = service_setup(tmp_path, real_data, planned=ISSUED)
    op = tmp_path / "ops" / "lift.toml"
    op.write_text(op.read_text().replace('name = "spool lift"', 'name = "."'))
    with pytest.raises(ConfigError) as e:
        load_service_config(cfg)
    assert "job[0] ('nightly').operations[0] (lift.toml).name: '.' '.' is not a file name" in str(
        e.value
    )
    assert output_path(tmp_path, "spool lift", ".json") == tmp_path / "spool_lift.json"


def test_an_operation_named_index_is_refused():
    from wxops.service.files import name_problem

    assert "index page" in name_problem("index")
    assert "index page" in name_problem("Index!")
    assert name_problem("index lift") is None


@pytest.mark.parametrize("out_dir", ["../elsewhere", "/tmp/wxops-outside", "out/../../x"])
def test_output_dir_outside_the_output_root_is_refused(tmp_path, real_data, out_dir):
    cfg = service_setup(tmp_path, real_data, planned=ISSUED)
    cfg.write_text(cfg.read_text().replace('output_dir = "out"', f'output_dir = "{out_dir}"'))
    with pytest.raises(ConfigError) as e:
        load_service_config(cfg)
    msg = str(e.value)
    assert msg.startswith("1 problem in service config ")
    assert "job[0] ('nightly').output_dir:" in msg and "outside the output root" in msg


def test_output_dir_symlink_is_resolved_once_and_confined(tmp_path, real_data):
    cfg = service_setup(tmp_path, real_data, planned=ISSUED)
    outside = tmp_path.parent / f"{tmp_path.name}-outside"
    outside.mkdir()
    (tmp_path / "out").symlink_to(outside)  # "out" looks inside, points outside
    with pytest.raises(ConfigError, match="outside the output root"):
        load_service_config(cfg)
    cfg.write_text(f'output_root = "{tmp_path.parent}"\n' + cfg.read_text())  # explicitly allowed
    job = load_service_config(cfg).job("nightly")
    assert job.output_dir == outside.resolve()


def test_service_config_problems_are_listed_at_once(tmp_path):
    (tmp_path / "op.toml").write_text('name = "lift"\nt_pop_h = 12\n[limits.hs]\nop_lim = 2.0\n')
    cfg = tmp_path / "service.toml"
    cfg.write_text(
        "settle_s = -1\ncolour = 1\n"
        '[[job]]\nname = "a"\ninterval_s = nan\nsite = "field"\n'
        'ingest = [{ glob = "in/*", kind = "forcast" }, { glob = "" }]\n'
        'operations = ["op.toml"]\noutput_dir = "out"\nmisfire_grace_s = 0\n'
        '[[job]]\nname = "a"\ncron = "* * *"\nsite = "field"\noperations = []\noutput_dir = "out"\n'
    )
    with pytest.raises(ConfigError) as e:
        load_service_config(cfg)
    lines = str(e.value).splitlines()
    assert lines[0] == f"10 problems in service config {cfg}:"
    assert lines[1:] == [
        "  settle_s: must be a number of seconds in [0, 3600] (got -1)",
        "  colour: unknown field (known: db, job, misfire_grace_s, output_root, settle_s)",
        "  job[0] ('a').interval_s: must be a finite number (got nan)",
        "  job[0] ('a').ingest[0].kind: Input should be 'hindcast', 'measured', 'nrt' or 'forecast'",
        "  job[0] ('a').ingest[1].glob: must not be empty",
        "  job[0] ('a').misfire_grace_s: must be a number of seconds in [1, 604800] (got 0)",
        "  job[1] ('a').operations: must list 1 to 100 operation files (got 0)",
        "  job[1] ('a').cron: '* * *' is not a five-field cron expression (minute hour day month day-of-week)",
        "  job: duplicate job name 'a'",
        f"  job[1] ('a').output_dir: {tmp_path / 'out'} is also the output folder of job[0] ('a'): "
        "both jobs would write index.html there; give each job its own output_dir",
    ]
    cfg.write_text(
        'settle_s = 12.5\n[[job]]\nname = "a"\ninterval_s = 60\nsite = "field"\n'
        'ingest = { glob = "in/*" }\noperations = ["op.toml"]\noutput_dir = "out"\n'
    )
    job = load_service_config(cfg).job("a")
    assert (
        job.settle_s == 12.5
        and job.ingest[0].kind == "forecast"
        and job.output_dir == tmp_path / "out"
    )


def test_run_job_and_serve_refuse_an_implicit_store(tmp_path, real_data, monkeypatch):
    cfg = service_setup(tmp_path, real_data, planned=ISSUED)
    monkeypatch.delenv("WXOPS_DB", raising=False)
    monkeypatch.chdir(tmp_path)
    for cmd in (["run-job", "nightly"], ["serve"]):
        r = CliRunner().invoke(cli, [*cmd, "--config", str(cfg)])
        assert r.exit_code == 1, r.output
        assert r.output.startswith(
            f"error: {cmd[0]} needs an explicit store: give --db FILE, set $WXOPS_DB"
        )
        assert not (tmp_path / "wxops.duckdb").exists()
    monkeypatch.setenv("WXOPS_DB", str(tmp_path / "env.duckdb"))
    r = CliRunner().invoke(cli, ["run-job", "nightly", "--config", str(cfg), "--now", str(NOW)])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "env.duckdb").exists() and not (tmp_path / "wxops.duckdb").exists()
