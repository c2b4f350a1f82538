"""Numbers that are zero print as 0 (issue 21, "The first hour"): floating noise around 0 beside
a column's (or an expression's) scale, e.g. a fit that stopped at its bound (the contours' title
once read ``sigma = 1.58e-21 + 0.315 exp(...)``), prints ``0`` in ``table`` output and titles;
CSV and JSON keep the exact value.

Oracle: the rule stated in ``wxops.output.ZERO_REL`` applied by hand (|v| <= 1e-9 x the largest
finite |v| of the same column), under hypothesis, and the printed table read back.
"""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest
from click.testing import CliRunner
from hypothesis import given
from hypothesis import strategies as st

from wxops.output import ZERO_REL, emit, snap_zeros


def test_noise_beside_the_scale_is_zero_and_real_values_are_kept():
    assert snap_zeros([1.58e-21, 0.315]) == [0.0, 0.315]
    assert snap_zeros([-3e-17, 2.5, "text", None, 4]) == [0.0, 2.5, "text", None, 4]
    # a column of tiny values alone keeps them: its scale is its own
    assert snap_zeros([1e-21, 3e-21]) == [1e-21, 3e-21]
    # a small but real value (above 1e-9 of the scale) is kept
    assert snap_zeros([1e-6, 1.0]) == [1e-6, 1.0]
    out = snap_zeros([float("nan"), float("inf"), 1e-30])
    assert math.isnan(out[0]) and out[1] == float("inf") and out[2] == 1e-30


finite = st.floats(allow_nan=False, allow_infinity=False, min_value=-1e12, max_value=1e12)


@given(st.lists(finite, min_size=1, max_size=20))
def test_snap_zeros_against_the_rule_by_hand(values):
    scale = max(abs(v) for v in values)
    want = [0.0 if abs(v) <= ZERO_REL * scale else v for v in values]
    assert snap_zeros(values) == want


def _emit(df: pd.DataFrame, fmt: str, capsys) -> str:
    emit(df, fmt)
    return capsys.readouterr().out


def test_table_prints_zero_csv_and_json_keep_the_value(capsys):
    df = pd.DataFrame({"name": ["a", "b"], "sigma": [1.58e-21, 0.315], "n": [0, 3]})
    table = _emit(df, "table", capsys)
    rows = [line.split() for line in table.splitlines()[2:]]
    assert rows == [["a", "0", "0"], ["b", "0.315", "3"]]
    assert "e-21" not in table
    csv_text = _emit(df, "csv", capsys)
    assert "1.58e-21" in csv_text
    assert json.loads(_emit(df, "json", capsys))[0]["sigma"] == 1.58e-21


@pytest.mark.slow  # 9 s: the joint model fitted on 22 years
def test_contours_title_prints_sigma_b0_as_zero(tmp_path):
    """NDBC 44007's ln Tz | Hs sigma: b0 ends at its bound 0 (1.58e-21), printed 0."""
    from helpers import bundled_store

    from wxops.cli import cli

    db = tmp_path / "wx.duckdb"
    bundled_store(db, "ndbc44007")
    r = CliRunner().invoke(
        cli, ["--db", str(db), "contours", "ndbc44007", "--return-periods", "10", "--n-boot", "0"]
    )
    assert r.exit_code == 0, r.output
    title = r.stdout.splitlines()[0]
    assert "sigma = 0 + 0.315 exp(" in title, title
    js = CliRunner().invoke(
        cli,
        [
            "--db",
            str(db),
            "contours",
            "ndbc44007",
            "--return-periods",
            "10",
            "--n-boot",
            "0",
            "--format",
            "json",
        ],
    )
    sigma = json.loads(js.stdout)["model"]["sigma"]
    assert 0 <= sigma[0] < 1e-12 and sigma[1] > 0.3  # the exact fit is still in JSON


def test_api_repr_prints_noise_as_zero_and_table_keeps_it():
    from wxops.api.result import Result

    t = pd.DataFrame({"site": ["x", "x"], "b": [1.58e-21, 0.315], "n": [1, 2]})
    r = Result("contours", "test", t)
    body = repr(r).splitlines()[2:]
    assert [line.split() for line in body] == [["b", "n"], ["0", "1"], ["0.315", "2"]]
    assert "e-21" not in r._repr_html_()
    assert r.table["b"].iloc[0] == 1.58e-21  # the data are untouched
