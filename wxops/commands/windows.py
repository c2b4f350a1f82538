"""The ``windows`` command: weather windows per criterion, duration and period (docs/methods.md 2.5)."""

from __future__ import annotations

import click

from wxops.commands.series import (
    _drop_empty_note,
    _length_note,
    _load,
    _refuse_all_columns,
    _site_table_options,
    _title,
)
from wxops.context import AppContext, pass_app
from wxops.options import spec_params
from wxops.output import emit
from wxops.weather.analyses import WINDOWS

__all__ = ["windows"]


@click.command()
@_site_table_options(WINDOWS)
@pass_app
def windows(
    app: AppContext, site: str, all_columns, kind, dataset, start, end, fmt, **values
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
    from wxops.weather.windows import HEADERS, MAIN_COLUMNS

    _refuse_all_columns(fmt)
    params, kernel = spec_params(WINDOWS, values)
    df = _load(app, site, kind, dataset, start, end)
    table = WINDOWS.run(df, **kernel)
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
            params["max_gap_h"],
        ),
    )
