"""Choice lists defined once (weather/choices.py): the CLI, the config schemas and the library share them.

The CLI check walks every command module's source: a ``click.Choice`` built from a literal list is
a second definition of a choice list, so it fails here. The library checks call each function with
a value outside its list and expect the one wording of :func:`check_choice`.
"""

from __future__ import annotations

import ast
import typing
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from wxops.weather import choices
from wxops.weather.choices import check_choice
from wxops.weather.errors import InputError

ROOT = Path(__file__).resolve().parents[1]


def _literal_choices(path: Path) -> list[tuple[int, list[str]]]:
    """(line, values) of each ``click.Choice([...])`` / ``Choice((...))`` with literal strings."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if (
            isinstance(node, ast.Call)
            and getattr(node.func, "attr", getattr(node.func, "id", None)) == "Choice"
            and node.args
            and isinstance(node.args[0], ast.List | ast.Tuple)
            and all(isinstance(e, ast.Constant) for e in node.args[0].elts)
        ):
            out.append((node.lineno, [e.value for e in node.args[0].elts]))
    return out


def test_no_command_defines_its_own_choice_list():
    found = {
        f"{p.relative_to(ROOT)}:{line}": vals
        for p in sorted((ROOT / "wxops").rglob("*.py"))
        for line, vals in _literal_choices(p)
    }
    assert not found, f"literal click.Choice lists (define them in weather/choices.py): {found}"


def test_the_walk_would_see_a_literal_list(tmp_path):
    p = tmp_path / "cmd.py"
    p.write_text('import click\nopt = click.option("--by", type=click.Choice(["a", "b"]))\n')
    assert _literal_choices(p) == [(2, ["a", "b"])]


def test_every_choice_list_is_a_tuple_of_distinct_names():
    lists = {n: getattr(choices, n) for n in choices.__all__ if n.isupper()}
    assert len(lists) >= 25
    for name, vals in lists.items():
        assert isinstance(vals, tuple) and vals, name
        assert len(set(vals)) == len(vals), name
        assert all(isinstance(v, str) and v == v.strip() and v for v in vals), name


def test_the_cli_offers_the_library_lists():
    from wxops.cli import cli as main

    def options(cmd, path=()):
        for p in getattr(cmd, "params", []):
            yield (*path, cmd.name, p.name), p
        for sub in getattr(cmd, "commands", {}).values():
            yield from options(sub, (*path, cmd.name))

    offered = {
        key: tuple(p.type.choices)
        for key, p in options(main)
        if hasattr(p.type, "choices") and key[-1] != "fmt"
    }
    want = {
        ("extremes", "by"): choices.SEASONAL_BY,
        ("extremes", "annual"): choices.ANNUAL_METHODS,
        ("operability", "method"): choices.OPERABILITY_METHODS,
        ("operability", "cell"): choices.SCATTER_CELLS,
        ("operability", "form"): choices.OPERABILITY_FORMS,
        ("operability", "by"): choices.BY_CHOICES,
        ("scatter", "values"): choices.SCATTER_VALUES,
        ("from-rao", "statistic"): choices.RESPONSE_STATISTICS,
        ("from-rao", "rao_convention"): choices.RAO_CONVENTIONS,
        ("from-response", "convert"): choices.RESPONSE_CONVERSIONS,
        ("hours-below", "by"): choices.EXCEEDANCE_BY,
        ("window-starts", "by"): choices.CALENDAR_BY,
        ("campaign", "by"): choices.CAMPAIGN_BY,
        ("campaign", "rank_by"): choices.RANK_BY,
        ("simulate", "gaps"): choices.GAP_RULES,
        ("ingest", "on_conflict"): choices.ON_CONFLICT,
        ("contours", "period"): choices.PERIOD_VARIABLES,
        ("design", "method"): choices.EXTREMES_METHODS,
    }
    for (cmd, opt), vals in want.items():
        hits = [v for k, v in offered.items() if k[-2:] == (cmd, opt)]
        assert hits, (cmd, opt)
        assert all(h == vals for h in hits), (cmd, opt, hits)


def test_check_choice_wording():
    assert check_choice("--by", "week", choices.CAMPAIGN_BY) == "week"
    with pytest.raises(InputError, match=r"^--by 'day': choose one of week, month$"):
        check_choice("--by", "day", choices.CAMPAIGN_BY)


def test_typed_literals_match_their_lists():
    from wxops.weather.ingest import OnConflict

    assert typing.get_args(OnConflict) == choices.ON_CONFLICT


def _frame(n: int = 24 * 400) -> pd.DataFrame:
    t = pd.date_range("2000-01-01", periods=n, freq="h", tz="UTC")
    rng = np.random.default_rng(3)
    hs = 1.0 + 0.8 * np.sin(np.arange(n) / 30.0) ** 2 + 0.2 * rng.random(n)
    return pd.DataFrame({"hs": hs, "tz": 4.0 + hs, "tp": 5.5 + hs}, index=t)


def test_the_library_refuses_a_value_outside_each_list():
    from wxops.activities.aggregate import rank_campaign
    from wxops.operability.operability import operability, operability_scatter
    from wxops.operability.response import read_rao
    from wxops.operability.scatter import scatter_diagram
    from wxops.weather.climate_tables import hours_below, window_start_probability
    from wxops.weather.extremes.analysis import fit_extremes
    from wxops.weather.longterm import fit_joint_model

    df = _frame()
    cases = [
        (lambda: fit_extremes(df, annual="both"), "annual 'both'", choices.ANNUAL_METHODS),
        (lambda: fit_extremes(df, by="week"), "--by 'week'", choices.SEASONAL_BY),
        (lambda: operability(df, [], method="model"), "method 'model'", None),
        (lambda: operability_scatter(df, [], cell="edge"), "cell 'edge'", None),
        (lambda: read_rao("x.csv", convention="orcaflex"), "RAO heading convention", None),
        (lambda: hours_below(df, "hs", [1.0], by="day"), "--by 'day'", choices.EXCEEDANCE_BY),
        (lambda: window_start_probability(df, "hs < 2", 24, by="month"), "--by 'month'", None),
        (lambda: fit_joint_model(df, period="tm02"), "period 'tm02'", None),
        (lambda: scatter_diagram(df, period="t1"), "period 't1'", None),
        (lambda: scatter_diagram(df).to_frame(values="pct"), "values 'pct'", None),
        (lambda: rank_campaign(None, by="year"), "--by 'year'", choices.CAMPAIGN_BY),  # type: ignore[arg-type]
    ]
    for call, start, vals in cases:
        with pytest.raises(InputError, match="choose one of") as e:
            call()
        assert str(e.value).startswith(start), str(e.value)
        if vals is not None:
            assert str(e.value).endswith(", ".join(vals)), str(e.value)
