"""``wxops demo``: the whole job on the bundled data."""

from __future__ import annotations

from pathlib import Path

import click

__all__ = ["COMMANDS"]


@click.command()
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("wxops-demo"),
    show_default=True,
    help="Folder for the demo store and its results.",
)
def demo(out: Path) -> None:
    """Run every analysis on the bundled real data (NORA10 hindcast, NDBC 44007 buoy), offline.

    Creates OUT/wxops.duckdb, ingests the bundled series and writes each result
    (tables as CSV/JSON, plots, the report) into OUT.

    \b
    Example:
      wxops demo --out /tmp/wxops-demo
    """
    from wxops.demo import run_demo

    run_demo(out, echo=click.echo)


COMMANDS: list[click.Command] = [demo]
