"""Activity-network and fleet commands: ``network template|check``, ``simulate``, ``campaign``
(RP-H103 8.5.3; docs/methods.md 6, 8, 9).

One module per command (:mod:`~wxops.commands.campaign.network`,
:mod:`~wxops.commands.campaign.simulate`, :mod:`~wxops.commands.campaign.ranking`; the
``simulate --decide-on`` group in :mod:`~wxops.commands.campaign.decide`), a fleet file's views in :mod:`~wxops.commands.campaign.fleet`, what ``simulate`` and ``campaign``
share on the command line in :mod:`~wxops.commands.campaign.options`; their analysis options
are declared in :mod:`wxops.activities.analyses`. This package lists the commands.
"""

from __future__ import annotations

import click

from wxops.commands.campaign.network import network
from wxops.commands.campaign.ranking import campaign_cmd
from wxops.commands.campaign.simulate import simulate_cmd

__all__ = ["COMMANDS"]

COMMANDS: list[click.Command] = [network, simulate_cmd, campaign_cmd]
