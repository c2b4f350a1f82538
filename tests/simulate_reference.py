"""The plain hour-by-hour reference of the network simulation (docs/methods.md 6) and hypothesis strategies.

Kept apart from the tests that use it: tests/test_simulate_reference.py compares the fast path
with it on random networks and series; tests/test_simulate.py uses it on hand cases.
"""

from __future__ import annotations

import datetime as dt
import math

import numpy as np
import pandas as pd
from helpers import ref_fill
from hypothesis import strategies as st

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


# ---------------------------------------------------------------- calendars, step by step


def _utc(t: dt.datetime) -> dt.datetime:
    return t.astimezone(dt.UTC)


def ref_daylight(t0: dt.datetime, t1: dt.datetime, lat: float, lon: float, civil: bool) -> bool:
    """``[t0, t1)`` wholly between sunrise and sunset of one local solar date (astral's API)."""
    from astral import Observer
    from astral.sun import dawn, dusk, elevation, sunrise, sunset

    obs = Observer(lat, lon, 0.0)
    solar = dt.timezone(dt.timedelta(minutes=round(lon * 4)))  # local solar time zone
    day = t0.astimezone(solar).date()
    for d in (day - dt.timedelta(days=1), day, day + dt.timedelta(days=1)):
        try:
            r = dawn(obs, d, tzinfo=solar) if civil else sunrise(obs, d, tzinfo=solar)
            s = dusk(obs, d, tzinfo=solar) if civil else sunset(obs, d, tzinfo=solar)
        except ValueError:
            continue
        if r <= t0 and t1 <= s:
            return True
    # polar day: the step within a UTC date on which astral finds no rise or set
    d = t0.date()
    if t1 > dt.datetime(d.year, d.month, d.day, tzinfo=dt.UTC) + dt.timedelta(days=1):
        return False
    try:
        (dawn if civil else sunrise)(obs, d)
        (dusk if civil else sunset)(obs, d)
        return False
    except ValueError:
        noon = dt.datetime(d.year, d.month, d.day, tzinfo=dt.UTC) + dt.timedelta(
            hours=12 - lon / 15
        )
        return elevation(obs, noon) > (-6.0 if civil else -0.833)


def _wall(d: dt.date, minutes: int, zone) -> dt.datetime:
    d = d + dt.timedelta(days=minutes // 1440)
    m = minutes % 1440
    return dt.datetime(d.year, d.month, d.day, m // 60, m % 60, tzinfo=zone, fold=0)


def ref_hours(t0: dt.datetime, t1: dt.datetime, text: str, tz: str) -> bool:
    """``[t0, t1)`` wholly inside ``HH:MM-HH:MM`` of one local date (fold=0)."""
    from zoneinfo import ZoneInfo

    zone = ZoneInfo(tz)
    a_txt, b_txt = text.split("-")
    a = int(a_txt[:2]) * 60 + int(a_txt[3:])
    b = int(b_txt[:2]) * 60 + int(b_txt[3:])
    if a % 1440 == b % 1440:
        return True
    if b < a:
        b += 1440
    day = t0.astimezone(zone).date()
    for d in (day - dt.timedelta(days=2), day - dt.timedelta(days=1), day):
        if _utc(_wall(d, a, zone)) <= t0 and t1 <= _utc(_wall(d, b, zone)):
            return True
    return False


def ref_closed(t0: dt.datetime, t1: dt.datetime, ranges: list[str], tz: str) -> bool:
    """``[t0, t1)`` overlaps a closed local day."""
    from zoneinfo import ZoneInfo

    zone = ZoneInfo(tz)
    d = t0.astimezone(zone).date() - dt.timedelta(days=1)
    while _utc(_wall(d, 0, zone)) < t1:
        if _utc(_wall(d, 1440, zone)) > t0:  # the step overlaps local day d
            for r in ranges:
                lo, hi = r.split("..")
                if len(lo) == 5:
                    md, a_, b_ = (
                        (d.month, d.day),
                        tuple(map(int, lo.split("-"))),
                        tuple(map(int, hi.split("-"))),
                    )
                    if (a_ <= md <= b_) if a_ <= b_ else (md >= a_ or md <= b_):
                        return True
                elif dt.date.fromisoformat(lo) <= d <= dt.date.fromisoformat(hi):
                    return True
        d += dt.timedelta(days=1)
    return False


def ref_permitted(a: dict, t0: dt.datetime, step_h: float, tz: str, lat, lon) -> bool:
    t1 = t0 + dt.timedelta(hours=step_h)
    if a.get("daylight") and not ref_daylight(t0, t1, lat, lon, a["daylight"] == "civil"):
        return False
    if a.get("hours") and not ref_hours(t0, t1, a["hours"], tz):
        return False
    return not (a.get("closed") and ref_closed(t0, t1, a["closed"], tz))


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


def _scan(spec, rows, n, step_h, t0, alpha, gaps, perfect, permit, attempts=None):
    """One start: each activity's end (None past the record), gap met, restarts exhausted.

    Plain event loop (docs/methods.md 6, 8): an activity is computed once all its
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
                while u < n:
                    if unknown(a, u):
                        gap = True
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
            if any(unknown(by[m][1], u) for m in mem for u in range(ready, last)):
                gap = True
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
        end, gap, dead = _scan(spec, rows, n, step_h, t0, alpha, gaps, False, permit, tried)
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


# ---------------------------------------------------------------- strategies


CRITERIA = [
    "hs <= 1.5",
    "hs <= 1.5 and wind_speed < 10",
    "tp >= 4 and hs < 2",
    "wind_speed <= 7.5",
    "hs > 0.5 and hs <= 2",
]
HOURS = ["06:00-18:00", "18:00-06:00", "00:00-00:00", "07:30-19:15", "22:00-02:30", "01:00-03:00"]
CLOSED = [
    ["03-02..03-03"],
    ["12-20..01-05", "03-25..03-25"],
    ["2001-03-04..2001-03-04"],
    ["06-21..06-22"],
    ["10-28..10-28"],
]
ZONES = ["UTC", "Europe/Oslo", "America/New_York", "Australia/Lord_Howe"]


@st.composite
def networks(draw, calendars: bool = False, restarts: bool = False):
    """Random networks; with ``calendars``: criteria strings, daylight, hours, closures, a tz;
    with ``restarts``: back-to-back groups, maximum waits and restart targets."""
    n = draw(st.integers(2 if restarts else 1, 6))
    acts = []
    for k in range(n):
        a = {"name": f"a{k}", "duration_h": draw(st.sampled_from([1, 2, 3, 4.5, 6, 7, 10]))}
        if draw(st.booleans()):
            a["contingency_h"] = draw(st.sampled_from([0, 1, 2.5, 6]))
        lim = {}
        if draw(st.integers(0, 3)):
            lim["hs_max"] = draw(st.sampled_from([0.5, 1.0, 1.5, 2.0, 2.5]))
        if draw(st.integers(0, 3)) == 0:
            lim["wind_speed_max"] = draw(st.sampled_from([5.0, 10.0]))
        if draw(st.integers(0, 3)) == 0:
            lim["tp_min"] = draw(st.sampled_from([4.0, 6.0]))
        if lim:
            a["limits"] = lim
        a["mode"] = draw(st.sampled_from(["continuous", "interruptible"]))
        if calendars:
            if draw(st.integers(0, 2)) == 0:
                a["criterion"] = draw(st.sampled_from(CRITERIA))
            if draw(st.integers(0, 3)) == 0:
                a["daylight"] = draw(st.sampled_from([True, "civil"]))
            if draw(st.integers(0, 2)) == 0:
                a["hours"] = draw(st.sampled_from(HOURS))
            if draw(st.integers(0, 3)) == 0:
                a["closed"] = draw(st.sampled_from(CLOSED))
        if k > 0 and draw(st.booleans()):
            a["after"] = sorted(
                draw(st.sets(st.sampled_from([f"a{j}" for j in range(k)]), max_size=3))
            )
        acts.append(a)
    out = {"name": "random", "activity": acts}
    if calendars:
        out["tz"] = draw(st.sampled_from(ZONES))
    if restarts:
        _groups_and_restarts(draw, acts)
    return out


def _groups_and_restarts(draw, acts: list[dict]) -> None:
    """Back-to-back groups on consecutive continuous pairs; max waits with restart targets."""
    names = [a["name"] for a in acts]
    preds = {
        a["name"]: list(a.get("after", [names[k - 1]] if k > 0 else [])) for k, a in enumerate(acts)
    }
    succ = {n: [m for m in names if n in preds[m]] for n in names}
    grouped: set[str] = set()
    for k in range(1, len(acts)):
        a, b = acts[k - 1], acts[k]
        if (
            preds[b["name"]] == [a["name"]]
            and succ[a["name"]] == [b["name"]]
            and a["mode"] == b["mode"] == "continuous"
            and a["name"] not in grouped
            and draw(st.booleans())
        ):
            a["group"] = b["group"] = f"g{k}"
            grouped |= {a["name"], b["name"]}
    for k, a in enumerate(acts):
        first_of_group = a.get("group") is None or acts[k - 1].get("group") != a["group"] or k == 0
        if a["mode"] != "continuous" or not first_of_group or draw(st.integers(0, 2)) == 0:
            continue
        a["max_wait_h"] = draw(st.sampled_from([0, 1, 2, 5]))
        anc = sorted(_ancestors(preds, a["name"]))
        if anc and draw(st.integers(0, 3)):
            a["on_timeout"] = "restart:" + draw(st.sampled_from(anc))
            a["restart_delay_h"] = draw(st.sampled_from([0, 1, 3]))
            a["max_restarts"] = draw(st.sampled_from([0, 1, 3, 10]))


@st.composite
def sites(draw):
    """First step (UTC; some near DST changes and solstices) and a site (lat within +-60 deg)."""
    t = draw(
        st.sampled_from(
            [
                "2001-03-01",
                "2001-03-24 18:00",
                "2001-10-27 20:00",
                "2001-06-20 03:00",
                "2001-12-31 12:00",
                "2001-04-01 01:30",
            ]
        )
    )
    lat = draw(st.floats(-60, 60))
    lon = draw(st.floats(-180, 180))
    return t, lat, lon


@st.composite
def series(draw):
    n = draw(st.integers(5, 160))
    step_h = draw(st.sampled_from([1.0, 3.0, 0.5]))
    cols = {}
    for var, scale in (("hs", 0.25), ("wind_speed", 2.5), ("tp", 1.0)):
        k = draw(st.lists(st.integers(0, 12), min_size=n, max_size=n))
        v = np.array(k, dtype=float) * scale
        # Gaps: a few runs of NaN of random length (short ones get filled, long ones stay).
        for _ in range(draw(st.integers(0, 4))):
            i0 = draw(st.integers(0, n - 1))
            v[i0 : i0 + draw(st.integers(1, 10))] = np.nan
        if draw(st.integers(0, 9)) == 0:
            v[:] = v + 0.1 * draw(st.floats(0, 1))  # non-grid values now and then
        if np.isnan(v).all():
            v[-1] = 0.0  # an all-missing column is "the site lacks it": tested apart
        cols[var] = v
    return step_h, cols


def frame_of(
    cols: dict[str, np.ndarray],
    step_h: float,
    t_first: str = "2001-03-01",
    lat: float | None = None,
    lon: float | None = None,
) -> pd.DataFrame:
    n = len(cols["hs"])
    idx = pd.date_range(t_first, periods=n, freq=pd.Timedelta(hours=step_h), tz="UTC", name="time")
    df = pd.DataFrame(cols, index=idx)
    df.attrs["step_h"] = step_h
    if lat is not None:
        df.attrs.update(lat=lat, lon=lon)
    return df


# ---------------------------------------------------------------- property tests
