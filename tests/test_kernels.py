"""The shared run-length / next-event kernels against plain loops (hypothesis)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.weather.kernels import next_index, run_remaining, runs, window_begins

flags = st.lists(st.booleans(), min_size=0, max_size=60).map(lambda x: np.array(x, dtype=bool))


@settings(max_examples=80, deadline=None)
@given(flags)
def test_next_index_and_run_remaining_match_loops(f):
    n = f.size
    nxt = [next((j for j in range(t, n) if f[j]), n) for t in range(n)]
    rem = []
    for t in range(n):
        k = 0
        while t + k < n and f[t + k]:
            k += 1
        rem.append(k)
    assert next_index(f).tolist() == nxt
    assert run_remaining(f).tolist() == rem


@settings(max_examples=80, deadline=None)
@given(flags, st.integers(0, 8))
def test_window_begins_match_loop(f, n_steps):
    n = f.size
    want = (
        [s for s in range(n) if s + n_steps <= n and all(f[s : s + n_steps])]
        if n_steps
        else list(range(n))
    )
    assert window_begins(f, n_steps).tolist() == want


@given(st.lists(st.integers(0, 2), max_size=40))
def test_runs_reconstruct_the_array(x):
    x = np.array(x, dtype=np.int64)
    starts, lengths, values = runs(x)
    assert np.repeat(values, lengths).tolist() == x.tolist()
    assert (starts == np.concatenate(([0], np.cumsum(lengths)[:-1]))).all() if x.size else True
    assert all(values[i] != values[i + 1] for i in range(len(values) - 1))
