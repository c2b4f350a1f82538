"""A command's own option group declared as Params (wxops.options.param_options) is the same
command line as the click options written by hand it replaced: help, parsing, defaults, bounds,
and a missing required option still click's usage error (exit 2)."""

from __future__ import annotations

import click
from click.testing import CliRunner

from wxops.cli import cli
from wxops.options import param_options
from wxops.params import Float, FloatList, Time
from wxops.weather.analysis import Param

PARAMS = (
    Param("site", "text", "Site name.", required=True),
    Param("kind", "choice", "What.", default="b", choices=("a", "b"), show_default=True),
    Param("depth_m", "float", "Depth [m].", lo=0, hi=10, lo_open=True, unit="m", flag="--depth"),
    Param("rows", "floats", "Rows [h].", default=(12, 24), lo=0, hi=48, unit="h"),
    Param("issued", "time", "Issue."),
    Param("mapping", "texts", "Map.", flag="--map", metavar="K=V"),
    Param("all_points", "flag", "Every point."),
)


def _echo(**kw):
    click.echo(repr(sorted(kw.items())))


declared = click.command("c")(param_options(PARAMS)(_echo))

# the same options as they were written by hand before (data.py's ingest, forecast.py's alpha fit)
by_hand = click.command("c")(
    click.option("--site", required=True, help="Site name.")(
        click.option(
            "--kind", type=click.Choice(("a", "b")), default="b", show_default=True, help="What."
        )(
            click.option(
                "--depth",
                "depth_m",
                type=Float(0, 10, lo_open=True, unit="m"),
                default=None,
                help="Depth [m].",
            )(
                click.option(
                    "--rows",
                    type=FloatList(Float(0, 48, unit="h")),
                    default="12,24",
                    help="Rows [h].",
                )(
                    click.option("--issued", type=Time(), default=None, help="Issue.")(
                        click.option("--map", "mapping", multiple=True, metavar="K=V", help="Map.")(
                            click.option("--all-points", is_flag=True, help="Every point.")(_echo)
                        )
                    )
                )
            )
        )
    )
)


def _run(cmd, args):
    r = CliRunner().invoke(cmd, args)
    return r.exit_code, r.output


def test_help_is_the_hand_written_one():
    assert _run(declared, ["--help"]) == _run(by_hand, ["--help"])


def test_values_defaults_and_refusals_are_the_hand_written_ones():
    cases = [
        ["--site", "x"],
        [
            "--site",
            "x",
            "--kind",
            "a",
            "--depth",
            "2.5",
            "--rows",
            "6,7",
            "--map",
            "a=b",
            "--map",
            "c=d",
        ],
        ["--site", "x", "--issued", "2020-01-01T06:00Z", "--all-points"],
        ["--site", "x", "--depth", "0"],  # bound lo_open
        ["--site", "x", "--rows", "49"],  # bound of an item
        ["--site", "x", "--kind", "z"],
        ["--kind", "a"],  # --site missing
    ]
    for args in cases:
        assert _run(declared, args) == _run(by_hand, args), args
    code, out = _run(declared, ["--kind", "a"])
    assert code == 2 and "Missing option '--site'" in out


def test_migrated_commands_keep_their_required_options_and_bounds():
    runner = CliRunner()
    r = runner.invoke(cli, ["limits", "barge-hit", "--tz", "7"])
    assert r.exit_code == 2 and "Missing option '--hoist-speed'" in r.output
    r = runner.invoke(cli, ["limits", "barge-hit", "--hoist-speed", "0.3", "--probability", "1"])
    assert r.exit_code != 0 and "--probability" in r.output and "(0, 1)" in r.output
    r = runner.invoke(cli, ["alpha", "fit", "s"])
    assert r.exit_code == 2 and "Missing option '--truth-dataset'" in r.output
