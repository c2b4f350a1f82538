"""Activity-network commands: ``network template|check``, ``simulate``, ``campaign`` (RP-H103 8.5.3).

Each command lives in its own module (:mod:`~wxops.commands.activities_network`,
:mod:`~wxops.commands.activities_simulate`, :mod:`~wxops.commands.activities_campaign`), the
options and helpers ``simulate`` and ``campaign`` share in
:mod:`~wxops.commands.activities_options`; this module lists the commands and re-exports the
names other modules import from here.
"""

from __future__ import annotations

import click

from wxops.commands.activities_campaign import campaign_cmd
from wxops.commands.activities_network import (  # noqa: F401  (re-exported: they lived here)
    calendar_warnings,
    check_cmd,
    network,
    template_cmd,
)
from wxops.commands.activities_options import network_params, parse_alpha
from wxops.commands.activities_simulate import simulate_cmd

__all__ = ["COMMANDS", "network", "simulate_cmd", "campaign_cmd", "parse_alpha", "network_params"]

COMMANDS: list[click.Command] = [network, simulate_cmd, campaign_cmd]
