"""Hypothesis strategies for the simulation against its reference, and the frame the fast path takes.

Random networks (with calendars, groups and restarts on request), sites and series with gaps;
``frame_of`` turns the reference's columns into the series frame of ``simulate`` (``hourly``: of an
hs list).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from hypothesis import strategies as st
from simulate_reference import _ancestors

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


def hourly(hs: list[float]) -> pd.DataFrame:
    """An hourly series of ``hs`` [m] only, from 2001-03-01 (the simulation's hand cases)."""
    return frame_of({"hs": np.array(hs, dtype=float)}, 1.0)
