"""The commands of the generic analyses: ``wxops <name> SITE``, built from each spec alone.

A spec with ``generic = True`` (:mod:`wxops.declared`) gets a command that takes the spec's
options, the series options every site command has (``--kind``, ``--dataset``, ``--start``,
``--end``) and ``--format``; it runs the kernel on the site's series and prints its table,
titled with the site, the data span and the spec's title.
"""

from __future__ import annotations

import click

from wxops.commands.series import _load, _series_options
from wxops.context import AppContext, pass_app
from wxops.options import spec_options, spec_params
from wxops.output import emit, format_option
from wxops.weather.analysis import AnalysisSpec

__all__ = ["COMMANDS", "command_of"]


def command_of(spec: AnalysisSpec) -> click.Command:
    """The site command of a generic analysis."""

    @pass_app
    def run(app: AppContext, site: str, kind, dataset, start, end, fmt, **values) -> None:
        _params, kernel = spec_params(spec, values)
        df = _load(app, site, kind, dataset, start, end)
        table = spec.run(df, **kernel)
        span = f"{df.index[0]:%Y-%m-%d} to {df.index[-1]:%Y-%m-%d}"
        emit(table, fmt, title=f"{site} ({df.attrs.get('dataset', '?')}, {span}): {spec.title}")

    f = format_option(run)
    f = _series_options(f)
    f = spec_options(spec)(f)
    f = click.argument("site")(f)
    import inspect

    return click.command(
        spec.name.replace("_", "-"), help=inspect.cleandoc(spec.help or spec.title)
    )(f)


def _commands() -> list[click.Command]:
    from wxops.declared import generic_specs

    return [command_of(s) for s in generic_specs()]


COMMANDS: list[click.Command] = _commands()
