"""Operability commands: ``limits`` (from-rao, from-response, barge-hit, slack-sling), ``scatter``, ``operability``.

The ``limits`` group lives in :mod:`~wxops.commands.operability_limits`, ``scatter`` and
``operability`` in :mod:`~wxops.commands.operability_site`, the options and helpers they share
in :mod:`~wxops.commands.operability_options`; this module lists the commands and re-exports
the names other modules import from here.
"""

from __future__ import annotations

import click

from wxops.commands.operability_limits import (  # noqa: F401  (re-exported: they lived here)
    barge_hit_cmd,
    from_rao,
    from_response,
    limits,
    out_option,
    parse_periods,
    slack_sling_cmd,
)
from wxops.commands.operability_options import (  # noqa: F401  (re-exported: they lived here)
    bin_options,
    gamma_option,
    parse_gamma,
    site_options,
)
from wxops.commands.operability_site import (
    operability_cmd,
    operability_criteria,
    scatter,
)

__all__ = [
    "COMMANDS",
    "limits",
    "scatter",
    "operability_cmd",
    "parse_periods",
    "parse_gamma",
    "operability_criteria",
    "bin_options",
]

COMMANDS: list[click.Command] = [limits, scatter, operability_cmd]
