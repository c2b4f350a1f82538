"""The meaning of an operation file: its limits, alpha tables and steps, checked.

After the file's shape (:mod:`wxops.activities.gonogo.schema`), these build the
checked steps of :func:`wxops.activities.gonogo.operation.parse_operation`: one step with
its ``[limits.<variable>]`` tables (:func:`single_step`), or the continuous activities of a
network file at their planned offsets with ``[alpha]`` per variable
(:func:`network_steps`). An alpha table must cover the step's T_POP (and OP_LIM) when the
standard makes the step weather-restricted. Problems go to one
:class:`~wxops.weather.validation.Problems` with their dotted paths.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from wxops.activities.gonogo.model import LimitSpec, Step
from wxops.activities.gonogo.schema import LIMIT_KEYS, OperationFile, num
from wxops.weather.alpha import AlphaSpec, Standard, load_alpha_table
from wxops.weather.errors import WxopsError
from wxops.weather.validation import Problems
from wxops.weather.variables import VARIABLES

__all__ = ["network_steps", "single_step"]


def _alpha_spec(
    raw: dict, path: str, base: Path | None, p: Problems, default_param: str
) -> AlphaSpec:
    a = raw.get("alpha", "os-h101-4-1" if default_param == "hs" else None)
    col = raw.get("alpha_column")
    below = raw.get("alpha_below_min")
    if below is not None and not (num(below) and 0 < below <= 1):
        p.add(f"{path}.alpha_below_min", f"must be a number in (0, 1] (got {below!r})")
        below = None
    if a is None:
        p.add(
            f"{path}.alpha",
            f"missing: give a number in (0, 1] or a table name/file "
            f"(no default table for {default_param})",
        )
        return AlphaSpec(value=1.0)
    if num(a):
        if not 0 < a <= 1:
            p.add(f"{path}.alpha", f"must be in (0, 1] (OP_WF = alpha x OP_LIM; got {a!r})")
        return AlphaSpec(value=float(a))
    if not isinstance(a, str):
        p.add(f"{path}.alpha", f"must be a number or a table name/file (got {a!r})")
        return AlphaSpec(value=1.0)
    try:
        t = load_alpha_table(a, base_dir=base)
    except WxopsError as exc:
        p.add(f"{path}.alpha", str(exc))
        return AlphaSpec(value=1.0)
    if t.columns_kind == "category" and col not in t.columns:
        p.add(
            f"{path}.alpha_column",
            f"table {t.name} has named columns: alpha_column must be one of "
            f"{', '.join(t.columns)} (got {col!r})",
        )
        col = t.columns[0]
    return AlphaSpec(table=t, column=col, below_min=below)


def _check_alpha(spec: AlphaSpec, lim: LimitSpec, t_pop_h: float, path: str, p: Problems) -> None:
    """The table must cover T_POP (and a numeric OP_LIM): "alpha table outside its range"."""
    if spec.table is None:
        return
    try:
        op = (
            lim.op_lim
            if lim.op_lim is not None
            else float(spec.table.columns[0])
            if spec.table.columns_kind == "op_lim"
            else None
        )
        spec.resolve(t_pop_h, op if op is not None else 0.0, lead_h=np.array([t_pop_h]))
    except WxopsError as exc:
        p.add(f"{path}.alpha", f"outside the alpha table's range: {exc}")


def _limit(param: str, raw: Any, path: str, base: Path | None, p: Problems) -> LimitSpec | None:
    if param not in VARIABLES:
        p.add(path, f"unknown parameter {param!r} (known: {', '.join(VARIABLES)})")
        return None
    if not isinstance(raw, dict):
        p.add(path, f'must be a table like {{ op_lim = 2.5, alpha = "os-h101-4-1" }} (got {raw!r})')
        return None
    for k in sorted(set(raw) - LIMIT_KEYS):
        p.add(f"{path}.{k}", f"unknown field (known: {', '.join(sorted(LIMIT_KEYS))})")
    op: Any = raw.get("op_lim")
    table = tpath = None
    if isinstance(op, str):
        if param != "hs":
            p.add(f"{path}.op_lim", "a limiting-Hs table applies to hs only")
        tpath = Path(op) if Path(op).is_absolute() or base is None else base / op
        try:
            from wxops.operability.limits import load_limit_table

            table = load_limit_table(tpath)
        except WxopsError as exc:
            p.add(f"{path}.op_lim", f"cannot load limiting-Hs table: {exc}")
        op = None
    elif not (num(op) and op > 0):
        p.add(f"{path}.op_lim", f"missing or not a positive number / table file (got {op!r})")
        op = 1.0
    h = raw.get("heading_deg")
    if h is not None and not num(h):
        p.add(f"{path}.heading_deg", f"must be a number in degrees (got {h!r})")
        h = None
    spec = _alpha_spec(raw, path, base, p, param)
    return LimitSpec(
        param,
        None if op is None else float(op),
        spec,
        table,
        tpath,
        None if h is None else float(h),
    )


def single_step(
    data: dict, shape: OperationFile, name: str, base: Path | None, p: Problems, standard: Standard
) -> list[Step]:
    """The one step of an operation without a network: T_POP, T_C and the limits.

    ``shape`` holds the fields the schema accepted (a field it refused is already reported and
    reads as its default here, so it is not reported twice).
    """
    if data.get("t_pop_h") is None:
        p.add("t_pop_h", "missing (planned operation period T_POP in hours)")
    t_pop = shape.t_pop_h if shape.t_pop_h is not None else 1.0
    # OS-H101 B402: T_C = T_POP (so T_R >= 2 T_POP) when T_C is not assessed
    t_c = shape.t_c_h if shape.t_c_h is not None else t_pop
    if "alpha" in data:
        p.add("alpha", "a top-level [alpha] table is for network operations; give alpha per limit")
    limits_raw = data.get("limits")
    limits: list[LimitSpec] = []
    if not isinstance(limits_raw, dict) or not limits_raw:
        p.add("limits", "missing: at least one [limits.<parameter>] table with op_lim and alpha")
    else:
        for param, raw in limits_raw.items():
            lim = _limit(str(param), raw, f"limits.{param}", base, p)
            if lim is not None:
                limits.append(lim)
    step = Step(name=name, t_pop_h=float(t_pop), t_c_h=float(t_c), limits=tuple(limits))
    if standard.is_weather_restricted(step.t_pop_h, step.t_r_h):
        for lim in limits:
            _check_alpha(lim.alpha, lim, step.t_pop_h, f"limits.{lim.parameter}", p)
    return [step]


def network_steps(
    data: dict, base: Path | None, p: Problems, standard: Standard
) -> tuple[list[Step], Any]:
    for k in ("t_pop_h", "t_c_h", "limits"):
        if k in data:
            p.add(
                k, "not allowed with network = ...: durations and limits come from the network file"
            )
    net_path = data.get("network")
    if not isinstance(net_path, str):
        p.add("network", f"must be a network file path (got {net_path!r})")
        return [], None
    path = Path(net_path) if Path(net_path).is_absolute() or base is None else base / net_path
    try:
        from wxops.activities.network import load_network

        net = load_network(path)
    except WxopsError as exc:
        p.add("network", str(exc))
        return [], None
    alpha_raw = data.get("alpha", {})
    if not isinstance(alpha_raw, dict):
        p.add("alpha", 'must be a table of alpha per parameter, e.g. { hs = "os-h101-4-1" }')
        alpha_raw = {}
    specs: dict[str, AlphaSpec] = {}
    params = {lim.variable for a in net.activities for lim in a.limits if lim.bound == "max"}
    if any(a.limit_table is not None for a in net.activities):
        params.add("hs")
    for prm in sorted(params):
        raw = alpha_raw.get(prm)
        raw = {"alpha": raw} if raw is not None and not isinstance(raw, dict) else (raw or {})
        specs[prm] = _alpha_spec(raw, f"alpha.{prm}", base, p, prm)
    cp = net.critical_path().table
    offsets = dict(zip(cp["activity"], cp["earliest_start_h"]))
    steps: list[Step] = []
    for a in net.activities:
        lims: list[LimitSpec] = []
        for lim in a.limits:
            spec = (
                specs.get(lim.variable, AlphaSpec(value=1.0))
                if lim.bound == "max"
                else AlphaSpec(value=1.0)
            )
            lims.append(
                LimitSpec(lim.variable, lim.value, spec, bound=lim.bound, heading_deg=a.heading_deg)
            )
        if a.limit_table is not None:
            from wxops.operability.limits import load_limit_table

            lims.append(
                LimitSpec(
                    "hs",
                    None,
                    specs["hs"],
                    load_limit_table(a.limit_table),
                    a.limit_table,
                    a.heading_deg,
                )
            )
        checked = a.mode == "continuous" and a.weather_dependent
        step = Step(
            a.name,
            a.duration_h,
            a.contingency_h,
            tuple(lims),
            float(offsets[a.name]),
            checked,
            a.mode,
        )
        if checked and standard.is_weather_restricted(step.t_pop_h, step.t_r_h):
            for spec_lim in step.limits:
                if spec_lim.bound == "max":
                    _check_alpha(
                        spec_lim.alpha,
                        spec_lim,
                        step.t_pop_h,
                        f"alpha.{spec_lim.parameter} ({a.name})",
                        p,
                    )
        steps.append(step)
    return steps, net
