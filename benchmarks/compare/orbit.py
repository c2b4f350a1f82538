"""wxops against NREL's ORBIT (``orbit-nrel``, the ``compare`` extra) on the same weather.

Run: ``python benchmarks/compare/orbit.py`` from the repository root (``pip install -e ".[compare]"``).
The weather is OMAE 2020 benchmark dataset D (coastDat-2, 54.0N 6.575E, 25 years hourly, U10 and
Hs, complete), from ``../shared/data/real/omae2020/`` (or ``$WXOPS_REAL_DATA``).

Part 1 (issue #10): ORBIT's vessel task delays (``marmot.Agent.task``: a suspendable transit of
8 h under Hs <= 3 m, then a non-suspendable 20 h lift under Hs <= 2 m and U10 <= 15 m/s)
against ``wxops.activities.simulate`` on the same two activities (interruptible, continuous),
for every daily start over 25 years: agreement per start, and times in process and as whole
processes (each side in its own ``python`` process, imports and data reading included); and the
ORBIT time per start against the record length (each task scans the remaining record, so the
total grows with the square of the record).

Part 2 (issue #12): a 60-monopile campaign in ORBIT's ``MonopileInstallation`` (one WTIV carrying
4 monopile + transition-piece sets per trip, 60 nm = 111.12 km from port at 10 kn = 18.52 km/h)
and the same campaign as a wxops fleet file: ORBIT's task list (names, durations, limits) is read
from a calm-weather ORBIT run and written as the item network, so both run the same tasks under
the same limits and day rate. Printed for 12 starts (the 1st of each month of 1975): both
durations and costs, and the time ratio. Each difference in semantics is printed with the results.
"""

from __future__ import annotations

import importlib.util
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(os.environ.get("WXOPS_REAL_DATA", ROOT.parents[1] / "shared" / "data" / "real"))
D_FILE = DATA / "omae2020" / "ec-benchmark_dataset_D.txt"
#: ORBIT's limits are inclusive (``le``: x <= max); wxops's ``*_max`` are strict (x < max). On data
#: with 4 decimals, ``x < max + EPS`` is ``x <= max``.
EPS = 1e-6

# ORBIT is imported where it is used (its import alone takes seconds); its task engine is marmot.
SKIP = (
    None
    if importlib.util.find_spec("ORBIT") and importlib.util.find_spec("marmot")
    else ("skipped: ORBIT is not installed; pip install -e '.[compare]' (orbit-nrel)")
)


def read_d() -> pd.DataFrame:
    """Dataset D as an hourly UTC frame with canonical ``hs`` [m] and ``wind_speed`` [m/s]."""
    df = pd.read_csv(D_FILE, sep=";", skipinitialspace=True)
    df.columns = ["time", "wind_speed", "hs"]
    idx = pd.to_datetime(df["time"], format="%Y-%m-%d-%H", utc=True)
    out = pd.DataFrame(
        {"hs": df["hs"].to_numpy(float), "wind_speed": df["wind_speed"].to_numpy(float)},
        index=pd.DatetimeIndex(idx, name="time"),
    )
    out.attrs["step_h"] = 1.0
    return out


def orbit_weather(df: pd.DataFrame) -> np.ndarray:
    w = np.zeros(len(df), dtype=[("windspeed", float), ("waveheight", float)])
    w["windspeed"] = df["wind_speed"].to_numpy()
    w["waveheight"] = df["hs"].to_numpy()
    return w


# ---------------------------------------------------------------- part 1: vessel task delays

TASKS = [
    ("transit", 8, {"waveheight": 3.0}, True),
    ("lift", 20, {"waveheight": 2.0, "windspeed": 15.0}, False),
]
_VAR = {"waveheight": "hs", "windspeed": "wind_speed"}


def orbit_tasks(w: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Duration [h] of ORBIT's task sequence from each start (NaN: the record ends first)."""
    from marmot import Agent, Environment, le
    from marmot._exceptions import StateExhausted, WindowNotFound

    out = np.full(starts.size, np.nan)
    for j, s in enumerate(starts):
        env = Environment("e", state=w[s:])
        a = Agent("vessel")
        env.register(a)

        def proc(a=a):
            for name, dur, lim, susp in TASKS:
                yield a.task(name, dur, {k: le(v) for k, v in lim.items()}, suspendable=susp)

        env.process(proc())
        try:
            env.run()
            out[j] = float(env.now)
        except (WindowNotFound, StateExhausted):  # the record ends first: censored
            out[j] = np.nan
    return out


def wxops_tasks(df: pd.DataFrame, starts: pd.DatetimeIndex) -> np.ndarray:
    from wxops.activities.network import parse_network
    from wxops.activities.simulate import simulate

    acts = [
        {
            "name": name,
            "duration_h": dur,
            "mode": "interruptible" if susp else "continuous",
            "limits": {f"{_VAR[k]}_max": v + EPS for k, v in lim.items()},
        }
        for name, dur, lim, susp in TASKS
    ]
    net = parse_network({"name": "transit and lift", "activity": acts})
    return simulate(df, net, starts=starts, max_gap_h=0).duration_h


def part1(df: pd.DataFrame) -> None:
    from wxops.activities.starts import select_starts

    print(
        "== part 1 (#10): vessel task delays, ORBIT (marmot Agent.task) against wxops simulate =="
    )
    starts = select_starts(df.index, "daily")
    pos = df.index.get_indexer(starts)
    w = orbit_weather(df)
    t = time.perf_counter()
    d_wx = wxops_tasks(df, starts)
    t_wx = time.perf_counter() - t
    t = time.perf_counter()
    d_or = orbit_tasks(w, pos)
    t_or = time.perf_counter() - t
    both = ~np.isnan(d_wx) & ~np.isnan(d_or)
    same = both & (d_wx == d_or)
    cens_same = int((np.isnan(d_wx) & np.isnan(d_or)).sum())
    print(
        f"{len(starts)} daily starts over {len(df) / 8766:.0f} years: identical duration in "
        f"{same.sum()} of {both.sum()} starts both complete ({100 * same.sum() / max(both.sum(), 1):.2f} %); "
        f"censored by both {cens_same}, by one only {int((np.isnan(d_wx) ^ np.isnan(d_or)).sum())}"
    )
    if both.any() and not same[both].all():
        k = np.flatnonzero(both & ~same)[0]
        print(f"  first difference: start {starts[k]}: wxops {d_wx[k]:g} h, ORBIT {d_or[k]:g} h")
    print(f"in process: wxops {t_wx:.3f} s, ORBIT {t_or:.1f} s: wxops {t_or / t_wx:.0f}x faster")
    # Whole processes: each side reads the data and computes in its own interpreter.
    wall = {}
    for side in ("wxops", "orbit"):
        t = time.perf_counter()
        subprocess.run([sys.executable, __file__, "--only", side], check=True, capture_output=True)
        wall[side] = time.perf_counter() - t
    print(
        f"as whole processes: wxops {wall['wxops']:.2f} s, ORBIT {wall['orbit']:.1f} s: wxops "
        f"{wall['orbit'] / wall['wxops']:.0f}x faster"
    )
    # ORBIT's cost per start grows with the record behind it (every task scans what is left).
    sub = pos[:200]
    for years in (5, 10, 25):
        n = int(years * 8766)
        t = time.perf_counter()
        orbit_tasks(w[:n], sub)
        per = (time.perf_counter() - t) / sub.size * 1e3
        print(
            f"  ORBIT on a {years:2d}-year record: {per:.2f} ms per start "
            f"(x {years * 365} daily starts = {per * years * 365 / 1e3:.1f} s)"
        )


def only(side: str) -> None:
    from wxops.activities.starts import select_starts

    df = read_d()
    starts = select_starts(df.index, "daily")
    if side == "wxops":
        wxops_tasks(df, starts)
    else:
        orbit_tasks(orbit_weather(df), df.index.get_indexer(starts))


# ---------------------------------------------------------------- part 2: monopile campaign

DAY_RATE = 180000.0  # EUR (ORBIT: USD) per day, one rate for every state (ORBIT has one)
WTIV = {
    "name": "jack-up",
    "crane_specs": {
        "max_hook_height": 100,
        "max_lift": 1200,
        "max_windspeed": 15,
        "crane_rate": 100,
    },
    # jacking 30 m below at 0.75 m/min and 10 m above at 0.5 m/min: exactly 1 h
    "jacksys_specs": {
        "leg_length": 110,
        "max_depth": 75,
        "max_extension": 85,
        "speed_above_depth": 0.5,
        "speed_below_depth": 0.75,
    },
    "storage_specs": {"max_cargo": 8000, "max_deck_load": 15, "max_deck_space": 4000},
    "transport_specs": {"max_waveheight": 2.5, "max_windspeed": 20, "transit_speed": 18.52},
    "vessel_specs": {"day_rate": DAY_RATE, "mobilization_days": 0, "mobilization_mult": 0},
}
CONFIG = {
    "wtiv": WTIV,
    "site": {"depth": 30, "distance": 111.12},
    "plant": {"num_turbines": 60},
    "turbine": {"hub_height": 100},
    "port": {"num_cranes": 1, "monthly_rate": 0},
    # deck space 900 + 100 m2 per set: 4 sets per trip; 100 m monopile: upend 1 h at 100 m/h
    "monopile": {"length": 100, "diameter": 8, "deck_space": 900, "mass": 900, "unit_cost": 0},
    "transition_piece": {"deck_space": 100, "mass": 300, "unit_cost": 0},
}
KWARGS = {"mono_drive_rate": 15}  # 30 m embedment at 15 m/h: 2 h


def orbit_campaign(w: np.ndarray, start: int, log: list | None = None) -> tuple[float, float]:
    """ORBIT's MonopileInstallation from ``start``: (duration h, WTIV cost); NaN if the record ends."""
    from marmot import Agent
    from marmot._exceptions import StateExhausted, WindowNotFound
    from ORBIT.phases.install import MonopileInstallation

    phase = MonopileInstallation(CONFIG, weather=w[start:], **KWARGS)
    if log is not None:  # record every task ORBIT asks marmot for (name, duration, limits)
        import marmot.agent as ma

        assert ma.Agent is Agent
        real = ma.Agent.task

        def spy(self, name, duration, constraints=None, suspendable=False, **kw):
            constraints = constraints or {}
            log.append(
                (
                    name,
                    float(duration),
                    {k: float(v.val) for k, v in constraints.items() if k in _VAR},
                    bool(suspendable),
                )
            )
            return real(self, name, duration, constraints, suspendable, **kw)

        ma.Agent.task = spy
        try:
            phase.run()
        finally:
            ma.Agent.task = real
    else:
        try:
            phase.run()
        except (WindowNotFound, StateExhausted):  # the record ends first: censored
            return float("nan"), float("nan")
    acts = pd.DataFrame(phase.env.actions)
    return float(phase.total_phase_time), float(acts.loc[acts["agent"] == "jack-up", "cost"].sum())


def fleet_from_orbit(log: list) -> tuple[dict, list, list]:
    """The wxops fleet mapping of ORBIT's first trip: load, per-pile tasks, the same limits."""
    first_transit = next(i for i, t in enumerate(log) if t[0] == "Transit")
    loads = log[:first_transit]
    per_trip = sum(1 for t in loads if t[0] == "Fasten Monopile")
    i = first_transit + 1
    pile: list[tuple] = []
    while log[i][0] != "Position Onsite" or not pile:  # tasks of the first pile
        pile.append(log[i])
        i += 1
    acts = []
    for name, dur, lim, susp in pile:
        if (
            dur < 0.5
        ):  # ORBIT's 0.004 h "Lower Monopile": folded into the task before it (see notes)
            acts[-1]["contingency_h"] = acts[-1].get("contingency_h", 0) + math.ceil(dur)
            continue
        a = {
            "name": f"{name} {len(acts)}" if any(x["name"] == name for x in acts) else name,
            "duration_h": dur,
            "limits": {f"{_VAR[k]}_max": v + EPS for k, v in lim.items()},
        }
        if susp:
            a["mode"] = "interruptible"
        acts.append(a)
    tr = next(t for t in log if t[0] == "Transit")
    load_h = sum(t[1] for t in loads)  # every trip carries per_trip sets (60 = 15 x 4)
    rates = {s: DAY_RATE for s in ("working", "waiting", "transit", "port")}
    return (
        {
            "name": "ORBIT monopile campaign in wxops",
            "currency": "USD",
            "port": {"distance_nm": 111.12 / 1.852},
            "vessel": [
                {
                    "name": "jack-up",
                    "speed_kn": 18.52 / 1.852,
                    "capacity": per_trip,
                    "transit_limits": {f"{_VAR[k]}_max": v + EPS for k, v in tr[2].items()},
                    "rates": rates,
                }
            ],
            "items": {
                "count": 60,
                "load": {
                    "duration_h": load_h,
                    "mode": "interruptible",
                    "limits": {f"{_VAR[k]}_max": v + EPS for k, v in loads[0][2].items()},
                },
                "activity": acts,
            },
        },
        loads,
        pile,
    )


DIFFERENCES = """differences in semantics (each one changes the numbers above):
  * port loading: ORBIT fastens each monopile (12 h) and transition piece (8 h) as its own
    non-suspendable task, each needing a window under the vessel's TRANSIT limits at the site's
    weather; wxops has one load activity per trip: here interruptible, under the same limits, of
    the trip's total (4 sets: 80 h). ORBIT needs 8 windows of 12 or 8 h, wxops 80 workable hours:
    equal without weather; in weather wxops may use hours ORBIT cannot (a 7 h calm between storms).
  * every other ORBIT task is non-suspendable with a window of ceil(duration) h (wxops: continuous,
    T_C = 0); the transit is suspendable (wxops: interruptible). Same rule.
  * ORBIT's limits are inclusive (x <= max), wxops's strict (x < max): wxops is given max + 1e-6.
  * ORBIT runs on fractional hours and checks the weather from ceil(now); wxops counts whole steps.
    All durations are set to whole hours (jacking speeds, crane rate, drive rate) except ORBIT's
    "Lower Monopile" (0.004 h = (depth + 10 m) / rate^2), which wxops folds into the upend task as
    1 h of contingency (the same two workable hours, 0.24 h shorter over 60 piles).
  * ORBIT has one day rate for every state; wxops is given the same rate for all four states and no
    mobilisation, so the costs compare directly (ORBIT's cost: the WTIV's action costs, port excluded).
  * ORBIT's campaign ends when the last monopile is installed, with the WTIV at site; a wxops
    vessel is released when it is back in port (docs/methods.md 9): wxops adds the last transit back
    (6 h without weather, more when it waits).
  * a start ORBIT cannot finish inside the record raises (censored here); wxops censors it (end).
"""


def part2(df: pd.DataFrame) -> None:
    from wxops.activities.fleet.io import parse_fleet
    from wxops.activities.fleet.simulate import nominal, simulate_fleet

    print(
        "\n== part 2 (#12): a 60-monopile campaign, ORBIT MonopileInstallation against wxops fleet =="
    )
    w = orbit_weather(df)
    calm = w.copy()
    calm["waveheight"] = 0.5
    calm["windspeed"] = 5.0
    log: list = []
    d_calm, c_calm = orbit_campaign(calm[: 24 * 400], 0, log)
    spec, _, pile = fleet_from_orbit(log)
    fleet = parse_fleet(spec)
    nom = nominal(fleet)
    print("ORBIT's tasks per pile: " + ", ".join(f"{n} {d:g} h" for n, d, _, _ in pile))
    print(
        f"without weather: ORBIT {d_calm:.2f} h, {c_calm:,.0f} USD; wxops {nom['duration_h']:g} h, "
        f"{nom['cost']:,.0f} USD"
    )
    starts = pd.DatetimeIndex([pd.Timestamp(1975, m, 1, tz="UTC") for m in range(1, 13)])
    pos = df.index.get_indexer(starts)
    t = time.perf_counter()
    res = simulate_fleet(df, fleet, starts=starts, max_gap_h=0)
    t_wx = time.perf_counter() - t
    t = time.perf_counter()
    orb = [orbit_campaign(w, int(p)) for p in pos]
    t_or = time.perf_counter() - t
    rows = pd.DataFrame(
        {
            "start": starts.strftime("%Y-%m-%d"),
            "orbit_h": [o[0] for o in orb],
            "wxops_h": res.duration_h,
            "orbit_cost": [o[1] for o in orb],
            "wxops_cost": res.cost,
        }
    )
    rows["d_h"] = rows["wxops_h"] - rows["orbit_h"]
    rows["d_cost_pct"] = 100 * (rows["wxops_cost"] / rows["orbit_cost"] - 1)
    print(rows.to_string(index=False, float_format=lambda x: f"{x:,.1f}"))
    print(
        f"mean |difference|: {rows['d_h'].abs().mean():.1f} h ({100 * (rows['d_h'].abs() / rows['orbit_h']).mean():.2f} %)"
    )
    print(
        f"times for these 12 starts: wxops {t_wx:.2f} s, ORBIT {t_or:.1f} s: wxops {t_or / t_wx:.0f}x faster"
    )
    t = time.perf_counter()
    from wxops.activities.starts import select_starts

    alls = select_starts(df.index, "daily")
    simulate_fleet(df, fleet, starts=alls, max_gap_h=0)
    t_all = time.perf_counter() - t
    print(
        f"wxops for all {len(alls)} daily starts: {t_all:.2f} s (ORBIT at its rate: "
        f"{t_or / 12 * len(alls) / 3600:.1f} h)"
    )
    print(DIFFERENCES)


def main() -> None:
    if SKIP:
        print(SKIP)
        return
    if not D_FILE.is_file():
        print(f"skipped: dataset D not found at {D_FILE} (set WXOPS_REAL_DATA)")
        return
    if len(sys.argv) == 3 and sys.argv[1] == "--only":
        only(sys.argv[2])
        return
    df = read_d()
    if "--part2" not in sys.argv:
        part1(df)
    if "--part1" not in sys.argv:
        part2(df)


if __name__ == "__main__":
    main()
