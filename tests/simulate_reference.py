"""The plain hour-by-hour reference of the network simulation (METHODS 6) and hypothesis strategies.

Kept apart from the tests that use it: tests/test_simulate_reference.py compares the fast path
with it on random networks and series; tests/test_simulate.py uses it on hand cases.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from helpers import ref_fill
from hypothesis import strategies as st

# ---------------------------------------------------------------- reference


def ref_fill_h(values: list[float], step_h: float, max_gap_h: float) -> list[float]:
    """METHODS 1.3: gaps of k steps with k*dt <= max_gap filled (the plain loop of tests/helpers.py)."""
    return ref_fill(values, math.floor(max_gap_h / step_h + 1e-9))


def ref_workable(rows: dict[str, list[float]], limits: dict[str, float], t: int) -> bool:
    for key, lim in limits.items():
        var, bound = key.rsplit("_", 1)
        x = rows[var][t]
        if math.isnan(x):
            return False
        if bound == "max" and not x < lim:
            return False
        if bound == "min" and not x >= lim:
            return False
    return True


def ref_known(rows: dict[str, list[float]], limits: dict[str, float], t: int) -> bool:
    """Every limited value present at step t (METHODS 6 Gaps)."""
    return all(not math.isnan(rows[key.rsplit("_", 1)[0]][t]) for key in limits)


def reference(spec: dict, columns: dict[str, list[float]], step_h: float,
              starts: list[int], max_gap_h: float | None = 6.0,
              trace: list[dict[str, int | None]] | None = None,
              alpha: float | None = None, gaps: str = "censor",
              reasons: list[str] | None = None) -> list[int | None]:
    """Completion step of each start, or None when censored (hour-by-hour scan).

    ``max_gap_h=None``: the columns are already filled (the benchmark fills once).
    ``trace``: receives, per start, each activity's end step (None past the record).
    ``alpha``: continuous activities decide their start on ``alpha * max`` limits.
    ``gaps``: ``censor`` (METHODS 6: a weather-dependent activity that meets a
    missing step censors the start, reason ``gap``) or ``unworkable``.
    ``reasons``: receives, per start, ``""``, ``"end"`` or ``"gap"``.
    """
    rows = columns if max_gap_h is None else {k: ref_fill_h(v, step_h, max_gap_h)
                                              for k, v in columns.items()}
    n = len(next(iter(rows.values())))
    acts = spec["activity"]
    names = [a["name"] for a in acts]
    out: list[int | None] = []
    for t0 in starts:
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
            limits = a.get("limits", {})
            e: int | None = None
            if not limits:
                e = ready + n_pop if ready + n_pop <= n else None
            elif a.get("mode", "continuous") == "continuous":
                if alpha is not None:
                    limits = {k: (v * alpha if k.endswith("_max") else v) for k, v in limits.items()}
                s = ready
                while s + n_r <= n:
                    if all(ref_workable(rows, limits, u) for u in range(s, s + n_r)):
                        e = s + n_pop
                        break
                    s += 1
                # candidates before the window found, or every step to the end when none
                last = s if e is not None else n
                if gaps == "censor" and any(not ref_known(rows, limits, u) for u in range(ready, last)):
                    gap = True
            else:
                count = 0
                u = ready
                while u < n:
                    if gaps == "censor" and not ref_known(rows, limits, u):
                        gap = True
                    if ref_workable(rows, limits, u):
                        count += 1
                        if count == n_pop:
                            e = u + 1
                            break
                    u += 1
            end[a["name"]] = e
        vals = list(end.values())
        ended = not any(v is None for v in vals)
        out.append(max(vals) if ended and not gap else None)
        if reasons is not None:
            reasons.append("gap" if gap else ("" if ended else "end"))
        if trace is not None:
            trace.append(end)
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


@st.composite
def networks(draw):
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
        if k > 0 and draw(st.booleans()):
            a["after"] = sorted(draw(st.sets(st.sampled_from([f"a{j}" for j in range(k)]),
                                             max_size=3)))
        acts.append(a)
    return {"name": "random", "activity": acts}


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


def frame_of(cols: dict[str, np.ndarray], step_h: float) -> pd.DataFrame:
    n = len(cols["hs"])
    idx = pd.date_range("2001-03-01", periods=n, freq=pd.Timedelta(hours=step_h), tz="UTC",
                        name="time")
    df = pd.DataFrame(cols, index=idx)
    df.attrs["step_h"] = step_h
    return df


# ---------------------------------------------------------------- property tests


