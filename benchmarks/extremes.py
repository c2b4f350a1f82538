"""Benchmark: the long-term statistics on the bundled NORA10 series (22 years, 3-hourly).

Figures: ``extremes`` per method (year + 4 seasons, 200 bootstrap resamples), the
joint model and three contours, the planner tables; and the two vectorised
kernels against the plain reference each replaces, in the same process:

- GEV bootstrap: 200 resamples of 22 annual maxima fitted at once (vectorised
  Levenberg-Marquardt) against a loop of ``scipy.stats.genextreme.fit``;
  the return values are compared before the times are (the few that differ are
  degenerate resamples of 9-11 distinct maxima, where the MLE is irregular:
  xi < -1 or a scale going to 0, for scipy and for us).
- Weibull-3P bootstrap: 200 year-resamples fitted at once (weighted profile
  likelihood) against a loop of ``scipy.stats.weibull_min.fit`` on 20 resamples
  (scaled to 200).

CPU time of this process (``time.process_time``), best of 2.
Run: ``python benchmarks/extremes.py``
"""

from __future__ import annotations

import time
import warnings

import numpy as np
import pandas as pd
from scipy import stats

from wxops.bundled import data_dir
from wxops.weather.climate_tables import hours_below, window_start_probability
from wxops.weather.extremes.analysis import fit_extremes
from wxops.weather.extremes.gev import _gev_fit_rows, fit_gev
from wxops.weather.extremes.weibull3 import fit_weibull3
from wxops.weather.longterm import fit_joint_model, iform_contour
from wxops.weather.readers import read_file


def best(f, n=2):
    t = []
    out = None
    for _ in range(n):
        t0 = time.process_time()
        out = f()
        t.append(time.process_time() - t0)
    return min(t), out


def main() -> None:
    warnings.simplefilter("ignore")
    df = read_file(data_dir() / "nora10_NORA_test.txt.gz")[0].frame
    df.attrs["step_h"] = 3.0
    print(f"NORA10: {len(df)} steps, {df.index[0]:%Y} to {df.index[-1]:%Y}")
    for m in ("pot", "gev", "weibull3"):
        t, _ = best(lambda m=m: fit_extremes(df, by="season", method=m, n_boot=200))
        print(f"extremes --method {m:8s} --by season, 200 resamples: {t:6.2f} s")
    t, model = best(lambda: fit_joint_model(df, period="tp"))
    t2, _ = best(lambda: [iform_contour(model, T) for T in (1, 10, 100)])
    print(f"joint model fit: {t:.3f} s; 3 contours: {t2:.4f} s")
    t, _ = best(lambda: hours_below(df, "hs", np.arange(0.5, 10.5, 0.5), by="month"))
    print(f"hours below 20 thresholds per year and month: {t:.3f} s")
    t, _ = best(lambda: window_start_probability(df, "hs < 2", 24, by="day"))
    print(f"window-start probability per day: {t:.3f} s")

    am = df["hs"].groupby(df.index.year).max().to_numpy()
    rng = np.random.default_rng(0)
    R = rng.choice(am, size=(200, am.size))
    xi, mu, sig = fit_gev(am)
    tv, vec = best(lambda: _gev_fit_rows(R, (mu, np.log(sig), xi)))

    def loop():
        return np.array([stats.genextreme.fit(r) for r in R])

    tl, ref = best(loop, 1)
    q = np.exp(-1 / 100)
    a = stats.genextreme.ppf(q, -vec[:, 0], vec[:, 1], vec[:, 2])
    b = stats.genextreme.ppf(q, ref[:, 0], ref[:, 1], ref[:, 2])
    nll = lambda c, l, s_, r: -stats.genextreme.logpdf(r, c, l, s_).sum()
    ours = np.array([nll(-vec[i, 0], vec[i, 1], vec[i, 2], R[i]) for i in range(len(R))])
    theirs = np.array([nll(*ref[i], R[i]) for i in range(len(R))])
    close = np.abs(a - b) < 0.01
    print(
        f"GEV bootstrap, 200 resamples: vectorised {tv:.3f} s, scipy loop {tl:.2f} s, "
        f"ratio {tl / tv:.0f}x; 100-year values within 1 cm in {close.mean():.0%} of the "
        f"resamples (median difference {np.nanmedian(np.abs(a - b)):.1e} m); likelihood at "
        f"least scipy's (-1e-6) in {(ours <= theirs + 1e-6).mean():.0%}"
    )

    from wxops.weather.extremes.weibull3 import _w3_boot

    v = df["hs"].to_numpy()
    years = df.index.year.to_numpy()
    tv, _ = best(lambda: _w3_boot(v, years, 200, np.random.default_rng(1)))
    yk = np.unique(years)

    def loop_w3():
        out = []
        r = np.random.default_rng(1)
        for _ in range(20):
            pick = r.choice(yk, size=yk.size)
            x = np.concatenate([v[years == y] for y in pick])
            out.append(stats.weibull_min.fit(x))
        return out

    tl, _ = best(loop_w3, 1)
    print(
        f"Weibull-3P bootstrap, 200 year-resamples: vectorised {tv:.2f} s, scipy loop "
        f"{tl * 10:.1f} s (20 timed, x10), ratio {tl * 10 / tv:.0f}x"
    )
    _ = fit_weibull3, pd


if __name__ == "__main__":
    main()
