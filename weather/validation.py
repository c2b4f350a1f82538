"""One declarative validation layer for every configuration file (pydantic v2).

Each TOML file the product reads (networks, fleets, operations, limit tables, objects,
services, reports) is described by a :class:`Schema` subclass; :func:`validate` turns the
parsed TOML into the model or raises one :class:`~wxops.weather.errors.ConfigError` listing
every problem at once, the same way everywhere::

    3 problems in network plan.toml:
      activity[1].duration_h: must be a finite number > 0 (got -2)
      activity[2].limits.hs_mx: unknown field (known: hs_max, hs_min, ...)
      name: missing

Checks that need more than one field (a cycle in a network, a restart target that is not an
ancestor) are added to the same list through :class:`Problems`, so the file still fails once,
with everything that is wrong in it.

The problem text never quotes more than a short, sanitised piece of the offending value
(:func:`show`), so a file that is not ours cannot be echoed into logs or run histories.
"""

from __future__ import annotations

import math
from functools import partial
from pathlib import Path
from typing import Annotated, Any, TypeVar

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
)
from pydantic_core import ErrorDetails

# show lives in errors: the CLI's option checks need it without loading pydantic
# the bounds every face shares (the command line, the API, configuration files)
from wxops.weather.analysis import MAX_HOURS, MAX_ITEMS, MAX_RETURN_PERIOD_Y, ParamError
from wxops.weather.errors import ConfigError, show

__all__ = [
    "Schema",
    "Problems",
    "validate",
    "show",
    "dotted",
    "FiniteFloat",
    "PositiveFloat",
    "NonNegativeFloat",
    "finite",
    "OneOf",
    "choice",
    "ConfigPath",
    "files",
    "VariableName",
    "between",
    "MAX_HOURS",
    "MAX_RETURN_PERIOD_Y",
    "MAX_ITEMS",
    "param_type",
]


M = TypeVar("M", bound=BaseModel)


def finite(x: float) -> float:
    """Refuse NaN and infinities (a limit of ``inf`` would silently mean "no limit")."""
    if not math.isfinite(x):
        raise ValueError(f"must be a finite number (got {x})")
    return x


def _positive(x: float) -> float:
    if not x > 0:
        raise ValueError(f"must be > 0 (got {x:g})")
    return x


def _non_negative(x: float) -> float:
    if not x >= 0:
        raise ValueError(f"must be >= 0 (got {x:g})")
    return x


class OneOf:
    """A choice check: ``Annotated[str, AfterValidator(OneOf(MODES))]``.

    The message is ``'hz' is not one of tz, tp`` and :attr:`choices` is the tuple it was
    given (the constant of :mod:`wxops.weather.choices`), so a schema's choice lists can be
    read back (``wxops.reports.sections.registry.SectionSpec.choices``).
    """

    def __init__(self, choices: tuple[str, ...]):
        self.choices = choices

    def __call__(self, v: str) -> str:
        if v not in self.choices:
            raise ValueError(f"{show(v)} is not one of {', '.join(self.choices)}")
        return v


def choice(choices: tuple[str, ...]) -> Any:
    """The type of a text field that must be one of ``choices`` (``'hz' is not one of tz, tp``)."""
    return Annotated[str, AfterValidator(OneOf(choices))]


def _config_path(v: Any, info: ValidationInfo) -> Path:
    if not isinstance(v, str | Path):
        raise ValueError(f"expected a file path (got {show(v)})")
    base = (info.context or {}).get("base")
    p = Path(v) if base is None or Path(v).is_absolute() else Path(base) / v
    if not p.is_file():
        raise ValueError(f"file {str(p)!r} not found")
    return p


#: a file named in a configuration file: relative to ``context={"base": folder}`` of
#: :func:`validate` (the file's own folder), and it must exist
ConfigPath = Annotated[Path, BeforeValidator(_config_path)]


def files(what: str) -> Any:
    """A required, non-empty list of :data:`ConfigPath` (``list at least one WHAT file``)."""
    message = f"list at least one {what} file"

    def non_empty(v: list[Path]) -> list[Path]:
        if not v:
            raise ValueError(message)
        return v

    return Annotated[list[ConfigPath], AfterValidator(non_empty), Field(description=message)]


def _variable(v: str) -> str:
    from wxops.weather.variables import CANONICAL

    if v not in CANONICAL:
        raise ValueError(
            f"{show(v)} is not a known variable (known: {', '.join(CANONICAL)}; "
            "the names of wxops.weather.variables)"
        )
    return v


def between(lo: float, hi: float, unit: str = "", *, lo_open: bool = False) -> Any:
    """A finite number in ``[lo, hi]`` (``(lo, hi]`` with ``lo_open``), its limit in the message.

    Finite but huge values (``1e300``) are refused here, with the limit named, instead of
    overflowing to ``inf`` (or asking for 1e300 bins) in the analysis behind the field.
    """
    left = "(" if lo_open else "["
    span = f"{left}{lo:g}, {hi:g}]" + (f" {unit}" if unit else "")

    def check(x: float) -> float:
        ok = (lo < x if lo_open else lo <= x) and x <= hi
        if not ok:
            raise ValueError(f"must be a number in {span} (got {x:g})")
        return x

    return Annotated[float, AfterValidator(finite), AfterValidator(check)]


def param_type(p: Any) -> Any:
    """The pydantic type of a declared parameter (:class:`wxops.weather.analysis.Param`): its
    bounds and unit (a number or each item of a list), or its choice words, so a configuration
    file's field accepts what the command line and the API accept."""
    if p.kind in ("float", "floats"):
        lo = -math.inf if p.lo is None else p.lo
        hi = math.inf if p.hi is None else p.hi
        item = between(lo, hi, p.unit, lo_open=p.lo_open)
        return Annotated[list[item], Field(max_length=p.max_items)] if p.kind == "floats" else item  # type: ignore[valid-type]
    if p.kind == "choice":
        return choice(p.choices)
    if p.kind == "int":
        return int
    if p.kind == "flag":
        return bool
    if p.kind == "time":  # the parameter's own check, so the file refuses what the CLI does
        return Annotated[str, AfterValidator(partial(_time, p))]
    return list[str] if p.kind == "texts" else str


def _time(p: Any, v: str) -> str:
    """``v`` if the declared time parameter ``p`` takes it (an ISO 8601 time, or a word of
    ``p.choices``), else its refusal in the parameter's words (without the name: the field's
    path leads the message)."""
    try:
        p.check(v)
    except ParamError as exc:
        raise ValueError(exc.template) from None
    return v


#: a canonical variable name of the registry (``hs``, ``tp``, ...); anything else is refused
VariableName = Annotated[str, AfterValidator(_variable)]

FiniteFloat = Annotated[float, AfterValidator(finite)]
PositiveFloat = Annotated[float, AfterValidator(finite), AfterValidator(_positive)]
NonNegativeFloat = Annotated[float, AfterValidator(finite), AfterValidator(_non_negative)]


class Schema(BaseModel):
    """Base of every configuration schema: unknown keys are errors, values are not coerced."""

    model_config = ConfigDict(
        extra="forbid", strict=True, frozen=True, arbitrary_types_allowed=True
    )


def dotted(loc: tuple[Any, ...]) -> str:
    """``("activity", 1, "limits", "hs_max")`` -> ``activity[1].limits.hs_max``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:  # a key of the file: printable, at most 40 characters (it is shown, not its value)
            text = "".join(ch if ch.isprintable() else "?" for ch in str(part))
            out += ("." if out else "") + (text if len(text) <= 40 else text[:37] + "...")
    return out or "(top level)"


def _message(err: ErrorDetails, model: type[BaseModel]) -> str:
    kind = err["type"]
    if kind == "missing":
        hint = _field_description(model, err["loc"])
        return f"missing: {hint}" if hint else "missing"
    if kind == "extra_forbidden":
        known = _known_fields(model, err["loc"])
        return "unknown field" + (f" (known: {', '.join(known)})" if known else "")
    msg = str(err["msg"])
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    if kind in {
        "float_type",
        "int_type",
        "string_type",
        "bool_type",
        "dict_type",
        "list_type",
        "model_type",
        "float_parsing",
        "int_parsing",
        "int_from_float",
    }:
        msg = f"{msg.lower()} (got {show(err.get('input'))})"
    return msg


def _fields_at(model: type[BaseModel], loc: tuple[Any, ...]) -> dict[str, Any]:
    """The fields of the (sub)model that holds the key at ``loc`` ({} when there is none)."""
    current: Any = model
    for part in loc[:-1]:
        if isinstance(part, int) or current is None:
            continue
        fields = getattr(current, "model_fields", None)
        if not fields or part not in fields:
            return {}
        current = _model_in(fields[part].annotation)
    return dict(getattr(current, "model_fields", None) or {})


def _known_fields(model: type[BaseModel], loc: tuple[Any, ...]) -> list[str]:
    """Field names of the (sub)model that holds the unknown key at ``loc``, for the message."""
    return sorted(f.alias or name for name, f in _fields_at(model, loc).items())


def _field_description(model: type[BaseModel], loc: tuple[Any, ...]) -> str | None:
    """The ``Field(description=...)`` of the field at ``loc`` (what to give when it is missing)."""
    f = _fields_at(model, loc).get(loc[-1]) if loc else None
    return f.description if f is not None else None


def _model_in(ann: Any) -> Any:
    """The BaseModel inside ``list[X]``, ``X | None``, ``dict[str, X]`` annotations, if any."""
    if isinstance(ann, type) and issubclass(ann, BaseModel):
        return ann
    for arg in getattr(ann, "__args__", ()) or ():
        found = _model_in(arg)
        if found is not None:
            return found
    return None


class Problems:
    """Collects problems of one file; :meth:`raise_if_any` raises them as one ConfigError.

    Parameters
    ----------
    what : what the file is, for the summary line (``"network"``, ``"service config"``).
    where : the file (or a label for an inline mapping).
    """

    def __init__(self, what: str, where: str | Path | None):
        self.what = what
        self.where = str(where) if where is not None else "(inline)"
        self.items: list[str] = []

    def add(self, path: str, message: str) -> None:
        """Record ``path: message`` (``path`` dotted, e.g. ``activity[2].after``)."""
        self.items.append(f"{path}: {message}" if path else message)

    def extend_from(
        self, exc: ValidationError, model: type[BaseModel], prefix: tuple[Any, ...] = ()
    ) -> None:
        """Add every error of a pydantic ValidationError, with dotted paths."""
        for err in exc.errors(include_url=False):
            loc = tuple(prefix) + tuple(p for p in err["loc"] if not _is_union_tag(p))
            self.add(dotted(loc), _message(err, model))

    def __bool__(self) -> bool:
        return bool(self.items)

    def __len__(self) -> int:
        return len(self.items)

    def error(self) -> ConfigError:
        """The one ConfigError: a summary line, then one problem per line."""
        n = len(self.items)
        return ConfigError(
            f"{n} problem{'s' if n != 1 else ''} in {self.what} {self.where}:\n  "
            + "\n  ".join(self.items)
        )

    def raise_if_any(self) -> None:
        if self.items:
            raise self.error()


def _is_union_tag(part: Any) -> bool:
    # pydantic inserts the member type name into loc for unions ("float", "function-after[...]")
    return isinstance(part, str) and ("[" in part or part in {"float", "int", "str", "bool"})


def validate(
    model: type[M],
    data: Any,
    *,
    what: str,
    where: str | Path | None,
    problems: Problems | None = None,
    prefix: tuple[Any, ...] = (),
    context: dict[str, Any] | None = None,
    salvage: bool = False,
) -> M | None:
    """Validate parsed TOML ``data`` against ``model``.

    Parameters
    ----------
    model : the :class:`Schema` subclass of the file.
    data : the parsed TOML (a dict).
    what, where : for the message (``"network"``, the file path).
    problems : an existing collector; when given, errors are added to it and ``None`` is
        returned on failure (so cross-field checks can add theirs before raising once).
    prefix : the dotted location of ``data`` inside its file (an inline table), prepended
        to every path.
    context : passed to the validators (``{"base": folder}`` for :data:`ConfigPath`).
    salvage : with ``problems``, on failure return the model validated without the top-level
        fields that failed (their defaults instead), so that meaning checks can run on every
        field that is good and each problem is reported once; ``None`` if even that fails.

    Returns
    -------
    The validated model (or, when ``problems`` was given and validation failed, ``None`` or
    with ``salvage`` the model of the good fields).

    Raises
    ------
    ConfigError : "N problems in WHAT WHERE:" then one ``dotted.path: message`` per line,
        when ``problems`` is not given.
    """
    own = problems is None
    probs = problems if problems is not None else Problems(what, where)
    known = {f.alias or name for name, f in model.model_fields.items()} | set(model.model_fields)
    if isinstance(data, dict) and data and not prefix and not (set(map(str, data)) & known):
        # not a file of this kind at all (e.g. /etc/shadow read as TOML): its keys are its
        # content, so they are counted, not shown
        probs.add(
            "(top level)",
            f"none of its {len(data)} keys is a field of a {what} (expected: "
            f"{', '.join(sorted(known)[:20])}): not a {what} file",
        )
        if own:
            raise probs.error() from None
        return None
    try:
        return model.model_validate(data, context=context)
    except ValidationError as exc:
        probs.extend_from(exc, model, prefix)
        if own:
            raise probs.error() from None
        if not (salvage and isinstance(data, dict)):
            return None
        bad = {e["loc"][0] for e in exc.errors() if e["loc"]}
    try:
        return model.model_validate(
            {k: v for k, v in data.items() if k not in bad}, context=context
        )
    except ValidationError:
        return None
