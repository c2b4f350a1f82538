"""The ``wxops`` command line: a thin layer that parses, calls one library function, formats.

Every analysis command takes ``--format table|json|csv``. Errors wxops raises
on purpose print one ``error: ...`` line on stderr and exit 1; usage errors
exit 2.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from wxops.context import AppContext, default_db_path
from wxops.weather.errors import WxopsError

__all__ = ["cli", "main", "describe"]


def describe(exc: BaseException) -> str:
    """One line for an exception that is not a :class:`WxopsError` (OS, DuckDB, a bug).

    The line names the file or the store where the exception says which, and never quotes the
    exception's own text for unexpected errors (pandas and friends echo input values).
    """
    import errno

    if isinstance(exc, OSError):
        what = exc.strerror or type(exc).__name__
        if exc.errno == errno.ENOSPC:
            what = "no space left on device (disk full)"
        return f"{exc.filename}: {what}" if exc.filename is not None else what
    if isinstance(exc, MemoryError):
        return "out of memory: the input or the request is too large for this machine"
    if isinstance(exc, UnicodeDecodeError):
        return f"cannot decode text as {exc.encoding} (byte {exc.start}): save the file as UTF-8"
    mod = type(exc).__module__.split(".")[0]
    if mod in ("duckdb", "_duckdb"):
        first = (str(exc).strip().splitlines() or [""])[0][:200]
        return f"store: {type(exc).__name__}: {first}"
    tb = exc.__traceback__
    where = ""
    while tb is not None:  # the innermost wxops frame says where it happened
        name = tb.tb_frame.f_globals.get("__name__", "")
        if name.startswith("wxops"):
            where = f" in {name}.{tb.tb_frame.f_code.co_name}"
        tb = tb.tb_next
    return f"unexpected {type(exc).__name__}{where}; run with `--debug` for the traceback"


class WxopsGroup(click.Group):
    """A click group that turns every error into one ``error: ...`` line and exit 1.

    :class:`WxopsError` prints its message; OS, DuckDB and other exceptions are described by
    :func:`describe`; ``--debug`` lets anything but a WxopsError through with its traceback.
    """

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except WxopsError as exc:
            if ctx.params.get("debug") and exc.__cause__ is not None:
                raise  # the exception behind it, with its traceback
            click.echo(f"error: {exc}", err=True)
            ctx.exit(1)
        except (click.exceptions.ClickException, click.exceptions.Exit, click.exceptions.Abort):
            raise
        except BrokenPipeError:
            ctx.exit(1)  # the reader of our output went away (| head): nothing to say
        except Exception as exc:
            if ctx.params.get("debug"):
                raise
            click.echo(f"error: {describe(exc)}", err=True)
            ctx.exit(1)
        finally:
            app = ctx.find_object(AppContext)
            if app is not None and ctx.parent is None:
                app.close()


@click.group(
    cls=WxopsGroup,
    context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 100},
)
@click.option(
    "--db",
    "db",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="DuckDB store file [default: $WXOPS_DB, else ./wxops.duckdb].",
)
@click.option("--debug", is_flag=True, help="Show the traceback of an unexpected error.")
@click.version_option(package_name="wxops")
@click.pass_context
def cli(ctx: click.Context, db: Path | None, debug: bool) -> None:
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
    cli.add_command(__import__("wxops.commands.tide", fromlist=["tide"]).tide)  # wxops tide ...
    cli.add_command(__import__("wxops.commands.synth", fromlist=["synth"]).synth)  # wxops synth ...


_register()


def main() -> None:
    """Console-script entry point."""
    cli.main(prog_name="wxops", standalone_mode=True)


if __name__ == "__main__":  # pragma: no cover
    main()  # click's standalone mode exits with the command's code itself
