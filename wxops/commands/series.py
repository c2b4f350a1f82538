"""What the site commands share: series and period options, loading, titles, notes.

``persistence``, ``windows``, ``extremes`` and the long-term commands read a site's series
from the store with the same options (``--kind``, ``--dataset``, ``--start``, ``--end``) and
title their tables the same way (their analysis parameters are declared in
:mod:`wxops.weather.analyses`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, TypeVar

import click

from wxops.context import AppContext
from wxops.params import Time
from wxops.weather.errors import InputError

if TYPE_CHECKING:  # pandas loads inside the commands (`wxops --help` stays fast)
    import pandas as pd

    from wxops.weather.analysis import AnalysisSpec

F = TypeVar("F", bound=Callable[..., Any])

__all__ = [
    "_series_options",
    "_site_table_options",
    "_refuse_all_columns",
    "_load",
    "_max_gap_option",
    "_time_span_options",
    "_title",
    "_coverage",
    "_step",
    "_usable",
    "_length_note",
    "_drop_empty_note",
]


def _time_span_options(f):
    """``--start`` / ``--end``: the part of the series to use (a grid run takes them too)."""
    for opt in reversed(
        [
            click.option(
                "--start",
                type=Time(),
                default=None,
                help="First time to use (UTC, e.g. 1990-01-01).",
            ),
            click.option("--end", type=Time(), default=None, help="Last time to use (UTC)."),
        ]
    ):
        f = opt(f)
    return f


def _series_options(f):
    f = _time_span_options(f)  # innermost: listed after --kind and --dataset
    for opt in reversed(
        [
            click.option(
                "--kind",
                default=None,
                help="Dataset kind (hindcast, measured, nrt) [default: the site's one "
                "hindcast or measured dataset].",
            ),
            click.option("--dataset", default=None, help="Dataset name within the site."),
        ]
    ):
        f = opt(f)
    return f


def _site_table_options(spec: AnalysisSpec) -> Callable[[F], F]:
    """A site command whose table shows the main columns of ``spec``'s (``windows``,
    ``extremes``): ``SITE``, the spec's options, ``--all-columns``, the series options and
    ``--format``, in that order."""
    from wxops.options import spec_options
    from wxops.output import format_option

    all_columns = click.option(
        "--all-columns", is_flag=True, help="Table: every column (CSV and JSON always have all)."
    )

    def deco(f: F) -> F:
        for d in (format_option, _series_options, all_columns, spec_options(spec)):
            f = d(f)
        return click.argument("site")(f)

    return deco


def _refuse_all_columns(fmt: str) -> None:
    """``--all-columns`` chooses the table's columns: refused with JSON and CSV (all of them)."""
    from wxops.options import refuse_unused

    refuse_unused(
        {
            "all_columns": (
                "is for the table; JSON and CSV always have every column"
                if fmt != "table"
                else None
            ),
        }
    )


def _load(app: AppContext, site: str, kind, dataset, start, end) -> pd.DataFrame:
    df = app.store(read_only=True).series(site, kind=kind, dataset=dataset, start=start, end=end)
    if len(df) < 2:
        span = f" between {start or 'the start'} and {end or 'the end'}" if (start or end) else ""
        raise InputError(f"site {site!r} has no data{span} (empty period)")
    return df


def _max_gap_option(f):
    """``--max-gap-h`` (old name ``--max-gap``, hidden): the short-gap fill of docs/methods.md 1.3."""
    from wxops.options import param_option
    from wxops.weather.analyses import MAX_GAP

    return param_option(MAX_GAP)(f)


def _title(
    site: str, df: pd.DataFrame, row: pd.Series, extra: str, max_gap_h: float | None = None
) -> str:
    flagged = df.attrs.get("qc_flagged") or {}
    qc = "".join(
        f" ({n} {v} values flagged by QC, outside its range, count as missing)"
        for v, n in flagged.items()
        if v in df.columns
    )
    return (
        f"{site} ({df.attrs.get('kind', '?')} '{df.attrs.get('dataset', '?')}'): "
        f"{row['start']:%Y-%m-%d %H:%M} to {row['end']:%Y-%m-%d %H:%M} UTC, "
        f"step {_step(float(row['step_h']))}, {int(row['n_samples'])} samples, "
        f"{_coverage(row, max_gap_h)}{qc}, {int(row['n_segments'])} segment(s); {extra}"
    )


def _coverage(row: pd.Series, max_gap_h: float | None = None) -> str:
    """'10.4 % missing; 1.1 % filled (gaps <= 6 h), so 90.7 % usable': the parts add up."""
    missing, usable = float(row["missing_pct"]), _usable(row)
    filled = max(0.0, usable - (100.0 - missing))  # usable = present + filled
    within = f" (gaps <= {max_gap_h:g} h)" if max_gap_h is not None else ""
    return (
        f"{missing:.1f} % missing, {filled:.1f} % filled{within}: {usable:.1f} % usable "
        f"= {100.0 - missing:.1f} % present + {filled:.1f} % filled"
    )


def _step(step_h: float) -> str:
    return f"{step_h * 60:.4g} min" if step_h < 1 else f"{step_h:g} h"


def _usable(row: pd.Series) -> float:
    """Percent of the steps the statistics use (known after filling short gaps)."""
    return 100.0 * float(row["data_years"]) / float(row["record_years"])


def _length_note(years: float) -> None:
    """Years of usable data (after gap filling) against RP-H103 8.3.4 / docs/methods.md 3."""
    from wxops.weather.extremes.record import years_text

    if years < 5:
        click.echo(
            f"warning: THE RECORD HOLDS ONLY {years_text(years).upper()} OF DATA (< 5): "
            "too short for planning statistics; RP-H103 8.3.4 asks for 5-10 years for "
            "planning, 20+ for climatic variability (docs/methods.md 3)",
            err=True,
        )
    elif years < 20:
        click.echo(
            f"warning: the record holds {years_text(years)} of data (< 20): RP-H103 "
            "8.3.4 asks for 20+ years to cover climatic variability",
            err=True,
        )


def _drop_empty_note(df: pd.DataFrame) -> pd.DataFrame:
    if "note" in df.columns and not df["note"].astype(str).str.len().any():
        return df.drop(columns=["note"])
    return df
