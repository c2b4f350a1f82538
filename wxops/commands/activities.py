"""Activity-network commands: ``network template|check``, ``simulate``, ``campaign`` (RP-H103 8.5.3).

Each command lives in its own module (:mod:`~wxops.commands.activities_network`,
:mod:`~wxops.commands.activities_simulate`, :mod:`~wxops.commands.activities_campaign`), the
options and helpers ``simulate`` and ``campaign`` share in
:mod:`~wxops.commands.activities_options`; this module lists the commands.
"""

from __future__ import annotations

import click

from wxops.commands.activities_campaign import campaign_cmd
from wxops.commands.activities_network import network
from wxops.commands.activities_simulate import simulate_cmd

__all__ = ["COMMANDS"]

COMMANDS: list[click.Command] = [network, simulate_cmd, campaign_cmd]
