"""One declaration per analysis: its parameters, kernel, keys, main variable and plots.

An :class:`AnalysisSpec` is what the four faces of an analysis are built from:

* the CLI's options and help (:func:`wxops.options.spec_options`: each :class:`Param` becomes
  a click option with the validated types of :mod:`wxops.params`); a command module keeps
  only what is really CLI (its views, titles and notes);
* ``Site.<name>(**params)`` of the Python API (:meth:`AnalysisSpec.bind`: the same names,
  defaults and bounds, a wrong keyword answered with the keywords there are);
* the grid's analysis (``wxops grid <name>``): the same options, those whose
  :attr:`Param.grid` gives a reason refused with it;
* a report section, which reads its options' bounds and descriptions from here.

Declaring a parameter once means its name, unit, bounds, choice words, default and help are
written once. Specs import nothing heavy (``wxops --help`` builds every command's options
from them): the kernel and the plots are ``"module:function"`` strings, imported when run.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import PurePath
from typing import Any, Literal

from wxops.weather.errors import InputError, show

__all__ = [
    "HS_MAX_M",
    "MAX_BOOT",
    "MAX_HOURS",
    "MAX_ITEMS",
    "MAX_RETURN_PERIOD_Y",
    "MAX_SECTORS",
    "AnalysisSpec",
    "Param",
    "NumbersError",
    "ParamError",
    "parse_numbers",
    "resolve",
]

#: the bounds every face shares (the CLI's options, the API, configuration files):
#: most items in a list (the CLI's comma-separated lists, the API's sequences)
MAX_ITEMS = 100
#: longest duration, gap, separation or deadline [h] (ten years)
MAX_HOURS = 87_660.0
#: largest Hs threshold or limit [m]
HS_MAX_M = 30.0
#: most direction sectors (5 degree sectors)
MAX_SECTORS = 72
#: most bootstrap resamples
MAX_BOOT = 10_000
#: longest return period [years]
MAX_RETURN_PERIOD_Y = 10_000.0

Kind = Literal["float", "int", "floats", "choice", "flag", "text", "texts", "time"]


class ParamError(ValueError):
    """A parameter value or combination the analysis refuses, in the face's words.

    A bad value names its parameter (``name``, ``value``, ``why``): the CLI says
    ``--by 'day': choose one of ...``, the API ``by='day': choose one of ...``. A refused
    combination (``usage``) is a ``template`` naming parameters as ``{name}``, spelled as the
    face does (``--hs`` on the command line, ``hs=`` in the API).
    """

    def __init__(
        self, template: str, *, usage: bool = False, name: str = "", value: Any = None
    ) -> None:
        super().__init__(template)
        self.template, self.usage, self.name, self.value = template, usage, name, value

    def text(self, spell: Callable[[str], str], *, api: bool = False) -> str:
        """The message with the parameters spelled by ``spell`` (and a value as given)."""
        import re

        from wxops.weather.errors import show

        if self.name:  # a bad value: "--by 'day': why" / "by='day': why"
            value = repr(self.value) if api else show(self.value)
            lead = f"{spell(self.name)}{value}" if api else f"{spell(self.name)} {value}"
            return f"{lead}: {self.template}"
        return re.sub(r"\{(\w+)\}", lambda m: spell(m.group(1)), self.template)


def resolve(ref: str) -> Any:
    """The object a ``"module:name"`` string names (imported now)."""
    module, _, name = ref.partition(":")
    return getattr(importlib.import_module(module), name)


def _g(x: float) -> str:
    return str(x) if isinstance(x, int) else f"{x:g}"


def interval_text(
    lo: float | None, hi: float | None, lo_open: bool, hi_open: bool, unit: str
) -> str:
    """Bounds in words, as every message gives them: ``in (0, 87660] h``, ``>= 0``, ``finite``."""
    u = f" {unit}" if unit else ""
    if lo is not None and hi is not None:
        return f"in {'(' if lo_open else '['}{_g(lo)}, {_g(hi)}{')' if hi_open else ']'}{u}"
    if lo is not None:
        return f"{'>' if lo_open else '>='} {_g(lo)}{u}"
    if hi is not None:
        return f"{'<' if hi_open else '<='} {_g(hi)}{u}"
    return "finite"


def number_why(
    value: Any,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
    unit: str = "",
) -> tuple[float | None, str]:
    """``(x, "")`` for a finite number within the bounds, else ``(None, why not)`` (the one
    check of a number, for the command line's types and the declared parameters alike)."""
    kind = "a positive number" if lo == 0 and lo_open else "a number"
    limit = interval_text(lo, hi, lo_open, hi_open, unit)
    if isinstance(value, bool):
        return None, f"is not a number: must be {kind} {limit}"
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None, f"is not a number: must be {kind} {limit}"
    if not math.isfinite(x):
        return None, f"is not a finite number: must be {kind} {limit}"
    if (lo is not None and (x < lo or (lo_open and x == lo))) or (
        hi is not None and (x > hi or (hi_open and x == hi))
    ):
        return None, f"must be {kind} {limit}"
    return x, ""


@dataclass(frozen=True)
class Param:
    """One parameter of an analysis, as every face offers it.

    Attributes
    ----------
    name : the API keyword and the kernel's keyword (units in the name: ``durations_h``).
    kind : ``float``, ``int``, ``floats`` (a list of numbers; comma-separated on the command
        line), ``choice`` (one of ``choices``), ``flag``, ``text``, ``texts`` (repeatable) or
        ``time`` (an ISO 8601 time, or one of ``choices``: ``latest``; passed on as given).
    help : one sentence for ``--help`` and the docs, with the unit in brackets.
    default : the value when not given (None: no value).
    required : the analysis cannot run without it.
    unit : the unit of a number (``h``, ``m``), named in limits and messages.
    lo, hi, lo_open, hi_open : the bounds of a number (each item of a list).
    choices : the words of a choice (from :mod:`wxops.weather.choices`).
    flag : the CLI's option (default ``--`` + the name with dashes); ``aliases`` the hidden
        old spellings still accepted.
    metavar : the CLI's placeholder.
    max_items : most items of a list.
    grid : why it cannot apply per grid point (None: the grid offers it).
    show_default : ``--help`` shows the default.
    """

    name: str
    kind: Kind
    help: str
    default: Any = None
    required: bool = False
    unit: str = ""
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple[str, ...] = ()
    flag: str = ""
    aliases: tuple[str, ...] = ()
    metavar: str = ""
    max_items: int = MAX_ITEMS
    grid: str | None = None
    show_default: bool = False

    @property
    def option(self) -> str:
        """The CLI's spelling (``--durations``)."""
        return self.flag or "--" + self.name.replace("_", "-")

    @property
    def limit(self) -> str:
        """The bounds in words (``in (0, 87660] h``), as the CLI's messages give them."""
        return interval_text(self.lo, self.hi, self.lo_open, self.hi_open, self.unit)

    def number_why(self, value: Any) -> tuple[float | None, str]:
        """``(x, "")`` for a valid number, else ``(None, why not)``."""
        return number_why(value, self.lo, self.hi, self.lo_open, self.hi_open, self.unit)

    def check(self, value: Any) -> Any:
        """The value as the kernel takes it, or a :class:`ParamError` naming the parameter.

        What the API passes goes through here (the CLI's click types apply the same bounds
        while parsing). None stands for "not given" wherever the default is None.
        """
        if value is None and (self.default is None or self.kind == "float"):
            if self.required:
                raise ParamError(f"{{{self.name}}} is required: {self.help}", usage=True)
            return None
        try:
            return getattr(self, f"_check_{self.kind}")(value)
        except _Bad as exc:  # the value's own words: "--by 'day': why" / "by='day': why"
            raise ParamError(str(exc), name=self.name, value=value) from None

    def _check_float(self, value: Any) -> float:
        x, why = self.number_why(value)
        if x is None:
            raise _Bad(why)
        return x

    def _check_int(self, value: Any) -> int:
        # the bounds as the CLI's Int type words them
        bounded = self.lo is not None or self.hi is not None
        why = "must be a whole number" + (
            f" {interval_text(self.lo, self.hi, False, False, self.unit)}" if bounded else ""
        )
        if isinstance(value, bool) or not isinstance(value, int):
            raise _Bad(why)
        if (self.lo is not None and value < self.lo) or (self.hi is not None and value > self.hi):
            raise _Bad(why)
        return value

    def _check_time(self, value: Any) -> Any:
        if isinstance(value, str) and value.strip() in self.choices:
            return value.strip()
        import pandas as pd

        try:
            pd.Timestamp(value)
        except (ValueError, TypeError, OverflowError):
            words = "".join(f"'{w}' or " for w in self.choices)
            raise _Bad(f"must be {words}an ISO 8601 time such as 2020-01-31T06:00Z") from None
        return value

    def _check_floats(self, value: Any) -> list[float]:
        try:
            return parse_numbers(
                value,
                lo=self.lo,
                hi=self.hi,
                lo_open=self.lo_open,
                hi_open=self.hi_open,
                unit=self.unit,
                max_items=self.max_items,
            )
        except NumbersError as exc:
            raise _Bad(exc.why) from None

    def _check_choice(self, value: Any) -> str:
        if value not in self.choices:
            raise _Bad(f"choose one of {', '.join(self.choices)}")
        return value

    def _check_flag(self, value: Any) -> bool:
        return bool(value)

    def _check_texts(self, value: Any) -> list[str]:
        texts = [value] if isinstance(value, str | PurePath) else list(value or ())
        if not all(isinstance(t, str | PurePath) for t in texts):
            raise _Bad("must be text or a list of texts")
        if self.required and not texts:
            raise ParamError(f"{{{self.name}}} is required: {self.help}", usage=True)
        return [str(t) for t in texts]

    def _check_text(self, value: Any) -> str:
        if not isinstance(value, str):
            raise _Bad("must be text")
        return value


class _Bad(ValueError):
    """Why a value is refused (:meth:`Param.check` names the parameter and the value)."""


class NumbersError(InputError):
    """Why a list of numbers is refused, in the words of the face that parsed it (an input
    error: the CLI prints it as one ``error:`` line).

    ``why`` says what is wrong without naming the parameter (``'six' is not a number: must
    be ...``); ``item`` is the item at fault (None when the list as a whole is: an empty item,
    too many items); ``name`` is the parameter as the face spells it (``--durations`` on the
    command line, ``durations_h`` in the API), the message's lead when given.
    """

    def __init__(self, why: str, *, item: Any = None, name: str = "") -> None:
        super().__init__(f"{name}: {why}" if name else why)
        self.why, self.item, self.name = why, item, name


def parse_numbers(
    value: Any,
    *,
    name: str = "",
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
    unit: str = "",
    max_items: int = MAX_ITEMS,
) -> list[float]:
    """The one parser of a list of numbers: ``"1,1.5,2"`` (the CLI's text), one number or a
    sequence, each item finite and within the bounds.

    Parameters
    ----------
    value : the text (comma-separated), a number or a sequence of numbers.
    name : the parameter as the face spells it (``--durations``, ``durations_h``); the lead
        of the message (empty: the caller adds its own).
    lo, hi, lo_open, hi_open : the bounds of each item (None: unbounded), in ``unit``.
    unit : the unit of the items (``h``, ``m``), named in the limit.
    max_items : most items.

    Returns
    -------
    The items as floats, in order.

    Raises
    ------
    NumbersError
        An empty item or list, too many items, or an item that is not a finite number
        within the bounds (the first such), saying which and the limit.
    """
    if isinstance(value, str):
        parts: list[Any] = [p.strip() for p in value.split(",")]
        if any(p == "" for p in parts):
            raise NumbersError("must be a comma-separated list of numbers, e.g. 6,12,24", name=name)
    elif isinstance(value, Iterable):
        parts = list(value)
    else:
        parts = [value]
    if not parts:
        raise NumbersError("give at least one number", name=name)
    if len(parts) > max_items:
        raise NumbersError(f"at most {max_items} values (got {len(parts)})", name=name)
    out = []
    for item in parts:
        x, why = number_why(item, lo, hi, lo_open, hi_open, unit)
        if x is None:
            raise NumbersError(f"{show(item)} {why}", item=item, name=name)
        out.append(x)
    return out


@dataclass(frozen=True)
class AnalysisSpec:
    """Everything the faces need to know about one analysis.

    Attributes
    ----------
    name : the command, the API method and the grid analysis (``windows``).
    title : what it computes, with its docs/methods.md section (the grid's ``long_name``).
    params : its parameters, in the order ``--help`` lists them.
    kernel : ``"module:function"`` called as ``kernel(frame, **kernel_params)`` returning the
        long table (one row per key combination; the site command's JSON/CSV rows).
    keys : the table's key columns (the grid's dimensions), in order.
    main : the variable a summary or a map shows by default.
    plots : plot name -> ``"module:function"`` drawing a result (``fn(result, **kw)``).
    prepare : ``"module:function"`` turning the checked parameters into the kernel's keywords
        (e.g. ``hs`` / ``criterion`` into criteria); None: passed as they are. It may raise
        :class:`ParamError` for a combination of parameters.
    help : the command's help (what it computes, ``Examples:``), for a generic analysis.
    generic : every face is derived (:mod:`wxops.declared`): the command ``wxops <name>
        SITE`` prints the kernel's table, ``Site.<name>()`` returns it; False: a command
        module of its own shows it (views, titles, notes).
    grid : a generic analysis also runs per grid point (``wxops grid <name>``); its table
        has one row per combination of ``keys`` and numeric value columns.
    """

    name: str
    title: str
    params: tuple[Param, ...]
    kernel: str
    keys: tuple[str, ...]
    main: str
    plots: Mapping[str, str] = field(default_factory=dict)
    prepare: str | None = None
    help: str = ""
    generic: bool = False
    grid: bool = False

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(f"{self.name} has no parameter {name!r}")

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.params]

    def defaults(self) -> dict[str, Any]:
        return {p.name: p.default for p in self.params}

    def grid_refused(self) -> dict[str, str]:
        """Parameter -> why it cannot apply per grid point."""
        return {p.name: p.grid for p in self.params if p.grid}

    def bind(
        self, given: Mapping[str, Any], *, where: str, also: tuple[str, ...] = ()
    ) -> dict[str, Any]:
        """Every parameter checked, defaults filled in; unknown keywords refused.

        ``where`` names the caller in the message of an unknown keyword (``Site.windows()``);
        ``also`` are the keywords the face adds (the API's ``dataset``), listed with the
        spec's. Raises TypeError for an unknown keyword (listing the keywords there are) and
        :class:`ParamError` for a bad value.
        """
        wrong = [k for k in given if k not in self.names]
        if wrong:
            raise TypeError(
                f"{where} got unexpected keyword(s) {', '.join(map(repr, wrong))}; "
                f"its keywords are {', '.join([*self.names, *also])}"
            )
        return {p.name: p.check(given.get(p.name, p.default)) for p in self.params}

    def kernel_params(self, params: Mapping[str, Any]) -> dict[str, Any]:
        """The kernel's keywords from checked parameters (through :attr:`prepare`)."""
        if self.prepare is None:
            return dict(params)
        return resolve(self.prepare)(dict(params))

    def run(self, frame: Any, *inputs: Any, **kernel_params: Any) -> Any:
        """The kernel on one series (``kernel_params`` as :meth:`kernel_params` gives them);
        a kernel reading a store takes the store, then ``inputs`` (the site, the operation)."""
        return resolve(self.kernel)(frame, *inputs, **kernel_params)

    def doc(self) -> str:
        """A numpy-style docstring: the title, then every parameter with its default and help."""
        lines = [self.title[:1].upper() + self.title[1:] + ".", "", "Parameters", "----------"]
        for p in self.params:
            default = "required" if p.required else f"default {p.default!r}"
            lines += [f"{p.name} : {p.kind}, {default}", f"    {p.help}"]
        return "\n".join(lines)

    def plot_functions(self) -> dict[str, Callable[..., Any]]:
        """Plot name -> function (imported now; the functions import matplotlib when they draw)."""
        return {name: resolve(ref) for name, ref in self.plots.items()}
