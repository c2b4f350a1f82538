"""The extremes' shortcuts (issue 25) equal what they replace: numpy's quantile, the gap fill's
covered time, pandas' list-of-dicts table, the eager fit of the year."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.weather.extremes.quantile import quantile

QS = (0.0, 0.01, 0.5, 0.9, 0.96, 0.99, 0.995, 0.999, 1.0)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=1, max_size=60),
    st.floats(0.0, 1.0),
)
def test_equal_to_numpy_on_short_samples(values, q):
    a = np.array(values)
    assert quantile(a, q) == float(np.quantile(a, q))


@pytest.mark.parametrize("n", [4097, 20_000, 219_144])
@pytest.mark.parametrize("kind", ["ties", "continuous", "sorted", "reversed", "storms"])
def test_equal_to_numpy_on_long_records(n, kind):
    """Long records take the bounds' path: tied (Hs to 1 cm), ordered, a seasonal cycle."""
    rng = np.random.default_rng(n)
    a = rng.weibull(1.4, n) * 2.0
    if kind == "ties":
        a = np.round(a, 2)
    elif kind == "sorted":
        a = np.sort(a)
    elif kind == "reversed":
        a = np.sort(a)[::-1].copy()
    elif kind == "storms":  # autocorrelated, the largest values bunched in one stretch
        a = np.round(np.convolve(a, np.ones(48) / 48, "same") + (np.arange(n) > 0.8 * n) * 3, 2)
    before = a.copy()
    for q in QS + tuple(rng.uniform(0, 1, 20)):
        assert quantile(a, q) == float(np.quantile(a, q)), q
    assert np.array_equal(a, before)  # the input is not reordered


def test_percentiles_of_the_distribution_columns():
    """The three percentiles the table shows (50, 90, 99) as np.percentile gives them."""
    a = np.round(np.random.default_rng(3).gamma(2.0, 1.0, 100_000), 2)
    assert [quantile(a, p / 100) for p in (50, 90, 99)] == list(np.percentile(a, [50, 90, 99]))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.booleans(), min_size=1, max_size=80), st.integers(0, 6))
def test_covered_steps_are_those_the_gap_fill_fills(valid, max_steps):
    """fit_extremes' covered time (analysis._covered) against fill_short_gaps itself."""
    from wxops.weather.extremes.analysis import _covered
    from wxops.weather.gaps import fill_short_gaps

    v = np.array(valid)
    x = np.where(v, 1.0, np.nan)
    want = ~np.isnan(fill_short_gaps(x, max_steps)[0])
    assert np.array_equal(_covered(v, max_steps), want)


def _series(n_years: int = 6, seed: int = 5):
    import pandas as pd
    from helpers import series

    rng = np.random.default_rng(seed)
    n = n_years * 8766
    season = 1.0 + 0.6 * np.cos(2 * np.pi * np.arange(n) / 8766.0)
    hs = np.round(np.convolve(rng.weibull(1.3, n) * season, np.ones(12) / 12, "same"), 2)
    hs[rng.integers(0, n, 300)] = np.nan  # gaps: covered time, blocks left out
    df = series(hs, step_h=1.0)
    assert isinstance(df.index, pd.DatetimeIndex)
    return df


@pytest.mark.parametrize("method", ["pot", "gev", "weibull3"])
@pytest.mark.parametrize("by", ["all", "season", "month"])
@pytest.mark.filterwarnings("ignore")  # a 6-year record: the record-length warning
def test_the_table_is_the_list_of_dicts_frame(method, by, monkeypatch):
    """result._table builds its columns in order: the frame pandas makes from the rows, reordered
    (main columns first), with the same dtypes and missing keys as NaN."""
    import pandas as pd

    from wxops.weather.extremes import analysis, result

    seen = {}
    real = result._table

    def spy(rows, *a):
        seen["rows"] = [dict(r) for r in rows]
        return real(rows, *a)

    monkeypatch.setattr(analysis, "_table", spy)
    got = analysis.fit_extremes(_series(), method=method, by=by, n_boot=0).table
    old = pd.DataFrame(seen["rows"])
    first = ["period", "return_period_y", "value", "ci_low", "ci_high", "method"]
    old = old[first + [c for c in old.columns if c not in first]]
    pd.testing.assert_frame_equal(got, old, check_exact=True)
    assert list(got.dtypes) == list(old.dtypes)


@pytest.mark.parametrize("method", ["pot", "gev", "weibull3"])
@pytest.mark.parametrize("n_boot", [0, 25])
@pytest.mark.filterwarnings("ignore")  # a 6-year record: the record-length warning
def test_the_derived_years_own_fit_is_the_eager_one(method, n_boot):
    """With a derived year, fits["all"] is made on first read: the same parameters and
    bootstrap as fitting it right after the seasons from the same random stream (the order
    the eager fit drew in), and as the fitted year's own fit without a bootstrap."""
    from wxops.weather.extremes.analysis import _series as series_of
    from wxops.weather.extremes.analysis import fit_extremes
    from wxops.weather.extremes.fit_group import _fit_groups
    from wxops.weather.extremes.periods import _groups

    df = _series()
    res = fit_extremes(df, method=method, n_boot=n_boot, seed=3)
    s, _ = series_of(df, "hs")
    parts, shown, _ = _groups(df, "hs", "all", None, None, None, s.idx, s.valid)
    kw = {"q": None, "min_sep": 48.0, "sea_state_h": 3.0, "n_boot": n_boot}
    eager, _ = _fit_groups(parts + shown, method, s, rng=np.random.default_rng(3), **kw)
    assert list(res.fits) == list(eager)
    for name, f in eager.items():
        assert res.fits[name].params == f.params, name
        assert res.fits[name].boot.keys() == f.boot.keys()
        for k in f.boot:
            assert np.array_equal(res.fits[name].boot[k], f.boot[k]), (name, k)
    if not n_boot:
        own = fit_extremes(df, method=method, n_boot=0, annual="fit").fits["all"]
        assert own.params == res.fits["all"].params
