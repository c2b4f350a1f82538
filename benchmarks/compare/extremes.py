"""Benchmark: wxops' extreme-value fits and contours against the peers, in one run (issue 25).

For each method, on dataset D (coastDat-2, 25 years hourly, no gaps; the OMAE benchmark's D in
the shared real-data folder) and on a gappy measured buoy (NDBC 44007, the bundled A + Ar, 21.75
years hourly with 8 % of the steps missing): the CPU time of wxops and of each peer on the same
sample (best of ``REPEAT``, interleaved), the ratio ``peer time / wxops time`` against the
fastest peer, and the log-likelihood each fit reaches on the same sample (wxops' sample:
declustered peaks, complete-year maxima, all sea states).

- POT/GPD return levels without intervals (``fit_extremes(method="pot", n_boot=0)``, the
  user's default year derived from the seasons, and ``annual="fit"``) against pyextremes
  (``EVA.get_extremes("POT", threshold=u, r="48h")``, ``fit_model("MLE", "genpareto")``,
  ``get_return_value``) and metocean-stats (``return_levels_pot(dist="GP")``), at wxops' year
  threshold (the 0.99 quantile).
- GEV of annual maxima without intervals (``method="gev"``) against pyextremes
  (``get_extremes("BM")``, MLE) and metocean-stats (``return_levels_annual_max``).
- Weibull-3P of all sea states (``method="weibull3"``) against metocean-stats
  (``return_levels_idm``, method of moments), virocon (``WeibullDistribution.fit``, MLE =
  ``scipy.stats.weibull_min.fit``) and scipy.
- IFORM contours, fit and three return periods (1, 10, 100 years) against virocon's DNV model
  (``get_DNVGL_Hs_Tz``, its default method-of-moments Hs fit): on NDBC 44007 and NORA10 (D has
  no wave period); the contours' checks against the extremes (``contour_checks``) timed apart.

"ll" is the log-likelihood on wxops' sample (higher is better; the peers' parameters evaluated on
it), beside the oracle's (scipy's own MLE on that sample: ``genpareto.fit(floc=0)``,
``genextreme.fit``, ``weibull_min.fit``); the run asserts wxops' ll >= the oracle's and every
peer's. The goal (issue 25) is ratio >= 3 at ll >= the fastest peer's. Shared machines: read the
ratios, not the times. Run: ``python benchmarks/compare/extremes.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import os
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from wxops.bundled import data_dir
from wxops.weather.extremes.analysis import fit_extremes
from wxops.weather.extremes.periods import block_maxima
from wxops.weather.extremes.weibull3 import fit_weibull3
from wxops.weather.longterm import contour_checks, fit_joint_model, iform_contour
from wxops.weather.readers import read_file
from wxops.weather.seasons import Period

RPS = [1.0, 10.0, 50.0, 100.0]
REPEAT = 3


def real_dir() -> Path:
    if os.environ.get("WXOPS_REAL_DATA"):
        return Path(os.environ["WXOPS_REAL_DATA"])
    here = Path(__file__).resolve().parents[2]
    for p in (here.parent / "shared/data/real", here.parents[1] / "shared/data/real"):
        if p.is_dir():
            return p
    return Path("/work/shared/data/real")


def hourly(f: pd.DataFrame) -> pd.DataFrame:
    f = f[~f.index.duplicated()]
    f = f.reindex(pd.date_range(f.index[0], f.index[-1], freq="1h", name="time"))
    f.attrs["step_h"] = 1.0
    return f


def load() -> dict[str, pd.DataFrame]:
    d = read_file(real_dir() / "omae2020" / "ec-benchmark_dataset_D.txt")[0].frame
    b = pd.concat(
        [read_file(data_dir() / n)[0].frame for n in ("ndbc44007_A.txt.gz", "ndbc44007_Ar.txt.gz")]
    )
    n = read_file(data_dir() / "nora10_NORA_test.txt.gz")[0].frame
    n.attrs["step_h"] = 3.0
    return {"D": hourly(d), "NDBC 44007": hourly(b), "NORA10": n}


def naive(s: pd.Series) -> pd.Series:
    """The series on a time axis without a zone (metocean-stats' indexing needs it)."""
    s = s.copy()
    s.index = s.index.tz_localize(None)
    return s


def timed(fns: dict[str, object], repeat: int) -> dict[str, tuple[float, object]]:
    """CPU time (best of ``repeat``, the callables interleaved) and the last result of each."""
    best = {k: np.inf for k in fns}
    out: dict[str, object] = {}
    for _ in range(repeat):
        for k, f in fns.items():
            t0 = time.process_time()
            out[k] = f()  # type: ignore[operator]
            best[k] = min(best[k], time.process_time() - t0)
    return {k: (best[k], out[k]) for k in fns}


def report(
    title: str,
    res: dict[str, tuple[float, object]],
    ll: dict[str, float],
    oracle: float,
    other_model: tuple[str, ...] = (),
) -> None:
    """Print the times, log-likelihoods and ratios; assert wxops' fit reaches the oracle's
    likelihood (scipy's own MLE on wxops' sample) and every peer's that fits the same model
    (``other_model``: peers with another one, e.g. a GPD with a free location)."""
    ours = [k for k in res if k.startswith("wxops")]
    peers = [k for k in res if not k.startswith("wxops")]
    fastest = min(peers, key=lambda k: res[k][0])
    print(f"\n{title}")
    for k in res:
        lk = ll.get(k, np.nan)
        print(f"  {k:34s} {res[k][0] * 1000:9.1f} ms   ll {lk:14.3f}")
    print(f"  {'oracle: scipy MLE on the sample':34s} {'':12s}   ll {oracle:14.3f}")
    for k in ours:
        mine = ll[k]
        # the assertion of issue 25: wxops' optimum at least the oracle's and every peer's
        assert mine >= oracle - 1e-9 * abs(mine), (title, k, mine, oracle)
        for p in set(peers) - set(other_model):
            assert mine >= ll.get(p, -np.inf) - 1e-9 * abs(mine), (title, k, p)
    for k in ours:
        r = res[fastest][0] / res[k][0]
        mine = ll.get(k, np.nan)
        ok = mine >= ll.get(fastest, np.nan) - 1e-6 * abs(mine)
        print(
            f"  -> {k}: {r:5.2f}x the fastest peer ({fastest}); ll "
            f"{'>=' if ok else '<'} the peer's; goal 3x: {'met' if r >= 3 and ok else 'NOT met'}"
        )
        # the fastest peer that reaches wxops' likelihood (the same fit, not a cruder one)
        same = [p for p in peers if ll.get(p, -np.inf) >= mine - 1e-6 * abs(mine)]
        if same and min(same, key=lambda p: res[p][0]) != fastest:
            f2 = min(same, key=lambda p: res[p][0])
            print(f"     {res[f2][0] / res[k][0]:5.2f}x the fastest peer at wxops' ll ({f2})")


def gpd_ll(exc: np.ndarray, xi: float, sigma: float) -> float:
    return float(stats.genpareto.logpdf(exc, xi, scale=sigma).sum())


def bench_pot(name: str, df: pd.DataFrame, repeat: int) -> None:
    from metocean_stats.stats.extreme import return_levels_pot
    from pyextremes import EVA

    s = naive(df["hs"].dropna())
    wx = fit_extremes(df, "hs", method="pot", annual="fit", n_boot=0, return_periods=RPS)
    fy = wx.fits["all"]
    u = float(fy.params["threshold"])
    exc = fy.sample - u

    def pyx():
        m = EVA(s)
        m.get_extremes("POT", threshold=u, r="48h")
        m.fit_model("MLE", distribution="genpareto")
        return m, m.get_return_value(return_period=RPS, alpha=None)

    fns = {
        "wxops (default: year from seasons)": lambda: fit_extremes(
            df, "hs", method="pot", n_boot=0, return_periods=RPS
        ),
        "wxops --annual fit": lambda: fit_extremes(
            df, "hs", method="pot", annual="fit", n_boot=0, return_periods=RPS
        ),
        "pyextremes POT": pyx,
        "metocean-stats POT GP": lambda: return_levels_pot(
            s.to_frame(), "hs", dist="GP", periods=RPS, threshold=u
        ),
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = timed(fns, repeat)
    m = res["pyextremes POT"][1][0]  # type: ignore[index]
    px = m.model.fit_parameters
    # metocean-stats fits a 3-parameter GPD (free location): its own peaks, rescored on ours
    ms_peaks = np.sort(m.extremes.to_numpy())
    c, loc, sc = stats.genpareto.fit(ms_peaks - u)
    ll = {
        "wxops --annual fit": gpd_ll(exc, fy.params["shape"], fy.params["scale"]),
        "pyextremes POT": gpd_ll(exc, px["c"], px["scale"]),
        "metocean-stats POT GP": float(stats.genpareto.logpdf(exc, c, loc, sc).sum()),
    }
    ll["wxops (default: year from seasons)"] = ll["wxops --annual fit"]  # the year's fit
    oc, _, osc = stats.genpareto.fit(exc, floc=0)
    same = np.array_equal(np.sort(fy.sample), ms_peaks)
    report(
        f"{name}: POT/GPD return levels without intervals (u = {u:.3f} m, {exc.size} peaks; "
        f"pyextremes' peaks {'the same' if same else 'differ'}; ll of the year's GPD)",
        res,
        ll,
        gpd_ll(exc, oc, osc),
        other_model=("metocean-stats POT GP",),  # a 3-parameter GPD (free location)
    )


def bench_gev(name: str, df: pd.DataFrame, repeat: int) -> None:
    from metocean_stats.stats.extreme import return_levels_annual_max
    from pyextremes import EVA

    s = naive(df["hs"].dropna())
    x = df["hs"].to_numpy(float)
    mx, _, left = block_maxima(x, ~np.isnan(x), df.index, 1.0, Period("all"))

    def pyx():
        m = EVA(s)
        m.get_extremes("BM", block_size="365.2425D", errors="ignore")
        m.fit_model("MLE", distribution="genextreme")
        return m, m.get_return_value(return_period=RPS[1:], alpha=None)

    fns = {
        "wxops (default: year from seasons)": lambda: fit_extremes(
            df, "hs", method="gev", n_boot=0, return_periods=RPS
        ),
        "wxops --annual fit": lambda: fit_extremes(
            df, "hs", method="gev", annual="fit", n_boot=0, return_periods=RPS
        ),
        "pyextremes BM": pyx,
        "metocean-stats AM GEV": lambda: return_levels_annual_max(
            s.to_frame(), "hs", dist="GEV", periods=RPS[1:]
        ),
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = timed(fns, repeat)
    fy = res["wxops --annual fit"][1].fits["all"]  # type: ignore[union-attr]
    pm = res["pyextremes BM"][1][0].model.fit_parameters  # type: ignore[index]
    c_ms, l_ms, s_ms = stats.genextreme.fit(s.groupby(s.index.year).max().to_numpy())

    def gl(c, loc, sc):
        return float(stats.genextreme.logpdf(mx, c, loc, sc).sum())

    p = fy.params
    ll = {
        "wxops --annual fit": gl(-p["shape"], p["location"], p["scale"]),
        "pyextremes BM": gl(pm["c"], pm["loc"], pm["scale"]),
        "metocean-stats AM GEV": gl(c_ms, l_ms, s_ms),
    }
    ll["wxops (default: year from seasons)"] = ll["wxops --annual fit"]
    report(
        f"{name}: GEV of annual maxima without intervals ({mx.size} complete years, {left} left "
        "out; the peers take every calendar year: ll on wxops' maxima)",
        res,
        ll,
        gl(*stats.genextreme.fit(mx)),
    )


def bench_weibull3(name: str, df: pd.DataFrame, repeat: int) -> None:
    from metocean_stats.stats.extreme import return_levels_idm
    from virocon import WeibullDistribution

    s = naive(df["hs"].dropna())
    x = s.to_numpy()
    x = x[x > 0]

    def vir():
        w = WeibullDistribution()
        w.fit(x)
        return w.beta, w.gamma, w.alpha

    fns = {
        "wxops (default: year from seasons)": lambda: fit_extremes(
            df, "hs", method="weibull3", n_boot=0, return_periods=RPS
        ),
        "wxops --annual fit": lambda: fit_extremes(
            df, "hs", method="weibull3", annual="fit", n_boot=0, return_periods=RPS
        ),
        "wxops fit_weibull3": lambda: fit_weibull3(x),
        "metocean-stats idm (moments)": lambda: return_levels_idm(s.to_frame(), "hs", periods=RPS),
        "virocon Weibull MLE": vir,
        "scipy weibull_min.fit": lambda: stats.weibull_min.fit(x),
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = timed(fns, repeat)
        from metocean_stats.stats.aux_funcs import Weibull_method_of_moment

        mom = Weibull_method_of_moment(s)

    def wl(b, g, a):
        return float(stats.weibull_min.logpdf(x, b, g, a).sum())

    ours = res["wxops fit_weibull3"][1]
    ll = {
        "wxops fit_weibull3": wl(*ours),  # type: ignore[misc]
        "metocean-stats idm (moments)": wl(*mom),
        "virocon Weibull MLE": wl(*res["virocon Weibull MLE"][1]),  # type: ignore[misc]
        "scipy weibull_min.fit": wl(*res["scipy weibull_min.fit"][1]),  # type: ignore[misc]
    }
    ll["wxops --annual fit"] = ll["wxops fit_weibull3"]
    ll["wxops (default: year from seasons)"] = ll["wxops fit_weibull3"]
    report(
        f"{name}: Weibull-3P of all {x.size} sea states (ll of the year's fit)",
        res,
        ll,
        ll["scipy weibull_min.fit"],
    )


def bench_contours(name: str, df: pd.DataFrame, repeat: int) -> None:
    import virocon

    p = "tz" if "tz" in df.columns else "tp"
    d = float(df.attrs["step_h"])
    data = df[["hs", p]].dropna()
    arr = data.to_numpy()

    def vir():
        dd, fd, _ = virocon.get_DNVGL_Hs_Tz()
        ghm = virocon.GlobalHierarchicalModel(dd)
        ghm.fit(arr, fd)
        return ghm, [
            virocon.IFORMContour(ghm, virocon.calculate_alpha(d, T)).coordinates
            for T in (1, 10, 100)
        ]

    def ours():
        m = fit_joint_model(df, period=p)
        return m, [iform_contour(m, T, sea_state_h=d) for T in (1, 10, 100)]

    fns = {"wxops contours": ours, "virocon DNV model": vir}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = timed(fns, repeat)
        m = res["wxops contours"][1][0]  # type: ignore[index]
        t0 = time.process_time()
        contour_checks(df, m, [1, 10, 100], sea_state_h=d)
        t_chk = time.process_time() - t0
    h = arr[:, 0]
    vh = res["virocon DNV model"][1][0].distributions[0]  # type: ignore[index]
    ll = {
        "wxops contours": float(
            stats.weibull_min.logpdf(h, m.hs_shape, m.hs_location, m.hs_scale).sum()
        ),
        "virocon DNV model": float(stats.weibull_min.logpdf(h, vh.beta, vh.gamma, vh.alpha).sum()),
    }
    report(
        f"{name}: IFORM contours, fit + 3 return periods ({len(data)} sea states, Hs-{p}; ll of "
        f"the Hs marginal; the checks against the extremes take {t_chk * 1000:.0f} ms more)",
        res,
        ll,
        float(stats.weibull_min.logpdf(h, *stats.weibull_min.fit(h)).sum()),
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=REPEAT)
    a = ap.parse_args()
    warnings.simplefilter("ignore")
    data = load()
    for name in ("D", "NDBC 44007"):
        df = data[name]
        yrs = df["hs"].notna().sum() / 8766
        print(f"\n=== {name}: {len(df)} hourly steps, {yrs:.2f} years of Hs ===")
        bench_pot(name, df, a.repeat)
        bench_gev(name, df, a.repeat)
        bench_weibull3(name, df, a.repeat)
    for name in ("NDBC 44007", "NORA10"):
        bench_contours(name, data[name], a.repeat)


if __name__ == "__main__":
    main()
