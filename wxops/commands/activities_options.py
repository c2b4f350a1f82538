"""What ``simulate`` and ``campaign`` share: their options, reading them, writing tables (RP-H103 8.5.3).

One option = one definition: both commands (and ``wxops grid simulate``, through
:func:`wxops.options.options_of`) take these; :mod:`wxops.commands.activities` re-exports
the public names.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from wxops.commands.series import _max_gap_option
from wxops.context import AppContext
from wxops.weather.choices import GAP_RULES
from wxops.weather.errors import InputError

if TYPE_CHECKING:  # pandas loads inside the commands (`wxops --help` stays fast)
    import pandas as pd

__all__ = [
    "parse_alpha",
    "network_params",
    "_site_options",
    "_standard_option",
    "_starts_option",
    "_alpha_option",
    "_perturb_option",
    "_series",
    "_check_writable",
    "_write_table",
    "_censored_text",
    "_spread",
]


def _progress(iterable, **kw):
    """tqdm on stderr when it is a terminal; the bare iterable otherwise."""
    if not sys.stderr.isatty():
        return iterable
    from tqdm import tqdm

    return tqdm(iterable, file=sys.stderr, **kw)


def parse_alpha(text: str | None) -> Any:
    """``--alpha 0.8`` (a number) or ``--alpha os-h101-4-1`` / ``--alpha my_table.csv`` (a table)."""
    if text is None:
        return None
    try:
        value = float(text)
    except ValueError:
        from wxops.weather.alpha import load_alpha_table

        return load_alpha_table(text)
    if not 0 < value <= 1:
        raise InputError(f"--alpha {text}: a factor must be in (0, 1] (OP_WF = alpha * OP_LIM)")
    return value


def _series(app: AppContext, site: str, kind: str | None, dataset: str | None) -> pd.DataFrame:
    return app.store(read_only=True).series(site, kind=kind, dataset=dataset)


def _iso(ts: pd.DatetimeIndex) -> list[str]:
    import pandas as pd

    return ["" if pd.isna(t) else t.strftime("%Y-%m-%dT%H:%M:%SZ") for t in ts]


def _check_writable(*paths: Path | None) -> None:
    """Fail before the run, not after it, when an output file's folder does not exist."""
    for path in paths:
        if path is not None and not path.parent.is_dir():
            raise InputError(f"{path}: cannot write, folder {str(path.parent)!r} does not exist")


def _write_table(df: pd.DataFrame, path: Path, time_cols: list[str]) -> None:
    """CSV (times as ISO 8601 UTC, empty when censored; floats exact) or Parquet (UTC
    timestamps, null) by suffix: :func:`wxops.output.write_table`."""
    from wxops.output import write_table

    write_table(df, path, time_cols=time_cols)


_site_options = [
    click.option(
        "--kind", default=None, help="Dataset kind of the site (hindcast, measured, ...)."
    ),
    click.option("--dataset", default=None, help="Dataset name within the site."),
    click.option(
        "--start-months",
        default=None,
        metavar="MONTHS",
        help="Only starts in these months: Apr-Sep, Nov-Feb, May,Jun or 5-9.",
    ),
    _max_gap_option,
    click.option(
        "--gaps",
        type=click.Choice(GAP_RULES),
        default="censor",
        show_default=True,
        help="A longer gap is unknown weather: censor the starts that meet it (docs/methods.md 6), "
        "or count missing data as bad weather (unworkable).",
    ),
]


def _censored_text(res) -> str:
    """``"12 censored (3 end, 9 gap)"``: how many starts each reason removed (docs/methods.md 6, 8)."""
    c = res.censored_counts()
    parts = [
        f"{c[f'n_censored_{r}']} {r}"
        for r in ("end", "gap", "restarts")
        if c[f"n_censored_{r}"] or r == "end"
    ]
    return f"{c['n_censored']} censored ({', '.join(parts)})"


_standard_option = click.option(
    "--standard",
    default=None,
    metavar="NAME",
    help="Which operations an alpha TABLE applies to (weather-restricted by T_R/T_POP): "
    "os-h101-2011 (default: T_R < 96 h and T_POP < 72 h), rp-h103-2010 (T_R < 72 h) or st-n001 "
    "(T_POP < 72 h). A single --alpha number applies to every continuous activity.",
)
_starts_option = click.option(
    "--starts",
    default="daily",
    show_default=True,
    help="daily (00:00 UTC), hourly (every step), or dates: 2000-05-01,2001-05-01T06.",
)
_alpha_option = click.option(
    "--alpha",
    "alpha_text",
    default=None,
    metavar="TABLE|NUMBER",
    help="Alpha factor on the start decision of continuous activities: a table "
    "(os-h101-4-1 .. 4-5, or a file) or a number such as 0.8.",
)
_perturb_option = click.option(
    "--perturb",
    "perturb_text",
    default=None,
    metavar="sd=M,bias=M,n=N,seed=S",
    help="Also repeat on the record plus N(bias, sd) error on hs [m]; report the spread.",
)


def _check_standard(standard: str | None) -> None:
    """An unknown --standard is an error even when no alpha table uses it."""
    if standard is not None:
        from wxops.weather.alpha import get_standard

        get_standard(standard)


def network_params(
    network_file: Path, alpha_text: str | None, standard: str | None, deadline_h: float | None
):
    """``(network, alpha, deadline_h)`` as ``simulate`` reads its options (site and grid alike).

    The network file's own ``deadline_h`` overrides ``--deadline-h`` (docs/methods.md 8).
    """
    from wxops.activities import load_network

    net = load_network(network_file)
    if net.deadline_h is not None:
        deadline_h = net.deadline_h
    alpha = parse_alpha(alpha_text)
    _check_standard(standard)
    return net, alpha, deadline_h


def _spread(series, net, spec, starts, by, alpha, max_gap_h, standard, gaps):
    """``--perturb``: the run repeated on the record plus Hs error, P10/P50/P90 across realisations."""
    from wxops.activities.perturb import perturbed_spread

    return perturbed_spread(
        series,
        net,
        spec,
        starts=starts,
        by=by,
        alpha=alpha,
        max_gap_h=max_gap_h,
        standard=standard,
        gaps=gaps,
        progress=lambda it: _progress(it, desc="realisations", total=spec.n),
    )
