"""``wxops campaign SITE NETWORK.toml``: start months (or weeks) of a campaign ranked, or two
campaigns compared start by start (RP-H103 8.5.3; docs/methods.md 6, 9).

The options are :data:`wxops.activities.analyses.CAMPAIGN`'s and the ranking and the
comparison :mod:`wxops.activities.campaign`'s; this module keeps the views (a fleet's in
:mod:`wxops.commands.campaign.fleet`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from wxops.activities.analyses import CAMPAIGN
from wxops.commands.campaign.options import SITE_OPTIONS, _censored_text, plan_argument, plan_run
from wxops.commands.synth import campaign_bands
from wxops.context import AppContext, pass_app
from wxops.options import spec_options, spec_params
from wxops.output import apply_options, emit, format_option

__all__ = ["campaign_cmd"]


@click.command("campaign")
@click.argument("site")
@plan_argument
@spec_options(CAMPAIGN)
@apply_options(SITE_OPTIONS)
@format_option
@pass_app
def campaign_cmd(
    app: AppContext,
    site: str,
    network_file: Path,
    kind: str | None,
    dataset: str | None,
    fmt: str,
    **values: Any,
) -> None:
    """Rank start months (or weeks) of a campaign by P50, then P90 duration, then P50 waiting.

    \b
    Examples:
      wxops campaign nora10 data/examples/network_campaign.toml --start-months Mar-Sep
      wxops campaign nora10 campaign.toml --by week --format csv
      wxops campaign nora10 campaign.toml --start-months Apr-Aug --perturb sd=0.2,n=20,seed=1
      wxops campaign nora10 data/examples/campaign_fleet.toml --rank-by cost_p50
      wxops campaign nora10 two_vessels.toml --compare one_vessel.toml

    With --perturb the ranking (on the record) gains the spread of each
    period's P50 and P90 across realisations of the record plus Hs error.
    """
    from wxops.activities.campaign import (
        SPREAD_COLUMNS,
        check_compare,
        check_ranking,
        compare_plans,
        load_plan,
        perturbation,
        rank_plan,
        ranking_summary,
    )

    params, kernel = spec_params(CAMPAIGN, values)
    by, rank_by, spec = params["by"], params["rank_by"], kernel["perturb"]
    if params["compare"] is not None:  # docs/methods.md 9: a paired comparison
        check_compare(perturb=spec, rank_by=rank_by)
        pr = plan_run(app, site, network_file, kernel, kind, dataset)
        b = load_plan(params["compare"])
        out = compare_plans(pr.series, pr.plan, b, starts=pr.starts, by=by, site=site, **pr.run)
        return _comparison_view(out, site, fmt)
    pr = plan_run(app, site, network_file, kernel, kind, dataset)
    check_ranking(pr.plan, perturb=spec, rank_by=rank_by)
    res = pr.result()
    ranked = rank_plan(res, by=by, rank_by=rank_by)
    if pr.fleet:
        from wxops.commands.campaign import fleet

        if fmt == "json":
            return emit(ranking_summary(res, ranked, site=site, by=by, rank_by=rank_by), fmt)
        return fleet.ranking(res, ranked, site, by, rank_by, fmt)
    ranked = campaign_bands(app, pr.series, res, by, ranked)  # a synthetic record: P50/P90 bands
    if spec is not None:
        ranked = ranked.merge(pr.spread(spec, by)[SPREAD_COLUMNS], on="period", how="left")
    if fmt == "json":
        out = ranking_summary(res, ranked, site=site, by=by, rank_by=rank_by)
        return emit(out | ({"perturbation": perturbation(spec)} if spec else {}), fmt)
    _network_view(res, ranked, pr.plan, site, by, fmt, spec)


def _network_view(res, ranked, net, site: str, by: str, fmt: str, spec) -> None:
    """A network's ranking as a table (its header lines first) or CSV."""
    if fmt == "table":
        click.echo(
            f"campaign {net.name!r} ({len(net)} activities) on {site}: {res.n_starts} starts, "
            f"{_censored_text(res)}; without weather {res.base_h:g} h; best start first"
        )
        for note in res.notes:
            click.echo(f"  {note}")
        for w in res.censoring_warnings(by):
            click.echo(f"  warning: {w}")
        if spec is not None:
            click.echo(
                f"  perturbed: hs + N({spec.bias_m:g}, {spec.sd_m:g}) m, {spec.n} realisations; "
                "p50_h_p10/p90 = P10/P90 of the period's P50 across realisations"
            )
    emit(ranked, fmt)


def _comparison_view(out: dict[str, Any], site: str, fmt: str) -> None:
    """``--compare``: A against B start by start, as JSON, a table or CSV."""
    from wxops.activities.compare import PAIRED_COLUMNS

    if fmt == "json":
        emit(out, fmt)
        return
    table = out["comparison"]
    if fmt == "table":
        click.echo(
            f"A = {out['a']!r} ({out['n_censored_a']} censored) against B = {out['b']!r} "
            f"({out['n_censored_b']} censored) on {site}: {out['n_starts']} starts, "
            f"{out['n_paired']} uncensored in both (paired); d_ = percentiles of the per-start "
            "differences A - B over the paired starts; p_a_faster / p_a_cheaper = share of "
            "paired starts where A is faster / cheaper"
        )
        for nm, ws in out["censoring_warnings"].items():
            for w in ws:
                click.echo(f"  warning ({nm}): {w}")
        table = table[[c for c in PAIRED_COLUMNS if c in table.columns]]
    emit(table, fmt)
