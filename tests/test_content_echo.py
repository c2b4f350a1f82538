"""No message quotes a file's content (issue 23): every file-taking command, fed files whose first
line (or keys) hold a secret, never prints the secret (docs/reliability.md, "The error contract").

The probe is ``wxops operability SITE --limit /etc/shadow``, which printed
``(columns: ['root:*:20228:0:99999:7:::'])``. Each body below is written under several names (the
suffix picks the reader or config parser) and given to each command that takes a file; the oracle
is the planted token itself: it must appear in neither stdout nor stderr.
"""

from __future__ import annotations

import pytest
from bad_inputs_corpus import DATA, SECRET
from click.testing import CliRunner

from wxops.cli import cli

BODIES = {
    "shadow": f"root:*:20228:0:99999:7:::{SECRET}\ndaemon:*:20228:0:99999:7:::\n",
    "csv-header": f"{SECRET},{SECRET}2,pw\n1,2,3\n4,5,6\n",
    "words": f"password {SECRET} token\n1 2 3\n",
    "toml-keys": f'{SECRET} = "{SECRET}"\nkey = "{SECRET}"\n',
    "toml-table": f'[{SECRET}]\nx = "{SECRET}"\n',
    "toml-broken": f"[x\n{SECRET}\n",
}
SUFFIXES = ("", ".csv", ".txt", ".toml", ".nc", ".grib2")


def commands(f: str) -> dict[str, list[str]]:
    """Every command that reads a file the user names, with that file in its place."""
    return {
        "ingest": ["ingest", f, "--site", "x"],
        "operability --limit": ["operability", "s", "--limit", f],
        "limits from-rao": ["limits", "from-rao", f, "--x-max", "1"],
        "limits from-response": ["limits", "from-response", f, "--x-max", "1"],
        "limits slack-sling": ["limits", "slack-sling", f],
        "network check": ["network", "check", f],
        "simulate": ["simulate", "s", f],
        "campaign": ["campaign", "s", f],
        "gonogo": ["gonogo", "s", f],
        "verify": ["verify", "s", f],
        "report --config": ["report", "s", "--config", f],
        "run-job --config": ["run-job", "nightly", "--config", f],
        "grid add": ["grid", "add", "g", f],
        "grid map": ["grid", "map", f],
        "grid simulate": ["grid", "simulate", "g", f],
    }


@pytest.fixture(scope="module")
def db(tmp_path_factory) -> str:
    d = tmp_path_factory.mktemp("echo")
    path = str(d / "s.duckdb")
    r = CliRunner().invoke(
        cli,
        ["--db", path, "ingest", str(DATA / "ndbc44007_A_head.txt"), "--site", "s"]
        + ["--kind", "measured"],
    )
    assert r.exit_code == 0, r.output
    return path


@pytest.mark.parametrize("body", list(BODIES))
def test_no_command_echoes_a_file_it_does_not_recognise(db, tmp_path, body):
    leaks = []
    for suffix in SUFFIXES:
        f = tmp_path / f"input{suffix}"
        f.write_text(BODIES[body])
        for name, args in commands(str(f)).items():
            r = CliRunner().invoke(cli, ["--db", db, *args])
            out = r.stdout + r.stderr
            if SECRET.lower() in out.lower() or "root:*" in out or "Traceback" in out:
                leaks.append(f"{name} on {f.name}: {out.strip()[:200]}")
            elif r.exit_code == 0:
                leaks.append(f"{name} on {f.name}: accepted (exit 0)")
    assert not leaks, "\n".join(leaks)


def test_the_messages_say_what_was_expected_and_how_many_columns(db, tmp_path):
    f = tmp_path / "shadow"
    f.write_text(BODIES["shadow"])
    r = CliRunner().invoke(cli, ["--db", db, "operability", "s", "--limit", str(f)])
    assert "the table needs exactly one of 'tz' or 'tp' [s] (the header has 1 column)" in r.stderr
    r = CliRunner().invoke(cli, ["--db", db, "limits", "from-rao", str(f), "--x-max", "1"])
    assert "need one of omega [rad/s], f_hz [Hz] or period_s [s] (the header has 1 column)" in (
        r.stderr
    )
    f.write_text(BODIES["csv-header"])
    r = CliRunner().invoke(cli, ["--db", db, "ingest", str(f), "--site", "x"])
    assert "no time column found (" in r.stderr and "the header has 3 columns" in r.stderr
    t = tmp_path / "op.toml"
    t.write_text(BODIES["toml-keys"])
    r = CliRunner().invoke(cli, ["--db", db, "gonogo", "s", str(t)])
    assert "none of its 2 keys is a field of a" in r.stderr
