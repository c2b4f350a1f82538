"""Simulate and campaign declared once (issue 24): the CLI, the API and the grid from one spec.

* ``wxops simulate`` / ``wxops campaign`` offer exactly the parameters of
  :data:`~wxops.activities.analyses.SIMULATE` / ``CAMPAIGN`` (names, flags, bounds, help);
* ``Site.simulate()`` / ``Site.campaign()`` return the table the CLI's JSON holds, on a network
  and on a fleet file, and a wrong keyword is answered with the spec's keywords;
* ``wxops grid simulate`` refuses a per-site parameter with its ``Param.grid`` reason;
* ``parse_alpha`` agrees with a plain reference of its rule (a factor in (0, 1]).
"""

from __future__ import annotations

import json

import click
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.activities.analyses import CAMPAIGN, SIMULATE
from wxops.cli import cli
from wxops.weather.errors import InputError

EX = "data/examples"
NETWORK = f"{EX}/network_module_lift.toml"
FLEET = f"{EX}/campaign_fleet.toml"


def _options(name: str) -> dict[str, click.Option]:
    cmd = cli.get_command(click.Context(cli), name)
    assert cmd is not None
    return {p.name: p for p in cmd.params if isinstance(p, click.Option) and p.name}


@pytest.mark.parametrize("spec", [SIMULATE, CAMPAIGN], ids=["simulate", "campaign"])
def test_the_command_offers_the_declared_parameters(spec):
    options = _options(spec.name)
    for p in spec.params:
        opt = options[p.name]
        assert opt.opts[0] == p.option and set(opt.opts) == {p.option, *p.aliases}
        assert opt.help == p.help and opt.default == p.default
        if p.kind == "choice":
            assert tuple(opt.type.choices) == p.choices
        if p.kind == "float":
            assert (opt.type.lo, opt.type.hi, opt.type.lo_open) == (p.lo, p.hi, p.lo_open)
        if p.unit and p.unit != "deg":
            assert f"[{p.unit}]" in p.help, p.name
    assert len(set(spec.names)) == len(spec.names)


def test_the_specs_are_registered():
    from wxops.declared import specs

    assert specs()["simulate"] is SIMULATE and specs()["campaign"] is CAMPAIGN


@settings(max_examples=150, deadline=None)
@given(st.floats(allow_nan=True, allow_infinity=True))
def test_parse_alpha_takes_a_factor_in_zero_one(x):
    """The plain rule: a factor alpha with 0 < alpha <= 1 (OP_WF = alpha * OP_LIM)."""
    import math

    from wxops.activities.campaign import parse_alpha

    ok = math.isfinite(x) and 0 < x <= 1
    if ok:
        assert parse_alpha(repr(x)) == x
    else:
        with pytest.raises(InputError, match="a factor must be in"):
            parse_alpha(repr(x))


@pytest.fixture(scope="module")
def db(tmp_path_factory):
    from wxops.bundled import BUNDLED
    from wxops.weather.store import Store

    path = tmp_path_factory.mktemp("campaign_specs") / "s.duckdb"
    with Store(path) as store:
        next(b for b in BUNDLED if b.site == "nora10").ingest(store)
    return path


def _cli_json(db, argv: list[str]) -> dict:
    r = CliRunner().invoke(cli, ["--db", str(db), *argv, "--format", "json"])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


@pytest.mark.parametrize(
    ("plan", "argv", "call"),
    [
        (NETWORK, ["--start-months", "Jun-Jul", "--deadline-h", "150"], {}),
        (FLEET, ["--start-months", "Jun", "--by", "week"], {}),
    ],
    ids=["network", "fleet"],
)
def test_simulate_the_api_returns_the_table_the_cli_prints(db, plan, argv, call):
    import pandas as pd

    import wxops

    want = pd.DataFrame(_cli_json(db, ["simulate", "nora10", plan, *argv])["by_period"])
    kw = {a.removeprefix("--").replace("-", "_"): v for a, v in zip(argv[::2], argv[1::2])}
    kw["deadline_h"] = float(kw["deadline_h"]) if "deadline_h" in kw else None
    got = wxops.open(db).site("nora10").simulate(plan, **kw).table
    assert len(want) > 0 and list(got.columns) == list(want.columns)
    pd.testing.assert_frame_equal(
        want.reset_index(drop=True), got.reset_index(drop=True), check_dtype=False
    )


@pytest.mark.parametrize(
    ("plan", "argv", "key"),
    [
        (NETWORK, ["--start-months", "May-Aug", "--rank-by", "p90"], "ranking"),
        (FLEET, ["--start-months", "Jun-Jul", "--rank-by", "cost_p90"], "ranking"),
        (
            FLEET,
            ["--start-months", "Jun", "--compare", f"{EX}/campaign_one_vessel.toml"],
            "comparison",
        ),
    ],
    ids=["network", "fleet", "fleet-compare"],
)
def test_campaign_the_api_returns_the_table_the_cli_prints(db, plan, argv, key):
    import pandas as pd

    import wxops

    want = pd.DataFrame(_cli_json(db, ["campaign", "nora10", plan, *argv])[key])
    kw = {a.removeprefix("--").replace("-", "_"): v for a, v in zip(argv[::2], argv[1::2])}
    got = wxops.open(db).site("nora10").campaign(plan, **kw).table
    assert len(want) > 0 and list(got.columns) == list(want.columns)
    pd.testing.assert_frame_equal(
        want.reset_index(drop=True), got.reset_index(drop=True), check_dtype=False
    )


def test_a_wrong_keyword_lists_the_keywords(db):
    import wxops

    site = wxops.open(db).site("nora10")
    with pytest.raises(TypeError) as exc:
        site.simulate(NETWORK, month="Jun")
    text = str(exc.value)
    assert "Site.simulate() got unexpected keyword(s) 'month'" in text
    assert f"its keywords are {', '.join(SIMULATE.names)}, network, per_activity, dataset" in text
    with pytest.raises(TypeError, match=f"its keywords are {', '.join(CAMPAIGN.names)}, network"):
        site.campaign(NETWORK, rank="p90")


def test_the_api_refuses_what_the_cli_refuses(db):
    import wxops

    site = wxops.open(db).site("nora10")
    with pytest.raises(InputError, match=r"by='day': choose one of month, week, all"):
        site.simulate(NETWORK, by="day")
    with pytest.raises(
        InputError, match=r"deadline_h=0: must be a positive number in \(0, 87660\] h"
    ):
        site.simulate(NETWORK, deadline_h=0)
    with pytest.raises(InputError, match=r"alpha=1.5: a factor must be in \(0, 1\]"):
        site.simulate(NETWORK, alpha=1.5)
    with pytest.raises(InputError, match=r"perturb=: not available for fleet files"):
        site.campaign(FLEET, perturb="sd=0.2,n=2")
    # the same words on the command line
    r = CliRunner().invoke(cli, ["--db", str(db), "simulate", "nora10", NETWORK, "--alpha", "1.5"])
    assert r.exit_code == 1 and "error: --alpha 1.5: a factor must be in (0, 1]" in r.output


@pytest.mark.parametrize("name", [p.name for p in SIMULATE.params if p.grid])
def test_grid_simulate_refuses_with_the_params_grid_reason(name, tmp_path):
    p = SIMULATE.param(name)
    args = ["--db", str(tmp_path / "w.duckdb"), "grid", "simulate", "g", NETWORK]
    res = CliRunner().invoke(cli, [*args, "--out", str(tmp_path / "x.nc"), p.option, "x"])
    assert res.exit_code == 2, res.output
    assert f"{p.option} does not apply here: " in res.output
    assert p.grid is not None and p.grid in " ".join(res.output.split())
    assert not (tmp_path / "w.duckdb").exists()  # refused while parsing, before any work


def test_grid_simulate_offers_the_others_as_the_site_does():
    from wxops.commands.grid_analyses import simulate

    grid = {p.name: p for p in simulate.params if isinstance(p, click.Option)}
    site = _options("simulate")
    for p in SIMULATE.params:
        assert grid[p.name].hidden == (p.grid is not None)
        if p.grid is None:
            assert grid[p.name].help == site[p.name].help == p.help


@pytest.mark.parametrize(
    ("spec", "plan", "kw"),
    [
        (SIMULATE, NETWORK, {"start_months": "Jun", "deadline_h": 150}),
        (SIMULATE, FLEET, {"start_months": "Jun"}),
        (CAMPAIGN, NETWORK, {"start_months": "May-Jul", "rank_by": "p90"}),
        (CAMPAIGN, FLEET, {"start_months": "Jun-Jul", "rank_by": "cost_p50"}),
    ],
    ids=["simulate-network", "simulate-fleet", "campaign-network", "campaign-fleet"],
)
def test_the_declared_kernel_gives_the_api_table(db, spec, plan, kw):
    """The spec's kernel on the site's series is the table ``Site.<name>()`` returns."""
    import pandas as pd

    import wxops
    from wxops.activities.campaign import load_plan

    site = wxops.open(db).site("nora10")
    kernel = spec.kernel_params(spec.bind(kw, where="test"))
    got = spec.run(site.series(), network=load_plan(plan), **kernel)
    want = getattr(site, spec.name)(plan, **kw).table
    pd.testing.assert_frame_equal(want.reset_index(drop=True), got.reset_index(drop=True))


def test_the_api_schedule_is_the_clis(db):
    import wxops

    want = _cli_json(db, ["simulate", "nora10", NETWORK, "--schedule", "2001-05-01"])["schedule"]
    got = wxops.open(db).site("nora10").simulate(NETWORK, schedule="2001-05-01").meta["schedule"]
    assert json.loads(json.dumps(got, default=str)) == want
