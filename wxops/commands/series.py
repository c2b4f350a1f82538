"""What the site commands share: series and period options, loading, titles, notes.

``persistence``, ``windows``, ``extremes`` and the long-term commands read a site's series
from the store with the same options (``--kind``, ``--dataset``, ``--start``, ``--end``,
``--by``, ``--season``) and title their tables the same way. The names are re-exported by
:mod:`wxops.commands.persistence`, where they lived first.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import click

from wxops.context import AliasOption, AppContext
from wxops.params import Time
from wxops.weather.choices import BY_CHOICES
from wxops.weather.errors import InputError

if TYPE_CHECKING:  # pandas loads inside the commands (`wxops --help` stays fast)
    import pandas as pd

__all__ = [
    "_series_options",
    "_period_options",
    "_load",
    "_criteria",
    "_criteria_options",
    "_max_gap_option",
    "_numbers",
    "_title",
    "_coverage",
    "_step",
    "_usable",
    "_length_note",
    "_drop_empty_note",
]


def _series_options(f):
    for opt in reversed(
        [
            click.option(
                "--kind",
                default=None,
                help="Dataset kind (hindcast, measured, nrt) [default: the site's one "
                "hindcast or measured dataset].",
            ),
            click.option("--dataset", default=None, help="Dataset name within the site."),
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


def _period_options(f):
    for opt in reversed(
        [
            click.option(
                "--by",
                type=click.Choice(BY_CHOICES),
                default="all",
                show_default=True,
                help="Periods: the whole record, calendar months, seasons or years.",
            ),
            click.option(
                "--season",
                "seasons",
                multiple=True,
                metavar="NAME=Mon-Mon",
                help="A season for --by season, e.g. --season summer=Apr-Sep "
                "(repeatable; default DJF, MAM, JJA, SON).",
            ),
        ]
    ):
        f = opt(f)
    return f


def _load(app: AppContext, site: str, kind, dataset, start, end) -> pd.DataFrame:
    df = app.store(read_only=True).series(site, kind=kind, dataset=dataset, start=start, end=end)
    if len(df) < 2:
        span = f" between {start or 'the start'} and {end or 'the end'}" if (start or end) else ""
        raise InputError(f"site {site!r} has no data{span} (empty period)")
    return df


def _max_gap_option(f):
    """``--max-gap-h`` (old name ``--max-gap``, hidden): the short-gap fill of docs/methods.md 1.3."""
    from wxops.params import MAX_HOURS, Float

    return click.option(
        "--max-gap-h",
        "--max-gap",
        "max_gap_h",
        cls=AliasOption,
        type=Float(0, MAX_HOURS, unit="h"),
        default=6.0,
        show_default=True,
        help="Fill gaps up to this many hours by linear interpolation [h] (docs/methods.md 1.3).",
    )(f)


def _criteria_options(hs_help: str, criterion_example: str):
    """``--hs H1,H2,...`` and ``--criterion EXPR`` (repeatable), read by :func:`_criteria`."""
    from wxops.params import HS_MAX_M, Float, FloatList

    def deco(f):
        f = click.option(
            "--criterion",
            multiple=True,
            metavar="EXPR",
            help=f"A criterion, e.g. '{criterion_example}' (repeatable).",
        )(f)
        return click.option(
            "--hs",
            type=FloatList(Float(0, HS_MAX_M, lo_open=True, unit="m")),
            default=None,
            metavar="H1,H2,...",
            help=hs_help,
        )(f)

    return deco


def _criteria(hs: str | None, criterion: tuple[str, ...]):
    if hs is not None and criterion:
        raise click.UsageError("give either --hs or --criterion, not both")
    if hs is None and not criterion:
        raise click.UsageError("give --hs 1,1.5,2 or --criterion 'hs < 2 and wind_speed < 15'")
    from wxops.weather.criteria import hs_criteria

    return hs_criteria(hs) if hs is not None else list(criterion)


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


def _numbers(spec: str | list[float], what: str, unit: str = "hours") -> list[float]:
    """``"1,2,3"`` -> floats; InputError naming the item (``is not a number of <unit>``).

    A list (an option already parsed and bounded by :class:`wxops.params.FloatList`) passes as is.
    """
    if isinstance(spec, list | tuple):
        return [float(x) for x in spec]
    out = []
    for s in spec.split(","):
        try:
            out.append(float(s))
        except ValueError:
            of = f" of {unit}" if unit else ""
            raise InputError(f"{what} {s.strip()!r} is not a number{of}") from None
    return out
