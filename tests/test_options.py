"""Option values are validated where they enter (wxops/params.py): one `error:` line, its limit named, exit 1.

Each case is a finding of issue 15 (or its sibling on another command); the store is never
created, because the value is refused while the command line is parsed, before any work.
"""

from __future__ import annotations

import math

import click
import pytest
from click.testing import CliRunner

from wxops.cli import cli
from wxops.params import MAX_BOOT, MAX_HOURS, MAX_SECTORS, Float, FloatList, Int, OutputFile, Time

CASES = [
    # (command line, pieces the one error line must hold)
    (
        ["windows", "s", "--hs", "2", "--durations", "1e308"],
        ["--durations", "'1e308'", "(0, 87660] h"],
    ),
    (["windows", "s", "--hs", "2", "--durations", "6,nan"], ["--durations", "'nan'", "finite"]),
    (
        ["windows", "s", "--hs", "2", "--durations", ",".join(["6"] * 101)],
        ["--durations", "at most 100 values"],
    ),
    (["scatter", "s", "--hs-step", "nan"], ["--hs-step", "not a finite number", "[0.01, 20] m"]),
    (["scatter", "s", "--hs-step", "1e-7"], ["--hs-step", "[0.01, 20] m"]),
    (["scatter", "s", "--t-step", "0"], ["--t-step", "[0.1, 60] s"]),
    (["scatter", "s", "--sectors", "1000000"], ["--sectors", f"[1, {MAX_SECTORS}]"]),
    (["operability", "s", "--limit", "x.csv", "--hs-step", "inf"], ["--hs-step", "finite"]),
    (["history", "--limit", "-1"], ["--limit", "[1, 100000]", "'-1'"]),
    (["history", "--limit", "1.5"], ["--limit", "whole number"]),
    (["persistence", "s", "--hs", "2", "--start", "garbage"], ["--start", "ISO 8601"]),
    (["windows", "s", "--hs", "2", "--durations", "6", "--end", "garbage"], ["--end", "ISO 8601"]),
    (["extremes", "s", "--start", "3000-01-01"], ["--start", "between 1677-09-22 and 2262-04-11"]),
    (["export", "s", "--to", "x.csv", "--start", "garbage"], ["--start", "ISO 8601"]),
    (["extremes", "s", "--separation", "-1"], ["--separation", "[0, 87660] h"]),
    (["extremes", "s", "--n-boot", "10000000"], ["--n-boot", f"[0, {MAX_BOOT}]"]),
    (["extremes", "s", "--ci", "1"], ["--ci", "(0, 1)"]),
    (["extremes", "s", "--return-periods", "1,-5"], ["--return-periods", "'-5'", "positive"]),
    (["persistence", "s", "--hs", "2", "--max-gap", "-1"], ["--max-gap", "[0, 87660] h"]),
    (["simulate", "s", "n.toml", "--max-gap-h", "-1"], ["--max-gap-h", "[0, 87660] h"]),
    (["campaign", "s", "n.toml", "--max-gap-h", "nan"], ["--max-gap-h", "finite"]),
    (
        ["simulate", "s", "n.toml", "--deadline-h", "nan"],
        ["--deadline-h", "finite", "(0, 87660] h"],
    ),
    (
        ["simulate", "s", "n.toml", "--per-start", "x.docx"],
        ["--per-start", ".csv or .parquet", "x.docx"],
    ),
    (["simulate", "s", "n.toml", "--exceedance", "x"], ["--exceedance", ".csv or .parquet"]),
    (["alpha", "--t-pop", "12", "--op-lim", "nan"], ["--op-lim", "finite", "(0, 1000]"]),
    (["alpha", "--t-pop", "1e300", "--op-lim", "2"], ["--t-pop", "(0, 87660] h"]),
    (
        ["alpha", "fit", "s", "--truth-dataset", "b", "--min-count", "0"],
        ["--min-count", "[1, 1000000]"],
    ),
    (
        ["alpha", "fit", "s", "--truth-dataset", "b", "--t-pop", "12,x"],
        ["--t-pop", "'x'", "not a number"],
    ),
    (["gonogo", "s", __file__, "--max-age-h", "-3"], ["--max-age-h", "(0, 87660] h"]),
    (
        ["gonogo", "s", __file__, "--now", "3000-01-01"],
        ["--now", "between 1677-09-22 and 2262-04-11"],
    ),
    (["run-job", "j", "--config", __file__, "--now", "garbage"], ["--now", "ISO 8601"]),
    (["ingest", "f.csv", "--site", "s", "--lat", "1000"], ["--lat", "[-90, 90] deg"]),
    (["ingest", "f.csv", "--site", "s", "--depth", "-1"], ["--depth", "(0, 12000] m"]),
    (
        ["ingest", "f.csv", "--site", "s", "--kind", "forecast", "--issued", "soon"],
        ["--issued", "ISO 8601"],
    ),
    (["limits", "barge-hit", "--hoist-speed", "nan"], ["--hoist-speed", "finite"]),
    (
        ["limits", "barge-hit", "--hoist-speed", "0.3", "--probability", "2"],
        ["--probability", "(0, 1)"],
    ),
    (["limits", "barge-hit", "--hoist-speed", "0.3", "--out", "t.xlsx"], ["--out", ".csv file"]),
    (["limits", "from-rao", "r.csv", "--x-max", "-1"], ["--x-max", "positive"]),
]


@pytest.mark.parametrize("args, pieces", CASES, ids=[" ".join(a)[:60] for a, _ in CASES])
def test_bad_option_values_are_one_error_line(tmp_path, args, pieces):
    db = tmp_path / "w.duckdb"
    r = CliRunner().invoke(cli, ["--db", str(db), *args])
    assert r.exit_code == 1, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), r.output
    for p in pieces:
        assert p in lines[0], (p, lines[0])
    assert r.exception is None or isinstance(r.exception, SystemExit)  # no traceback
    assert not db.exists()  # refused before any work


def test_the_shape_of_the_command_line_stays_a_usage_error():
    """The one rule: bad VALUES are `error:` exit 1; unknown/missing options and choices are click's exit 2."""
    for args in (
        ["scatter", "s", "--values", "bogus"],
        ["windows", "s", "--durations", "24"],  # neither --hs nor --criterion
        ["history", "--nope"],
    ):
        r = CliRunner().invoke(cli, args)
        assert r.exit_code == 2, (args, r.output)


def test_good_values_pass_through_unchanged():
    assert Float(0, 1, lo_open=True).convert("0.5", None, None) == 0.5
    assert Float(0, 1).convert(0, None, None) == 0.0  # closed end included
    assert Int(1, 10).convert("10", None, None) == 10
    assert (
        FloatList(Float(0, MAX_HOURS, lo_open=True)).convert(" 6, 12,24", None, None) == " 6, 12,24"
    )
    assert Time().convert("2020-01-31T06:00Z", None, None) == "2020-01-31T06:00Z"
    assert OutputFile([".csv", ".parquet"]).convert("A.PARQUET", None, None).name == "A.PARQUET"


@pytest.mark.parametrize(
    "ptype, value, piece",
    [
        (Float(0, 1, lo_open=True), "0", "(0, 1]"),  # an open end excludes its value
        (Float(0, 1, hi_open=True), 1.0, "[0, 1)"),
        (Float(0, 1), True, "not a number"),  # booleans are not numbers
        (Float(), "-inf", "finite"),
        (Float(), math.nan, "finite"),
        (Int(0, 5), "1e3", "whole number"),
        (Int(0, 5), False, "whole number"),
        (Int(0, 5), 6, "[0, 5]"),
        (FloatList(Float(0, 1)), "0.5,,1", "comma-separated"),
        (FloatList(Float(0, 1), max_items=2), "0,0,0", "at most 2 values"),
        (Time(), "2262-04-12", "between"),
        (Time(), "NaT", "ISO 8601"),
        (OutputFile([".csv"]), "out", ".csv file"),
    ],
)
def test_each_type_names_its_limit(ptype, value, piece):
    opt = click.Option(["--x"])
    with pytest.raises(Exception) as e:
        ptype.convert(value, opt, None)
    assert type(e.value).__name__ == "InputError"
    assert str(e.value).startswith("--x: ") and piece in str(e.value)


def test_operation_file_periods_and_limit_tables_are_bounded(tmp_path):
    from wxops.activities.gonogo.operation import load_operation
    from wxops.operability.limits import load_limit_table
    from wxops.weather.errors import ConfigError

    op = tmp_path / "op.toml"
    op.write_text('name = "lift"\nt_pop_h = 1e300\n[limits.hs]\nop_lim = 2.0\n')
    with pytest.raises(
        ConfigError, match=r"t_pop_h: must be a number in \(0, 8760\] h \(got 1e\+300\)"
    ):
        load_operation(op)
    op.write_text('name = "lift"\nt_pop_h = 12\nt_c_h = 1e300\n[limits.hs]\nop_lim = 2.0\n')
    with pytest.raises(ConfigError, match=r"t_c_h: must be a number in \[0, 8760\] h"):
        load_operation(op)
    csv = tmp_path / "lim.csv"
    csv.write_text("tz,hs_max\n4,1.5\n6,inf\n")
    with pytest.raises(ConfigError, match=r"line 3, hs_max: must be a finite number \(got inf\)"):
        load_limit_table(csv)
    toml = tmp_path / "lim.toml"
    toml.write_text('name = "x"\ntz_s = [4.0, 6.0]\nhs_max_m = [1.5, inf]\n')
    with pytest.raises(ConfigError, match=r"hs_max_m\[1\]: must be a finite number \(got inf\)"):
        load_limit_table(toml)


def test_max_gap_is_one_option_everywhere():
    """--max-gap-h (hidden alias --max-gap) is the same bounded option on every command using it."""
    from click.testing import CliRunner

    from wxops.cli import cli

    for args in (
        ["persistence", "x", "--hs", "2"],
        ["windows", "x", "--hs", "2", "--durations", "24"],
        ["climate", "window-starts", "x", "--criterion", "hs < 2", "--duration", "24"],
    ):
        r = CliRunner().invoke(cli, [*args, "--max-gap", "-1"])  # the old name, same bounds
        assert r.exit_code == 1, (args, r.output)
        assert r.output.startswith("error: --max-gap-h: '-1' must be a number in [0, 87660] h")
        r = CliRunner().invoke(cli, [*args, "--max-gap-h", "nan"])
        assert r.exit_code == 1 and r.output.startswith("error: --max-gap-h:"), (args, r.output)
