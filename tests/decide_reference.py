"""The plain loop reference of decisions on forecasts (docs/methods.md 13).

A loop over starts, activities, candidate steps and issues: at each candidate the
latest issue at or before ``s - lead`` is looked up by scanning the issues, the
window's forecast values are tested one by one, and after a GO the truth is walked
step by step. tests/test_decide.py compares the vectorised kernel with it on random
networks (groups, maximum waits, calendars), series and forecasts. Networks are read
from the raw TOML mapping (as tests/simulate_reference.py does); the forecast is any
set of issues with values per (issue, lead), deterministic or members.
"""

from __future__ import annotations

import bisect
import datetime as dt
import math

import pandas as pd
from calendar_reference import ref_permitted
from simulate_reference import (
    _graph,
    _has_calendar,
    ref_conditions,
    ref_fill_h,
    ref_known,
    ref_workable,
)


def _steps(a: dict, step_h: float) -> tuple[int, int]:
    n_pop = math.ceil(round(a["duration_h"] / step_h, 9))
    n_r = math.ceil(round((a["duration_h"] + a.get("contingency_h", 0)) / step_h, 9))
    return n_pop, n_r


def reference_decide(
    spec: dict,
    columns: dict[str, list[float]],
    step_h: float,
    starts: list[int],
    issues: list[int],
    cover: list[int],
    forecast: dict[str, list],
    *,
    members: int = 0,
    alpha: float = 1.0,
    rule: str = "alpha",
    p_accept: float = 0.0,
    on_exceed: str = "abort",
    abort_delay_h: float = 0.0,
    decision_lead_h: float = 0.0,
    max_gap_h: float = 6.0,
    gaps: str = "censor",
    t_first: str = "2001-03-01",
    lat: float | None = None,
    lon: float | None = None,
    issue_lookup: str = "scan",
) -> list[dict]:
    """Per start: ``completion`` (None when censored), ``reason``, ``n_exceed``, ``n_abort``,
    ``lost`` (steps) and ``ends`` (per activity, None past the record).

    ``forecast[var][j][l]`` (deterministic) or ``forecast[var][m][j][l]`` (members) is the
    forecast of issue ``issues[j]`` for step ``issues[j] + l``; issue ``j`` covers
    ``cover[j]`` leads. ``issue_lookup``: ``scan`` (every issue, the plain loop) or
    ``bisect`` (the benchmark's faster baseline on long records).
    """
    rows = {k: ref_fill_h(v, step_h, max_gap_h) for k, v in columns.items()}
    n = len(next(iter(rows.values())))
    acts, names, preds = _graph(spec)
    by = {a["name"]: (k, a) for k, a in enumerate(acts)}
    groups: dict[str, list[str]] = {}
    for a in acts:
        if a.get("group"):
            groups.setdefault(a["group"], []).append(a["name"])
    head = {g[0]: g for g in groups.values()}
    member_of = {m for g in groups.values() for m in g[1:]}
    tz = spec.get("tz", "UTC")
    t_base = pd.Timestamp(t_first, tz="UTC").to_pydatetime()
    memo: dict[tuple, bool] = {}
    lead = math.ceil(round(decision_lead_h / step_h, 9))
    n_delay = math.ceil(round(abort_delay_h / step_h, 9))
    n_m = max(members, 1)

    def permit(a: dict, u: int) -> bool:
        if not _has_calendar(a):
            return True
        key = (a.get("daylight"), a.get("hours"), tuple(a.get("closed", ())), u)
        if key not in memo:
            memo[key] = ref_permitted(
                a, t_base + dt.timedelta(hours=u * step_h), step_h, tz, lat, lon
            )
        return memo[key]

    def plain(a: dict):
        return ref_conditions(a)

    def scaled(a: dict):
        mode = a.get("mode", "continuous")
        return ref_conditions(a, alpha if mode == "continuous" else None)

    def truth_ok(a: dict, u: int) -> bool:
        return ref_workable(rows, plain(a), u) and permit(a, u)

    def unknown(a: dict, u: int) -> bool:
        c = plain(a)
        return bool(c) and gaps == "censor" and not ref_known(rows, c, u)

    def issue_of(s: int) -> int | None:
        if issue_lookup == "bisect":
            j = bisect.bisect_right(issues, s - lead) - 1
            return j if j >= 0 else None
        best = None
        for j, i in enumerate(issues):  # a plain scan of the issues
            if i <= s - lead:
                best = j
        return best

    def fc_value(var: str, m: int | None, j: int, lt: int) -> float:
        if not members:
            return float(forecast[var][j][lt])
        if m is None:  # the ensemble mean
            return sum(float(forecast[var][k][j][lt]) for k in range(members)) / members
        return float(forecast[var][m][j][lt])

    def fc_ok(conds, m: int | None, j: int, lt: int) -> bool:
        for var, op, c in conds:
            x = fc_value(var, m, j, lt)
            if math.isnan(x) or not ref_workable({var: [x]}, [(var, op, c)], 0):
                return False
        return True

    def decision(mem: list[tuple[dict, int, int]], s: int):
        """(covered, GO) at candidate s for the members ``(activity, offset, n_window)``."""
        weather = [(a, o, w) for a, o, w in mem if plain(a)]
        go = True
        for a, o, w in mem:
            if not all(permit(a, u) for u in range(s + o, s + o + w)):
                go = False
        if not weather:
            return True, go
        j = issue_of(s)
        if j is None:
            return False, False
        i = issues[j]
        for _a, o, w in weather:
            if s + o + w - i > cover[j]:
                return False, False
        if rule in ("alpha", "both"):
            for a, o, w in weather:
                if not all(fc_ok(scaled(a), None, j, u - i) for u in range(s + o, s + o + w)):
                    go = False
        if rule in ("ensemble", "both"):
            bad = 0
            for m in range(n_m):
                if any(
                    not fc_ok(plain(a), m, j, u - i)
                    for a, o, w in weather
                    for u in range(s + o, s + o + w)
                ):
                    bad += 1
            if bad / n_m > p_accept:
                go = False
        return True, go

    out = []
    for t0 in starts:
        ends: dict[str, int | None] = {}
        gap = dead = nf = False
        n_exc = n_abort = lost = 0
        for name in names:
            if name in member_of:
                continue
            _k, a = by[name]
            mem_names = head.get(name, [name])
            pe = [ends[p] for p in preds[name]]
            if any(e is None for e in pe):
                for m in mem_names:
                    ends[m] = None
                continue
            ready = max(pe) if pe else t0
            mode = a.get("mode", "continuous")
            if len(mem_names) == 1 and not plain(a):  # no weather: as without forecasts
                n_pop, _ = _steps(a, step_h)
                if not _has_calendar(a):
                    ends[name] = ready + n_pop if ready + n_pop <= n else None
                    continue
                if mode == "interruptible":
                    cnt, u, e = 0, ready, None
                    while u < n:
                        if permit(a, u):
                            cnt += 1
                            if cnt == n_pop:
                                e = u + 1
                                break
                        u += 1
                    ends[name] = e
                    continue
            if len(mem_names) == 1 and mode == "interruptible":
                n_pop, _ = _steps(a, step_h)
                rem, u, e, a_nf = n_pop, ready, None, False
                while u < n:
                    if unknown(a, u):
                        gap = True
                    cov, go = decision([(a, 0, 1)], u)
                    if not cov:
                        nf = a_nf = True
                        break
                    tru = truth_ok(a, u)
                    if go and not tru:
                        n_exc += 1
                        if on_exceed == "abort":
                            n_abort += 1
                            u = max(u + n_delay, u + 1)
                            continue
                    if go:
                        rem -= 1
                        if rem == 0:
                            e = u + 1
                            break
                    elif tru:
                        lost += 1
                    u += 1
                ends[name] = None if a_nf else e
                continue
            # continuous or a group: windows of n_r,i from s + o_i
            mem, o = [], 0
            for m in mem_names:
                am = by[m][1]
                n_pop_m, n_r_m = _steps(am, step_h)
                mem.append((am, o, n_r_m, n_pop_m))
                o += n_pop_m
            span = max(o + w for _a, o, w, _p in mem)
            dmem = [(am, o, w) for am, o, w, _p in mem if plain(am) or _has_calendar(am)]
            n_w = (
                None
                if a.get("max_wait_h") is None
                else math.ceil(round(a["max_wait_h"] / step_h, 9))
            )
            r = ready
            start = None
            a_nf = a_dead = False
            while True:
                found, s = None, r
                while s + span <= n:
                    if n_w is not None and s > r + n_w:
                        break
                    cov, go = decision(dmem, s)
                    if not cov:
                        a_nf = True
                        break
                    if go:
                        found = s
                        break
                    if all(
                        truth_ok(am, u) or not (plain(am) or _has_calendar(am))
                        for am, o, w, _p in mem
                        for u in range(s + o, s + o + w)
                    ):
                        lost += 1
                    s += 1
                if a_nf:  # the search ends at the candidate without a forecast
                    if any(unknown(am, u) for am, *_ in mem for u in range(r, s + 1)):
                        gap = True
                    nf = True
                    break
                timeout = False
                if n_w is not None and (found is None or found > r + n_w):
                    if r + n_w + span <= n:
                        timeout = True
                    found = None
                last = (r + n_w + 1) if timeout else (found if found is not None else n)
                if any(unknown(am, u) for am, *_ in mem for u in range(r, min(last, n))):
                    gap = True
                if timeout:
                    dead = a_dead = True
                    break
                if found is None:
                    break
                exc = None
                for am, o, _w, n_pop_m in mem:
                    if not plain(am):
                        continue
                    for u in range(found + o, found + o + n_pop_m):
                        if unknown(am, u):
                            gap = True
                        if exc is None and not truth_ok(am, u):
                            exc = u
                if exc is None:
                    start = found
                    break
                n_exc += 1
                if on_exceed == "continue":
                    start = found
                    break
                n_abort += 1
                r = max(exc + n_delay, found + 1)
            for am, o, _w, n_pop_m in mem:
                ends[am["name"]] = None if start is None or a_nf or a_dead else start + o + n_pop_m
        vals = list(ends.values())
        done = not any(v is None for v in vals)
        reason = (
            "gap"
            if gap
            else ("restarts" if dead else ("no_forecast" if nf else ("" if done else "end")))
        )
        out.append(
            {
                "completion": max(vals) if done and not reason else None,
                "reason": reason,
                "n_exceed": n_exc,
                "n_abort": n_abort,
                "lost": lost,
                "ends": ends,
            }
        )
    return out
