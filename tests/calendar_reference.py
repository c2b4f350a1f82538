"""The calendar of the hour-by-hour reference, step by step (docs/methods.md 7).

Whether a step ``[t0, t1)`` lies in daylight (astral's sunrise and sunset), inside an activity's
working hours in its time zone, and outside its closed days: each decided on its own from the
wall clock, not from the library's masks. Used by tests/simulate_reference.py.
"""

from __future__ import annotations

import datetime as dt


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
    except ValueError as exc:
        # "Unable to find a sunset time on the date specified": the event lies just across
        # 00:00 UTC (a winter sunset near lon -103 at 00:00:40 UTC), on the neighbouring UTC
        # date; the sun does rise and set, and the local solar dates above decided. Only
        # astral's polar errors ("Sun is always ...", "Sun never reaches ...") are a day
        # without a rise or set (docs/methods.md 8; issue 22: hypothesis found the reference
        # permitting whole nights there, the kernel did not).
        if str(exc).startswith("Unable to find"):
            return False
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
