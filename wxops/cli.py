"""The ``wxops`` command line: a thin layer that parses, calls one library function, formats.

Every analysis command takes ``--format table|json|csv``. Errors wxops raises
on purpose print one ``error: ...`` line on stderr and exit 1; usage errors
exit 2.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click

from wxops.weather.errors import WxopsError
from wxops.context import AppContext, default_db_path

__all__ = ["cli", "main"]


class WxopsGroup(click.Group):
    """A click group that turns :class:`WxopsError` into one readable line and exit 1."""

    def invoke(self, ctx: click.Context):  # noqa: D401 - click API
        try:
            return super().invoke(ctx)
        except WxopsError as exc:
            click.echo(f"error: {exc}", err=True)
            ctx.exit(1)
        finally:
            app = ctx.find_object(AppContext)
            if app is not None and ctx.parent is None:
                app.close()


@click.group(cls=WxopsGroup, context_settings={"help_option_names": ["-h", "--help"],
                                               "max_content_width": 100})
@click.option("--db", "db", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="DuckDB store file [default: $WXOPS_DB, else ./wxops.duckdb].")
@click.version_option(package_name="wxops")
@click.pass_context
def cli(ctx: click.Context, db: Path | None) -> None:
    """wxops: weather windows and operability for offshore marine operations (DNV-RP-H103 Section 8).

    \b
    Load metocean series into a store, then ask it questions:
      wxops ingest hindcast.csv --site field
      wxops info field
      wxops persistence field --hs 1,1.5,2 --by month
      wxops windows field --hs 2 --durations 12,24,48
    Run `wxops demo` for the whole job on the bundled data.
    """
    ctx.obj = AppContext(db_path=db or default_db_path())


def _register() -> None:
    # Each area keeps its commands in its own module; the group just lists them.
    from wxops.commands import COMMANDS

    for command in COMMANDS:
        cli.add_command(command)
    cli.add_command(__import__("wxops.commands.grid", fromlist=["grid"]).grid)  # wxops grid ...


_register()


def main() -> None:
    """Console-script entry point."""
    cli.main(prog_name="wxops", standalone_mode=True)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
