"""CLI command modules, one per area; :data:`COMMANDS` is what ``wxops`` registers."""

from __future__ import annotations

import click

from wxops.commands import data

COMMANDS: list[click.Command] = [
    *data.COMMANDS,
]
