"""Refusing options a command does not use in the mode chosen (never ignore one silently).

A command states, for the mode it was called in, which of its options would have no
effect and why; any of them given on the command line (not left at its default) is a
usage error (exit 2) naming the option and the reason::

    refuse_unused({"seasons": None if by == "season" else "only applies with --by season"})
"""

from __future__ import annotations

import click
from click.core import ParameterSource

__all__ = ["given", "refuse_unused"]


def given(name: str, ctx: click.Context | None = None) -> bool:
    """True when the parameter ``name`` was set on the command line or by an environment variable."""
    ctx = ctx or click.get_current_context()
    return ctx.get_parameter_source(name) in (
        ParameterSource.COMMANDLINE,
        ParameterSource.ENVIRONMENT,
    )


def _flag(ctx: click.Context, name: str) -> str:
    for p in ctx.command.params:
        if p.name == name and isinstance(p, click.Option):
            return max(p.opts, key=len)
    return name


def refuse_unused(rules: dict[str, str | None], ctx: click.Context | None = None) -> None:
    """Raise a UsageError for the first option given whose rule says why it is unused (str)."""
    ctx = ctx or click.get_current_context()
    for name, why in rules.items():
        if why and given(name, ctx):
            raise click.UsageError(f"{_flag(ctx, name)} {why}", ctx=ctx)
