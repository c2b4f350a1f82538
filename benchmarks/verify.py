"""Decision verification benchmark (issue 13): the vectorised replay against a plain loop over issues.

An archive of 20 years of daily issues (7,300) x 20 members x 49 hourly leads (7.2 million
forecast values) built from the real NDBC 44007 Hs series (bundled) with the seeded AR(1)
lead-time error model of tests/forecast_samples.py. ``wxops.activities.verify.verify`` replays
every issue (alpha rule on the ensemble mean, p_exceed over members, truth windows) and sweeps
21 p_accept values. Reference: the go/no-go itself (``decide``) called once per issue in a
plain loop, timed on a slice of issues and scaled. Goal: the whole replay < 10 s, the same
decisions as the loop on the slice.

Run: ``python benchmarks/verify.py``
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from forecast_samples import ar1_archive

from wxops.activities.gonogo.decision import GO, decide
from wxops.activities.gonogo.operation import parse_operation
from wxops.activities.verify import verify
from wxops.weather.readers import read_file

LEADS = np.arange(49)


def main() -> None:
    [r] = read_file(ROOT / "data" / "ndbc44007_A.txt.gz")
    [r2] = read_file(ROOT / "data" / "ndbc44007_Ar.txt.gz")
    hs = pd.concat([r.frame["hs"], r2.frame["hs"]]).asfreq("1h")
    issues = pd.date_range("1996-01-02", periods=7300, freq="1D", tz="UTC")
    m = 20
    vals = ar1_archive(hs, issues, horizon_h=48, n_members=m, phi=0.9, sigma=0.12, seed=1)
    n_i, n_m, n_l = vals.shape
    issued = np.repeat(issues.as_unit("ns").asi8, n_m * n_l)
    arch = pd.DataFrame(
        {
            "issued": pd.to_datetime(issued, utc=True),
            "member": np.tile(np.repeat(np.arange(n_m), n_l), n_i),
            "time": pd.to_datetime(
                issued + np.tile(LEADS, n_i * n_m) * 3_600_000_000_000, utc=True
            ),
            "hs": vals.ravel(),
        }
    )
    truth = hs.to_frame("hs")
    op = parse_operation(
        {
            "name": "lift",
            "t_pop_h": 12,
            "t_c_h": 6,
            "start_at": "06:00",
            "p_accept": 0.1,
            "limits": {"hs": {"op_lim": 2.5, "alpha": "os-h101-4-1"}},
        }
    )
    t0 = time.perf_counter()
    v = verify(op, arch, truth)
    t_vec = time.perf_counter() - t0
    n_ref = 150
    t0 = time.perf_counter()
    same = 0
    for i in range(n_ref):
        t = issues[i]
        frames = []
        for k in range(m):
            f = pd.DataFrame({"hs": vals[i, k]}, index=t + pd.to_timedelta(LEADS, unit="h"))
            f.attrs["issued"] = t
            frames.append(f)
        d = decide(op, members=frames, now=t)
        same += (d.decision == GO) == bool(v.issues["go"].iloc[i])
    t_loop = (time.perf_counter() - t0) * len(issues) / n_ref
    print(
        f"archive: {len(issues)} issues x {m} members x {LEADS.size} leads = {len(arch):,} values"
    )
    print(f"verify (vectorised, incl. a 21-point p_accept curve): {t_vec:.2f} s")
    print(f"plain loop over issues (decide per issue), scaled from {n_ref}: {t_loop:.1f} s")
    print(f"ratio loop / vectorised: {t_loop / t_vec:.0f}x; same decision on {same}/{n_ref} issues")
    print(
        f"result: {v.n_issues} issues with truth, {v.n_no_truth} without; GO {v.go_safe} safe / "
        f"{v.go_exceed} exceeded; NO-GO {v.nogo_safe} safe / {v.nogo_exceed} exceeded"
    )
    print("goal < 10 s:", "met" if t_vec < 10 else "NOT met")


if __name__ == "__main__":
    main()
