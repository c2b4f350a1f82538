"""The plain hour-by-hour reference of the network simulation (docs/methods.md 6).

Kept apart from the tests that use it: tests/test_simulate_reference.py compares the fast path
with it on random networks and series (the strategies of tests/simulate_strategies.py);
tests/test_simulate.py uses it on hand cases. Whether a step is permitted by an activity's
calendar (daylight, working hours, closed days) is decided by tests/calendar_reference.py.
"""

from __future__ import annotations

import datetime as dt
import math

import pandas as pd
from calendar_reference import ref_permitted
from helpers import ref_fill

# ---------------------------------------------------------------- reference


def ref_fill_h(values: list[float], step_h: float, max_gap_h: float) -> list[float]:
    """docs/methods.md 1.3: gaps of k steps with k*dt <= max_gap filled (the plain loop of tests/helpers.py)."""
    return ref_fill(values, math.floor(max_gap_h / step_h + 1e-9))


_OPS = {
    "<": lambda x, c: x < c,
    "<=": lambda x, c: x <= c,
    ">": lambda x, c: x > c,
    ">=": lambda x, c: x >= c,
}


def ref_conditions(a: dict, alpha: float | None = None) -> list[tuple[str, str, float]]:
    """An activity's limits and criterion as ``(variable, op, value)`` (its own tiny parser).

    ``*_max`` -> ``<``, ``*_min`` -> ``>=``; ``criterion`` is a conjunction
    ``"hs <= 1.5 and wind_speed < 10"``. ``alpha`` scales the upper bounds.
    """
    out = []
    for key, lim in a.get("limits", {}).items():
        var, bound = key.rsplit("_", 1)
        out.append((var, "<" if bound == "max" else ">=", float(lim)))
    if a.get("criterion"):
        for part in a["criterion"].split(" and "):
            var, op, num = part.split()
            out.append((var, op, float(num)))
    if alpha is not None:
        out = [(v, op, c * alpha if op in ("<", "<=") else c) for v, op, c in out]
    return out


def ref_workable(rows: dict[str, list[float]], conds, t: int) -> bool:
    for var, op, c in conds:
        x = rows[var][t]
        if math.isnan(x) or not _OPS[op](x, c):
            return False
    return True


def ref_known(rows: dict[str, list[float]], conds, t: int) -> bool:
    """Every limited value present at step t (docs/methods.md 6 Gaps)."""
    return all(not math.isnan(rows[var][t]) for var, _, _ in conds)


def _has_calendar(a: dict) -> bool:
    return bool(a.get("daylight") or a.get("hours") or a.get("closed"))


def _graph(spec):
    acts = spec["activity"]
    names = [a["name"] for a in acts]
    preds = {
        a["name"]: list(a.get("after", [names[k - 1]] if k > 0 else [])) for k, a in enumerate(acts)
    }
    return acts, names, preds


def _ancestors(preds, name):
    out, todo = set(), list(preds[name])
    while todo:
        x = todo.pop()
        if x not in out:
            out.add(x)
            todo.extend(preds[x])
    return out


def _scan(spec, rows, n, step_h, t0, alpha, gaps, perfect, permit, attempts=None, hits=None):
    """One start: each activity's end (None past the record), gap met, restarts exhausted.

    ``hits`` receives ``(step, activity)`` for each missing step an activity met (the first
    of each evaluation). Plain event loop (docs/methods.md 6, 8): an activity is computed once all its
    predecessors are final; a back-to-back group is computed as one; a wait
    that times out makes the paths from the restart target to it run again.
    """
    acts, names, preds = _graph(spec)
    by = {a["name"]: (k, a) for k, a in enumerate(acts)}
    groups: dict[str, list[str]] = {}
    for a in acts:
        if a.get("group"):
            groups.setdefault(a["group"], []).append(a["name"])
    head = {g[0]: g for g in groups.values()}
    member = {m for g in groups.values() for m in g[1:]}
    final: dict[str, tuple[int | None, int | None]] = {}
    override: dict[str, int] = {}
    count: dict[str, int] = {}
    tries: dict[str, int] = {}
    gap = dead = False

    def steps(a):
        n_pop = math.ceil(round(a["duration_h"] / step_h, 9))
        n_r = math.ceil(round((a["duration_h"] + a.get("contingency_h", 0)) / step_h, 9))
        return n_pop, n_r

    def conds_of(a):
        mode = a.get("mode", "continuous")
        return ref_conditions(a, alpha if mode == "continuous" else None)

    def usable(k, a, u):
        c = conds_of(a)
        if c and not perfect and not ref_workable(rows, c, u):
            return False
        return not _has_calendar(a) or permit(k, u)

    def unknown(a, u):
        c = conds_of(a)
        return bool(c) and not perfect and gaps == "censor" and not ref_known(rows, c, u)

    progressed = True
    while progressed and not dead:
        progressed = False
        for name in names:
            if dead:
                break
            if name in final or name in member:
                continue
            if any(p not in final for p in preds[name]):
                continue
            progressed = True
            k, a = by[name]
            mem = head.get(name, [name])
            tries[name] = tries.get(name, 0) + 1
            pe = [final[p][1] for p in preds[name]]
            if any(e is None for e in pe):
                for m in mem:
                    final[m] = (None, None)
                    if attempts is not None:
                        attempts.append((m, tries[name], None, None))
                continue
            ready = override.get(name, max(pe) if pe else t0)
            mode = a.get("mode", "continuous")
            conds = conds_of(a)
            if len(mem) == 1 and not conds and not _has_calendar(a):
                n_pop, _ = steps(a)
                final[name] = (ready, ready + n_pop if ready + n_pop <= n else None)
                if attempts is not None:
                    attempts.append((name, tries[name], ready, final[name][1]))
                continue
            if len(mem) == 1 and mode == "interruptible":
                count_w, u, e, first = 0, ready, None, None
                n_pop, _ = steps(a)
                met = False
                while u < n:
                    if unknown(a, u):
                        gap = True
                        if hits is not None and not met:
                            hits.append((u, name))
                        met = True
                    if usable(k, a, u):
                        first = u if first is None else first
                        count_w += 1
                        if count_w == n_pop:
                            e = u + 1
                            break
                    u += 1
                final[name] = (first, e)
                if attempts is not None:
                    attempts.append((name, tries[name], first, e))
                continue
            # continuous, or a group: member i needs its own n_r,i usable steps from s + o_i
            offs, o = [], 0
            for m in mem:
                offs.append(o)
                o += steps(by[m][1])[0]
            span = max(off + steps(by[m][1])[1] for m, off in zip(mem, offs))

            def window(sv):
                for m, off in zip(mem, offs):
                    km, am = by[m]
                    weather = bool(conds_of(am)) or _has_calendar(am)
                    if weather and not all(
                        usable(km, am, u) for u in range(sv + off, sv + off + steps(am)[1])
                    ):
                        return False
                return True

            found = None
            sv = ready
            while sv + span <= n:
                if window(sv):
                    found = sv
                    break
                sv += 1
            n_w = (
                None
                if perfect or a.get("max_wait_h") is None
                else math.ceil(round(a["max_wait_h"] / step_h, 9))
            )
            timeout = False
            if n_w is not None and (found is None or found > ready + n_w):
                if ready + n_w + span <= n:
                    timeout = True
                else:
                    found = None
            last = (ready + n_w + 1) if timeout else (found if found is not None else n)
            for u in range(ready, last):
                if any(unknown(by[m][1], u) for m in mem):
                    gap = True
                    if hits is not None:
                        hits.append((u, name))
                    break
            if timeout:
                if attempts is not None:  # abandoned: never started
                    for m in mem:
                        attempts.append((m, tries[name], None, None))
                target = a.get("on_timeout", "").partition(":")[2]
                if not target:
                    dead = True
                    break
                count[name] = count.get(name, 0) + 1
                if count[name] > a.get("max_restarts", 10):
                    dead = True
                    break
                rerun = {
                    x
                    for x in _ancestors(preds, name) | {name}
                    if x == target or target in _ancestors(preds, x)
                } | {target, name}
                for x in rerun:
                    for g in head.get(x, [x]):
                        final.pop(g, None)
                override[target] = (
                    ready + n_w + math.ceil(round(a.get("restart_delay_h", 0) / step_h, 9))
                )
                continue
            for m, off in zip(mem, offs):
                if found is None:
                    final[m] = (None, None)
                else:
                    final[m] = (found + off, found + off + steps(by[m][1])[0])
                if attempts is not None:
                    attempts.append((m, tries[name], final[m][0], final[m][1]))
    end = {nm: (final[nm][1] if nm in final else None) for nm in names}
    return end, gap, dead


def reference(
    spec: dict,
    columns: dict[str, list[float]],
    step_h: float,
    starts: list[int],
    max_gap_h: float | None = 6.0,
    trace: list[dict[str, int | None]] | None = None,
    alpha: float | None = None,
    gaps: str = "censor",
    reasons: list[str] | None = None,
    t_first: str = "2001-03-01",
    lat: float | None = None,
    lon: float | None = None,
    details: list[dict] | None = None,
    attempts: list[list] | None = None,
    met_gap: list[tuple[int, set[str]] | None] | None = None,
) -> list[int | None]:
    """Completion step of each start, or None when censored (hour-by-hour scan).

    ``max_gap_h=None``: the columns are already filled (the benchmark fills once).
    ``trace``: receives, per start, each activity's end step (None past the record).
    ``alpha``: continuous activities decide their start on ``alpha * max`` limits.
    ``gaps``: ``censor`` (docs/methods.md 6: a weather-dependent activity that meets a
    missing step censors the start, reason ``gap``) or ``unworkable``.
    ``reasons``: receives, per start, ``""``, ``"end"`` or ``"gap"``.
    ``t_first``, ``lat``, ``lon``: the first step's UTC time and the site (calendars).
    ``details``: receives, per start, ``wow`` and ``calendar`` in steps (None when censored).
    ``met_gap``: receives, per start, ``(earliest missing step met, the activities that met
    it)``, or None when it met none.
    """
    rows = (
        columns
        if max_gap_h is None
        else {k: ref_fill_h(v, step_h, max_gap_h) for k, v in columns.items()}
    )
    n = len(next(iter(rows.values())))
    tz = spec.get("tz", "UTC")
    t_base = pd.Timestamp(t_first, tz="UTC").to_pydatetime()
    memo: dict[tuple, bool] = {}

    def permit(k: int, u: int) -> bool:
        a = spec["activity"][k]
        key = (a.get("daylight"), a.get("hours"), tuple(a.get("closed", ())), u)
        if key not in memo:
            memo[key] = ref_permitted(
                a, t_base + dt.timedelta(hours=u * step_h), step_h, tz, lat, lon
            )
        return memo[key]

    base = ref_base_steps(spec, step_h)
    out: list[int | None] = []
    for t0 in starts:
        tried: list = []
        hits: list[tuple[int, str]] = []
        end, gap, dead = _scan(spec, rows, n, step_h, t0, alpha, gaps, False, permit, tried, hits)
        if met_gap is not None:
            u0 = min((u for u, _ in hits), default=None)
            met_gap.append(None if u0 is None else (u0, {nm for u, nm in hits if u == u0}))
        p_end, _, _ = _scan(spec, rows, n, step_h, t0, None, gaps, True, permit)
        vals = list(end.values())
        pvals = list(p_end.values())
        ended = not any(v is None for v in vals) and not any(v is None for v in pvals)
        done = ended and not gap and not dead
        out.append(max(vals) if done else None)
        if attempts is not None:
            attempts.append(tried)
        if dead:  # restarts exhausted: the run stopped, its later activities never ran
            end = {k: None for k in end}
        if reasons is not None:
            reasons.append("gap" if gap else ("restarts" if dead else ("" if ended else "end")))
        if trace is not None:
            trace.append(end)
        if details is not None:
            perf = max(pvals) - t0 if done else None
            details.append(
                {
                    "wow": None if not done else max(vals) - t0 - perf,
                    "calendar": None if not done else perf - base,
                }
            )
    return out


def ref_base_steps(spec: dict, step_h: float) -> int:
    acts = spec["activity"]
    names = [a["name"] for a in acts]
    ef: dict[str, int] = {}
    for k, a in enumerate(acts):
        preds = a.get("after", [names[k - 1]] if k > 0 else [])
        ef[a["name"]] = max((ef[p] for p in preds), default=0) + math.ceil(
            round(a["duration_h"] / step_h, 9)
        )
    return max(ef.values())
