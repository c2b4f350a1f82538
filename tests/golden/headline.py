"""The headline numbers of the bundled data, computed through the Python API.

``python tests/golden/headline.py --regenerate`` rewrites ``headline.json`` beside this file
(review the diff: a changed headline number is a changed answer to a client). The test
``tests/test_golden.py`` recomputes them and compares with the tolerances below.

Tolerances: deterministic statistics (persistence, windows, operability, simulation) must match
to 1e-9 relative; bootstrap confidence bounds and fitted return values (seeded, but sensitive to
the optimiser's platform) to 1e-6 relative.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
GOLDEN = HERE / "headline.json"
TOLERANCE = {"exact": 1e-9, "fitted": 1e-6}


def _num(x: Any) -> float:
    return float(x)


def headline(db: str | Path) -> dict[str, dict[str, Any]]:
    """Each entry: ``{"value": number, "tol": "exact" | "fitted", "what": text}``."""
    import wxops
    from wxops.bundled import examples_dir

    study = wxops.open(db)
    nora, ndbc = study.site("nora10"), study.site("ndbc44007")
    out: dict[str, dict[str, Any]] = {}

    def put(key: str, value: Any, tol: str, what: str) -> None:
        out[key] = {"value": _num(value), "tol": tol, "what": what}

    p = nora.persistence(hs=[2.0], by="all").table.iloc[0]
    put("nora10.persistence.hs2.Nc", p["Nc"], "exact", "number of calms below 2 m (Table 8-2 site)")
    put("nora10.persistence.hs2.tau_c_h", p["tau_c_h"], "exact", "mean calm below 2 m [h]")
    w = nora.windows(hs=[2.0], durations_h=[24], by="month").table.set_index("period")
    for month in ("Jan", "Jul"):
        put(
            f"nora10.windows.hs2.24h.{month}.p_window",
            w.loc[month, "p_window"],
            "exact",
            f"share of {month} steps where a 24 h window below 2 m begins",
        )
        put(
            f"nora10.windows.hs2.24h.{month}.wait_p90_h",
            w.loc[month, "wait_p90_h"],
            "exact",
            f"P90 wait for a 24 h window below 2 m in {month} [h]",
        )
    e = nora.extremes("hs", by="all").table.set_index("return_period_y")
    for t in (10.0, 25.0):
        put(f"nora10.extremes.hs.{int(t)}y", e.loc[t, "value"], "fitted", f"{int(t)}-year Hs [m]")
    ex = examples_dir()
    limits = [ex / f"limit_moonpool_zs{z}.csv" for z in ("050", "075", "100")]
    o = ndbc.operability(limits, by="all").table
    o = o[(o["period"] == "all") & (o["method"] == "series")].set_index("limit")
    for name, row in o.iterrows():
        put(
            f"ndbc44007.operability.{name}",
            row["operability"],
            "exact",
            f"Table 8-2 form: operability of {name} (series)",
        )
    s = nora.simulate(ex / "network_module_lift.toml", by="month").table.set_index("period")
    for month in ("May", "Dec"):
        put(
            f"nora10.simulate.module_lift.{month}.p50_h",
            s.loc[month, "p50_h"],
            "exact",
            f"module lift from a {month} start: P50 duration [h]",
        )
        put(
            f"nora10.simulate.module_lift.{month}.p90_h",
            s.loc[month, "p90_h"],
            "exact",
            f"module lift from a {month} start: P90 duration [h]",
        )
    # docs/methods.md 6 gap rule on the gappy buoy record: starts that meet missing data are censored
    sim = ndbc.simulate(ex / "network_buoy_lift.toml", by="month")
    t = sim.table.set_index("period")
    put(
        "ndbc44007.simulate.buoy_lift.Jan.p90_h",
        t.loc["Jan", "p90_h"],
        "exact",
        "buoy lift from a January start: P90 duration over the starts with data [h]",
    )
    put(
        "ndbc44007.simulate.buoy_lift.n_censored_gap",
        int((sim.raw.reason == "gap").sum()),
        "exact",
        "buoy lift: daily starts censored because they met an unfilled data gap",
    )
    return out


if __name__ == "__main__":
    import tempfile

    sys.path.insert(0, str(HERE.parent))  # tests/, for helpers.py
    from helpers import bundled_store

    if "--regenerate" not in sys.argv[1:]:
        sys.exit("usage: python tests/golden/headline.py --regenerate")
    with tempfile.TemporaryDirectory() as tmp:
        db = bundled_store(Path(tmp) / "golden.duckdb")
        GOLDEN.write_text(json.dumps(headline(db), indent=1, sort_keys=True) + "\n")
    print(f"wrote {GOLDEN}")
