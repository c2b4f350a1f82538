"""The check's own size (docs/methods.md 14): a record that *is* a realisation of the model fails
about 10 % of the statistics by chance (each statistic 5 % below, 5 % above the band).

The oracle is the test's definition: with the real record replaced by a synthetic record of the
record's length from the same model (another seed), each statistic's value is one more draw of
the blocks' distribution, so it falls outside their 5-95 % quantiles with probability about 0.1
(a little more with a finite number of blocks). Slow: two runs and a check of 400 years.
"""

from __future__ import annotations

import numpy as np
import pytest

from wxops.weather.synth.check import check_blocks
from wxops.weather.synth.simulate import simulate_blocks

pytestmark = pytest.mark.slow


def _record(model, years: int, seed: int):
    parts = list(simulate_blocks(model, years, seed))
    t = np.concatenate([p.time for p in parts])
    x = np.column_stack([np.concatenate([p.values[v] for p in parts]) for v in model.variables])
    return t, x


def test_synthetic_from_synthetic_fails_about_ten_percent():
    import tempfile
    from pathlib import Path

    from helpers import ingest_bundled

    from wxops.weather.store import Store
    from wxops.weather.synth import fit_model

    with tempfile.TemporaryDirectory() as d:
        store = Store(Path(d) / "s.duckdb")
        ingest_bundled(store)
        rec = store.series("nora10", ["hs", "tp", "wind_speed"], end="1967-12-31T21:00Z")
        store.close()
    model = fit_model(rec, order_max=8)
    t_real, x_real = _record(model, 10, seed=101)  # the "record": 10 years of the model
    real = {v: x_real[:, j] for j, v in enumerate(model.variables)}
    shares = []
    for seed in (1, 2, 3):
        t, x = _record(model, 400, seed=seed)
        res = check_blocks(real, t_real, [(t, x)], model.variables, step_h=model.step_h)
        assert res.n_blocks == 40
        shares.append(1.0 - res.score)
    fail = float(np.mean(shares))
    # the nominal size is 0.10; statistics are correlated, so the share varies around it
    assert 0.03 <= fail <= 0.22, shares
