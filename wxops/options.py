"""Refusing options a command does not use in the mode chosen (never ignore one silently).

A command states, for the mode it was called in, which of its options would have no
effect and why; any of them given on the command line (not left at its default) is a
usage error (exit 2) naming the option and the reason::

    refuse_unused({"seasons": None if by == "season" else "only applies with --by season"})
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, TypeVar

import click
from click.core import ParameterSource

F = TypeVar("F", bound=Callable[..., Any])

__all__ = ["given", "options_of", "refuse_unused"]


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


def options_of(
    command: click.Command,
    *,
    refuse: dict[str, str] | None = None,
    only: Sequence[str] | None = None,
) -> Callable[[F], F]:
    """Decorate a command with the options of ``command`` itself: one definition, shared.

    Every option of ``command`` (not its arguments) is attached to the decorated
    command as a copy of the same :class:`click.Option` (same names, help, type and
    so validation, default), in ``command``'s order; ``only`` keeps the named ones (in its order).
    The options named in ``refuse`` (parameter name -> why) are attached hidden and
    refused when given: ``--kind does not apply here: <why>`` (exit 2), rather than
    click's bare "no such option". Used by the grid commands to offer exactly the
    site command's options (docs/methods.md 12).
    """
    import copy

    refuse = refuse or {}
    params = [
        p
        for p in command.params
        if isinstance(p, click.Option) and (only is None or p.name in only)
    ]
    if only is not None:
        order = list(only)
        params.sort(key=lambda p: order.index(p.name or ""))
    unknown = (set(refuse) | set(only or ())) - {p.name for p in params}
    if unknown:  # a rule for an option the site command no longer has: say so at import
        raise ValueError(f"{command.name}: no options {sorted(unknown)} to copy or refuse")
    copies = [_Refused(p, refuse[p.name]) if p.name in refuse else copy.copy(p) for p in params]

    def deco(f: F) -> F:
        for c in reversed(copies):
            click.decorators._param_memo(f, c)
        return f

    return deco


class _Refused(click.Option):
    """A hidden stand-in for ``option`` that refuses it when given: ``--x does not apply here: why``."""

    def __init__(self, option: click.Option, why: str) -> None:
        decls = [option.name or "", *option.opts]
        super().__init__(
            decls, is_flag=option.is_flag, multiple=option.multiple, hidden=True, expose_value=False
        )
        self.why = why

    def handle_parse_result(
        self, ctx: click.Context, opts: Mapping[str, Any], args: list[str]
    ) -> tuple[Any, list[str]]:
        if self.name in opts:  # given on the command line (the parser keys what it saw by name)
            raise click.UsageError(
                f"{max(self.opts, key=len)} does not apply here: {self.why}", ctx=ctx
            )
        return super().handle_parse_result(ctx, opts, args)
