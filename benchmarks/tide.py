"""Benchmark: tide prediction and tidal windows over 40 years hourly (issue 28 targets).

Targets: predicting 40 years hourly (350,640 steps) from stored constituents in under 2 s;
tidal windows on that series at the speed of the other window statistics (well under 1 s);
the same prediction by UTide's own ``utide.reconstruct`` runs in the same process (on a sample
of the times: it costs ~0.1 ms per step, scaled to the whole span) and the two must agree to
1e-6 m before the ratio is printed. The constituents are the real CO-OPS 9454460 fit (35
constituents, 32 with SNR >= 2).

Times are CPU time of this process (``time.process_time``): fair on a machine shared with
other jobs; each is the best of 3 runs. Run: ``python benchmarks/tide.py``
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd

from wxops.bundled import data_dir
from wxops.weather.readers import read_file
from wxops.weather.tide import fit_tide, predict_tide, reconstruct_utide, tide_frame
from wxops.weather.tide.windows import tidal_windows


def best(f, n: int = 3) -> tuple[float, object]:
    out, t_best = None, float("inf")
    for _ in range(n):
        t0 = time.process_time()
        out = f()
        t_best = min(t_best, time.process_time() - t0)
    return t_best, out


def main() -> None:
    [r] = read_file(data_dir() / "coops_9454460_hourly_height_2005-09.csv.gz")
    fit = fit_tide(r.frame["water_level"], lat=61.0233)
    times = pd.date_range("2006-01-01", periods=40 * 8766, freq="h", tz="UTC")
    t_pred, h = best(lambda: predict_tide(fit, times))
    pick = np.sort(np.random.default_rng(0).choice(len(times), 4000, replace=False))
    t_ut, ref = best(lambda: reconstruct_utide(fit, times[pick]), 2)
    err = float(np.max(np.abs(np.asarray(h)[pick] - np.asarray(ref))))
    assert err < 1e-6, f"prediction differs from utide.reconstruct by {err:.3g} m"
    t_ut_full = t_ut * len(times) / len(pick)
    frame = tide_frame(fit, times)
    t_win, w = best(lambda: tidal_windows(frame, "water_level >= 2.5", 2.0, tz="America/Anchorage"))
    print(f"constituents: {len(fit.constituents)} fitted, {len(fit.used())} summed (SNR >= 2)")
    print(f"predict 40 years hourly ({len(times):,} steps): {t_pred:.3f} s CPU (target < 2 s)")
    print(
        f"utide.reconstruct: {t_ut:.3f} s for {len(pick):,} steps -> {t_ut_full:.1f} s for 40 years;"
        f" ratio {t_ut_full / t_pred:.0f}x; max difference {err:.2e} m"
    )
    print(f"tidal windows (water_level >= 2.5 for 2 h): {t_win:.3f} s CPU, {len(w):,} windows")


if __name__ == "__main__":
    main()
