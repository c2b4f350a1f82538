"""Calendar periods: months, default and user seasons, period-years, spread."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from wxops.weather.errors import InputError
from wxops.weather.seasons import DEFAULT_SEASONS, parse_season, periods_for, spread


def test_default_seasons():
    assert [(p.name, p.months) for p in DEFAULT_SEASONS] == [
        ("DJF", (12, 1, 2)),
        ("MAM", (3, 4, 5)),
        ("JJA", (6, 7, 8)),
        ("SON", (9, 10, 11)),
    ]


def test_parse_season_and_wrap():
    p = parse_season("summer=Apr-Sep")
    assert p.name == "summer" and p.months == (4, 5, 6, 7, 8, 9)
    w = parse_season("winter = oct-MAR")
    assert w.months == (10, 11, 12, 1, 2, 3)
    assert parse_season("may=May").months == (5,)
    assert parse_season("q=1-3").months == (1, 2, 3)


@pytest.mark.parametrize("spec", ["summer", "=Apr-Sep", "x=Apx-Sep", "x=Apr-May-Jun", "x=13-2"])
def test_parse_season_errors(spec):
    with pytest.raises(InputError, match="season"):
        parse_season(spec)


def test_period_year_of_wrapping_season():
    idx = pd.date_range("2000-11-15", "2001-03-15", freq="15D", tz="UTC")
    month, year = idx.month.to_numpy(), idx.year.to_numpy()
    djf = DEFAULT_SEASONS[0]
    m = djf.mask(month, year)
    assert idx[m].month.tolist() == [12, 12, 1, 1, 2, 2]
    # December 2000 belongs to the winter of 2001, with January-February 2001
    assert set(djf.period_year(month, year)[m]) == {2001}
    assert (DEFAULT_SEASONS[1].period_year(month, year) == year).all()


def test_periods_for():
    idx = pd.date_range("1999-12-01", "2001-01-31", freq="D", tz="UTC")
    assert [p.name for p in periods_for("all", idx)] == ["all"]
    assert [p.name for p in periods_for("month", idx)][:3] == ["Jan", "Feb", "Mar"]
    assert [p.name for p in periods_for("year", idx)] == ["1999", "2000", "2001"]
    assert [p.name for p in periods_for("season", idx, ["a=Jan-Jun", "b=Jul-Dec"])] == ["a", "b"]
    with pytest.raises(InputError, match="only used with --by season"):
        periods_for("month", idx, ["a=Jan-Jun"])
    with pytest.raises(InputError, match="given twice"):
        periods_for("season", idx, ["a=Jan-Jun", "a=Jul-Dec"])
    with pytest.raises(InputError, match="--by"):
        periods_for("week", idx)


def test_spread():
    assert spread([1, 2, 3, 4, np.nan]) == pytest.approx(
        list(np.percentile([1, 2, 3, 4], [10, 50, 90]))
    )
    assert np.isnan(spread([np.nan])[0])
