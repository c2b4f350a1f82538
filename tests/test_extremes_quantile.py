"""The extremes' quantile and covered time equal numpy's and the gap fill's (issue 25)."""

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
