"""``statistics``: the analysis added through its spec alone (issue #24), on every face.

Oracle: a plain per-period loop over the rows (pandas only for reading the month), with
numpy's quantile; the CLI, the API and the grid give its numbers.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from wxops.cli import cli
from wxops.weather.statistics import variable_statistics


def _reference(values: list[float], months: list[int], month: int | None, qs) -> dict:
    """The statistics of one month (None: the record), by a plain loop."""
    x = [v for v, m in zip(values, months) if (month is None or m == month) and not math.isnan(v)]
    if not x:
        return {"n_values": 0}
    n = len(x)
    mean = sum(x) / n
    out = {"n_values": n, "mean": mean, "min": min(x), "max": max(x)}
    out["std"] = math.sqrt(sum((v - mean) ** 2 for v in x) / (n - 1)) if n > 1 else float("nan")
    xs = sorted(x)
    for q in qs:  # linear interpolation between order statistics
        h = (n - 1) * q
        lo = math.floor(h)
        hi = min(lo + 1, n - 1)
        out[f"p{100 * q:.6g}"] = xs[lo] + (h - lo) * (xs[hi] - xs[lo])
    return out


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.one_of(st.floats(0, 20, allow_nan=False), st.just(float("nan"))),
        min_size=1,
        max_size=400,
    ),
    st.sampled_from(["all", "month"]),
)
def test_matches_a_plain_loop(values, by):
    idx = pd.date_range("2001-01-20", periods=len(values), freq="3h")
    frame = pd.DataFrame({"hs": values}, index=idx)
    qs = (0.1, 0.5, 0.99)
    table = variable_statistics(frame, by=by, quantiles=qs).set_index("period")
    months = list(idx.month)
    names = ["all"] if by == "all" else list(table.index)
    for k, name in enumerate(names):
        want = _reference(values, months, None if by == "all" else k + 1, qs)
        got = table.loc[name]
        assert got["n_values"] == want["n_values"]
        for key, v in want.items():
            if key != "n_values":
                assert got[key] == pytest.approx(v, rel=1e-12, abs=1e-12, nan_ok=True), key
        if want["n_values"] == 0:
            assert np.isnan(got["mean"])


def test_an_unknown_variable_names_the_columns():
    frame = pd.DataFrame({"hs": [1.0, 2.0]}, index=pd.date_range("2001", periods=2, freq="h"))
    with pytest.raises(Exception, match=r"variable 'tp' is not in the series \(it has: hs\)"):
        variable_statistics(frame, variable="tp")


@pytest.fixture(scope="module")
def db(tmp_path_factory):
    from wxops.bundled import BUNDLED
    from wxops.weather.store import Store

    path = tmp_path_factory.mktemp("stats") / "s.duckdb"
    with Store(path) as store:
        next(b for b in BUNDLED if b.site == "nora10").ingest(store)
    return path


def test_cli_and_api_give_the_kernel_numbers(db):
    import wxops

    r = CliRunner().invoke(
        cli, ["--db", str(db), "statistics", "nora10", "--by", "season", "--format", "json"]
    )
    assert r.exit_code == 0, r.output
    rows = pd.DataFrame(json.loads(r.stdout))
    site = wxops.open(db).site("nora10")
    api = site.statistics(by="season").table
    pd.testing.assert_frame_equal(rows, api, check_dtype=False)
    assert list(api["period"]) == ["DJF", "MAM", "JJA", "SON"]
    assert (api["p50"] <= api["p90"]).all() and (api["max"] >= api["p99"]).all()
    # a bad value: one error line naming the option; the API names the keyword
    r = CliRunner().invoke(cli, ["--db", str(db), "statistics", "nora10", "--quantiles", "1.5"])
    assert r.exit_code == 1 and r.stderr.startswith("error: --quantiles")
    with pytest.raises(
        Exception, match=r"quantiles=\[1.5\]: 1.5 must be a positive number in \(0, 1\)"
    ):
        site.statistics(quantiles=[1.5])
    with pytest.raises(TypeError, match="its keywords are variable, by, seasons, quantiles"):
        site.statistics(quantile=[0.5])
