"""The plain hour-by-hour reference of the network simulation (METHODS 6) and hypothesis strategies.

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
    """METHODS 1.3: gaps of k steps with k*dt <= max_gap filled (the plain loop of tests/helpers.py)."""
    return ref_fill(values, math.floor(max_gap_h / step_h + 1e-9))


_OPS = {"<": lambda x, c: x < c, "<=": lambda x, c: x <= c, ">": lambda x, c: x > c,
        ">=": lambda x, c: x >= c}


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
    """Every limited value present at step t (METHODS 6 Gaps)."""
    return all(not math.isnan(rows[var][t]) for var, _, _ in conds)


# ---------------------------------------------------------------- calendars, step by step

def _utc(t: dt.datetime) -> dt.datetime:
    return t.astimezone(dt.timezone.utc)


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
    if t1 > dt.datetime(d.year, d.month, d.day, tzinfo=dt.timezone.utc) + dt.timedelta(days=1):
        return False
    try:
        (dawn if civil else sunrise)(obs, d)
        (dusk if civil else sunset)(obs, d)
        return False
    except ValueError:
        noon = dt.datetime(d.year, d.month, d.day, tzinfo=dt.timezone.utc) + dt.timedelta(hours=12 - lon / 15)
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
                    md, a_, b_ = (d.month, d.day), tuple(map(int, lo.split("-"))), tuple(map(int, hi.split("-")))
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
    if a.get("closed") and ref_closed(t0, t1, a["closed"], tz):
        return False
    return True


def _has_calendar(a: dict) -> bool:
    return bool(a.get("daylight") or a.get("hours") or a.get("closed"))


def _scan(spec, rows, n, step_h, t0, alpha, gaps, perfect, permit):
    """One start: each activity's end (None past the record) and whether a gap was met."""
    acts = spec["activity"]
    names = [a["name"] for a in acts]
    end: dict[str, int | None] = {}
    gap = False
    for k, a in enumerate(acts):
        preds = a.get("after", [names[k - 1]] if k > 0 else [])
        pe = [end[p] for p in preds]
        if any(e is None for e in pe):
            end[a["name"]] = None
            continue
        ready = max(pe) if pe else t0
        n_pop = math.ceil(round(a["duration_h"] / step_h, 9))
        n_r = math.ceil(round((a["duration_h"] + a.get("contingency_h", 0)) / step_h, 9))
        mode = a.get("mode", "continuous")
        conds = ref_conditions(a, alpha if mode == "continuous" else None)
        weather = bool(conds) and not perfect
        cal = _has_calendar(a)

        def usable(u: int) -> bool:
            if weather and not ref_workable(rows, conds, u):
                return False
            return not cal or permit(k, u)

        def unknown(u: int) -> bool:
            return weather and gaps == "censor" and not ref_known(rows, conds, u)

        e: int | None = None
        if not conds and not cal:
            e = ready + n_pop if ready + n_pop <= n else None
        elif mode == "continuous":
            s = ready
            while s + n_r <= n:
                if all(usable(u) for u in range(s, s + n_r)):
                    e = s + n_pop
                    break
                s += 1
            # candidates before the window found, or every step to the end when none
            last = s if e is not None else n
            if any(unknown(u) for u in range(ready, last)):
                gap = True
        else:
            count = 0
            u = ready
            while u < n:
                if unknown(u):
                    gap = True
                if usable(u):
                    count += 1
                    if count == n_pop:
                        e = u + 1
                        break
                u += 1
        end[a["name"]] = e
    return end, gap


def reference(spec: dict, columns: dict[str, list[float]], step_h: float,
              starts: list[int], max_gap_h: float | None = 6.0,
              trace: list[dict[str, int | None]] | None = None,
              alpha: float | None = None, gaps: str = "censor",
              reasons: list[str] | None = None, t_first: str = "2001-03-01",
              lat: float | None = None, lon: float | None = None,
              details: list[dict] | None = None) -> list[int | None]:
    """Completion step of each start, or None when censored (hour-by-hour scan).

    ``max_gap_h=None``: the columns are already filled (the benchmark fills once).
    ``trace``: receives, per start, each activity's end step (None past the record).
    ``alpha``: continuous activities decide their start on ``alpha * max`` limits.
    ``gaps``: ``censor`` (METHODS 6: a weather-dependent activity that meets a
    missing step censors the start, reason ``gap``) or ``unworkable``.
    ``reasons``: receives, per start, ``""``, ``"end"`` or ``"gap"``.
    ``t_first``, ``lat``, ``lon``: the first step's UTC time and the site (calendars).
    ``details``: receives, per start, ``wow`` and ``calendar`` in steps (None when censored).
    """
    rows = columns if max_gap_h is None else {k: ref_fill_h(v, step_h, max_gap_h)
                                              for k, v in columns.items()}
    n = len(next(iter(rows.values())))
    tz = spec.get("tz", "UTC")
    t_base = pd.Timestamp(t_first, tz="UTC").to_pydatetime()
    memo: dict[tuple, bool] = {}

    def permit(k: int, u: int) -> bool:
        a = spec["activity"][k]
        key = (a.get("daylight"), a.get("hours"), tuple(a.get("closed", ())), u)
        if key not in memo:
            memo[key] = ref_permitted(a, t_base + dt.timedelta(hours=u * step_h), step_h, tz, lat, lon)
        return memo[key]

    base = ref_base_steps(spec, step_h)
    out: list[int | None] = []
    for t0 in starts:
        end, gap = _scan(spec, rows, n, step_h, t0, alpha, gaps, False, permit)
        p_end, _ = _scan(spec, rows, n, step_h, t0, None, gaps, True, permit)
        vals = list(end.values())
        pvals = list(p_end.values())
        ended = not any(v is None for v in vals) and not any(v is None for v in pvals)
        done = ended and not gap
        out.append(max(vals) if done else None)
        if reasons is not None:
            reasons.append("gap" if gap else ("" if ended else "end"))
        if trace is not None:
            trace.append(end)
        if details is not None:
            perf = max(pvals) - t0 if done else None
            details.append({"wow": None if not done else max(vals) - t0 - perf,
                            "calendar": None if not done else perf - base})
    return out


def ref_base_steps(spec: dict, step_h: float) -> int:
    acts = spec["activity"]
    names = [a["name"] for a in acts]
    ef: dict[str, int] = {}
    for k, a in enumerate(acts):
        preds = a.get("after", [names[k - 1]] if k > 0 else [])
        ef[a["name"]] = max((ef[p] for p in preds), default=0) + math.ceil(
            round(a["duration_h"] / step_h, 9))
    return max(ef.values())


# ---------------------------------------------------------------- strategies


CRITERIA = ["hs <= 1.5", "hs <= 1.5 and wind_speed < 10", "tp >= 4 and hs < 2",
            "wind_speed <= 7.5", "hs > 0.5 and hs <= 2"]
HOURS = ["06:00-18:00", "18:00-06:00", "00:00-00:00", "07:30-19:15", "22:00-02:30", "01:00-03:00"]
CLOSED = [["03-02..03-03"], ["12-20..01-05", "03-25..03-25"], ["2001-03-04..2001-03-04"],
          ["06-21..06-22"], ["10-28..10-28"]]
ZONES = ["UTC", "Europe/Oslo", "America/New_York", "Australia/Lord_Howe"]


@st.composite
def networks(draw, calendars: bool = False):
    """Random networks; with ``calendars``: criteria strings, daylight, hours, closures, a tz."""
    n = draw(st.integers(1, 6))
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
            a["after"] = sorted(draw(st.sets(st.sampled_from([f"a{j}" for j in range(k)]),
                                             max_size=3)))
        acts.append(a)
    out = {"name": "random", "activity": acts}
    if calendars:
        out["tz"] = draw(st.sampled_from(ZONES))
    return out


@st.composite
def sites(draw):
    """First step (UTC; some near DST changes and solstices) and a site (lat within +-60 deg)."""
    t = draw(st.sampled_from(["2001-03-01", "2001-03-24 18:00", "2001-10-27 20:00",
                              "2001-06-20 03:00", "2001-12-31 12:00", "2001-04-01 01:30"]))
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
            v[i0:i0 + draw(st.integers(1, 10))] = np.nan
        if draw(st.integers(0, 9)) == 0:
            v[:] = v + 0.1 * draw(st.floats(0, 1))  # non-grid values now and then
        if np.isnan(v).all():
            v[-1] = 0.0  # an all-missing column is "the site lacks it": tested apart
        cols[var] = v
    return step_h, cols


def frame_of(cols: dict[str, np.ndarray], step_h: float, t_first: str = "2001-03-01",
             lat: float | None = None, lon: float | None = None) -> pd.DataFrame:
    n = len(cols["hs"])
    idx = pd.date_range(t_first, periods=n, freq=pd.Timedelta(hours=step_h), tz="UTC",
                        name="time")
    df = pd.DataFrame(cols, index=idx)
    df.attrs["step_h"] = step_h
    if lat is not None:
        df.attrs.update(lat=lat, lon=lon)
    return df


# ---------------------------------------------------------------- property tests


