"""Short-gap filling (docs/methods.md 1.3): hand cases, directions through north, a plain-loop reference."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from helpers import ref_fill
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.weather.gaps import fill_frame_gaps, fill_short_gaps, max_gap_steps


def test_hand_cases():
    nan = np.nan
    y, k = fill_short_gaps(np.array([1.0, nan, nan, 4.0, nan, nan, nan, 8.0, nan]), 2)
    np.testing.assert_allclose(y[:4], [1, 2, 3, 4])
    assert np.isnan(y[4:7]).all() and np.isnan(y[8]) and k == 2  # too long, and the open end
    y, _ = fill_short_gaps(np.array([nan, 1.0, nan]), 5)
    assert np.isnan(y[0]) and np.isnan(y[2])  # no valid sample on one side
    assert (
        max_gap_steps(6.0, 3.0) == 2
        and max_gap_steps(6.0, 1.0) == 6
        and max_gap_steps(6.0, 1 / 6) == 36
    )


def test_directions_fill_through_north():
    y, _ = fill_short_gaps(np.array([350.0, np.nan, 10.0]), 1, circular=True)
    assert y[1] == 0.0
    df = pd.DataFrame({"wave_dir": [340.0, np.nan, np.nan, 10.0], "hs": [1.0, np.nan, np.nan, 4.0]})
    out = fill_frame_gaps(df, ["wave_dir", "hs"], step_h=1.0, max_gap_h=2.0)
    np.testing.assert_allclose(out["wave_dir"], [340, 350, 0, 10])
    np.testing.assert_allclose(out["hs"], [1, 2, 3, 4])


@settings(max_examples=80, deadline=None)
@given(
    st.lists(st.one_of(st.floats(0, 10), st.just(math.nan)), min_size=1, max_size=60),
    st.integers(0, 8),
)
def test_matches_plain_loop(values, max_steps):
    got, n = fill_short_gaps(np.array(values), max_steps)
    want = ref_fill(values, max_steps)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    assert n == int(np.isnan(values).sum() - np.isnan(want).sum())
