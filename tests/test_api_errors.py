"""The Python API speaks its own language: keywords, error wording, reprs (the first hour).

The oracles are the signatures themselves (inspect: the keywords a wrong call is told about
are exactly those the method and its library function take) and hand-written expected texts.
"""

from __future__ import annotations

import inspect

import pytest
from helpers import bundled_store

from wxops.api.result import Result, _short
from wxops.weather.errors import InputError
from wxops.weather.windows import window_table


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    import wxops.api as api

    db = bundled_store(tmp_path_factory.mktemp("api_errors") / "wxops.duckdb", "nora10")
    return api.open(db).site("nora10")


def test_a_wrong_keyword_lists_the_keywords_there_are(site):
    with pytest.raises(TypeError) as exc:
        site.windows(hs=[2.0], durations=[24])  # the CLI's --durations; the API's durations_h
    text = str(exc.value)
    assert text.startswith("Site.windows() got unexpected keyword(s) 'durations';")
    listed = text.split("its keywords are ", 1)[1].split(", ")
    # the declared parameters (the CLI's options, named as the API spells them), then dataset
    assert listed == ["hs", "criterion", "durations_h", "by", "seasons", "max_gap_h", "dataset"]
    lib = [
        p.name
        for p in inspect.signature(window_table).parameters.values()
        if p.kind is p.KEYWORD_ONLY
    ]
    assert set(lib) <= set(listed)  # every keyword of the kernel is offered
    # a keyword there is still works
    assert len(site.windows(hs=[2.0], durations_h=[24], max_gap_h=6).table) == 1


def test_library_errors_name_the_api_keyword_not_the_cli_option(site):
    with pytest.raises(InputError) as exc:
        site.windows(hs=[2.0], by="day")
    assert str(exc.value).startswith("by='day': choose one of")
    assert "--" not in str(exc.value)


def test_reprs_round_to_four_significant_digits_and_list_the_plots(site):
    res = site.windows(hs=[2.0], durations_h=[24], by="season")
    text = repr(res)
    assert "0.1597" in text and "0.15971" not in text  # p_window of DJF, 0.159711...
    plots = repr(res.plot)
    assert plots.startswith("<plots of a windows result") and ".plot.heatmap(" in plots
    assert "object at 0x" not in plots


def test_short_numbers_by_hand():
    assert [_short(v) for v in (1.58e-21, 0.15971, 211.06, 1444166.6667, -0.0)] == [
        "0",
        "0.1597",
        "211.1",
        "1444167",
        "0",
    ]
    assert repr(Result("x", "t", __import__("pandas").DataFrame({"a": [1.0]})).plot) == (
        "<no plots for a x result>"
    )
