"""Operation files for forecast go/no-go (TOML), validated with every problem listed at once.

A single operation (ALPHA.md terms; RP-H103 8.4, OS-H101 B402/B701): ``name``,
``t_pop_h`` (T_POP [h]), optional ``t_c_h`` (T_C [h]; default ``T_POP``, i.e.
``T_R = 2 T_POP``), ``planned_start``, ``standard`` (weather-restricted
threshold: ``os-h101-2011`` default, ``rp-h103-2010``, ``st-n001``),
``max_forecast_age_h`` (12), and ``[limits.<variable>]`` tables with
``op_lim`` (a number, or a limiting-Hs table file for ``hs``), ``alpha`` (a
shipped table name, a table file, or a number; default ``os-h101-4-1`` for
hs), ``alpha_column`` (named-column tables such as 4-6), ``alpha_below_min``
(the "case by case" alpha below the table's first OP_LIM) and ``heading_deg``.
``[nrt]``: ``margin`` per variable, ``action`` (``flag``/``no-go``), ``max_age_h``.

Ensembles and daily starts (docs/methods.md 11): ``p_accept`` (acceptable probability
that a member reaches OP_LIM in the window, 0..1), ``rule`` (``ensemble``,
``alpha`` or ``both``, default ``both``: GO only when both allow), ``start_at``
(``"HH:MM"``: the planned start is the next such time after the forecast issue,
in ``tz``, default ``UTC``; instead of ``planned_start``), ``forecast_dataset`` (the
forecast dataset to decide on where the site holds several; a command's ``--dataset``
wins; docs/methods.md 11, "Which forecast a decision used").

The file's shape (types, unknown fields, finite numbers, hours at most one
year) is checked by the one validation layer (:mod:`wxops.weather.validation`),
the meaning (tables, standards, networks) here, all problems in one error.

Or ``network = "file.toml"`` (:mod:`wxops.activities.network`) with ``[alpha]``
per variable: each continuous activity is then checked over its own ``T_R``
under its own OP_WF. Examples: ``data/examples/operation_*.toml``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from wxops.activities.gonogo.model import Operation
from wxops.activities.gonogo.schema import NrtFile, OperationFile
from wxops.activities.gonogo.steps import network_steps, single_step
from wxops.weather.alpha import get_standard
from wxops.weather.errors import ConfigError
from wxops.weather.tomlfile import read_toml
from wxops.weather.validation import Problems, validate

# The file's shape (gonogo.schema), the operation's types (gonogo.model) and the steps built
# from the file (gonogo.steps) live apart: import their names from there.
__all__ = ["load_operation", "parse_operation"]


def load_operation(path: str | Path) -> Operation:
    """Read and validate an operation TOML file (module docstring); ConfigError lists every problem."""
    path = Path(path)
    return parse_operation(read_toml(path, "operation file"), source=path)


def _time(v: Any, path: str, p: Problems) -> pd.Timestamp | None:
    if v is None:
        return None
    try:
        t = pd.Timestamp(v)
    except (ValueError, TypeError):
        p.add(path, f"not an ISO time (got {v!r})")
        return None
    return t.tz_localize("UTC") if t.tzinfo is None else t.tz_convert("UTC")


def parse_operation(data: dict, *, source: str | Path | None = None) -> Operation:
    """Validate a parsed operation mapping into an :class:`Operation`."""
    src = Path(source) if source is not None else None
    base = src.parent if src is not None else None
    p = Problems("operation", str(src) if src else "<operation>")
    # the shape (types, bounds) through the one validation layer; the meaning checks below still
    # run on what they can read, so every problem is listed at once (one message per field)
    shape = validate(OperationFile, data, what="operation", where=p.where, problems=p, salvage=True)
    if shape is None:
        shape = OperationFile()
    if data.get("start_at") is not None and data.get("planned_start") is not None:
        p.add("start_at", "give planned_start (one time) or start_at (a daily time), not both")
    if data.get("rule") in ("ensemble", "both") and data.get("p_accept") is None:
        p.add(
            "rule",
            f"rule {data['rule']!r} needs p_accept (the acceptable probability of reaching OP_LIM)",
        )
    name = data.get("name")
    if not isinstance(name, str) or not name.strip():
        p.add("name", "missing or empty (the operation needs a name)")
        name = src.stem if src else "operation"
    try:
        standard = get_standard(data.get("standard"))
    except ConfigError as exc:
        p.add("standard", str(exc))
        standard = get_standard(None)
    start = _time(data.get("planned_start"), "planned_start", p)
    # types and bounds of max_forecast_age_h and [nrt] are the schema's (reported above); a file
    # with a problem elsewhere reaches here with the defaults and is refused at the end
    nrt = shape.nrt or NrtFile()
    network = None
    if "network" in data:
        steps, network = network_steps(data, base, p, standard)
    else:
        steps = single_step(data, shape, name, base, p, standard)
    seen: set[str] = set()
    p.items = [
        x for x in p.items if not (x.split(": ", 1)[0] in seen or seen.add(x.split(": ", 1)[0]))
    ]
    p.raise_if_any()
    return Operation(
        name=name.strip(),
        steps=tuple(steps),
        standard=standard,
        planned_start=start,
        max_forecast_age_h=float(shape.max_forecast_age_h),
        nrt_margin={str(k): float(v) for k, v in nrt.margin.items()},
        nrt_action=nrt.action,
        nrt_max_age_h=float(nrt.max_age_h),
        network=network,
        source=src,
        p_accept=shape.p_accept,
        rule=shape.rule or "both",
        start_at=shape.start_at,
        tz=shape.tz,
        forecast_dataset=shape.forecast_dataset,
    )
