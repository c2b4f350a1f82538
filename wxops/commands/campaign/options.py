"""What ``simulate`` and ``campaign`` share on the command line: the plan argument, reading the
site's series, writing tables, the censoring words (RP-H103 8.5.3).

Their analysis options are declared once in :mod:`wxops.activities.analyses` (the commands
take them with :func:`wxops.options.spec_options`); these are the CLI's own.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from wxops.context import AppContext
from wxops.weather.errors import InputError

if TYPE_CHECKING:  # pandas loads inside the commands (`wxops --help` stays fast)
    import pandas as pd

__all__ = ["SITE_OPTIONS", "PlanRun", "network_params", "plan_argument", "plan_run"]

#: which of the site's datasets the plan runs on
SITE_OPTIONS = [
    click.option(
        "--kind", default=None, help="Dataset kind of the site (hindcast, measured, ...)."
    ),
    click.option("--dataset", default=None, help="Dataset name within the site."),
]

#: the plan every activity command takes: an activity network or a fleet file (TOML)
plan_argument = click.argument(
    "network_file", metavar="NETWORK.toml", type=click.Path(dir_okay=False, path_type=Path)
)


def _progress(iterable, **kw):
    """tqdm on stderr when it is a terminal; the bare iterable otherwise."""
    if not sys.stderr.isatty():
        return iterable
    from tqdm import tqdm

    return tqdm(iterable, file=sys.stderr, **kw)


def _series(app: AppContext, site: str, kind: str | None, dataset: str | None) -> pd.DataFrame:
    return app.store(read_only=True).series(site, kind=kind, dataset=dataset)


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


def _censored_text(res) -> str:
    """``"12 censored (3 end, 9 gap)"``: how many starts each reason removed (docs/methods.md 6, 8)."""
    c = res.censored_counts()
    parts = [
        f"{c[f'n_censored_{r}']} {r}"
        for r in ("end", "gap", "restarts")
        if c[f"n_censored_{r}"] or r == "end"
    ]
    return f"{c['n_censored']} censored ({', '.join(parts)})"


def network_params(
    network_file: Path, alpha_text: str | None, standard: str | None, deadline_h: float | None
):
    """``(network, alpha, deadline_h)`` as ``simulate --decide-on`` reads its options.

    The network file's own ``deadline_h`` overrides ``--deadline-h`` (docs/methods.md 8).
    """
    from wxops.activities.campaign import check_standard, parse_alpha, plan_deadline
    from wxops.activities.network import load_network

    net = load_network(network_file)
    alpha = parse_alpha(alpha_text)
    check_standard(standard)
    return net, alpha, plan_deadline(net, deadline_h)


class PlanRun:
    """One plan read and run on a site, as ``simulate`` and ``campaign`` do (docs/methods.md 6, 9).

    ``plan`` (a Network or a Fleet), ``series``, ``starts``, ``run`` (the keywords of
    :func:`wxops.activities.campaign.run_plan`) and ``fleet`` (the plan is a fleet file).
    """

    def __init__(self, plan: Any, series: pd.DataFrame, starts: Any, run: dict[str, Any]):
        from wxops.activities.campaign import fleet_plan

        self.plan, self.series, self.starts, self.run = plan, series, starts, run
        self.fleet = fleet_plan(plan)

    def result(self, *, per_activity: bool = False) -> Any:
        from wxops.activities.campaign import run_plan

        return run_plan(
            self.series, self.plan, starts=self.starts, per_activity=per_activity, **self.run
        )

    def spread(self, spec: Any, by: str) -> pd.DataFrame:
        """``--perturb``: the run repeated on the record plus Hs error (a progress bar on a terminal)."""
        from wxops.activities.campaign import spread

        progress = lambda it: _progress(it, desc="realisations", total=spec.n)
        return spread(
            self.series, self.plan, spec, starts=self.starts, by=by, progress=progress, **self.run
        )


def plan_run(
    app: AppContext,
    site: str,
    network_file: Path,
    kernel: dict[str, Any],
    kind: str | None,
    dataset: str | None,
    *,
    schedule: str | None = None,
) -> PlanRun:
    """The plan file read, the site's series and the starts chosen, from the kernel's keywords
    (``kernel`` loses ``starts``, ``start_months``, ``schedule``; it keeps the run's)."""
    from wxops.activities.campaign import load_plan, plan_starts

    plan = load_plan(network_file)
    series = _series(app, site, kind, dataset)
    starts = plan_starts(series.index, kernel.pop("starts"), kernel.pop("start_months"), schedule)
    run = {k: kernel[k] for k in ("alpha", "max_gap_h", "standard", "gaps")}
    return PlanRun(plan, series, starts, run)
