"""Populations named by the user from an event list (docs/methods.md 10): the steps of each
population against a plain loop, each population fitted apart (scipy's GPD on its peaks), the
year as the root of the summed rates and never below a population, and the second-population
advice naming what the user has not yet done."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from scipy import stats

from wxops.weather.errors import DataError, InputError
from wxops.weather.extremes.analysis import fit_extremes
from wxops.weather.extremes.gpd import decluster_peaks
from wxops.weather.extremes.populations import OTHER, population_masks, read_event_list

pytestmark = pytest.mark.filterwarnings("ignore::wxops.weather.errors.WxopsWarning")


def cyclone_record(years: int = 25, seed: int = 11, strong: bool = False):
    """Winter storms (seasonal AR) and about one late-summer cyclone a year far above them;
    returns the series (3-hourly) and the cyclones' centre times."""
    step_h = 3.0
    n = int(years * 8766 / step_h)
    idx = pd.date_range("1990-01-01", periods=n, freq="3h", tz="UTC", name="time")
    rng = np.random.default_rng(seed)
    doy = idx.day_of_year.to_numpy()
    z = np.convolve(rng.normal(0, 1, n), np.ones(10) / np.sqrt(10), mode="same")
    hs = np.exp(0.4 + 0.45 * np.cos(2 * np.pi * (doy - 15) / 365.25) + 0.45 * z)
    aso = np.flatnonzero(np.isin(idx.month, [8, 9, 10]))
    centres = np.sort(rng.choice(aso, 2 * years, False))
    centres = centres[np.concatenate(([True], np.diff(centres) > 40))]  # apart: one each
    w = np.arange(-8, 9)
    for c in centres:  # cyclone peaks with an exponential tail: a regular GPD fit
        amp = rng.uniform(9, 14) if strong else 3.0 + rng.exponential(4.0)
        hs[np.clip(c + w, 0, n - 1)] += amp * np.exp(-0.5 * (w / 3.0) ** 2)
    df = pd.DataFrame({"hs": hs}, index=idx)
    df.attrs["step_h"] = step_h
    df.attrs["units"] = {"hs": "m"}
    return df, idx[centres]


def event_csv(path, centres, half_h: float = 36.0) -> None:
    lines = ["start,end,type,name"]
    for k, c in enumerate(centres):
        a, b = c - pd.Timedelta(hours=half_h), c + pd.Timedelta(hours=half_h)
        lines.append(f"{a:%Y-%m-%d %H:%M},{b:%Y-%m-%d %H:%M},tropical,storm {k}")
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture(scope="module")
def record(tmp_path_factory):
    df, centres = cyclone_record()
    f = tmp_path_factory.mktemp("pop") / "storms.csv"
    event_csv(f, centres)
    return df, f


def test_population_masks_against_a_plain_loop(record):
    df, f = record
    ev = read_event_list(f)
    assert list(ev.columns[:3]) == ["start", "end", "type"] and len(ev) > 40
    m = population_masks(df.index, ev)
    assert list(m) == ["tropical", OTHER]
    want = np.zeros(len(df), bool)
    for t_i, t in enumerate(df.index[::97]):  # a sample of steps, every event looked at
        inside = any(s <= t <= e for s, e in zip(ev["start"], ev["end"]))
        want[t_i * 97] = inside
        assert m["tropical"][t_i * 97] == inside
    assert (m["tropical"] ^ m[OTHER]).all()  # every step in exactly one population


def test_populations_fitted_apart_and_combined(record):
    df, f = record
    rps = [10.0, 50.0, 100.0]
    r = fit_extremes(df, populations=f, n_boot=0, return_periods=rps)
    t = r.table
    assert set(t.period) == {"all", "tropical", OTHER}
    assert "populations tropical, other (event list)" in r.year_from
    year = t[t.period == "all"].set_index("return_period_y")["value"]
    for name in ("tropical", OTHER):
        g = t[t.period == name].set_index("return_period_y")["value"]
        assert (year >= g - 1e-9).all()  # F_year = prod F_i: never below a population
    # the year is the root of the summed rates of the populations
    lam = [r.fits[n] for n in ("tropical", OTHER)]
    for T in rps:
        tot = sum(float(g.lam(np.array([year.loc[T]]))[0]) for g in lam)
        assert tot == pytest.approx(1.0 / T, rel=1e-6)
    # each population's GPD: scipy's MLE on that population's declustered peaks
    m = population_masks(df.index, read_event_list(f))["tropical"]
    trop = r.fits["tropical"]
    u = trop.params["threshold"]
    x = df["hs"].to_numpy()
    t_h = (df.index - df.index[0]) / pd.Timedelta(hours=1)
    peaks = decluster_peaks(np.where(m, x, np.nan), t_h.to_numpy(float), u, 48.0)
    assert np.sort(trop.sample) == pytest.approx(np.sort(peaks))
    c, _, sc = stats.genpareto.fit(peaks - u, floc=0)
    ll = lambda a, b: stats.genpareto.logpdf(peaks - u, a, scale=b).sum()
    assert ll(trop.params["shape"], trop.params["scale"]) >= ll(c, sc) - 1e-6
    assert (trop.params["shape"], trop.params["scale"]) == pytest.approx(
        (c, sc), rel=2e-3, abs=2e-3
    )
    assert trop.params["rate"] == pytest.approx(peaks.size / r.record_years)
    # the cyclones dominate the long return periods: the year follows the tropical population
    assert year.loc[100.0] == pytest.approx(
        t[(t.period == "tropical") & (t.return_period_y == 100.0)]["value"].iloc[0], rel=0.05
    )
    for method in ("gev", "weibull3"):  # every method takes the populations
        rm = fit_extremes(df, populations=f, n_boot=0, method=method, return_periods=rps)
        tm = rm.table
        ym = tm[tm.period == "all"].set_index("return_period_y")["value"]
        for name in ("tropical", OTHER):
            g = tm[tm.period == name].set_index("return_period_y")["value"]
            assert (ym >= g.fillna(-np.inf) - 1e-9).all()


def test_second_population_advice_names_what_is_not_yet_done(tmp_path):
    # cyclones far above the winter storms (as in the Gulf of Mexico): the finding fires
    df, centres = cyclone_record(strong=True)
    f = tmp_path / "strong.csv"
    event_csv(f, centres)

    def second(**kw):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = fit_extremes(df, n_boot=0, **kw)
        return next((w for w in r.warnings if w.startswith("second population")), "")

    plain = second()
    assert "--populations FILE" in plain and "--by season" in plain
    seasons = second(by="season")
    assert "--populations FILE" in seasons and "(--by season)" not in seasons
    apart = second(populations=f)
    assert "--populations FILE" not in apart and "--by season" not in apart
    assert not apart or "fitted apart here as the populations tropical, other" in apart
    assert plain and seasons  # the finding itself is kept


def test_event_list_errors(tmp_path, record):
    df, _ = record
    bad = tmp_path / "bad.csv"
    bad.write_text("start,end,type\n2000-01-01,2000-01-02,tropical\nnot a date,2000-02-01,x\n")
    with pytest.raises(InputError, match=r"line 3, start: not a date"):
        read_event_list(bad)
    bad.write_text("begin,end,type\n")
    with pytest.raises(InputError, match=r"line 1: .*missing: start"):
        read_event_list(bad)
    bad.write_text("start,end,type\n2000-01-05,2000-01-02,tropical\n2000-01-01,2000-01-02,\n")
    with pytest.raises(InputError, match=r"(?s)2 problem.*line 2, end: before its start.*line 3"):
        read_event_list(bad)
    bad.write_text("start,end,type\n1995-08-01,1995-08-05,a\n1995-08-04,1995-08-09,b\n")
    with pytest.raises(DataError, match="overlap at 1995-08-04"):
        fit_extremes(df, populations=bad, n_boot=0)
    bad.write_text("start,end,type\n2030-08-01,2030-08-05,tropical\n")
    with pytest.raises(DataError, match="no step of the series falls in a 'tropical' event"):
        fit_extremes(df, populations=bad, n_boot=0)
    with pytest.raises(InputError, match="--populations works with --by all"):
        fit_extremes(df, populations=bad, by="season")
    with pytest.raises(InputError, match="cannot read"):
        read_event_list(tmp_path / "missing.csv")


def test_cli_extremes_populations(tmp_path, record):
    from wxops.cli import cli

    df, f = record
    csv = tmp_path / "s.csv"
    out = df.iloc[: 8 * 365 * 12].copy()
    out.index = out.index.strftime("%Y-%m-%d %H:%M")
    out.to_csv(csv)
    db = str(tmp_path / "wx.duckdb")
    run = lambda *a: CliRunner().invoke(cli, ["--db", db, *a])
    assert run("ingest", str(csv), "--site", "s").exit_code == 0
    r = run("extremes", "s", "--populations", str(f), "--n-boot", "0", "--format", "json")
    assert r.exit_code == 0, r.output
    rows = json.loads(r.stdout)["rows"]
    assert {"all", "tropical", OTHER} == {x["period"] for x in rows}
    r = run("extremes", "s", "--populations", str(tmp_path / "none.csv"))
    assert r.exit_code == 1 and r.stderr.startswith("error:") and "cannot read" in r.stderr
