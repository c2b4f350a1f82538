"""CLI command modules, one per area; :data:`COMMANDS` is what ``wxops`` registers."""

from __future__ import annotations

import click

from wxops.commands import campaign as campaign_cmds
from wxops.commands import data, declared, demo
from wxops.commands import forecast as forecast_cmds
from wxops.commands import longterm as longterm_cmds
from wxops.commands import operability as operability_cmds
from wxops.commands import persistence as persistence_cmds
from wxops.commands import report as report_cmds
from wxops.commands import service as service_cmds
from wxops.commands import verify as verify_cmds

COMMANDS: list[click.Command] = [
    *data.COMMANDS,
    *demo.COMMANDS,
    *persistence_cmds.COMMANDS,
    *campaign_cmds.COMMANDS,
    *forecast_cmds.COMMANDS,
    *service_cmds.COMMANDS,
    *report_cmds.COMMANDS,
    *operability_cmds.COMMANDS,
    *verify_cmds.COMMANDS,
    *longterm_cmds.COMMANDS,
    *declared.COMMANDS,  # the generic analyses, each from its spec alone
]
