"""Operability commands: ``limits`` (from-rao, from-response, barge-hit, slack-sling), ``scatter``, ``operability``.

One module per concept: the ``limits`` group in :mod:`~wxops.commands.operability.limits`,
``scatter`` and ``operability`` in :mod:`~wxops.commands.operability.site` (their parameters
declared in :mod:`wxops.operability.analyses`), the options they share in
:mod:`~wxops.commands.operability.options`; this package lists the commands.
"""

from __future__ import annotations

import click

from wxops.commands.operability.limits import limits
from wxops.commands.operability.site import operability_cmd, scatter

__all__ = ["COMMANDS"]

COMMANDS: list[click.Command] = [limits, scatter, operability_cmd]
