"""Operating criteria such as ``hs < 2.5 and wind_speed < 15 and 6 <= tp <= 12`` (docs/methods.md 1.4).

A criterion is parsed by a small tokenizer and recursive-descent parser; no
``eval`` is ever used, so nothing but comparisons of canonical variables with
numbers can run. Grammar (keywords case-insensitive)::

    expr       := and_expr ("or" and_expr)*
    and_expr   := atom ("and" atom)*
    atom       := "(" expr ")" | comparison
    comparison := operand (OP operand)+        # chained: 6 <= tp <= 12
    operand    := NAME | NUMBER
    OP         := "<" | "<=" | ">" | ">="

Each adjacent pair of a (chained) comparison must be one variable and one
number. docs/methods.md 1.4 defines a criterion as a conjunction; ``or`` and
parentheses are supported too, with the usual precedence (``and`` binds
tighter).

"Calm" means the criterion holds; "storm" that it does not. A step where any
variable the criterion names is missing is *unknown* (a gap), never calm or
storm.

Margin function (used only for ``interpolate``-mode crossing times)
------------------------------------------------------------------
Each limit ``x OP c`` has the normalised signed distance
``m = (c - x)/s`` for ``<``/``<=`` and ``m = (x - c)/s`` for ``>``/``>=``,
with ``s = |c|`` (1 when ``c == 0``), so ``m > 0`` inside the limit. ``and``
takes the minimum of its parts' margins, ``or`` the maximum. For a single
threshold the zero of the linearly interpolated margin is exactly the level
crossing of the variable; for several limits it is an approximation (the
margin's own linear interpolation between the two straddling samples).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import NoReturn

import numpy as np
import pandas as pd

from wxops.weather.analysis import HS_MAX_M, parse_numbers
from wxops.weather.errors import DataError, InputError
from wxops.weather.variables import VARIABLES

__all__ = [
    "Limit",
    "And",
    "Or",
    "Criterion",
    "parse_criterion",
    "hs_criteria",
    "as_criterion",
    "limits_from_keys",
    "map_limits",
    "contradiction",
]

_OPS = ("<=", ">=", "<", ">")
_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<="}
_NUMBER = re.compile(r"(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_KEYWORDS = {"and", "or"}
MAX_DEPTH = 50  # nesting of parentheses


def _show(text: str, limit: int = 120) -> str:
    """The criterion for an error message: quoted, long ones cut (one readable line)."""
    return repr(text) if len(text) <= limit else repr(text[:limit]) + f"... ({len(text)} chars)"


@dataclass(frozen=True)
class Limit:
    """One limit ``variable OP value`` (units of the canonical variable)."""

    variable: str
    op: str
    value: float

    def holds(self, data: dict[str, np.ndarray]) -> np.ndarray:
        x = data[self.variable]
        if self.op == "<":
            return x < self.value
        if self.op == "<=":
            return x <= self.value
        if self.op == ">":
            return x > self.value
        return x >= self.value

    def margin(self, data: dict[str, np.ndarray]) -> np.ndarray:
        scale = abs(self.value) or 1.0
        x = data[self.variable]
        if self.op in ("<", "<="):
            return (self.value - x) / scale
        return (x - self.value) / scale

    @property
    def bound(self) -> str:
        """``"max"`` for an upper limit (``<``, ``<=``), ``"min"`` for a lower one."""
        return "max" if self.op in ("<", "<=") else "min"

    def scaled(self, alpha: float) -> Limit:
        """``OP_WF = alpha * OP_LIM`` on an upper limit (RP-H103 8.5.3.6); lower limits unchanged."""
        return Limit(self.variable, self.op, self.value * alpha) if self.bound == "max" else self

    def __str__(self) -> str:
        return f"{self.variable} {self.op} {self.value:g}"


@dataclass(frozen=True)
class And:
    parts: tuple[Node, ...]

    def holds(self, data):
        out = self.parts[0].holds(data)
        for p in self.parts[1:]:
            out = out & p.holds(data)
        return out

    def margin(self, data):
        return np.minimum.reduce([p.margin(data) for p in self.parts])

    def __str__(self) -> str:
        return " and ".join(f"({p})" if isinstance(p, Or) else str(p) for p in self.parts)


@dataclass(frozen=True)
class Or:
    parts: tuple[Node, ...]

    def holds(self, data):
        out = self.parts[0].holds(data)
        for p in self.parts[1:]:
            out = out | p.holds(data)
        return out

    def margin(self, data):
        return np.maximum.reduce([p.margin(data) for p in self.parts])

    def __str__(self) -> str:
        return " or ".join(str(p) for p in self.parts)


Node = Limit | And | Or


@dataclass(frozen=True)
class Criterion:
    """A parsed criterion: ``text`` as the user wrote it, ``node`` the expression tree."""

    text: str
    node: Node

    @property
    def variables(self) -> tuple[str, ...]:
        """Canonical variables the criterion reads, in order of appearance."""
        seen: list[str] = []

        def walk(n: Node) -> None:
            if isinstance(n, Limit):
                if n.variable not in seen:
                    seen.append(n.variable)
            else:
                for p in n.parts:
                    walk(p)

        walk(self.node)
        return tuple(seen)

    def _data(self, df: pd.DataFrame) -> dict[str, np.ndarray]:
        missing = [v for v in self.variables if v not in df.columns]
        if missing:
            avail = ", ".join(str(c) for c in df.columns) or "(none)"
            raise DataError(
                f"criterion {_show(self.text)} needs {', '.join(missing)}, "
                f"which the series does not have; available variables: {avail}"
            )
        return {v: df[v].to_numpy(dtype=float) for v in self.variables}

    def evaluate(self, df: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
        """Evaluate at every step.

        Returns
        -------
        holds : bool array, True where the criterion holds (calm); False where unknown.
        known : bool array, True where every variable the criterion names has a value.
        """
        return self.evaluate_arrays(self._data(df))

    def evaluate_arrays(self, data: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`evaluate` on a dict of float arrays (one per variable, same length)."""
        first, *rest = self.variables  # the grammar has no criterion without a variable
        known = ~np.isnan(data[first])
        for v in rest:
            known &= ~np.isnan(data[v])
        with np.errstate(invalid="ignore"):
            holds = np.asarray(self.node.holds(data), dtype=bool) & known
        return holds, known

    def margin(self, df: pd.DataFrame) -> np.ndarray:
        """Normalised signed distance to the limits (> 0 inside, see module doc); NaN if unknown."""
        return self.margin_arrays(self._data(df))

    def margin_arrays(self, data: dict[str, np.ndarray]) -> np.ndarray:
        """:meth:`margin` on a dict of float arrays."""
        return np.asarray(self.node.margin(data), dtype=float)

    def __str__(self) -> str:
        return self.text


# ---------------------------------------------------------------- tokenizer / parser
def _tokenize(text: str) -> list[tuple[str, str, int]]:
    """Tokens ``(kind, value, position)``; kind in NUM, NAME, OP, LP, RP, END."""
    toks: list[tuple[str, str, int]] = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c.isspace():
            i += 1
            continue
        if c == "(":
            toks.append(("LP", c, i))
            i += 1
            continue
        if c == ")":
            toks.append(("RP", c, i))
            i += 1
            continue
        op = next((o for o in _OPS if text.startswith(o, i)), None)
        if op:
            toks.append(("OP", op, i))
            i += len(op)
            continue
        sign = 1 if c == "-" and i + 1 < n and (text[i + 1].isdigit() or text[i + 1] == ".") else 0
        m = _NUMBER.match(text, i + sign)
        if m and (sign or c.isdigit() or c == "."):  # a leading minus belongs to the number
            end = m.end()
            if end < n and (text[end].isalpha() or text[end] == "_"):
                raise InputError(f"criterion {_show(text)}: malformed number at position {i}")
            toks.append(("NUM", text[i:end], i))
            i = end
            continue
        m = _NAME.match(text, i)
        if m:
            name = m.group()
            if name.startswith("_"):
                raise InputError(
                    f"criterion {_show(text)}: name {name!r} at position {i} is not "
                    "allowed (only variable names, numbers, comparisons, and/or)"
                )
            end = m.end()
            j = end
            while j < n and text[j].isspace():
                j += 1
            if j < n and text[j] == "(":
                raise InputError(
                    f"criterion {_show(text)}: function calls are not allowed "
                    f"({name}( at position {i})"
                )
            if j < n and text[j] == ".":
                raise InputError(
                    f"criterion {_show(text)}: attribute access is not allowed "
                    f"(after {name!r} at position {j})"
                )
            toks.append(("NAME", name, i))
            i = end
            continue
        if c == "=":
            raise InputError(
                f"criterion {_show(text)}: '=' at position {i} is not an operator; "
                "use <, <=, > or >="
            )
        raise InputError(f"criterion {_show(text)}: unexpected character {c!r} at position {i}")
    toks.append(("END", "", n))
    return toks


class _Parser:
    def __init__(self, text: str, available: Iterable[str] | None):
        self.text = text
        self.toks = _tokenize(text)
        self.i = 0
        self.depth = 0
        self.available = list(available) if available is not None else None

    def peek(self):
        return self.toks[self.i]

    def take(self):
        t = self.toks[self.i]
        self.i += 1
        return t

    def fail(self, msg: str, pos: int) -> NoReturn:
        raise InputError(f"criterion {_show(self.text)}: {msg} at position {pos}")

    def is_kw(self, word: str) -> bool:
        k, v, _ = self.peek()
        return k == "NAME" and v.lower() == word

    def parse(self) -> Node:
        if self.peek()[0] == "END":
            raise InputError("criterion is empty; write e.g. 'hs < 2.5 and wind_speed < 15'")
        node = self.expr()
        k, v, p = self.peek()
        if k != "END":
            self.fail(f"unexpected {v!r} (expected 'and', 'or' or the end)", p)
        return node

    def expr(self) -> Node:
        parts = [self.and_expr()]
        while self.is_kw("or"):
            self.take()
            parts.append(self.and_expr())
        return parts[0] if len(parts) == 1 else Or(tuple(parts))

    def and_expr(self) -> Node:
        parts = [self.atom()]
        while self.is_kw("and"):
            self.take()
            parts.append(self.atom())
        flat: list[Node] = []
        for p in parts:  # a chained comparison returns an And: flatten it
            flat.extend(p.parts if isinstance(p, And) else (p,))
        return flat[0] if len(flat) == 1 else And(tuple(flat))

    def atom(self) -> Node:
        k, _v, p = self.peek()
        if k == "LP":
            self.take()
            self.depth += 1
            if self.depth > MAX_DEPTH:  # recursive descent: refuse before Python's stack does
                self.fail(f"parentheses nested deeper than {MAX_DEPTH}", p)
            node = self.expr()
            self.depth -= 1
            k2, v2, p2 = self.take()
            if k2 != "RP":
                self.fail(f"expected ')' but found {v2 or 'the end'!r}", p2)
            return node
        return self.comparison()

    def operand(self):
        k, v, p = self.take()
        if k == "NUM":
            x = float(v)
            if not math.isfinite(x):
                self.fail(f"number {v!r} is not finite", p)
            return ("NUM", x, p)
        if k == "NAME":
            if v.lower() in _KEYWORDS:
                self.fail(f"expected a variable or a number, found keyword {v!r}", p)
            return ("NAME", self.variable(v, p), p)
        self.fail(f"expected a variable or a number, found {v or 'the end'!r}", p)

    def variable(self, name: str, pos: int) -> str:
        known = self.available if self.available is not None else list(VARIABLES)
        if name in known:
            return name
        if name.lower() in known:
            return name.lower()
        raise DataError(
            f"criterion {_show(self.text)}: unknown variable {name!r} at position "
            f"{pos}; available variables: {', '.join(known) or '(none)'}"
        )

    def comparison(self) -> Node:
        operands = [self.operand()]
        ops: list[tuple[str, int]] = []
        while self.peek()[0] == "OP":
            _, op, p = self.take()
            ops.append((op, p))
            operands.append(self.operand())
        if not ops:
            _k, v, p = self.peek()
            self.fail(
                f"expected a comparison operator (<, <=, >, >=) after "
                f"{operands[0][1]!r}, found {v or 'the end'!r}",
                p,
            )
        limits: list[Limit] = []
        for (op, p), a, b in zip(ops, operands[:-1], operands[1:]):
            if a[0] == "NAME" and b[0] == "NUM":
                limits.append(Limit(a[1], op, b[1]))
            elif a[0] == "NUM" and b[0] == "NAME":
                limits.append(Limit(b[1], _FLIP[op], a[1]))
            else:
                self.fail("each comparison must be between one variable and one number", p)
        return limits[0] if len(limits) == 1 else And(tuple(limits))


def parse_criterion(text: str, available: Iterable[str] | None = None) -> Criterion:
    """Parse a criterion expression (see module doc) without ``eval``.

    Parameters
    ----------
    text : e.g. ``"hs < 2.5 and wind_speed < 15 and 6 <= tp <= 12"``.
    available : variable names allowed (e.g. the series' columns); default the
        canonical registry.

    Raises
    ------
    InputError : the expression does not parse or tries anything but comparisons
        (calls, attributes, ``=``, ``;``...); the message gives the position.
    DataError : a name is not an available variable (the message lists them).
    """
    if not isinstance(text, str):
        raise InputError(f"criterion must be text, got {type(text).__name__}")
    node = _Parser(text, available).parse()
    return Criterion(text.strip(), node)


def as_criterion(c: str | Criterion, available: Iterable[str] | None = None) -> Criterion:
    """A :class:`Criterion` from text or an already parsed one."""
    if isinstance(c, Criterion):
        return c
    return parse_criterion(c, available)


def hs_criteria(spec: str | Iterable[float], variable: str = "hs") -> list[Criterion]:
    """``--hs 1,1.5,2`` -> criteria ``hs < 1``, ``hs < 1.5``, ``hs < 2`` (8.2.2: calm is Hs < Hs').

    Raises :class:`~wxops.weather.analysis.NumbersError` (an :class:`InputError`) for a
    threshold that is not a number in (0, 30] m.
    """
    hs = parse_numbers(spec, name="hs", lo=0, hi=HS_MAX_M, lo_open=True, unit="m")
    return [Criterion(f"{variable} < {x:g}", Limit(variable, "<", x)) for x in hs]


# ---------------------------------------------------------------- configuration helpers
def limits_from_keys(
    keys: dict, *, variables: Iterable[str] | None = None
) -> tuple[tuple[Limit, ...], list[tuple[str, str]]]:
    """``{"hs_max": 2.5, "tp_min": 5}`` -> limits ``hs < 2.5``, ``tp >= 5`` (docs/methods.md 6, 8).

    ``<variable>_max`` is strict (``x < max``), ``<variable>_min`` inclusive
    (``x >= min``). Returns the limits (sorted by variable, then bound) and the
    problems as ``(key, message)`` pairs: an unknown variable or suffix, a value
    that is not a finite number, or a bound that can never hold on the
    variable's valid range (``hs_max = 0``).
    """
    known = list(variables) if variables is not None else list(VARIABLES)
    out: list[Limit] = []
    problems: list[tuple[str, str]] = []
    for key, value in keys.items():
        var, _, bound = str(key).rpartition("_")
        if bound not in ("max", "min") or var not in known:
            problems.append(
                (
                    key,
                    "unknown limit: use <variable>_max or <variable>_min with a "
                    f"variable of {', '.join(known)}",
                )
            )
            continue
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
        ):
            problems.append((key, f"must be a finite number (got {value!r})"))
            continue
        v = VARIABLES.get(var)
        if v is not None and (
            (bound == "max" and value <= v.valid_min) or (bound == "min" and value > v.valid_max)
        ):
            # x < max with max <= the least valid value (or x >= min above the largest): never workable
            problems.append(
                (
                    key,
                    f"{value!r} can never hold: {var} lies in "
                    f"[{v.valid_min:g}, {v.valid_max:g}] {v.units}",
                )
            )
            continue
        out.append(Limit(var, "<" if bound == "max" else ">=", float(value)))
    return tuple(sorted(out, key=lambda lim: (lim.variable, lim.bound))), problems


def map_limits(node: Node, fn: Callable[[Limit], Node]) -> Node:
    """The expression tree with every :class:`Limit` replaced by ``fn(limit)`` (e.g. alpha-scaled)."""
    if isinstance(node, Limit):
        return fn(node)
    return type(node)(tuple(map_limits(p, fn) for p in node.parts))


def _tighten(bounds: dict, lim: Limit) -> dict:
    lo, hi = bounds.get(lim.variable, ((-math.inf, True), (math.inf, True)))
    if lim.bound == "max":
        cand = (lim.value, lim.op == "<=")
        if cand[0] < hi[0] or (cand[0] == hi[0] and not cand[1]):
            hi = cand
    else:
        cand = (lim.value, lim.op == ">=")
        if cand[0] > lo[0] or (cand[0] == lo[0] and not cand[1]):
            lo = cand
    return {**bounds, lim.variable: (lo, hi)}


def _empty(bounds: dict) -> str | None:
    for var, ((lo, lo_in), (hi, hi_in)) in bounds.items():
        if lo > hi or (lo == hi and not (lo_in and hi_in)):
            return var
    return None


def _feasible(node: Node, bounds: dict) -> bool:
    if isinstance(node, Limit):
        return _empty(_tighten(bounds, node)) is None
    if isinstance(node, Or):
        return any(_feasible(p, bounds) for p in node.parts)
    for p in node.parts:  # And: its limits first, then each other part under them
        if isinstance(p, Limit):
            bounds = _tighten(bounds, p)
    if _empty(bounds) is not None:
        return False
    return all(_feasible(p, bounds) for p in node.parts if not isinstance(p, Limit))


def contradiction(limits: Iterable[Limit], node: Node | None = None) -> str | None:
    """Why ``limits`` AND ``node`` can never hold together at one step, or None.

    Sound, not complete: it finds bounds on one variable that exclude each
    other (``hs < 1`` with ``hs >= 3``; ``hs <= 2 and hs > 2``), through ``and``
    and ``or``; it says nothing about combinations it cannot see.
    """
    limits = list(limits)
    bounds: dict = {}
    for lim in limits:
        bounds = _tighten(bounds, lim)
    var = _empty(bounds)
    if var is not None:
        return (
            " and ".join(str(lim) for lim in limits if lim.variable == var)
            + " can never hold together"
        )
    if node is not None and not _feasible(node, bounds):
        extra = " with " + " and ".join(map(str, limits)) if limits else ""
        return f"criterion '{node}'{extra} can never hold"
    return None
