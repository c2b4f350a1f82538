"""What the operability commands share beyond their declared parameters: the dataset options.

The parameters of ``scatter`` and ``operability`` (bins, ``--gamma``, limits) are declared in
:mod:`wxops.operability.analyses`.
"""

from __future__ import annotations

import click

from wxops.context import AppContext

__all__ = ["site_options", "_series"]


site_options = [
    click.option(
        "--kind",
        default=None,
        help="Dataset kind (hindcast, measured, ...) when the site has several.",
    ),
    click.option("--dataset", default=None, help="Dataset name when the site has several."),
]


def _series(app: AppContext, site: str, kind: str | None, dataset: str | None):
    return app.store(read_only=True).series(site, kind=kind, dataset=dataset)
