"""Operability commands: ``limits`` (from-rao, from-response, barge-hit, slack-sling), ``scatter``, ``operability``.

The ``limits`` group lives in :mod:`~wxops.commands.operability_limits`, ``scatter`` and
``operability`` in :mod:`~wxops.commands.operability_site` (their parameters declared in
:mod:`wxops.operability.analyses`); this module lists the commands.
"""

from __future__ import annotations

import click

from wxops.commands.operability_limits import limits
from wxops.commands.operability_site import operability_cmd, scatter

__all__ = ["COMMANDS"]

COMMANDS: list[click.Command] = [limits, scatter, operability_cmd]
