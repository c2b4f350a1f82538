"""Activity calendars: daylight, working hours and closures as step masks (docs/methods.md 8).

A step ``[t, t + dt)`` is *permitted* by an activity's calendar when

* ``daylight``: it lies wholly between a sunrise and the following sunset at
  the site (astral's NOAA formulas, observer at sea level; ``"civil"``: dawn
  and dusk at 6 deg depression). Where the sun neither rises nor sets on a
  date, the sun's elevation at local solar noon (12:00 UTC - lon/15 h) decides
  for the whole UTC date: above -0.833 deg (civil -6 deg), permitted;
* ``hours = "HH:MM-HH:MM"``: it lies wholly inside that interval of some local
  date in the network's time zone (wrapping past midnight; equal ends = the
  whole day; a local time that does not exist or occurs twice is read at
  zoneinfo's ``fold=0``);
* ``closed``: it overlaps no closed day (``MM-DD..MM-DD`` every year, may wrap
  the new year, or ``YYYY-MM-DD..YYYY-MM-DD``; whole local days, both ends
  inclusive).

The masks are ANDed into the workable mask (usable = workable & permitted).
Sunrise and sunset are computed for all dates at once with astral's own
formulas (:func:`sun_transits`, checked against ``astral.sun`` in the tests);
local midnights and working-hour bounds come from ``zoneinfo`` once per
calendar day. Nothing loops over time steps.
"""

from __future__ import annotations

import datetime as dt
import functools
import re
from dataclasses import dataclass
from zoneinfo import ZoneInfo, ZoneInfoNotFoundError

import numpy as np
import pandas as pd

from wxops.weather.errors import ConfigError

__all__ = [
    "Calendar",
    "parse_hours",
    "parse_closed",
    "check_tz",
    "closes_every_day",
    "permitted",
    "sun_transits",
    "months_without_window",
    "DAYLIGHT",
]

#: ``daylight`` values -> (depression passed to astral's ``time_of_transit``, the elevation
#: [deg below the horizon] that decides polar days): true = sunrise/sunset (the sun's apparent
#: radius, 16', plus refraction, as ``astral.sun.sunrise``), "civil" = dawn/dusk at 6 deg.
DAYLIGHT = {"sunrise": (16.0 / 60.0, 0.833), "civil": (6.0, 6.0)}
_HOURS = re.compile(r"^\s*(\d{1,2}):(\d{2})\s*-\s*(\d{1,2}):(\d{2})\s*$")
_MD = re.compile(r"^(\d{2})-(\d{2})$")
_YMD = re.compile(r"^(\d{4})-(\d{2})-(\d{2})$")
_NS_H = 3_600_000_000_000
_NS_DAY = 24 * _NS_H


@dataclass(frozen=True)
class Calendar:
    """An activity's calendar (hashable: it keys the mask cache).

    Attributes
    ----------
    daylight : None, ``"sunrise"`` or ``"civil"``.
    hours : ``(start_min, end_min)`` local minutes of the day, or None.
    closed : closure ranges ``(kind, a, b)``: ``("md", mmdd, mmdd)`` or ``("ymd", date, date)``.
    tz : IANA zone of ``hours`` and ``closed``.
    lat, lon : site coordinates [deg] (daylight only).
    """

    daylight: str | None = None
    hours: tuple[int, int] | None = None
    closed: tuple[tuple, ...] = ()
    tz: str = "UTC"
    lat: float | None = None
    lon: float | None = None

    @property
    def active(self) -> bool:
        return self.daylight is not None or self.hours is not None or bool(self.closed)

    def describe(self) -> str:
        parts = []
        if self.daylight:
            parts.append("daylight" if self.daylight == "sunrise" else "civil daylight")
        if self.hours is not None:
            (a, b) = self.hours
            text = f"hours {a // 60:02d}:{a % 60:02d}-{b // 60:02d}:{b % 60:02d} {self.tz}"
            if a % 1440 == b % 1440:  # docs/methods.md 8: equal ends mean the whole day
                text += " (equal ends: the whole day)"
            parts.append(text)
        if self.closed:
            parts.append(f"{len(self.closed)} closure(s)")
        return ", ".join(parts)


def parse_hours(text: str) -> tuple[int, int]:
    """``"06:00-18:00"`` -> ``(360, 1080)`` local minutes; ValueError with the reason."""
    m = _HOURS.match(text) if isinstance(text, str) else None
    if not m:
        raise ValueError(f'must be "HH:MM-HH:MM" such as "06:00-18:00" (got {text!r})')
    h0, m0, h1, m1 = map(int, m.groups())
    if h0 > 24 or h1 > 24 or m0 > 59 or m1 > 59 or (h0 == 24 and m0) or (h1 == 24 and m1):
        raise ValueError(f"{text!r} is not a time range of one day (00:00 to 24:00)")
    return h0 * 60 + m0, h1 * 60 + m1


def _md(tok: str, text: str) -> int:
    m = _MD.match(tok)
    if m is None:
        raise ValueError(f"{text!r}: {tok!r} is not a day MM-DD")
    mo, d = int(m.group(1)), int(m.group(2))
    if (mo, d) == (2, 29):
        raise ValueError(f"{text!r}: 02-29 does not exist every year; close 02-28 or 03-01")
    try:
        dt.date(2001, mo, d)
    except ValueError:
        raise ValueError(f"{text!r}: {tok} is not a day of the year") from None
    return mo * 100 + d


def parse_closed(items: list[str]) -> tuple[tuple, ...]:
    """``["06-01..08-31", "2027-12-24..2027-12-26"]`` -> closure ranges; ValueError with the reason."""
    out = []
    for text in items:
        a, sep, b = str(text).partition("..")
        a, b = a.strip(), b.strip()
        if sep and _MD.match(a) and _MD.match(b):
            out.append(("md", _md(a, text), _md(b, text)))
        elif sep and _YMD.match(a) and _YMD.match(b):
            try:
                da, db = dt.date.fromisoformat(a), dt.date.fromisoformat(b)
            except ValueError:
                raise ValueError(f"{text!r} is not a range of real dates") from None
            if db < da:
                raise ValueError(f"{text!r} ends before it begins")
            out.append(("ymd", da.toordinal(), db.toordinal()))
        else:
            raise ValueError(
                f'{text!r}: use "MM-DD..MM-DD" (every year) or "YYYY-MM-DD..YYYY-MM-DD"'
            )
    return tuple(out)


def closes_every_day(closed: tuple[tuple, ...]) -> bool:
    """True when the ``MM-DD..MM-DD`` closures shut every day of a common year (docs/methods.md
    8): an activity with that calendar can never run (``02-29`` alone open is no calendar to
    plan on either)."""
    days = np.arange(dt.date(2001, 1, 1).toordinal(), dt.date(2002, 1, 1).toordinal())
    return bool(_closed_days(Calendar(closed=closed), days).all())


def check_tz(name: str) -> str:
    """An IANA time zone name (``Europe/Oslo``) or ValueError."""
    try:
        ZoneInfo(name)
    except (ZoneInfoNotFoundError, ValueError, TypeError):
        raise ValueError(
            f'{name!r} is not an IANA time zone name (e.g. "Europe/Oslo", "UTC")'
        ) from None
    return name


# ---------------------------------------------------------------- the sun (astral, vectorised)


def sun_transits(
    lat: float, lon: float, days: np.ndarray, depression: float, rising: bool
) -> np.ndarray:
    """UTC time [ns since epoch] of sunrise (``rising``) or sunset on each UTC date, as astral.

    ``days``: UTC dates as days since 1970-01-01. Same formulas as
    ``astral.sun.time_of_transit`` (NOAA; zenith ``90 + depression``, with
    refraction, two iterations), vectorised; NaN where the sun does not reach
    that zenith on the date (astral raises ValueError there).
    """
    from astral.sun import refraction_at_zenith

    zenith = 90.0 + depression
    zenith += refraction_at_zenith(zenith)
    latitude = min(max(lat, -89.8), 89.8)
    jd = 2440587.5 + np.asarray(days, dtype=float)
    adjustment = np.zeros_like(jd)
    time_utc = np.zeros_like(jd)
    r = np.radians
    for _ in range(2):  # astral's fixed two passes
        jc = (jd + adjustment - 2451545.0) / 36525.0
        l0 = (280.46646 + jc * (36000.76983 + 0.0003032 * jc)) % 360.0
        m = 357.52911 + jc * (35999.05029 - 0.0001537 * jc)
        e = 0.016708634 - jc * (0.000042037 + 0.0000001267 * jc)
        mr = r(m)
        c = (
            np.sin(mr) * (1.914602 - jc * (0.004817 + 0.000014 * jc))
            + np.sin(mr + mr) * (0.019993 - 0.000101 * jc)
            + np.sin(mr + mr + mr) * 0.000289
        )
        omega = 125.04 - 1934.136 * jc
        app_long = l0 + c - 0.00569 - 0.00478 * np.sin(r(omega))
        seconds = 21.448 - jc * (46.815 + jc * (0.00059 - jc * 0.001813))
        oc = 23.0 + (26.0 + seconds / 60.0) / 60.0 + 0.00256 * np.cos(r(omega))
        decl = np.degrees(np.arcsin(np.sin(r(oc)) * np.sin(r(app_long))))
        with np.errstate(invalid="ignore"):
            h = (np.cos(r(zenith)) - np.sin(r(latitude)) * np.sin(r(decl))) / (
                np.cos(r(latitude)) * np.cos(r(decl))
            )
            ha = np.arccos(h)  # NaN outside [-1, 1]: no transit that day
        if not rising:
            ha = -ha
        delta = -lon - np.degrees(ha)
        y = np.tan(r(oc) / 2.0) ** 2
        eqtime = (
            np.degrees(
                y * np.sin(2.0 * r(l0))
                - 2.0 * e * np.sin(mr)
                + 4.0 * e * y * np.sin(mr) * np.cos(2.0 * r(l0))
                - 0.5 * y * y * np.sin(4.0 * r(l0))
                - 1.25 * e * e * np.sin(2.0 * mr)
            )
            * 4.0
        )
        offset = delta * 4.0 - eqtime
        offset = np.where(offset < -720.0, offset + 1440.0, offset)
        time_utc = 720.0 + offset
        adjustment = time_utc / 1440.0
    # astral truncates to whole microseconds (minutes_to_timedelta)
    us = np.trunc(time_utc * 60_000_000.0)
    return np.asarray(days, dtype=float) * _NS_DAY + us * 1000.0


def _merge(starts: np.ndarray, ends: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Union of intervals as sorted, disjoint ``[start, end]`` (touching ones joined)."""
    if starts.size == 0:
        return starts, ends
    o = np.argsort(starts, kind="stable")
    s, e = starts[o], ends[o]
    run_end = np.maximum.accumulate(e)
    new = np.ones(s.size, dtype=bool)
    new[1:] = s[1:] > run_end[:-1]
    return s[new], np.maximum.reduceat(e, np.flatnonzero(new))


def _inside(t0: np.ndarray, t1: np.ndarray, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """``[t0, t1)`` lies wholly inside one of the sorted disjoint intervals ``[start, end]``."""
    if starts.size == 0:
        return np.zeros(t0.shape, dtype=bool)
    k = np.searchsorted(starts, t0, side="right") - 1
    kk = np.maximum(k, 0)
    return (k >= 0) & (t1 <= ends[kk])


def _overlaps(t0: np.ndarray, t1: np.ndarray, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """``[t0, t1)`` overlaps one of the sorted disjoint half-open intervals ``[start, end)``."""
    if starts.size == 0:
        return np.zeros(t0.shape, dtype=bool)
    k = np.searchsorted(starts, t1, side="left") - 1
    kk = np.maximum(k, 0)
    return (k >= 0) & (ends[kk] > t0)


@functools.lru_cache(maxsize=32)
def _daylight_intervals(
    lat: float, lon: float, kind: str, d0: int, d1: int
) -> tuple[np.ndarray, np.ndarray]:
    """Daylight as sorted disjoint ``[start, end]`` [ns], UTC dates ``d0 .. d1`` (days since epoch)."""
    from astral import Observer
    from astral.sun import elevation

    dep, below = DAYLIGHT[kind]
    days = np.arange(d0, d1 + 1, dtype=np.int64)
    rise = sun_transits(lat, lon, days, dep, True)
    sets = sun_transits(lat, lon, days, dep, False)
    r = np.unique(rise[np.isfinite(rise)]).astype(np.int64)
    s = np.unique(sets[np.isfinite(sets)]).astype(np.int64)
    starts, ends = [], []
    if r.size and s.size:
        k = np.searchsorted(s, r, side="right")  # each sunrise pairs with the next sunset
        ok = k < s.size
        starts.append(r[ok])
        ends.append(s[k[ok]])
    # Dates without a sunrise or a sunset: the elevation at local solar noon decides (polar day).
    polar = days[~(np.isfinite(rise) & np.isfinite(sets))]
    obs = Observer(lat, lon, 0.0)
    limit = -below
    whole = [
        d
        for d in polar.tolist()
        if elevation(
            obs,
            dt.datetime(1970, 1, 1, tzinfo=dt.UTC) + dt.timedelta(days=d, hours=12 - lon / 15.0),
        )
        > limit
    ]
    if whole:
        w = np.asarray(whole, dtype=np.int64)
        starts.append(w * _NS_DAY)
        ends.append((w + 1) * _NS_DAY)
    if not starts:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    return _merge(np.concatenate(starts), np.concatenate(ends))


def _local_ns(tz: str, ordinals: np.ndarray, minutes: np.ndarray) -> np.ndarray:
    """UTC [ns] of local wall time ``minutes`` after midnight of local date ``ordinal`` (fold=0)."""
    zone = ZoneInfo(tz)
    out = np.empty(ordinals.size, dtype=np.int64)
    epoch = dt.datetime(1970, 1, 1, tzinfo=dt.UTC)
    for i, (o, mins) in enumerate(zip(ordinals.tolist(), minutes.tolist())):
        d = dt.date.fromordinal(o) + dt.timedelta(days=mins // 1440)
        m = mins % 1440
        wall = dt.datetime(d.year, d.month, d.day, m // 60, m % 60, tzinfo=zone, fold=0)
        out[i] = (wall - epoch) // dt.timedelta(microseconds=1) * 1000
    return out


@functools.lru_cache(maxsize=64)
def _day_bounds(tz: str, o0: int, o1: int, m0: int, m1: int) -> tuple[np.ndarray, np.ndarray]:
    """Per local date ``o0 .. o1``: UTC [ns] of local ``m0`` and of ``m1`` minutes (``m1`` may pass 1440)."""
    ords = np.arange(o0, o1 + 1, dtype=np.int64)
    return (
        _local_ns(tz, ords, np.full(ords.size, m0)),
        _local_ns(tz, ords, np.full(ords.size, m1)),
    )


def _closed_days(cal: Calendar, ords: np.ndarray) -> np.ndarray:
    dates = pd.to_datetime(ords - dt.date(1970, 1, 1).toordinal(), unit="D")
    md = np.asarray(dates.month * 100 + dates.day)
    closed = np.zeros(ords.size, dtype=bool)
    for kind, a, b in cal.closed:  # a loop over closure ranges, not days
        if kind == "md":
            closed |= ((md >= a) & (md <= b)) if a <= b else ((md >= a) | (md <= b))
        else:
            closed |= (ords >= a) & (ords <= b)
    return closed


def permitted(cal: Calendar, index: pd.DatetimeIndex, step_h: float) -> np.ndarray:
    """Per step of ``index``: the step ``[t, t + dt)`` is permitted by ``cal`` (docs/methods.md 8)."""
    t0 = pd.DatetimeIndex(index).as_unit("ns").asi8
    n = t0.size
    ok = np.ones(n, dtype=bool)
    if n == 0 or not cal.active:
        return ok
    t1 = t0 + int(round(step_h * _NS_H))
    d_first = int(t0[0] // _NS_DAY) - 2
    d_last = int(t1[-1] // _NS_DAY) + 2
    if cal.daylight is not None:
        if cal.lat is None or cal.lon is None:
            raise ConfigError("daylight needs the site's latitude and longitude")
        s, e = _daylight_intervals(float(cal.lat), float(cal.lon), cal.daylight, d_first, d_last)
        ok &= _inside(t0, t1, s, e)
    o_first = d_first + dt.date(1970, 1, 1).toordinal()
    o_last = d_last + dt.date(1970, 1, 1).toordinal()
    if cal.hours is not None:
        a, b = cal.hours
        if a % 1440 != b % 1440:  # equal ends: the whole day
            end = b if b > a else b + 1440  # wraps past midnight
            s, e = _day_bounds(cal.tz, o_first, o_last, a, end)
            ok &= _inside(t0, t1, s, e)
    if cal.closed:
        ords = np.arange(o_first, o_last + 1, dtype=np.int64)
        shut = ords[_closed_days(cal, ords)]
        if shut.size:
            # consecutive closed days form one range: [midnight of the first, midnight after the last)
            new = np.ones(shut.size, dtype=bool)
            new[1:] = np.diff(shut) > 1
            last = np.ones(shut.size, dtype=bool)
            last[:-1] = np.diff(shut) > 1
            s_all, e_all = _day_bounds(cal.tz, o_first, o_last + 1, 0, 1440)
            s = s_all[shut[new] - o_first]
            e = e_all[shut[last] - o_first]
            ok &= ~_overlaps(t0, t1, s, e)
    return ok


def months_without_window(
    cal: Calendar, n_steps: int, step_h: float = 1.0, year: int = 2001
) -> list[int]:
    """Months (1-12) of ``year`` in which no ``n_steps`` consecutive permitted steps begin.

    A continuous activity with this calendar can never start in those months
    (docs/methods.md 8: a 16 h window with daylight only, in December at 60 N).
    Vectorised: one permitted mask over the year (plus the days a window
    begun late in December may run into), remaining-run lengths by a reverse
    running minimum.
    """
    idx = pd.date_range(
        f"{year}-01-01",
        f"{year + 1}-01-01",
        freq=pd.Timedelta(hours=step_h),
        tz="UTC",
        inclusive="left",
    )
    tail = pd.date_range(
        idx[-1] + pd.Timedelta(hours=step_h),
        periods=n_steps,
        freq=pd.Timedelta(hours=step_h),
        tz="UTC",
    )
    full = pd.DatetimeIndex(idx.append(tail))
    ok = permitted(cal, full, step_h)
    pos = np.arange(ok.size)
    nxt_bad = np.minimum.accumulate(np.where(ok, ok.size, pos)[::-1])[::-1]
    fits = (nxt_bad - pos)[: idx.size] >= n_steps
    months = np.asarray(idx.month)
    return [m for m in range(1, 13) if not fits[months == m].any()]
