"""The compiled plan of a network: each activity as step counts and a start condition.

A :class:`PlanStep` is one activity (or back-to-back group) of a network turned into
what the vectorised kernel (:mod:`wxops.activities.plan_run`) needs on a record of step
``dt``: ``n_pop = ceil(T_POP / dt)``, ``n_r = ceil((T_POP + T_C) / dt)``, predecessors,
the condition that decides its start (alpha-reduced for continuous activities, RP-H103
8.5.3.6) and its calendar, wait and restart rule (docs/methods.md 6 and 8). The network
simulation and the fleet campaign compile their activities here, so both read the same
discrete rules.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Protocol

from wxops.activities.calendar import Calendar
from wxops.activities.masks import Condition
from wxops.activities.network import Activity, Network
from wxops.activities.record import wind_column
from wxops.weather.criteria import Limit, map_limits

__all__ = [
    "AlphaSource",
    "PlanStep",
    "alpha_name",
    "base_steps",
    "compile_plan",
    "n_steps",
]


class AlphaSource(Protocol):
    """What an alpha table offers: ``alpha(t_pop_h, op_lim)`` (``wxops.weather.alpha``)."""

    def alpha(self, t_pop_h: float, op_lim: float) -> float: ...


def n_steps(hours: float, step_h: float) -> int:
    """``ceil(hours / dt)``, immune to float noise such as ``0.3 / 0.1 = 2.9999999999999996``."""
    return int(math.ceil(round(hours / step_h, 9)))


@dataclass(frozen=True)
class PlanStep:
    """One activity (or back-to-back group) compiled for a step ``dt``.

    ``preds`` are activity names. A ``group`` step holds its members (each a
    continuous or independent PlanStep); ``n_wait`` is ``ceil(max_wait_h/dt)``;
    ``restart`` is ``(target, n_delay, max_restarts, rerun names)`` (docs/methods.md 8).
    """

    name: str
    kind: str  # "continuous" | "interruptible" | "independent" | "group"
    n_pop: int
    n_r: int
    preds: tuple[str, ...]
    criterion: Condition | None  # what decides the start (alpha-reduced for continuous)
    calendar: Calendar | None = None  # docs/methods.md 8: usable = workable & permitted
    members: tuple[PlanStep, ...] = ()
    n_wait: int | None = None
    restart: tuple[str, int, int, frozenset[str]] | None = None
    max_restarts: int = 10

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.members) if self.members else (self.name,)

    def key(self, perfect: bool = False) -> tuple:
        """The mask-cache key: weather condition (None in a perfect-weather run) and calendar."""
        return (None if perfect else self.criterion, self.calendar)


def alpha_name(alpha: float | AlphaSource) -> str:
    if isinstance(alpha, (int, float)):
        return f"{float(alpha):g}"
    return str(getattr(alpha, "name", "table"))


def _start_criterion(
    a: Activity, alpha: float | AlphaSource | None, notes: list[str], standard: str | None = None
) -> Condition:
    """The condition that decides the start of ``a``: alpha-reduced for continuous activities.

    Alpha scales upper limits (``<``, ``<=``) of both the ``limits`` keys and
    the ``criterion`` expression; lower limits stay (RP-H103 8.5.3.6).
    """
    heading = a.heading_deg if a.limit_table is not None else None  # only tables use it
    node = a.criterion.node if a.criterion is not None else None
    lims0 = a.limits
    if a.wind_height_m is not None:  # docs/methods.md 8: the wind limit holds at the stated height
        col = wind_column(a.wind_height_m)

        def at_height(lim):
            return Limit(col, lim.op, lim.value) if lim.variable == "wind_speed" else lim

        lims0 = tuple(at_height(lim) for lim in lims0)
        node = None if node is None else map_limits(node, at_height)
    a = replace(a, limits=lims0)
    plain = Condition(limits=a.limits, node=node, table=a.limit_table, heading_deg=heading)
    if alpha is None or a.mode != "continuous":
        return plain

    def scaled(fn: Callable[[Limit], Limit]) -> tuple:
        return tuple(fn(lim) for lim in a.limits), (None if node is None else map_limits(node, fn))

    if isinstance(alpha, (int, float)):
        # One number: every upper limit, and a limiting-Hs table's Hs limit.
        al = float(alpha)
        notes.append(f"{a.name}: start decision with alpha {al:g} on its upper limits")
        lims, nd = scaled(lambda lim: lim.scaled(al))
        return Condition(
            limits=lims,
            node=nd,
            table=a.limit_table,
            heading_deg=heading,
            table_alpha=al if a.limit_table is not None else 1.0,
        )
    from wxops.weather.alpha import get_standard

    std = get_standard(standard)
    if not std.is_weather_restricted(a.duration_h, a.reference_h):
        notes.append(f"{a.name}: no alpha (weather-unrestricted, {std.describe()})")
        return plain
    param = getattr(alpha, "parameter", "hs")

    def one(lim):
        if lim.variable != param or lim.bound != "max":
            return lim
        al = float(alpha.alpha(a.duration_h, lim.value))
        notes.append(
            f"{a.name}: {param} {lim.op} {lim.value:g} -> OP_WF {al * lim.value:.4g} "
            f"(alpha {al:.4g}, T_POP {a.duration_h:g} h, table {alpha_name(alpha)})"
        )
        return lim.scaled(al)

    lims, nd = scaled(one)
    if a.limit_table is not None and param == "hs":
        notes.append(
            f"{a.name}: limiting-Hs table scaled per step by alpha(T_POP {a.duration_h:g} h, "
            f"Hs_max), table {alpha_name(alpha)}"
        )
        return Condition(
            limits=lims,
            node=nd,
            table=a.limit_table,
            heading_deg=heading,
            alpha_key=alpha_name(alpha),
            t_pop_h=a.duration_h,
            alpha_table=alpha,
        )
    return Condition(limits=lims, node=nd, table=a.limit_table, heading_deg=heading)


def compile_plan(
    network: Network,
    step_h: float,
    alpha: float | AlphaSource | None = None,
    notes: list[str] | None = None,
    standard: str | None = None,
) -> list[PlanStep]:
    """Turn a network (topological order) into :class:`PlanStep` s for a record of step ``dt`` [h].

    ``notes`` (if given) receives one line per alpha decision. ``standard``
    (``wxops.weather.alpha.STANDARDS``, default OS-H101 2011) decides which
    activities an alpha TABLE applies to (weather-restricted ones only).
    """
    notes = notes if notes is not None else []
    single: dict[str, PlanStep] = {}
    for a in network.activities:
        cal = a.calendar if a.calendar.active else None
        # A calendar without weather limits still waits: for permitted steps (docs/methods.md 8).
        kind = a.mode if (a.weather_dependent or cal is not None) else "independent"
        restart = None
        if a.on_timeout is not None:
            restart = (
                a.on_timeout,
                n_steps(a.restart_delay_h, step_h),
                a.max_restarts,
                frozenset(network.rerun(a.name)),
            )
        single[a.name] = PlanStep(
            name=a.name,
            kind=kind,
            n_pop=n_steps(a.duration_h, step_h),
            n_r=n_steps(a.reference_h, step_h),
            preds=tuple(a.after),
            criterion=_start_criterion(a, alpha, notes, standard) if a.weather_dependent else None,
            calendar=cal,
            n_wait=None if a.max_wait_h is None else n_steps(a.max_wait_h, step_h),
            restart=restart,
            max_restarts=a.max_restarts,
        )
    first_of = {g[0]: g for g in network.groups()}
    in_group = {n for g in first_of.values() for n in g}
    plan = []
    for a in network.activities:
        if a.name in first_of:
            mem = tuple(single[n] for n in first_of[a.name])
            head = mem[0]
            plan.append(
                PlanStep(
                    name=head.name,
                    kind="group",
                    n_pop=sum(m.n_pop for m in mem),
                    n_r=0,
                    preds=head.preds,
                    criterion=None,
                    members=mem,
                    n_wait=head.n_wait,
                    restart=head.restart,
                    max_restarts=head.max_restarts,
                )
            )
        elif a.name not in in_group:
            plan.append(single[a.name])
    return plan


def base_steps(plan: list[PlanStep]) -> int:
    """Network duration in steps with every step workable: the longest path of ``n_pop``."""
    ef: dict[str, int] = {}
    for step in plan:
        t = max((ef[p] for p in step.preds), default=0)
        for mb in step.members or (step,):
            t += mb.n_pop
            ef[mb.name] = t
    return max(ef.values(), default=0)
