"""Options from an analysis' declaration, and refusing those a command does not use.

:func:`spec_options` builds a command's options from the parameters of its
:class:`~wxops.weather.analysis.AnalysisSpec` (the same names, bounds, defaults and help
on the site command and its grid analysis; the grid refuses the parameters the spec says
cannot apply per point, with the spec's reason); :func:`spec_params` checks the values
and turns them into the kernel's keywords, a spec's :class:`ParamError` in the CLI's words.

Refusing options a command does not use in the mode chosen (never ignore one silently):

A command states, for the mode it was called in, which of its options would have no
effect and why; any of them given on the command line (not left at its default) is a
usage error (exit 2) naming the option and the reason::

    refuse_unused({"seasons": None if by == "season" else "only applies with --by season"})
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import TYPE_CHECKING, Any, TypeVar

import click
from click.core import ParameterSource

if TYPE_CHECKING:
    from wxops.weather.analysis import AnalysisSpec, Param

F = TypeVar("F", bound=Callable[..., Any])

__all__ = [
    "given",
    "param_option",
    "param_options",
    "refuse_options",
    "refuse_unused",
    "spec_options",
    "spec_params",
]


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


def refuse_options(command: click.Command, reasons: Mapping[str, str]) -> Callable[[F], F]:
    """Decorate a command with hidden stand-ins of ``command``'s options named in ``reasons``
    (parameter name -> why), each refused when given: ``--kind does not apply here: <why>``
    (exit 2), rather than click's bare "no such option". The grid analyses refuse so the site
    command's own options that cannot apply per point (docs/methods.md 12).
    """
    options = {p.name: p for p in command.params if isinstance(p, click.Option)}
    unknown = set(reasons) - set(options)
    if unknown:  # a reason for an option the site command no longer has: say so at import
        raise ValueError(f"{command.name}: no options {sorted(unknown)} to refuse")
    return _attach([_Refused(options[name], why) for name, why in reasons.items()])


def _attach(options: list[click.Option]) -> Callable[[F], F]:
    """Decorate a command with built click options, listed in ``--help`` in the given order."""

    def deco(f: F) -> F:
        for o in reversed(options):
            click.decorators._param_memo(f, o)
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


def _click_option(p: Param, *, bound: bool = True) -> click.Option:
    """The click option of one declared parameter (the validated types of wxops.params).

    ``bound``: the values go through the spec's ``bind``, which says "is required" in its own
    words, so click lets a required option default to None; a command's own option group is
    not bound and click reports a missing required option (exit 2).
    """
    from wxops.context import AliasOption

    decls = [p.option, *p.aliases, p.name]
    kw: dict[str, Any] = {"help": p.help, "show_default": p.show_default}
    if p.metavar:
        kw["metavar"] = p.metavar
    kw |= _kind_kwargs(p)
    kw["required"] = p.required
    if p.required and not bound:
        kw.pop("default", None)
    return (AliasOption if p.aliases else click.Option)(decls, **kw)


def _kind_kwargs(p: Param) -> dict[str, Any]:
    """The click type (or flag, or repeat) and default of a parameter's kind."""
    from wxops.params import Float, FloatList, Int, Time

    number = Float(p.lo, p.hi, lo_open=p.lo_open, hi_open=p.hi_open, unit=p.unit)
    if p.kind == "float":
        return {"type": number, "default": p.default}
    if p.kind == "int":
        lo, hi = (None if b is None else int(b) for b in (p.lo, p.hi))
        return {"type": Int(lo, hi, p.unit), "default": p.default}
    if p.kind == "floats":
        # a default list as the command line writes it ("12,24,48"), also in --help
        default = p.default
        if isinstance(default, tuple | list):
            default = ",".join(f"{x:g}" for x in default)
        return {"type": FloatList(number, p.max_items), "default": default}
    if p.kind == "choice":
        return {"type": click.Choice(p.choices), "default": p.default}
    if p.kind == "flag":
        return {"is_flag": True}
    if p.kind == "texts":
        return {"multiple": True}
    if p.kind == "time":
        return {"type": Time(words=p.choices), "default": p.default}
    return {"default": p.default}


def param_option(p: Param) -> Callable[[F], F]:
    """Decorate a command with the option of one declared parameter."""
    return _attach([_click_option(p)])


def param_options(params: Iterable[Param]) -> Callable[[F], F]:
    """Decorate a command with the options of declared parameters, in their order (a command's
    own option group, declared once as :class:`~wxops.weather.analysis.Param` s)."""
    return _attach([_click_option(p, bound=False) for p in params])


def spec_options(spec: AnalysisSpec, *, grid: bool = False) -> Callable[[F], F]:
    """Decorate a command with the options of ``spec``'s parameters, in its order.

    ``grid``: the grid's analysis; a parameter with a :attr:`Param.grid` reason is attached
    hidden and refused when given (``--t-prime does not apply here: <why>``, exit 2).
    """
    options = []
    for p in spec.params:
        opt = _click_option(p)
        options.append(_Refused(opt, p.grid) if grid and p.grid else opt)
    return _attach(options)


def spec_params(
    spec: AnalysisSpec, values: dict[str, Any], ctx: click.Context | None = None
) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(checked parameters, the kernel's keywords)`` from a command's values.

    Pops the spec's parameters from ``values`` (what is left is the command's own: views,
    series selection, output). A combination the spec refuses is a usage error (exit 2), a
    bad value an input error (exit 1), each naming the options as given on the command line.
    """
    from wxops.weather.analysis import ParamError
    from wxops.weather.errors import InputError

    flags = {p.name: p.option for p in spec.params}
    given = {n: values.pop(n) for n in spec.names if n in values}
    try:
        checked = spec.bind(given, where=f"wxops {spec.name}")
        return checked, spec.kernel_params(checked)
    except ParamError as exc:
        text = exc.text(lambda n: flags.get(n, n))  # the names as the command line spells them
        if exc.usage:
            raise click.UsageError(text, ctx=ctx or click.get_current_context()) from None
        raise InputError(text) from None
