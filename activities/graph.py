"""Graph helpers for activity networks: topological order, cycles, ancestors, critical path.

Pure functions on ``{name: predecessors}`` mappings, so the TOML layer
(:mod:`wxops.activities.network`, :mod:`wxops.activities.network_checks`) and the
simulation share one ordering; :func:`ancestors` and :func:`rerun_set` give what a restart
runs again (docs/methods.md 8).
"""

from __future__ import annotations

import heapq
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import pandas as pd

__all__ = [
    "topological_order",
    "find_cycle",
    "ancestors",
    "rerun_set",
    "CriticalPath",
    "critical_path",
]


def topological_order(preds: Mapping[str, Sequence[str]]) -> tuple[list[str], list[str]]:
    """Kahn's algorithm, stable in definition order.

    Parameters
    ----------
    preds : ``{name: [predecessor, ...]}`` in definition order; unknown
        predecessors must have been removed by the caller.

    Returns
    -------
    (order, left) : the names in a topological order (ties broken by
        definition order) and the names left over because they lie on or
        behind a cycle (empty for a DAG).
    """
    names = list(preds)
    pos = {n: i for i, n in enumerate(names)}
    indeg = {n: len(set(preds[n])) for n in names}
    succs: dict[str, list[str]] = {n: [] for n in names}
    for n in names:
        for p in set(preds[n]):
            succs[p].append(n)
    heap = [pos[n] for n in names if indeg[n] == 0]
    heapq.heapify(heap)
    order: list[str] = []
    while heap:
        n = names[heapq.heappop(heap)]
        order.append(n)
        for s in succs[n]:
            indeg[s] -= 1
            if indeg[s] == 0:
                heapq.heappush(heap, pos[s])
    done = set(order)
    return order, [n for n in names if n not in done]


def find_cycle(preds: Mapping[str, Sequence[str]], among: Sequence[str]) -> list[str]:
    """One cycle among the nodes ``among`` (those :func:`topological_order` left over).

    Returns the cycle as ``[a, b, ..., a]`` in dependency order (``a`` must
    finish before ``b``), or ``[]`` if there is none.
    """
    left = set(among)
    for start in among:
        # Walk predecessors inside the leftover set; every leftover node has one
        # (else Kahn would have freed it), so the walk must revisit a node.
        path: list[str] = []
        seen: dict[str, int] = {}
        node = start
        while node not in seen:
            seen[node] = len(path)
            path.append(node)
            nxt = [p for p in preds[node] if p in left]
            if not nxt:
                break
            node = nxt[0]
        else:
            cyc = path[seen[node] :] + [node]
            return cyc[::-1]
    return []


@dataclass(frozen=True)
class CriticalPath:
    """Schedule of a network without weather (every step workable, no rounding to steps).

    Attributes
    ----------
    total_h : network duration [h] = the longest path of planned durations ``T_POP``.
    path : the activities on one critical path, first to last.
    table : per activity ``activity``, ``duration_h``, ``earliest_start_h``,
        ``earliest_finish_h``, ``latest_start_h``, ``float_h``, ``critical``.
    """

    total_h: float
    path: list[str]
    table: pd.DataFrame


def critical_path(
    preds: Mapping[str, Sequence[str]],
    duration_h: Mapping[str, float],
    order: Sequence[str] | None = None,
) -> CriticalPath:
    """Critical path method (forward and backward pass) on planned durations [h].

    Parameters
    ----------
    preds : ``{name: [predecessor, ...]}`` of a DAG.
    duration_h : planned duration ``T_POP`` of each activity [h].
    order : a topological order (computed when omitted).
    """
    if order is None:
        order, left = topological_order(preds)
        if left:
            raise ValueError(f"network has a cycle: {' -> '.join(find_cycle(preds, left))}")
    es: dict[str, float] = {}
    ef: dict[str, float] = {}
    for n in order:
        es[n] = max((ef[p] for p in preds[n]), default=0.0)
        ef[n] = es[n] + float(duration_h[n])
    total = max(ef.values(), default=0.0)
    succs: dict[str, list[str]] = {n: [] for n in order}
    for n in order:
        for p in preds[n]:
            succs[p].append(n)
    lf: dict[str, float] = {}
    ls: dict[str, float] = {}
    for n in reversed(order):
        lf[n] = min((ls[s] for s in succs[n]), default=total)
        ls[n] = lf[n] - float(duration_h[n])
    # Tolerance: float sums of hours; a path is critical when its float is ~0.
    tol = 1e-9 * max(total, 1.0)
    path: list[str] = []
    if order:
        node = max(order, key=lambda n: (ef[n], -order.index(n)))
        while True:
            path.append(node)
            cands = [p for p in preds[node] if abs(ef[p] - es[node]) <= tol]
            if not cands:
                break
            node = cands[0]
        path.reverse()
    table = pd.DataFrame(
        {
            "activity": list(order),
            "duration_h": [float(duration_h[n]) for n in order],
            "earliest_start_h": [es[n] for n in order],
            "earliest_finish_h": [ef[n] for n in order],
            "latest_start_h": [ls[n] for n in order],
            "float_h": [ls[n] - es[n] for n in order],
        }
    )
    table["critical"] = table["float_h"].abs() <= tol
    return CriticalPath(total_h=total, path=path, table=table)


def ancestors(preds: dict[str, list[str]], name: str) -> set[str]:
    """Every activity that must finish before ``name`` (transitively)."""
    out: set[str] = set()
    todo = list(preds[name])
    while todo:
        a = todo.pop()
        if a not in out:
            out.add(a)
            todo.extend(preds[a])
    return out


def rerun_set(preds: dict[str, list[str]], target: str, name: str) -> set[str]:
    """docs/methods.md 8: the activities on the paths from ``target`` to ``name``, both ends included."""
    anc = ancestors(preds, name)
    return {a for a in anc | {name} if a == target or target in ancestors(preds, a)} | {
        target,
        name,
    }
