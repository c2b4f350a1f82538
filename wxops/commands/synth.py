"""``wxops synth fit|run|check``: synthetic long records (docs/methods.md 14; RP-H103 8.5.1.3)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from wxops.context import AppContext, pass_app
from wxops.output import emit, format_option
from wxops.params import MAX_HOURS, Float, Int
from wxops.weather.choices import SYNTH_GROUPS, SYNTH_RESIDUALS
from wxops.weather.errors import InputError

if TYPE_CHECKING:
    import pandas as pd

    from wxops.weather.store import Store

__all__ = ["synth", "COMMANDS", "campaign_bands"]

#: the most synthetic years one run writes
MAX_YEARS = 10_000


@click.group("synth")
def synth() -> None:
    """Synthetic long records: fit a generator to a site's record, run it, check it.

    \b
    Examples:
      wxops synth fit nora10
      wxops synth run nora10 --years 250 --seed 1 --dataset synth250
      wxops synth check nora10 --dataset synth250
      wxops campaign nora10 data/examples/network_module_lift.toml --dataset synth250
    """


def _variables(text: str | None) -> list[str] | None:
    if text is None:
        return None
    out = [v.strip() for v in text.split(",") if v.strip()]
    if not out:
        raise InputError("--variables: name at least one variable, e.g. hs,tp,wind_speed")
    return out


@synth.command("fit")
@click.argument("site")
@click.option(
    "--variables",
    default=None,
    metavar="V1,V2,...",
    help="Variables to model [default: those of hs,tp,wind_speed,wave_dir the record has]; "
    "directions are modelled as their cosine and sine.",
)
@click.option(
    "--order-max",
    type=Int(1, 200, unit="steps"),
    default=24,
    show_default=True,
    help="Largest VAR order BIC may choose [steps].",
)
@click.option(
    "--order",
    type=Int(1, 200, unit="steps"),
    default=None,
    help="A fixed VAR order instead of BIC's choice [steps].",
)
@click.option(
    "--dataset",
    default=None,
    help="Record to fit on (default: the site's hindcast or measured one).",
)
@click.option("--kind", default=None, help="Kind of that record (hindcast, measured, ...).")
@click.option(
    "--max-gap-h",
    type=Float(0, MAX_HOURS, unit="h"),
    default=6.0,
    show_default=True,
    help="Gaps up to this long are filled before the fit (docs/methods.md 1.3) [h].",
)
@format_option
@pass_app
def fit_cmd(
    app: AppContext,
    site: str,
    variables: str | None,
    order_max: int,
    order: int | None,
    dataset: str | None,
    kind: str | None,
    max_gap_h: float,
    fmt: str,
) -> None:
    """Fit the synthetic-record model of SITE and store it with the site (docs/methods.md 14).

    Per variable a marginal that changes with the day of year (Fourier series) maps values to
    normal scores; a VAR on the scores (statsmodels, order by BIC up to --order-max) fitted on
    the gap-free stretches carries persistence and the dependence between variables; Hs and
    the period keep the record's steepness limit.

    \b
    Examples:
      wxops synth fit nora10
      wxops synth fit nora10 --variables hs,tp,wind_speed --order-max 12 --format json
    """
    from wxops.weather.synth.site import fit_site, fit_summary

    store = app.store()
    model_id, model = fit_site(
        store,
        site,
        variables=_variables(variables),
        order_max=order_max,
        order=order,
        dataset=dataset,
        kind=kind,
        max_gap_h=max_gap_h,
    )
    out = fit_summary(model_id, model)
    rows = [{"key": k, "value": v} for k, v in out.items() if k not in ("bic", "columns")]
    # JSON: the whole summary; the table: its headline over the rows (CSV: the rows)
    emit(
        out if fmt == "json" else rows,
        fmt,
        title=f"synthetic-record model {model_id} of {site}: VAR({out['order']}) on "
        f"{', '.join(out['columns'])}; {out['equations']} equations from {out['stretches']} "
        f"gap-free stretch(es) of {out['dataset']} ({out['record_years']} years, step "
        f"{out['step_h']:g} h); largest root {out['largest_root']:.4f}",
    )


@synth.command("run")
@click.argument("site")
@click.option(
    "--years", type=Int(1, MAX_YEARS, unit="years"), required=True, help="Synthetic years to write."
)
@click.option(
    "--seed",
    type=Int(0, 2**63 - 1),
    required=True,
    help="Random seed (the same seed gives the same dataset).",
)
@click.option("--dataset", required=True, help="Name of the new synthetic dataset.")
@click.option(
    "--model", "model_id", type=Int(1), default=None, help="Model id [default: the site's latest]."
)
@click.option(
    "--residuals",
    type=click.Choice(SYNTH_RESIDUALS),
    default="gaussian",
    show_default=True,
    help="VAR innovations: Gaussian with the fit's covariance, or the fit's residuals resampled.",
)
@format_option
@pass_app
def run_cmd(
    app: AppContext,
    site: str,
    years: int,
    seed: int,
    dataset: str,
    model_id: int | None,
    residuals: str,
    fmt: str,
) -> None:
    """Write YEARS synthetic years of SITE to the store as dataset NAME (kind synthetic).

    Written block by block in one transaction (memory bounded); the provenance names the
    model and the seed. Every analysis reads the dataset as it reads a record
    (``--dataset NAME``): pandas' calendar holds 584 years from 1678 and its time spans 292, so
    runs for ``simulate`` and ``campaign`` stay below 292 years (run several with other seeds);
    longer runs are for ``synth check`` and the statistics (which read blocks themselves).

    \b
    Examples:
      wxops synth run nora10 --years 250 --seed 1 --dataset synth250
      wxops windows nora10 --dataset synth250 --hs 2 --durations 24
    """
    from wxops.weather.synth.site import run_site

    rep = run_site(
        app.store(),
        site,
        years=years,
        seed=seed,
        dataset=dataset,
        model_id=model_id,
        residuals=residuals,
    )
    out = rep.to_dict()
    emit(
        out if fmt == "json" else [{"key": k, "value": v} for k, v in out.items()],
        fmt,
        title=f"synthetic dataset {dataset!r} of {site}: {years} years, {rep.n_steps} steps of "
        f"{rep.step_h:g} h from model {rep.model_id}, seed {seed}",
    )


@synth.command("check")
@click.argument("site")
@click.option("--dataset", required=True, help="The synthetic dataset to check.")
@click.option(
    "--group",
    "groups",
    type=click.Choice(SYNTH_GROUPS),
    multiple=True,
    help="Table: list the statistics of this group (repeatable) instead of the summary.",
)
@click.option("--failed", is_flag=True, help="Table: list only the statistics that fail.")
@click.option(
    "--plots",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Write one figure per group (check_GROUP.png) into this folder.",
)
@format_option
@pass_app
def check_cmd(
    app: AppContext,
    site: str,
    dataset: str,
    groups: tuple[str, ...],
    failed: bool,
    plots: Path | None,
    fmt: str,
) -> None:
    """The Monte Carlo check of a synthetic dataset against its record (docs/methods.md 14).

    The synthetic record is cut into blocks of the record's length; a statistic passes when
    the record's value lies between the 5 % and 95 % quantiles of the blocks' values. Groups:
    marginals (monthly quantiles), persistence (Nc, mean calm duration at 4 Hs thresholds),
    windows (p_window 12/24/48 h), correlations (lags 1-48 h, Hs-wind), extremes (annual
    maxima). The share passing is the generator's score.

    \b
    Examples:
      wxops synth check nora10 --dataset synth250
      wxops synth check nora10 --dataset synth250 --format json
      wxops synth check nora10 --dataset synth250 --group persistence --failed
      wxops synth check nora10 --dataset synth250 --plots figures/
    """
    from wxops.weather.synth.site import check_site

    if plots is not None and not plots.is_dir():
        raise InputError(f"--plots {plots}: no such folder")
    res = check_site(app.store(read_only=True), site, dataset)
    if plots is not None:
        from wxops.figures import save_figure
        from wxops.reports.plots.synth import check_group_figure

        for g in SYNTH_GROUPS:
            fig = check_group_figure(res.table, res.blocks, g, caption=_caption(res))
            save_figure(fig, plots / f"check_{g}.png", dpi=120)
    if fmt == "json":
        emit({**res.to_dict(), "statistics": res.table}, fmt)
        return
    table: Any = res.groups
    if groups or failed:
        table = res.table
        if groups:
            table = table[table["group"].isin(groups)]
        if failed:
            table = table[~table["passed"]]
    emit(
        table,
        fmt,
        title=f"check of {dataset!r} ({res.meta['years']} synthetic years, model "
        f"{res.meta['model_id']}, seed {res.meta['seed']}) against {res.meta['record']} "
        f"({res.meta['record_years']} years): {res.n_blocks} blocks of {res.block_steps} "
        f"steps; Hs thresholds {', '.join(f'{t:g}' for t in res.thresholds)} m; "
        f"score {res.score:.1%}",
    )


def _caption(res: Any) -> str:
    m = res.meta
    return (
        f"{m['site']}: {m['dataset']} ({m['years']} synthetic years, seed {m['seed']}) against "
        f"{m['record']}; {res.n_blocks} blocks"
    )


def campaign_bands(
    app: AppContext | Store, series: pd.DataFrame, result: Any, by: str, table: pd.DataFrame
) -> pd.DataFrame:
    """``table`` (one row per start period with ``p50_h``/``p90_h``) with the 90 % band of each
    across record-length blocks beside it, when ``series`` is a synthetic dataset
    (docs/methods.md 14); unchanged otherwise."""
    if series.attrs.get("kind") != "synthetic":
        return table
    import numpy as np

    from wxops.activities.aggregate import period_labels
    from wxops.weather.synth.bands import block_bands
    from wxops.weather.synth.storage import synthetic_run

    store = app.store(read_only=True) if isinstance(app, AppContext) else app
    run = synthetic_run(store, str(series.attrs["site"]), str(series.attrs["dataset"]))
    keys, labels = period_labels(result.start, by)
    bands = block_bands(
        result.start,
        result.duration_h,
        np.asarray(result.censored),
        keys,
        labels,
        block_h=float(run["block_steps"]) * float(run["step_s"]) / 3600.0,
        origin=series.index[0],
        end=series.index[-1],
        step_h=float(series.attrs["step_h"]),
    )
    return table.merge(bands, on="period", how="left")


COMMANDS: list[click.Command] = [synth]
