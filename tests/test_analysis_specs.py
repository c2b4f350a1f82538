"""One declaration per analysis (issue #24): the faces built from each AnalysisSpec agree with it.

* the CLI command's options are the spec's parameters (names, flags, defaults, bounds, help);
* ``Site.<name>()`` takes exactly the spec's keywords (and ``dataset``), checks values by the
  spec's bounds and returns the table the CLI prints;
* a parameter's bounds check agrees with a plain reference under hypothesis.
"""

from __future__ import annotations

import json
import math

import click
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.activities.analyses import CAMPAIGN, SIMULATE
from wxops.activities.gonogo.analyses import DECIDE, GONOGO, VERIFY
from wxops.cli import cli
from wxops.operability.analyses import OPERABILITY, SCATTER
from wxops.weather.analyses import (
    CONTOURS,
    DESIGN,
    EXTREMES,
    HOURS_BELOW,
    PERSISTENCE,
    SPLICE,
    WINDOW_STARTS,
    WINDOWS,
)
from wxops.weather.analysis import Param, ParamError

#: spec -> the command path that shows it
SPECS = [
    WINDOWS,
    PERSISTENCE,
    EXTREMES,
    CONTOURS,
    DESIGN,
    OPERABILITY,
    SCATTER,
    HOURS_BELOW,
    WINDOW_STARTS,
    SIMULATE,
    CAMPAIGN,
    GONOGO,
    VERIFY,
    DECIDE,
    SPLICE,
]
COMMANDS = {
    "windows": ["windows"],
    "persistence": ["persistence"],
    "extremes": ["extremes"],
    "contours": ["contours"],
    "design": ["design"],
    "operability": ["operability"],
    "scatter": ["scatter"],
    "hours_below": ["climate", "hours-below"],
    "window_starts": ["climate", "window-starts"],
    "simulate": ["simulate"],
    "campaign": ["campaign"],
    "gonogo": ["gonogo"],
    "verify": ["verify"],
    "decide": ["simulate"],  # the --decide-on group
    "splice": ["splice"],
}


def _command(path: list[str]) -> click.Command:
    cmd: click.Command = cli
    ctx = click.Context(cli)
    for name in path:
        assert isinstance(cmd, click.Group)
        found = cmd.get_command(ctx, name)
        assert found is not None, name
        cmd = found
    return cmd


@pytest.mark.parametrize("spec", SPECS, ids=[s.name for s in SPECS])
def test_the_command_offers_exactly_the_declared_parameters(spec):
    options = {
        p.name: p for p in _command(COMMANDS[spec.name]).params if isinstance(p, click.Option)
    }
    for p in spec.params:
        opt = options[p.name]
        assert opt.opts[0] == p.option and set(opt.opts) == {p.option, *p.aliases}
        assert opt.help == p.help and opt.required == p.required
        assert opt.multiple == (p.kind == "texts") and opt.is_flag == (p.kind == "flag")
        if p.kind == "choice":
            assert tuple(opt.type.choices) == p.choices
        if p.kind in ("float", "floats"):
            number = opt.type if p.kind == "float" else opt.type.item
            assert (number.lo, number.hi, number.lo_open, number.hi_open) == (
                p.lo,
                p.hi,
                p.lo_open,
                p.hi_open,
            )
    for p in spec.params:  # a unit is said in the help, in brackets
        if p.unit and p.unit not in ("deg",):
            assert f"[{p.unit}]" in p.help, (spec.name, p.name)


def test_every_declared_name_is_unique_and_documented():
    for spec in SPECS:
        assert len(set(spec.names)) == len(spec.names), spec.name
        assert all(p.help.strip().endswith((".", ")")) for p in spec.params), spec.name


def _reference_ok(p: Param, x: float) -> bool:
    """The bounds of a number, written out plainly."""
    if not math.isfinite(x):
        return False
    if p.lo is not None and (x < p.lo or (p.lo_open and x == p.lo)):
        return False
    return not (p.hi is not None and (x > p.hi or (p.hi_open and x == p.hi)))


@settings(max_examples=200, deadline=None)
@given(
    st.sampled_from([WINDOWS.param("durations_h"), PERSISTENCE.param("max_gap_h")]),
    st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0.0, 87660.0])),
)
def test_bounds_check_matches_a_plain_reference(p, x):
    ok = _reference_ok(p, x)
    try:
        got = p.check([x] if p.kind == "floats" else x)
    except ParamError as exc:
        assert not ok, (p.name, x, exc.template)
        assert exc.name == p.name
        return
    assert ok, (p.name, x)
    assert got == ([x] if p.kind == "floats" else x)


def test_a_value_error_is_worded_for_each_face():
    with pytest.raises(ParamError) as exc:
        WINDOWS.bind({"hs": [2], "by": "day"}, where="x")
    assert exc.value.text(lambda n: f"{n}=", api=True) == (
        "by='day': choose one of all, month, season, year"
    )
    assert (
        exc.value.text(lambda n: "--" + n) == "--by 'day': choose one of all, month, season, year"
    )
    with pytest.raises(TypeError, match="its keywords are hs, criterion, durations_h"):
        WINDOWS.bind({"durations": [2]}, where="Site.windows()")


@pytest.fixture(scope="module")
def db(tmp_path_factory):
    from wxops.bundled import BUNDLED
    from wxops.weather.store import Store

    path = tmp_path_factory.mktemp("specs") / "s.duckdb"
    with Store(path) as store:
        next(b for b in BUNDLED if b.site == "nora10").ingest(store)
    return path


@pytest.mark.parametrize(
    ("spec", "argv", "call"),
    [
        (
            WINDOWS,
            ["--hs", "2", "--durations", "24", "--by", "month"],
            {"hs": [2.0], "durations_h": [24], "by": "month"},
        ),
        (
            HOURS_BELOW,
            ["--thresholds", "1,2", "--by", "year"],
            {"thresholds": [1, 2], "by": "year"},
        ),
        (
            WINDOW_STARTS,
            ["--criterion", "hs < 2", "--duration", "24"],
            {"criterion": "hs < 2", "duration_h": 24},
        ),
    ],
    ids=["windows", "hours_below", "window_starts"],
)
def test_the_api_returns_the_table_the_cli_prints(db, spec, argv, call):
    import pandas as pd

    import wxops

    r = CliRunner().invoke(
        cli, ["--db", str(db), *COMMANDS[spec.name], "nora10", *argv, "--format", "json"]
    )
    assert r.exit_code == 0, r.output
    cli_rows = pd.DataFrame(json.loads(r.stdout))
    table = getattr(wxops.open(db).site("nora10"), spec.name)(**call).table
    shared = [c for c in cli_rows.columns if c in table.columns and c not in ("start", "end")]
    assert len(shared) >= 4
    pd.testing.assert_frame_equal(
        cli_rows[shared].reset_index(drop=True),
        table[shared].reset_index(drop=True),
        check_dtype=False,
    )


def test_the_api_refuses_what_the_cli_refuses(db):
    import wxops
    from wxops.weather.errors import InputError

    site = wxops.open(db).site("nora10")
    with pytest.raises(InputError, match=r"duration_h=nan: is not a finite number"):
        site.window_starts("hs < 2", duration_h=float("nan"))
    with pytest.raises(ValueError, match="seasons only applies with by season"):
        site.windows(hs=[2], seasons=["s=Apr-Sep"])
    with pytest.raises(TypeError, match="its keywords are variable, thresholds, by, per_year"):
        site.hours_below(threshold=[1])


def test_the_report_section_takes_the_declared_bounds():
    """The persistence section's options are typed from the same Params: what the CLI refuses
    the report config refuses, with the same limit."""
    from pydantic import ValidationError

    from wxops.reports.sections.persistence import PersistenceOptions

    assert PersistenceOptions(durations_h=[87660]).durations_h == [87660]
    for field, bad, limit in (
        ("thresholds_hs_m", [31.0], "(0, 30] m"),
        ("durations_h", [0.0], "(0, 87660] h"),
        ("max_gap_h", float("nan"), ""),
        ("mode", "sample", "samples"),
    ):
        with pytest.raises(ValidationError) as exc:
            PersistenceOptions(**{field: bad})
        assert limit in str(exc.value), (field, str(exc.value))


@pytest.mark.slow  # three campaigns (a few seconds)
def test_the_api_ranks_campaigns_as_the_cli_does(db):
    """Issue 24 (API parity): networks and fleet files, start months, the ranking words."""
    import pandas as pd

    import wxops
    from wxops.bundled import examples_dir

    site = wxops.open(db).site("nora10")
    for name, args, kw in (
        ("network_campaign.toml", ["--start-months", "Apr-Sep"], {"start_months": "Apr-Sep"}),
        ("network_campaign.toml", ["--rank-by", "p90"], {"rank_by": "p90"}),
        ("campaign_fleet.toml", ["--rank-by", "cost_p50"], {"rank_by": "cost_p50"}),
    ):
        path = str(examples_dir() / name)
        r = CliRunner().invoke(
            cli, ["--db", str(db), "campaign", "nora10", path, *args, "--format", "json"]
        )
        assert r.exit_code == 0, r.output
        want = pd.DataFrame(json.loads(r.stdout)["ranking"])
        got = site.campaign(path, **kw).table
        cols = ["rank", "period", "p50_h", "p90_h"]
        pd.testing.assert_frame_equal(
            want[cols].reset_index(drop=True), got[cols].reset_index(drop=True), check_dtype=False
        )
    fleet = site.simulate(str(examples_dir() / "campaign_fleet.toml"), start_months="Jun")
    assert list(fleet.table["period"]) == ["Jun"] and "cost_p50" in fleet.table.columns
    with pytest.raises(Exception, match=r"rank_by=cost_\*: for fleet files"):
        site.campaign(str(examples_dir() / "network_campaign.toml"), rank_by="cost_p50")
