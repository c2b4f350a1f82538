"""The ``windows`` command: weather windows per criterion, duration and period (docs/methods.md 2.5)."""

from __future__ import annotations

import click

from wxops.commands.series import (
    _criteria,
    _criteria_options,
    _drop_empty_note,
    _length_note,
    _load,
    _max_gap_option,
    _period_options,
    _series_options,
    _title,
)
from wxops.context import AppContext, pass_app
from wxops.options import refuse_unused
from wxops.output import emit, format_option
from wxops.params import MAX_HOURS, Float, FloatList

__all__ = ["windows"]


@click.command()
@click.argument("site")
@_criteria_options(
    "Hs limits [m]: the criteria hs < H, e.g. --hs 1,1.5,2,2.5.",
    "hs < 2 and wind_speed < 12",
)
@click.option(
    "--durations",
    type=FloatList(Float(0, MAX_HOURS, lo_open=True, unit="h")),
    required=True,
    metavar="D1,D2,...",
    help="Window lengths [h], e.g. --durations 6,12,24,48.",
)
@_period_options
@_max_gap_option
@click.option(
    "--all-columns", is_flag=True, help="Table: every column (CSV and JSON always have all)."
)
@_series_options
@format_option
@pass_app
def windows(
    app: AppContext,
    site: str,
    hs,
    criterion,
    durations,
    by,
    seasons,
    max_gap_h,
    all_columns,
    kind,
    dataset,
    start,
    end,
    fmt,
) -> None:
    """Weather windows: probability, waiting time and count per period (docs/methods.md 2.5).

    \b
    Examples:
      wxops windows field --hs 2 --durations 12,24,48
      wxops windows field --hs 1.5 --durations 24 --by month --format json
      wxops windows field --hs 1,1.5,2,2.5 --durations 12,24
      wxops windows field --criterion 'hs < 2 and wind_speed < 12' --durations 6,12 --by season

    p_window: fraction of steps where a window of the duration begins; waits:
    from each step to the next window start (censored when the data end first);
    p_year_with_window: fraction of years with at least one window in the period.
    """
    from wxops.weather.windows import HEADERS, MAIN_COLUMNS, window_table

    refuse_unused(
        {
            "seasons": None if by == "season" else "only applies with --by season",
            "all_columns": (
                "is for the table; JSON and CSV always have every column"
                if fmt != "table"
                else None
            ),
        }
    )
    crits = _criteria(hs, criterion)
    df = _load(app, site, kind, dataset, start, end)
    table = window_table(
        df, crits, durations, by=by, seasons=list(seasons) or None, max_gap_h=max_gap_h
    )
    first = table.iloc[0]
    _length_note(float(first["data_years"]))
    if fmt == "table":
        if not all_columns:
            table = _drop_empty_note(table[[c for c in MAIN_COLUMNS if c in table.columns]])
        # the count is of waits that run past the data (JSON/CSV keep the key `censored`)
        table = table.rename(columns=HEADERS)
    emit(
        table,
        fmt,
        title=_title(
            site,
            df,
            first,
            "waits [h]; censored_waits: waits running past the end of the data or an unfilled gap",
            max_gap_h,
        ),
    )
