"""The result object of the Python API (:mod:`wxops.api`): its table, data, fits and plots.

:class:`Result` is what every analysis of :class:`wxops.api.Site` returns; ``.plot.<kind>()``
draws the report's figures through the functions in :mod:`wxops.api.plots`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from wxops.output import snap_zeros

__all__ = ["Result"]


def _short(value: Any) -> str:
    """A number to 4 significant digits for a repr (a float within 1e-12 of 0 is 0; from
    10,000 on, the whole number: a cost of 1,444,167 is not 1.444e+06)."""
    if isinstance(value, float):
        if value != value or abs(value) < 1e-12:
            return "nan" if value != value else "0"
        return f"{value:.0f}" if abs(value) >= 1e4 else f"{value:.4g}"
    return str(value)


class _PlotAccessor:
    """``result.plot.<kind>()``: the report's figures for this result."""

    def __init__(self, result: Result):
        self._result = result

    def __dir__(self) -> list[str]:
        return sorted(self._result.plots)

    def __getattr__(self, kind: str) -> Callable[..., Any]:
        plots = self._result.plots
        if kind not in plots:
            raise AttributeError(
                f"no plot {kind!r} for a {self._result.kind} result "
                f"(available: {', '.join(sorted(plots)) or 'none'})"
            )
        return lambda **kw: plots[kind](self._result, **kw)

    def __repr__(self) -> str:
        import inspect

        plots = self._result.plots
        if not plots:
            return f"<no plots for a {self._result.kind} result>"
        lines = [f"<plots of a {self._result.kind} result: call .plot.<name>(...)>"]
        for name, fn in plots.items():
            params = list(inspect.signature(fn).parameters.values())[1:]  # after the result
            args = ", ".join(
                p.name if p.default is p.empty else f"{p.name}={p.default!r}"
                for p in params
                if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)
            )
            doc = (inspect.getdoc(fn) or "").split("\n", 1)[0]
            lines.append(f"  .plot.{name}({args})" + (f": {doc}" if doc else ""))
        return "\n".join(lines)

    def __call__(self, **kw: Any) -> Any:
        """The first (main) plot of the result."""
        first = next(iter(self._result.plots), None)
        if first is None:
            raise TypeError(f"a {self._result.kind} result has no plot")
        return getattr(self, first)(**kw)


@dataclass
class Result:
    """An analysis result.

    Attributes
    ----------
    kind : ``persistence``, ``windows``, ``extremes``, ``contours``, ``design``,
        ``operability``, ``simulation``, ``tide_fit``, ``tide_predict`` or ``tide_windows``.
    title : one line saying what and where.
    table : the tidy table (the columns the CLI's ``--format csv`` and the report use).
    data : what the table was computed from (the series, or the per-start frame).
    fits : fitted distributions, ``{(criterion, period): scipy frozen distribution}``.
    meta : small facts about the run (variable, breakdown, network name).
    raw : the library's own result object, where it has one.
    diagnostics : extra tables of the analysis (the threshold diagnostics of ``extremes``).
    """

    kind: str
    title: str
    table: Any
    data: Any = None
    fits: dict[Any, Any] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    raw: Any = None
    diagnostics: Any = None
    plots: dict[str, Callable[..., Any]] = field(default_factory=dict, repr=False)

    @property
    def plot(self) -> _PlotAccessor:
        return _PlotAccessor(self)

    def to_frame(self) -> Any:
        return self.table

    def _split(self) -> tuple[dict[str, Any], Any]:
        """Columns with one value in every row (the data basis) apart from the varying ones."""
        t = self.table
        if len(t) < 2:
            return {}, t
        const = [
            c
            for c in t.columns
            if t[c]
            .map(lambda v: v if isinstance(v, str | int | float) or v is None else repr(v))
            .nunique(dropna=False)
            == 1
        ]
        nested = [
            c
            for c in t.columns
            if c not in const and t[c].map(lambda v: isinstance(v, dict | list)).any()
        ]  # fits and curves: see .table / .fits
        varying = t.drop(columns=const + nested)
        # floating noise around 0 beside its column's scale shows as 0 (wxops.output.ZERO_REL)
        for c in varying.columns:
            if varying[c].dtype.kind == "f":
                varying[c] = snap_zeros([float(v) for v in varying[c]])
        return {c: t[c].iloc[0] for c in const}, varying

    def __repr__(self) -> str:
        import pandas as pd

        basis, varying = self._split()
        head = ", ".join(f"{k}={_short(v)}" for k, v in list(basis.items())[:8])
        with pd.option_context(
            "display.max_columns", 10, "display.width", 110, "display.max_colwidth", 20
        ):
            # 4 significant digits, as the report's tables (not 4 decimals: 1.58e-21 is 0)
            body = varying.head(12).to_string(index=False, float_format=_short)
        more = (
            f"\n... {len(self.table)} rows x {self.table.shape[1]} columns (.table)"
            if len(self.table) > 12 or varying.shape[1] > 10
            else ""
        )
        return f"<wxops {self.kind}: {self.title}>\n{head}\n{body}{more}"

    def _repr_html_(self) -> str:
        import html

        basis, varying = self._split()
        head = ", ".join(f"{html.escape(str(k))}={html.escape(str(v))}" for k, v in basis.items())
        more = f"<p>{len(self.table)} rows (.table)</p>" if len(self.table) > 50 else ""
        return (
            f"<p><b>wxops {html.escape(self.kind)}</b>: {html.escape(self.title)}</p>"
            f"<p><small>{head}</small></p>"
            + varying.head(50).to_html(index=False, float_format=lambda x: f"{x:.4g}")
            + more
        )
